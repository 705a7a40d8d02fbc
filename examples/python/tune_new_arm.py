#!/usr/bin/env python3
"""Tune the cascaded PID of an aerial manipulator with longer, heavier links
than the seed's (Table 5.1) and plot the front.

    PYTHONPATH=build/release/python /usr/bin/python3 examples/python/tune_new_arm.py \\
        --link-length 0.15 --link-mass 0.08 --population 24 --generations 10

sera.tune is the library call under `sera tune`: it writes the same run folder
(pareto.csv, summary.json, config.yaml, plots) and returns the front. This
script prints the knee's gains and goals and, with matplotlib installed,
writes front.png: the front in its two objectives, A, B, the knee and the
seed's manual set 4 flown on the same arm.
"""
import argparse

import numpy as np

import sera


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--link-length", type=float, default=0.15, help="every link's length (m)")
    parser.add_argument("--link-mass", type=float, default=0.08, help="every link's mass (kg)")
    parser.add_argument("--population", type=int, default=24)
    parser.add_argument("--generations", type=int, default=10)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--run", default=None, help="run folder (default runs/tune-<timestamp>)")
    parser.add_argument("--out", default="front.png", help="plot file (needs matplotlib)")
    args = parser.parse_args()

    r = sera.tune(link_length=args.link_length, link_mass=args.link_mass, population=args.population,
                  generations=args.generations, seed=args.seed, out=args.run)
    print(r["summary"].brief_report())
    print(f"run folder: {r['out_dir']}")
    front, names = r["front"], r["objective_names"]
    if r["knee"] is None:
        raise SystemExit("no gain set kept the arm flying; try more generations")
    knee = r["knee"]
    print(f"front: {len(front['names'])} gain sets; knee (row {knee}) "
          + ", ".join(f"{n} {v:.4g}" for n, v in zip(names, front["objectives"][knee]))
          + ("" if front["meets_hard_goals"][knee] else "; misses a hard goal"))
    for goal, value in zip(r["goal_names"], front["goals"][knee]):
        print(f"  {goal:>24} {value:10.4g}   (<= 1 meets the goal)")
    for name, value in zip(r["gain_names"], front["gains"][knee]):
        print(f"  {name:>9} {value:8.3f}")

    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no plot")
        return
    f = front["objectives"][front["flies"]]
    order = np.argsort(f[:, 0])
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    ax.plot(f[order, 0], f[order, 1], "o-", ms=4, label="NSGA-II front")
    for key, style in (("a", "g^"), ("b", "bv"), ("knee", "r*")):
        row = r[key]
        if row is not None:
            ax.plot(*front["objectives"][row, :2], style, ms=12 if key == "knee" else 9, label=key)
    manual = r["manual"]
    set4 = manual["names"].index("set4")
    if manual["flies"][set4]:
        ax.plot(*manual["objectives"][set4, :2], "ks", label="manual set 4")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(names[0])
    ax.set_ylabel(names[1])
    ax.set_title(f"links {args.link_length} m, {args.link_mass} kg: "
                 f"{args.population} x {args.generations} generations")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()

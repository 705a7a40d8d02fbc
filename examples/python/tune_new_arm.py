#!/usr/bin/env python3
"""Tune the cascaded PID of an aerial manipulator with longer, heavier links
than the seed's (Table 5.1) and plot the front.

    PYTHONPATH=build/release/python /usr/bin/python3 examples/python/tune_new_arm.py \\
        --link-length 0.15 --link-mass 0.08 --population 24 --generations 10

sera.tune is the library call under `sera tune`: it writes the same run folder
(runs/tune-<timestamp>: pareto.csv, summary.json, config.yaml, plots) and
returns the front. By default this script tunes the two soft goals alone
(Bryson-normalised tracking and smoothness), warm-started from the seed's set
4, so that a short run traces a whole front; --default-goals keeps `sera
tune`'s hard goals too. It prints the knee's goals and gains and, with
matplotlib installed, writes front.png in the run folder: the front, A, B, the
knee and the seed's manual set 4 flown on the same arm.
"""
import argparse
import os

import numpy as np

import sera


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--link-length", type=float, default=0.15, help="every link's length (m)")
    parser.add_argument("--link-mass", type=float, default=0.08, help="every link's mass (kg)")
    parser.add_argument("--population", type=int, default=24)
    parser.add_argument("--generations", type=int, default=10)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--initial-population", default="set4",
                        help="warm start: set names or a gains CSV (the seed's set 4 flies most arms)")
    parser.add_argument("--default-goals", action="store_true",
                        help="sera tune's default goals (hard limits on deviation, overshoot, settling, tilt; "
                             "they take more generations to meet on a new arm) instead of the two soft goals alone")
    parser.add_argument("--run", default=None, help="run folder (default runs/tune-<timestamp>)")
    parser.add_argument("--out", default=None, help="plot file (default: front.png in the run folder; needs matplotlib)")
    args = parser.parse_args()

    # The soft goals alone (Bryson-normalised tracking and smoothness, the
    # defaults' objectives) make a quick run trace a whole front.
    soft_only = {"tuning": {"goals": [{"type": "tracking"}, {"type": "smoothness"}]}}
    r = sera.tune(None if args.default_goals else soft_only, link_length=args.link_length,
                  link_mass=args.link_mass, population=args.population, generations=args.generations,
                  seed=args.seed, initial_population=args.initial_population, out=args.run)
    print(r["summary"].brief_report())
    print(f"run folder: {r['out_dir']}; fly the knee with: sera simulate --run {r['out_dir']} --row knee")
    front, names = r["front"], r["objective_names"]
    if r["knee"] is None:
        raise SystemExit("no gain set kept the arm flying; try more generations")
    knee = r["knee"]
    print(f"front: {len(front['names'])} gain sets; knee (row {knee}) "
          + ", ".join(f"{n} {v:.4g}" for n, v in zip(names, front["objectives"][knee]))
          + ("" if front["meets_hard_goals"][knee] else "; misses a hard goal"))
    hard = {g["name"]: g["hard"] for g in r["report"]["goals"]}
    for goal, value in zip(r["goal_names"], front["goals"][knee]):
        print(f"  {goal:>24} {value:10.4g}   " + ("hard goal (met when <= 1)" if hard[goal] else "objective"))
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
            ax.plot(*front["objectives"][row, :2], style, ms=12 if key == "knee" else 9,
                    label={"a": "A", "b": "B"}.get(key, key))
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
    png = args.out or os.path.join(r["out_dir"], "front.png")
    fig.savefig(png, dpi=120)
    print(f"wrote {png}")


if __name__ == "__main__":
    main()

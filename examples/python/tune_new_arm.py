#!/usr/bin/env python3
"""Tune the cascaded PID of an aerial manipulator with longer, heavier links
than the seed's (Table 5.1) and plot the G1-G2 front.

    PYTHONPATH=build/release/python python3 examples/python/tune_new_arm.py \
        --link-length 0.15 --link-mass 0.08 --population 40 --generations 20

Prints the knee point's gains and metrics; with matplotlib installed, writes
front.png (the front, the knee and the seed's manual set 4 for comparison).
"""
import argparse

import numpy as np

import sera


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--link-length", type=float, default=0.15, help="every link's length (m)")
    parser.add_argument("--link-mass", type=float, default=0.08, help="every link's mass (kg)")
    parser.add_argument("--population", type=int, default=40)
    parser.add_argument("--generations", type=int, default=20)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--out", default="front.png", help="plot file (needs matplotlib)")
    args = parser.parse_args()

    problem = sera.PidTuningProblem(link_length=args.link_length, link_mass=args.link_mass)
    solver = sera.Nsga2(population_size=args.population, generations=args.generations,
                        seed=args.seed, num_threads=0)
    front = solver.solve(problem)
    print(front.brief_report())
    feasible = front.g[:, 0] <= 0
    f, x = front.f[feasible], front.x[feasible]
    if len(f) == 0:
        raise SystemExit("no gain set kept the arm flying; try more generations")

    knee = sera.knee_point_index(f)
    metrics = problem.simulate(x[knee])
    print(f"front: {len(f)} gain sets; knee G1 {f[knee, 0]:.6g}, G2 {f[knee, 1]:.6g}, "
          f"link overshoot {metrics['overshoot_deg']} deg")
    for name, value in zip(problem.gain_names(), x[knee]):
        print(f"  {name:>9} {value:8.3f}")

    manual = sera.simulate(gains="set4", link_length=args.link_length, link_mass=args.link_mass)
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no plot")
        return
    order = np.argsort(f[:, 0])
    fig, ax = plt.subplots(figsize=(6, 4.5))
    ax.plot(f[order, 0], f[order, 1], "o-", ms=4, label="NSGA-II front")
    ax.plot(f[knee, 0], f[knee, 1], "r*", ms=14, label="knee")
    ax.plot(manual["metrics"]["g1"], manual["metrics"]["g2"], "ks", label="manual set 4")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("G1 (tracking error)")
    ax.set_ylabel("G2 (control rate)")
    ax.set_title(f"links {args.link_length} m, {args.link_mass} kg")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()

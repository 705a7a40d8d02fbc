#!/usr/bin/env python3
"""Wall time of `sera tune` (its default case unless --config) for one or
more sera binaries, run alternately, with the load average before and after.
Prints JSON. A benchmark, not a test: quote ratios measured in one run.

  bench/tune_wall.py --repeats 3 --threads 2 build/release/sera /tmp/base/sera > bench/results/x.json

--threads 1,2 runs every binary at each thread count in turn within each
repeat (so a machine whose speed drifts slows both alike) and adds the
medians per thread count and the scaling, the first count's median over the
last's.
"""
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

from bench_script import builds_parser, load_average


def main():
    p = builds_parser(__doc__)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--threads", default="2", help="a thread count, or several separated by commas (1,2)")
    p.add_argument("--config", default=None)
    a = p.parse_args()
    if a.repeats < 1:
        p.error("--repeats: expected >= 1")
    try:
        threads = [int(t) for t in a.threads.split(",")]
    except ValueError:
        p.error(f"--threads: expected a count or counts separated by commas (1,2), got {a.threads!r}")
    if not threads or any(t < 0 for t in threads):
        p.error(f"--threads: expected counts >= 0 (0: all cores), got {a.threads!r}")
    out = {"load_average_at_start": load_average(), "threads": threads[0] if len(threads) == 1 else threads,
           "config": a.config or "embedded default", "cpus": os.cpu_count(), "runs": {b: [] for b in a.binaries}}
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(a.repeats):
            for i, b in enumerate(a.binaries):
                for t in threads:
                    folder = os.path.join(tmp, f"run{i}_{r}_{t}")
                    cmd = [b, "tune", "--quiet", "--threads", str(t), "--out", folder]
                    if a.config:
                        cmd[2:2] = ["--config", a.config]
                    t0 = time.perf_counter()
                    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
                    wall = time.perf_counter() - t0
                    with open(os.path.join(folder, "summary.json")) as f:
                        s = json.load(f)
                    run = {"process_wall_s": wall, "solver_wall_s": s["wall_time_s"], "evaluations": s["evaluations"]}
                    if len(threads) > 1:
                        run["threads"] = t
                    out["runs"][b].append(run)

    def median(v, key, t=None):
        return statistics.median(x[key] for x in v if t is None or x["threads"] == t)

    if len(threads) == 1:
        out["median_process_wall_s"] = {b: median(v, "process_wall_s") for b, v in out["runs"].items()}
    else:
        for key in ("process_wall_s", "solver_wall_s"):
            out["median_" + key] = {b: {str(t): median(v, key, t) for t in threads} for b, v in out["runs"].items()}
        out["scaling"] = {b: {key: median(v, key, threads[0]) / median(v, key, threads[-1])
                              for key in ("process_wall_s", "solver_wall_s")} for b, v in out["runs"].items()}
    out["load_average_at_end"] = load_average()
    json.dump(out, sys.stdout, indent=2)
    print()


if __name__ == "__main__":
    main()

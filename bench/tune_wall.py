#!/usr/bin/env python3
"""Wall time of `sera tune` (its default case unless --config) for one or
more sera binaries, run alternately, with the load average before and after.
Prints JSON. A benchmark, not a test: quote ratios measured in one run.

  bench/tune_wall.py --repeats 3 --threads 2 build/release/sera /tmp/base/sera > bench/results/x.json
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time


def load_average():
    with open("/proc/loadavg") as f:
        return f.read().split()[:3]


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("binaries", nargs="+")
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--config", default=None)
    a = p.parse_args()
    if a.repeats < 1:
        sys.exit("--repeats: expected >= 1")
    out = {"load_average_at_start": load_average(), "threads": a.threads, "config": a.config or "embedded default",
           "cpus": os.cpu_count(), "runs": {b: [] for b in a.binaries}}
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(a.repeats):
            for i, b in enumerate(a.binaries):
                folder = os.path.join(tmp, f"run{i}_{r}")
                cmd = [b, "tune", "--quiet", "--threads", str(a.threads), "--out", folder]
                if a.config:
                    cmd[2:2] = ["--config", a.config]
                t0 = time.perf_counter()
                subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
                wall = time.perf_counter() - t0
                with open(os.path.join(folder, "summary.json")) as f:
                    s = json.load(f)
                out["runs"][b].append({"process_wall_s": wall, "solver_wall_s": s["wall_time_s"],
                                       "evaluations": s["evaluations"]})
    out["median_process_wall_s"] = {b: statistics.median(x["process_wall_s"] for x in v) for b, v in out["runs"].items()}
    out["load_average_at_end"] = load_average()
    json.dump(out, sys.stdout, indent=2)
    print()


if __name__ == "__main__":
    main()

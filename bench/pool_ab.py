#!/usr/bin/env python3
"""The 1-thread pool of two or more bench_throughput builds, run alternately
(`--pool-only REPEATS` each, so a machine whose speed drifts slows them
alike), with the load average before and after. Prints JSON: per build the
pool's wall times (each run's first left out, a warm-up), their minimum and
median, and the medians of the limit / pool ratio and of its paired form.
A benchmark, not a test: quote ratios measured in one run.

  bench/pool_ab.py --rounds 8 /tmp/base/bench_throughput build/release/bench/bench_throughput
"""
import json
import os
import statistics
import subprocess
import sys

from bench_script import builds_parser, load_average


def main():
    p = builds_parser(__doc__)
    p.add_argument("--rounds", type=int, default=8)
    p.add_argument("--repeats", type=int, default=3, help="pool runs per call (--pool-only REPEATS)")
    a = p.parse_args()
    if not 1 <= a.rounds <= 1000:
        p.error(f"--rounds: expected 1..1000, got {a.rounds}")
    if not 2 <= a.repeats <= 1000:
        p.error(f"--repeats: expected 2..1000 (the first run is a warm-up), got {a.repeats}")
    for b in a.binaries:
        if not os.access(b, os.X_OK):
            p.error(f"binaries: {b!r} is not an executable file")
    out = {"load_average_at_start": load_average(), "cpus": os.cpu_count(), "rounds": a.rounds,
           "repeats": a.repeats, "builds": {}}
    runs = {b: {"wall_s": [], "limit_over_pool": [], "paired": [], "ticks": None} for b in a.binaries}
    for _ in range(a.rounds):
        for b in a.binaries:
            # An argument list, no shell: the paths are data.
            done = subprocess.run([b, "--pool-only", str(a.repeats)], check=True, capture_output=True, text=True)
            d = json.loads(done.stdout)
            r = runs[b]
            r["wall_s"] += d["wall_s"][1:]
            r["limit_over_pool"].append(d["limit_over_pool_1_thread"])
            r["paired"].append(d["paired"]["median_limit_over_pool_1_thread"])
            r["ticks"] = d["ticks"]
    for b, r in runs.items():
        out["builds"][b] = dict(r, min_wall_s=min(r["wall_s"]), median_wall_s=statistics.median(r["wall_s"]),
                                median_limit_over_pool=statistics.median(r["limit_over_pool"]),
                                median_paired=statistics.median(r["paired"]))
    out["load_average_at_end"] = load_average()
    json.dump(out, sys.stdout, indent=2)
    print()


if __name__ == "__main__":
    main()

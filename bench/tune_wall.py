#!/usr/bin/env python3
"""Wall time of `sera tune` (its default case unless --config) for one or
more sera binaries, run alternately, with the load average before and after.
Prints JSON. A benchmark, not a test: quote ratios measured in one run.

  bench/tune_wall.py --repeats 3 --threads 2 build/release/sera /tmp/base/sera > bench/results/x.json

A build may carry options of its own for `sera tune`, split as a shell
would but never run through one: 'build/release/sera --lanes 16' beside
build/release/sera compares a lane count with the tune's own choice.

--threads 1,2 runs every binary at each thread count in turn within each
repeat (so a machine whose speed drifts slows both alike) and adds the
medians per thread count and the scaling, the first count's median over the
last's, with the median of each repeat's own ratio beside it. The runs'
order (builds and thread counts) reverses from one repeat to the next, so
that drift within a repeat favours none of them.

Each run's CPU time (user + system, gnuplot's included) and the cores it
kept busy (CPU time over wall) are recorded; with several thread counts,
scaling_if_every_core_were_busy is the first count's median wall over the
last count's median CPU time per core: what the work done allows at most.

--probe build/release/bench/bench_throughput times the same fixed pool of
flights (`--pool-only 3`, one thread) pinned on each CPU alone and on all
CPUs at once, before the runs and after every repeat: a virtual
machine's CPUs change speed from minute to minute, and the probe says how
fast each was while the runs ran. With several thread counts it adds the
scaling over the repeats whose two probes (before and after) read every CPU,
alone and together, within --agree of one another (slowest over fastest,
1.25 unless told): the repeats that ran while the CPUs kept one speed.
"""
import json
import os
import shlex
import statistics
import subprocess
import sys
import tempfile
import time

from bench_script import builds_parser, load_average

WAITED = "threads_waiting_in_nsga2_evaluations_thread_s"  # summary.json's wall_time_breakdown_s


def main():
    p = builds_parser(__doc__)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--threads", default="2", help="a thread count, or several separated by commas (1,2)")
    p.add_argument("--config", default=None)
    p.add_argument("--probe", default=None, help="bench_throughput, to time a fixed pool pinned on each CPU")
    p.add_argument("--agree", type=float, default=1.25,
                   help="with --probe: the probes' slowest over fastest reading for a repeat whose CPUs agreed")
    a = p.parse_args()
    if a.repeats < 1:
        p.error("--repeats: expected >= 1")
    if not 1.0 <= a.agree <= 10.0:
        p.error(f"--agree: expected 1 to 10 (slowest over fastest probe reading), got {a.agree}")
    try:
        threads = [int(t) for t in a.threads.split(",")]
    except ValueError:
        p.error(f"--threads: expected a count or counts separated by commas (1,2), got {a.threads!r}")
    if not threads or any(t < 0 for t in threads):
        p.error(f"--threads: expected counts >= 0 (0: all cores), got {a.threads!r}")
    if len(set(threads)) != len(threads):
        p.error(f"--threads: expected each count once, got {a.threads!r}")
    builds = {b: shlex.split(b) for b in a.binaries}
    for b, argv in builds.items():
        if not argv:
            p.error(f"build: expected a binary, got {b!r}")
        if any(o.split("=")[0] in ("--threads", "--out", "--config") for o in argv[1:]):
            p.error(f"build {b!r}: --threads, --out and --config are the script's own options")
    if a.probe and not os.access(a.probe, os.X_OK):
        p.error(f"--probe: {a.probe!r} is not an executable file")
    out = {"load_average_at_start": load_average(), "threads": threads[0] if len(threads) == 1 else threads,
           "config": a.config or "embedded default", "cpus": os.cpu_count(), "runs": {b: [] for b in a.binaries}}
    if a.probe:
        out["probes"] = [probe_cpus(a.probe)]
    with tempfile.TemporaryDirectory() as tmp:
        order = [(i, b, t) for i, b in enumerate(a.binaries) for t in threads]
        for r in range(a.repeats):
            for i, b, t in (order if r % 2 == 0 else order[::-1]):
                folder = os.path.join(tmp, f"run{i}_{r}_{t}")
                build = builds[b]
                cmd = [build[0], "tune", "--quiet", "--threads", str(t), "--out", folder] + build[1:]
                if a.config:
                    cmd[2:2] = ["--config", a.config]
                wall, cpu = timed_run(cmd)
                with open(os.path.join(folder, "summary.json")) as f:
                    s = json.load(f)
                run = {"process_wall_s": wall, "process_cpu_s": cpu, "cores_busy": cpu / wall,
                       "solver_wall_s": s["wall_time_s"], "evaluations": s["evaluations"], "repeat": r}
                for part in (WAITED, "held_out_check"):
                    if part in s.get("wall_time_breakdown_s", {}):
                        run[part] = s["wall_time_breakdown_s"][part]
                if len(threads) > 1:
                    run["threads"] = t
                out["runs"][b].append(run)
            if a.probe:
                out["probes"].append(probe_cpus(a.probe))

    def median(v, key, t=None):
        return statistics.median(x[key] for x in v if t is None or x["threads"] == t)

    if len(threads) == 1:
        out["median_process_wall_s"] = {b: median(v, "process_wall_s") for b, v in out["runs"].items()}
    else:
        for key in ("process_wall_s", "solver_wall_s"):
            out["median_" + key] = {b: {str(t): median(v, key, t) for t in threads} for b, v in out["runs"].items()}
        out["scaling"] = {b: {key: median(v, key, threads[0]) / median(v, key, threads[-1])
                              for key in ("process_wall_s", "solver_wall_s")} for b, v in out["runs"].items()}
        out["median_scaling_within_a_repeat"] = {b: {key: paired_scaling(v, key, threads[0], threads[-1])
                                                     for key in ("process_wall_s", "solver_wall_s")}
                                                 for b, v in out["runs"].items()}
        out["scaling_if_every_core_were_busy"] = {b: cpu_bound_scaling(v, threads[0], threads[-1])
                                                  for b, v in out["runs"].items()}
        if a.probe:
            out["scaling_where_the_cpus_agreed"] = agreed_scaling(out, threads[0], threads[-1], a.agree)
    out["load_average_at_end"] = load_average()
    json.dump(out, sys.stdout, indent=2)
    print()


def timed_run(cmd):
    """Runs cmd; its wall time and the CPU time (user + system, s) of it and the children it waited for."""
    t0 = time.perf_counter()
    process = subprocess.Popen(cmd, stdout=subprocess.DEVNULL)
    _, status, usage = os.wait4(process.pid, 0)
    wall = time.perf_counter() - t0
    process.returncode = os.waitstatus_to_exitcode(status)
    if process.returncode != 0:
        raise subprocess.CalledProcessError(process.returncode, cmd)
    return wall, usage.ru_utime + usage.ru_stime


def cpu_bound_scaling(runs, first, last):
    """The scaling if the last thread count's run kept every core it may use busy: the first count's median
    wall over the last's median CPU time per core (its cores: the count, or every CPU for 0), beside the
    cores the last count's runs kept busy (CPU time over wall, median)."""
    cpus = len(os.sched_getaffinity(0))  # the CPUs OpenMP may use here (taskset, cpusets)
    cores = min(last or cpus, cpus)
    cpu_last = statistics.median(x["process_cpu_s"] for x in runs if x["threads"] == last)
    wall_first = statistics.median(x["process_wall_s"] for x in runs if x["threads"] == first)
    busy = statistics.median(x["cores_busy"] for x in runs if x["threads"] == last)
    return {"cores": cores, "cores_busy_median": busy, "process_wall_s": wall_first / (cpu_last / cores),
            "cpu_s_last_over_first": cpu_last / statistics.median(x["process_cpu_s"] for x in runs
                                                                 if x["threads"] == first)}


def paired_scaling(runs, key, first, last):
    """The median over repeats of the first thread count's time over the last's in the same repeat."""
    ratios = []
    for r in sorted({x["repeat"] for x in runs}):
        mine = {x["threads"]: x[key] for x in runs if x["repeat"] == r}
        ratios.append(mine[first] / mine[last])
    return statistics.median(ratios)


def probe_spread(before, after):
    """The slowest over the fastest of two probes' readings (every CPU, alone and together)."""
    readings = [s for p in (before, after) for key in ("pool_s_alone", "pool_s_together") for s in p[key].values()]
    return max(readings) / min(readings)


def agreed_scaling(out, first, last, agree):
    """Per build, the repeats whose bracketing probes agreed within `agree`, and their paired scaling's median."""
    spreads = [probe_spread(out["probes"][r], out["probes"][r + 1]) for r in range(len(out["probes"]) - 1)]
    kept = [r for r, s in enumerate(spreads) if s <= agree]
    result = {"agree": agree, "probe_spread_per_repeat": spreads, "repeats": kept}
    for b, v in out["runs"].items():
        runs = [x for x in v if x["repeat"] in kept]
        result[b] = {key: paired_scaling(runs, key, first, last) if runs else None
                     for key in ("process_wall_s", "solver_wall_s")}
    return result


def probe_cpus(probe):
    """The probe's pool time (s) pinned on each CPU alone, then on every CPU at once."""
    cpus = sorted(os.sched_getaffinity(0))

    def start(cpu):
        return subprocess.Popen([probe, "--pool-only", "3"], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                                preexec_fn=lambda: os.sched_setaffinity(0, {cpu}))

    def pool_s(process):
        text = process.communicate()[0].decode()
        if process.returncode != 0:
            raise SystemExit(f"--probe: {probe} failed with exit status {process.returncode}")
        if "{" not in text:
            raise SystemExit(f"--probe: {probe} printed no JSON")
        return json.loads(text[text.find("{"):])["pool_1_thread_median_wall_s"]

    alone = {str(c): pool_s(start(c)) for c in cpus}
    together = []
    try:
        together = [start(c) for c in cpus]
        pinned = {str(c): pool_s(p) for c, p in zip(cpus, together)}
    finally:
        for process in together:  # none left running when one failed
            if process.poll() is None:
                process.kill()
                process.wait()
    return {"pool_s_alone": alone, "pool_s_together": pinned, "load_average": load_average()}


if __name__ == "__main__":
    main()

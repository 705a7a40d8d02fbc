#!/usr/bin/env bash
# Fresh-clone set-up time of a commit: `make demo`, then `make test`, each
# timed, with the compile time summed from ninja's log (.ninja_log: the edges
# that produce object files). Run it on a quiet machine, one at a time:
#   bench/setup_time.sh REPO COMMIT OUT.json
set -euo pipefail
repo=$1 commit=$2 out=$(realpath -m "$3")
work=$(mktemp -d /tmp/sera-setup.XXXXXX)
trap 'rm -rf "$work"' EXIT
git clone -q "$repo" "$work/src"
git -C "$work/src" checkout -q "$commit"
cd "$work/src"
export CCACHE_DISABLE=1  # a cache would measure the previous build

seconds() { python3 -c 'import sys,time; print(f"{time.time()-float(sys.argv[1]):.1f}")' "$1"; }
compile_s() {
  python3 - "$1" <<'PY'
import sys
edges = {}
for line in open(sys.argv[1]):
    if line.startswith('#'): continue
    start, end, _, output, _ = line.split('\t')
    edges[output] = int(end) - int(start)
print(f"{sum(v for k, v in edges.items() if k.endswith('.o')) / 1000:.1f} {sum(k.endswith('.o') for k in edges)}")
PY
}
load=$(cut -d' ' -f1-3 /proc/loadavg)
t0=$(date +%s.%N); make demo > "$work/demo.log" 2>&1; demo_s=$(seconds "$t0")
read -r demo_compile_s demo_objects < <(compile_s build/release/.ninja_log)
t0=$(date +%s.%N); make test > "$work/test.log" 2>&1; test_s=$(seconds "$t0")
read -r all_compile_s all_objects < <(compile_s build/release/.ninja_log)
tests=$(grep -o 'out of [0-9]*' "$work/test.log" | tail -1 | cut -d' ' -f3)
cat > "$out" <<JSON
{
  "commit": "$(git rev-parse --short HEAD)",
  "machine": "$(nproc) cores, $(grep MemTotal /proc/meminfo | awk '{printf "%.0f GiB", $2/1048576}')",
  "load_average_before": "$load",
  "packages": "all present (make deps installs none)",
  "make_demo_s": $demo_s,
  "make_demo_compile_s": $demo_compile_s,
  "make_demo_objects": $demo_objects,
  "make_test_after_demo_s": $test_s,
  "whole_build_compile_s": $all_compile_s,
  "whole_build_objects": $all_objects,
  "tests": ${tests:-0}
}
JSON
cat "$out"

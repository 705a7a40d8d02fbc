#!/usr/bin/env bash
# Runs every bench program one after another (never two at once: timings on a
# 2-core machine are only meaningful on a quiet machine) and collects their JSON.
set -euo pipefail
build_dir=${1:-build/release}
out_dir=${BENCH_OUT:-runs/bench}
mkdir -p "$out_dir"
echo "load: $(uptime)" >&2
for exe in "$build_dir"/bench/bench_*; do
  [ -x "$exe" ] || continue
  name=$(basename "$exe")
  echo "== $name" >&2
  if "$exe" --help 2>&1 | grep -q benchmark_format; then
    "$exe" --benchmark_format=json --benchmark_out="$out_dir/$name.json" --benchmark_out_format=json >&2
  else
    "$exe" > "$out_dir/$name.json"
  fi
  echo "   -> $out_dir/$name.json" >&2
done

#!/bin/sh
# Runs each harness built by build_fuzzers.sh, one at a time, for RUNS inputs
# (default 10^6) from its committed seed corpus (tests/fuzz/corpus/<name>/,
# read only: new inputs go to FUZZ_DIR/corpus/<name>/), and prints libFuzzer's
# last status line (execs, exec/s) and the wall time of each. Exit non-zero at
# the first finding (the crashing input is left in FUZZ_DIR).
#   scripts/run_fuzzers.sh [FUZZ_DIR=build/fuzz] [RUNS=1000000] [NAME...]
# NAMEs (yaml_config, gains_csv, maze, checkpoint) pick harnesses; default all.
set -eu
FUZZ_DIR=${1:-build/fuzz}
RUNS=${2:-1000000}
[ $# -ge 2 ] && shift 2 || shift $#
NAMES=${*:-$(for f in "$FUZZ_DIR"/*_fuzzer; do basename "$f" _fuzzer; done)}
for name in $NAMES; do
  fuzzer="$FUZZ_DIR/${name}_fuzzer"
  [ -x "$fuzzer" ] || { echo "fuzz: no harness $fuzzer (run scripts/build_fuzzers.sh)"; exit 1; }
  mkdir -p "$FUZZ_DIR/corpus/$name"
  start=$(date +%s)
  if ! "$fuzzer" -runs="$RUNS" -max_len=4096 -timeout=10 -rss_limit_mb=2048 -artifact_prefix="$FUZZ_DIR/$name-" \
      "$FUZZ_DIR/corpus/$name" "tests/fuzz/corpus/$name" > "$FUZZ_DIR/$name.log" 2>&1; then
    tail -n 40 "$FUZZ_DIR/$name.log"
    echo "fuzz: $name FOUND A PROBLEM (see $FUZZ_DIR/$name.log)"
    exit 1
  fi
  end=$(date +%s)
  echo "fuzz: $name: $(grep -E '^#[0-9]+' "$FUZZ_DIR/$name.log" | tail -n 1) ($((end - start)) s, load $(cut -d' ' -f1-3 /proc/loadavg))"
done

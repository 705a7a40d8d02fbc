#!/bin/sh
# Builds the libFuzzer harnesses of tests/fuzz/ with clang, ASan and UBSan:
#   scripts/build_fuzzers.sh [FUZZ_DIR=build/fuzz] [RELEASE_DIR=build/release]
# The parsers under test (YAML config, gains CSV, maze, checkpoint) are
# compiled here with coverage and sanitizers; the rest of sera is linked from
# the release build's libraries (built by `make build`), uninstrumented.
set -eu
FUZZ_DIR=${1:-build/fuzz}
RELEASE_DIR=${2:-build/release}
CXX=${FUZZ_CXX:-clang++}
mkdir -p "$FUZZ_DIR/obj"
FLAGS="-std=c++20 -O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=undefined \
  -I$RELEASE_DIR/include -I. -I/usr/include/eigen3"
# The libraries and their dependencies, as CMake links the sera executable.
LIBS=$(sed -n '/^build sera:/,/LINK_LIBRARIES/p' "$RELEASE_DIR/build.ninja" | sed -n 's/^ *LINK_LIBRARIES = //p' |
  sed "s#\(^\| \)\([a-z]*/libsera_[a-z_]*\.a\)#\1$RELEASE_DIR/\2#g")
[ -n "$LIBS" ] || { echo "build_fuzzers.sh: no sera link line in $RELEASE_DIR/build.ninja (run make build first)"; exit 1; }
INSTRUMENTED="toolbox/config/simulation_config.cc toolbox/io/yaml_fields.cc toolbox/io/gains_csv.cc toolbox/io/csv_table.cc
  toolbox/io/checkpoint.cc toolbox/io/atomic_file.cc toolbox/io/run_folder.cc models/maze.cc solvers/nsga2.cc tuning/scenario.cc
  tuning/pid_gains.cc"
# Objects are rebuilt when their source or any header of the tree is newer
# (a stale object against new libraries mixes two layouts of one struct).
NEWEST_HEADER=$(ls -t $(find models solvers tuning learning toolbox -name '*.h') | head -n 1)
OBJECTS=""
for source in $INSTRUMENTED; do
  object="$FUZZ_DIR/obj/$(echo "$source" | tr / _).o"
  if [ ! -f "$object" ] || [ "$source" -nt "$object" ] || [ "$NEWEST_HEADER" -nt "$object" ]; then
    echo "fuzz: compiling $source"
    $CXX $FLAGS -fsanitize=fuzzer-no-link -c "$source" -o "$object"
  fi
  OBJECTS="$OBJECTS $object"
done
for harness in tests/fuzz/*_fuzzer.cc; do
  name=$(basename "$harness" .cc)
  echo "fuzz: linking $FUZZ_DIR/$name"
  # shellcheck disable=SC2086
  $CXX $FLAGS -fsanitize=fuzzer "$harness" $OBJECTS $LIBS -o "$FUZZ_DIR/$name"
done

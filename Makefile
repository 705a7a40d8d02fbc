# sera: two commands on a fresh Debian 12 machine, `make demo` and `make test`.
# Every target installs what it needs first (only the missing Debian packages).

PRESET ?= release
JOBS ?= $(shell nproc)
BUILD_DIR := build/$(PRESET)

DEBIAN_PACKAGES := cmake ninja-build g++ make pkg-config \
  libeigen3-dev libsundials-dev libnlopt-cxx-dev coinor-libipopt-dev libceres-dev \
  libgtest-dev libgmock-dev libbenchmark-dev libcli11-dev libyaml-cpp-dev \
  nlohmann-json3-dev libpagmo-dev gnuplot-nox libxsimd-dev \
  pybind11-dev python3-dev python3-numpy python3-pytest python3-pip python3-venv python3-setuptools python3-wheel \
  libopenmpi-dev openmpi-bin \
  chromium octave octave-control
# chromium: the browser tests of `sera report` (ctest -L browser; skipped
# without it). Measured on Debian 12 with --no-install-recommends: 15 packages,
# 122 MB downloaded, 411 MB on disk, 27 s for apt-get update + install.
# octave, octave-control: the cross-check of sera analyze's margins and
# eigenvalues (ClosedLoopAnalysis.MarginsAgreeWithOctave; skipped without
# them). Measured the same way: 61 packages, 48.7 MB, 149 MB on disk, 20 s.

# Only `make fuzz` and `make check-asan` need these (`make test` does not).
FUZZ_PACKAGES := clang libfuzzer-14-dev

.PHONY: all deps fuzz-deps install-packages configure build demo test bench fuzz check-asan clean

# libFuzzer harnesses (tests/fuzz/) with ASan + UBSan in build/fuzz, each run
# FUZZ_RUNS inputs (one at a time) from its committed seed corpus.
FUZZ_RUNS ?= 1000000

all: build

deps:
	@$(MAKE) --no-print-directory install-packages PACKAGES="$(DEBIAN_PACKAGES)"

fuzz-deps:
	@$(MAKE) --no-print-directory install-packages PACKAGES="$(FUZZ_PACKAGES)"

# Installs the missing ones of $(PACKAGES).
install-packages:
	@missing=""; \
	for p in $(PACKAGES); do \
	  dpkg-query -W -f='$${Status}\n' $$p 2>/dev/null | grep -q 'install ok installed' || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "make: installing missing Debian packages:$$missing"; \
	  if [ "$$(id -u)" -eq 0 ]; then sudo=""; else sudo="sudo"; fi; \
	  $$sudo apt-get update -q && \
	  DEBIAN_FRONTEND=noninteractive $$sudo apt-get install -y -q --no-install-recommends $$missing; \
	else \
	  echo "make: all Debian packages present ($(words $(PACKAGES)) checked)"; \
	fi

configure: deps
	cmake --preset $(PRESET)

build: configure
	cmake --build --preset $(PRESET) -j $(JOBS)

# The demo builds only what it runs (the `sera` executable and its
# libraries); `make test` builds the rest (tests, benches, examples, Python).
demo: configure
	cmake --build --preset $(PRESET) --target sera -j $(JOBS)
	./$(BUILD_DIR)/sera tune

test: build
	ctest --preset $(PRESET) -j $(JOBS)

bench: build
	scripts/run_benchmarks.sh $(BUILD_DIR)

fuzz: build fuzz-deps
	scripts/build_fuzzers.sh build/fuzz $(BUILD_DIR)
	scripts/run_fuzzers.sh build/fuzz $(FUZZ_RUNS)

# The unit tests under ASan + UBSan (the asan preset, build/asan; long on two
# cores, so not part of `make test`), then each libFuzzer harness over its
# committed corpus only (a few seconds). Slow tests stay excluded.
check-asan: build fuzz-deps
	cmake --preset asan
	cmake --build --preset asan -j $(JOBS)
	ctest --preset asan -j $(JOBS) -LE slow
	scripts/build_fuzzers.sh build/fuzz $(BUILD_DIR)
	scripts/run_fuzzers.sh build/fuzz 0

clean:
	rm -rf build

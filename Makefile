# sera: two commands on a fresh Debian 12 machine, `make demo` and `make test`.
# Every target installs what it needs first (only the missing Debian packages).

PRESET ?= release
JOBS ?= $(shell nproc)
BUILD_DIR := build/$(PRESET)

DEBIAN_PACKAGES := cmake ninja-build g++ make pkg-config \
  libeigen3-dev libsundials-dev libnlopt-cxx-dev coinor-libipopt-dev libceres-dev \
  libgtest-dev libgmock-dev libbenchmark-dev libcli11-dev libyaml-cpp-dev \
  nlohmann-json3-dev libpagmo-dev gnuplot-nox \
  pybind11-dev python3-dev python3-numpy python3-pytest python3-pip python3-venv python3-setuptools python3-wheel \
  clang libfuzzer-14-dev libopenmpi-dev openmpi-bin

.PHONY: all deps configure build demo test bench fuzz clean

# libFuzzer harnesses (tests/fuzz/) with ASan + UBSan in build/fuzz, each run
# FUZZ_RUNS inputs (one at a time) from its committed seed corpus.
FUZZ_RUNS ?= 1000000

all: build

deps:
	@missing=""; \
	for p in $(DEBIAN_PACKAGES); do \
	  dpkg-query -W -f='$${Status}\n' $$p 2>/dev/null | grep -q 'install ok installed' || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "make deps: installing missing Debian packages:$$missing"; \
	  if [ "$$(id -u)" -eq 0 ]; then sudo=""; else sudo="sudo"; fi; \
	  $$sudo apt-get update -q && \
	  DEBIAN_FRONTEND=noninteractive $$sudo apt-get install -y -q --no-install-recommends $$missing; \
	else \
	  echo "make deps: all Debian packages present"; \
	fi

configure: deps
	cmake --preset $(PRESET)

build: configure
	cmake --build --preset $(PRESET) -j $(JOBS)

demo: build
	./$(BUILD_DIR)/sera tune

test: build
	ctest --preset $(PRESET) -j $(JOBS)

bench: build
	scripts/run_benchmarks.sh $(BUILD_DIR)

fuzz: build
	scripts/build_fuzzers.sh build/fuzz $(BUILD_DIR)
	scripts/run_fuzzers.sh build/fuzz $(FUZZ_RUNS)

clean:
	rm -rf build

# Two set-up commands for a fresh Debian 12 machine (as root):
#   make demo   install packages, build (Release), explore the default scene into out/demo/
#   make test   install packages, build, run the test suite (ctest)
# Variables: BUILD_DIR (build), JOBS (all cores), WERROR (ON in CI), CTEST_ARGS.

BUILD_DIR ?= build
JOBS ?= $(shell nproc)
WERROR ?= OFF
CTEST_ARGS ?=
export CCACHE_BASEDIR := $(CURDIR)

.PHONY: deps configure build demo test bench clean

deps:
	bash scripts/install-deps

configure: deps
	cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=Release -DTACTEX_WARNINGS_AS_ERRORS=$(WERROR)

build: configure
	cmake --build $(BUILD_DIR) -j $(JOBS)

demo: build
	$(BUILD_DIR)/apps/tactex explore --out out/demo

test: build
	cd $(BUILD_DIR) && ctest --output-on-failure --timeout 900 -j $(JOBS) $(CTEST_ARGS)

bench: build
	$(BUILD_DIR)/benchmarks/tactex_bench_sensor

clean:
	rm -rf $(BUILD_DIR)

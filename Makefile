# Two set-up commands for a fresh Debian 12 machine (as root):
#   make demo   install packages, build (Release), explore the default scene into out/demo/
#   make test   install packages, build, run the test suite (ctest)
#   make figures  every experiment preset with --small, then the figure notebooks (out/figures/)
# Variables: BUILD_DIR (build), JOBS (all cores), WERROR (ON in CI), CTEST_ARGS.

BUILD_DIR ?= build
JOBS ?= $(shell nproc)
WERROR ?= OFF
CTEST_ARGS ?=
export CCACHE_BASEDIR := $(CURDIR)

FIGURE_EXPERIMENTS ?= table_plane segmentation push_accuracy model_quality parameters planners noise_filter

.PHONY: deps configure build demo test bench figures clean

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

figures: build
	@set -e; for e in $$($(BUILD_DIR)/apps/tactex experiment --list); do \
	  $(BUILD_DIR)/apps/tactex experiment $$e --small --jobs $(JOBS) --out out/experiments/$$e; done
	@set -e; for e in $(FIGURE_EXPERIMENTS); do \
	  /usr/bin/python3 scripts/run-notebook notebooks_docs/figures/$$e.ipynb out/experiments/$$e out/figures; done
	@echo "figures: out/figures/ (tables: out/experiments/*/table_small.csv)"

bench: build
	$(BUILD_DIR)/benchmarks/tactex_bench_sensor

clean:
	rm -rf $(BUILD_DIR)

# The README's commands. Each target installs what is missing first (tools/setup.sh), so both
# work on a fresh Debian 12 machine as root and are idempotent.
#   make test       every test: lint, C++ gtests (ctest), pytest, the golden tests under the
#                   plainest kernels, then the catkin workspace build and the rostests (node I/O,
#                   the closed loop through ROS)
#   make test-kernels  the golden tests (pytest -m golden, the golden gtests) under the plainest
#                   CPU kernels libtorch offers, on one thread
#   make test-navigation NAV_WS=...  the plugin test and every sim_move_base*.test against a
#                   navigation workspace the user built
#   make demo       the main job: TERP and DWA drive a simulated Husky across terp-eval's first
#                   high-elevation hazard episode of the test block, with a figure and metrics
#   make eval       the paper's Table I and figures, every method on the same episodes (results/)
#   make validation the benchmark's validation block: its tasks (terp-tasks) and every method and
#                   anchor on 30 episodes per scenario (results/validation)
#   make sweeps     the baselines' parameter sweeps on validation episodes (results/validation/sweeps)
#   make fuzz       10^4 random cloud/pose sequences through the cost-map core, counted
#   make soak       the closed loop through ROS for an hour (SOAK_S): the nodes' memory and cycles
#   make docs       regenerate config/param_fields.json and docs/parameters.md
#   make benchmark  cost-map stages (against the reference way, and over a 1 000-frame drive),
#                   waypoint selection vs skimage MCP, simulation rates (out/), then make eval
SHELL := /bin/bash
ROOT := $(abspath $(dir $(lastword $(MAKEFILE_LIST))))
VENV := $(ROOT)/.venv
PY := $(VENV)/bin/python
BUILD := $(ROOT)/build
JOBS ?= 2
CXX_SOURCES = $(shell git -C $(ROOT) ls-files '*.cpp' '*.h')

.PHONY: all setup build test test-kernels test-navigation lint docs fuzz soak ros-build rostest demo eval validation sweeps benchmark \
  benchmark-costmap \
  clean

all: build

setup:
	@$(ROOT)/tools/setup.sh

# Plain CMake build (no ROS): cores, gtests, benchmarks and the Python module, then an editable
# install of terp_training into the venv (once).
build: setup
	@mkdir -p $(BUILD)
	@cmake -S $(ROOT) -B $(BUILD) -DTERP_WITH_ROS=OFF -DCMAKE_BUILD_TYPE=Release \
	  -DPython3_EXECUTABLE=/usr/bin/python3 -DTERP_PYTHON=$(PY) > $(BUILD)/configure.log 2>&1 \
	  || { cat $(BUILD)/configure.log; exit 1; }
	@cmake --build $(BUILD) -j$(JOBS)
	@cd / && $(PY) -c "import terp_training.core" 2>/dev/null || \
	  $(PY) -m pip install --disable-pip-version-check -q --no-deps --no-build-isolation \
	    -e $(ROOT)/terp_training

lint: setup
	@$(VENV)/bin/ruff check $(ROOT)
	@$(VENV)/bin/ruff format --check $(ROOT)
	@clang-format --dry-run --Werror $(addprefix $(ROOT)/,$(CXX_SOURCES))
	@echo "lint: ok"

# The generated references: config/param_fields.json from the compiled cores, then
# docs/parameters.md from it and the Python dataclasses (pytest fails when either is stale).
docs: build
	@cd $(ROOT) && $(PY) -m terp_training.docs.param_fields && $(PY) -m terp_training.docs.param_docs

# The catkin workspace .catkin-ws (src/terp links to this checkout; hidden, because roslaunch
# follows links when it looks for files but skips dot folders), built by catkin_make: the cores
# with libtorch, the ROS adapters and nodes, then `catkin_make tests` for the gtests the rostests
# sit beside (catkin leaves them out of `all`). (catkin build works too: README.)
WS := $(ROOT)/.catkin-ws
# $(call catkin_ws,WORKSPACE,SOURCE_FIRST): TERP linked into WORKSPACE/src and built there by
# catkin_make (the cores with libtorch, the adapters and nodes, then the tests), after sourcing
# SOURCE_FIRST (a setup.bash, or /dev/null for Debian's ROS alone).
define catkin_ws
	@mkdir -p $(1)/src
	@ln -sfn $(ROOT) $(1)/src/terp
	@source $(2) && cd $(1) && catkin_make -j$(JOBS) -DCMAKE_BUILD_TYPE=Release \
	  -DPYTHON_EXECUTABLE=/usr/bin/python3 -DPython3_EXECUTABLE=/usr/bin/python3 \
	  -DTERP_PYTHON=$(PY) -DTERP_BUILD_PYTHON=OFF -DTERP_BUILD_TESTS=OFF \
	  -DTERP_BUILD_BENCHMARKS=OFF > $(1)/build.log 2>&1 || { tail -60 $(1)/build.log; exit 1; }
	@source $(2) && cd $(1) && catkin_make -j$(JOBS) tests >> $(1)/build.log 2>&1 \
	  || { tail -60 $(1)/build.log; exit 1; }
endef
ros-build: setup
	$(call catkin_ws,$(WS),/dev/null)
	@echo "ros-build: ok"

# The rostests (node I/O, the closed loop) and the plugin test (skipped, and said so, where the
# plugins are not built) through ctest, which fails when a test fails (catkin_make run_tests exits
# 0 regardless), then catkin_test_results over their XML.
rostest: ros-build
	@rm -rf $(WS)/build/test_results
	@source $(VENV)/bin/activate && source $(WS)/devel/setup.bash && \
	  ctest --test-dir $(WS)/build --output-on-failure
	@catkin_test_results $(WS)/build/test_results

# The tests that need the navigation stack (Debian 12 packages neither costmap_2d, nav_core nor
# move_base, so make test cannot build them): the plugin test (test_plugins) and every
# test/ros/sim_move_base*.test, against the navigation workspace NAV_WS that the user built
# (docs/ros.md), in the workspace .catkin-nav-ws on top of it. Fails when one of them fails or
# when one of them was not built (no costmap_2d / nav_core / move_base in NAV_WS).
NAV_WS ?=
NAV_TERP_WS := $(ROOT)/.catkin-nav-ws
NAV_TESTS := gtest_test_plugins$$|rostest_test_ros_sim_move_base
test-navigation: setup
	@[ -n "$(NAV_WS)" ] && [ -f "$(NAV_WS)/devel/setup.bash" ] || { echo "test-navigation:" \
	  "NAV_WS=... must name a built navigation workspace (NAV_WS/devel/setup.bash)"; exit 2; }
	$(call catkin_ws,$(NAV_TERP_WS),$(abspath $(NAV_WS))/devel/setup.bash)
	@rm -rf $(NAV_TERP_WS)/build/test_results
	@want=$$(ls $(ROOT)/test/ros/sim_move_base*.test | wc -l); \
	  got=$$(ctest --test-dir $(NAV_TERP_WS)/build -N -R '$(NAV_TESTS)' | grep -c 'Test *#'); \
	  [ "$$got" -eq "$$((want + 1))" ] || { echo "test-navigation: $$got of the $$((want + 1))" \
	  "tests were built: is costmap_2d, nav_core and move_base in $(NAV_WS)?"; exit 1; }
	@source $(VENV)/bin/activate && source $(NAV_TERP_WS)/devel/setup.bash && \
	  ctest --test-dir $(NAV_TERP_WS)/build --output-on-failure -R '$(NAV_TESTS)'
	@catkin_test_results $(NAV_TERP_WS)/build/test_results

# The closed loop through ROS for SOAK_S seconds (terp_training.ros.soak, launch/soak.launch): the bridge
# runs episode after episode with moving obstacles while the nodes keep running, a fixed-work
# control cycling beside them; each one's memory and cycle times every minute, to SOAK_OUT (csv,
# json, png). `make test` runs a 2-minute version (ctest soak_short).
SOAK_S ?= 3600
SOAK_OUT ?= $(ROOT)/out/soak
soak: ros-build
	@source $(VENV)/bin/activate && source $(WS)/devel/setup.bash && cd $(ROOT) && \
	  $(PY) -m terp_training.ros.soak --duration $(SOAK_S) --out $(SOAK_OUT)

test: build lint
	@ctest --test-dir $(BUILD) --output-on-failure
	@cd $(ROOT) && $(PY) -m pytest -q terp_training/tests
	@$(MAKE) --no-print-directory test-kernels
	@$(MAKE) --no-print-directory rostest

# The tests that compare float32 results with committed golden files, again under the plainest
# kernels (no AVX in ATen, SSE4.1 in oneDNN, one thread): their tolerances are derived from the
# computation (terp_training.export.tolerance), so they hold whichever kernels a CPU runs.
KERNELS := ATEN_CPU_CAPABILITY=default ONEDNN_MAX_CPU_ISA=SSE41 OMP_NUM_THREADS=1
GOLDEN_GTESTS := --gtest_filter='*TorchScript*:*Golden*' --gtest_color=no --gtest_brief=1
test-kernels: build
	@cd $(ROOT) && $(KERNELS) $(PY) -m pytest -q -m golden terp_training/tests
	@$(KERNELS) $(BUILD)/terp_costmap_layer/core/test_costmap_core $(GOLDEN_GTESTS)
	@$(KERNELS) $(BUILD)/terp_local_planner/core/test_planner_core $(GOLDEN_GTESTS)

demo: build
	@cd $(ROOT) && $(PY) -m terp_training.demo --out out/demo

# Table I (terp-eval): every method on the same held-out episodes; resumable, so an interrupted
# run continues where it stopped. EPISODES per method and scenario, WORKERS processes.
# The committed results/benchmark uses true-terrain maps (LiDAR episodes cost ~6x more here);
# EVAL_ARGS="--perception lidar --out ..." for LiDAR maps in another folder.
EPISODES ?= 50
WORKERS ?= 2
EVAL_ARGS ?= --perception ground_truth
eval: build
	@cd $(ROOT) && $(PY) -m terp_training.eval.cli --out results/benchmark \
	  --episodes $(EPISODES) --workers $(WORKERS) $(EVAL_ARGS)

# The validation block (docs/evaluation.md): what its tasks are, then every method and both anchors
# on them. Sweeps, ablations and defaults are decided here; the test block makes Table I once.
VALIDATION_EPISODES ?= 30
validation: build
	@cd $(ROOT) && $(PY) -m terp_training.eval.task_report --out results/validation \
	  --split validation --episodes $(VALIDATION_EPISODES) --no-progress
	@cd $(ROOT) && $(PY) -m terp_training.eval.cli --out results/validation --split validation \
	  --episodes $(VALIDATION_EPISODES) --workers $(WORKERS) --perception ground_truth

# The baselines' parameters, set on validation episodes like TERP's (docs/evaluation.md), in this
# order: each sweep runs with the defaults the ones before it picked.
SWEEP_EPISODES ?= 10
SWEEP = cd $(ROOT) && $(PY) -m terp_training.eval.sweep --episodes $(SWEEP_EPISODES) \
  --workers $(WORKERS) --out results/validation/sweeps
sweeps: build
	@$(SWEEP) --method dwa --param obstacle_height --values 0.15,0.25,0.35,0.5
	@$(SWEEP) --method ego_graph --param gradient_weight --values 1,3,10
	@$(SWEEP) --method ego_graph_plus --param distance_weight --values 0.25,0.5,1

# Random sequences of clouds and poses through the cost-map core (the pytest runs 300).
FUZZ_SEQUENCES ?= 10000
fuzz: build
	@mkdir -p $(ROOT)/out
	@cd $(ROOT) && $(PY) -m terp_training.bench.costmap_fuzz --sequences $(FUZZ_SEQUENCES) \
	  --out out/fuzz_costmap.json

# The cost-map chain against the reference way of building the map, and a 1 000-frame drive
# (docs/performance.md); JSON, drive CSV and figures go to BENCH_OUT.
BENCH_OUT ?= $(ROOT)/out
DRIVE_FRAMES ?= 1000
benchmark-costmap: build
	@mkdir -p $(BENCH_OUT)
	@$(BUILD)/terp_costmap_layer/core/bench_costmap $(ROOT)/test/fixtures/attention_fixture.pt 30 \
	  $(DRIVE_FRAMES) $(BENCH_OUT)/bench_costmap_drive.csv | tee $(BENCH_OUT)/bench_costmap.json
	@cd $(ROOT) && $(PY) -m terp_training.bench.costmap_plot --json $(BENCH_OUT)/bench_costmap.json \
	  --drive $(BENCH_OUT)/bench_costmap_drive.csv --out $(BENCH_OUT)

benchmark: benchmark-costmap
	@cd $(ROOT) && $(PY) -m terp_training.bench.planner --out out/bench_planner.json
	@cd $(ROOT) && $(PY) -m terp_training.bench.sim --out out/bench_sim.json
	@$(MAKE) --no-print-directory eval

clean:
	rm -rf $(BUILD) $(WS) $(NAV_TERP_WS)

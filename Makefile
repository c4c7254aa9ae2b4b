# regrasp — the two commands a user needs are `make demo` and `make test`.
BUILD_DIR ?= build
JOBS ?= $(shell nproc)
SCENE ?= scenes/heptagon.yaml

SANITIZE_DIR ?= build-sanitize

.PHONY: all setup configure build test test-release test-sanitize demo bench scaling fuzz clean

all: build

setup:
	@tools/setup.sh

$(BUILD_DIR)/build.ninja: CMakeLists.txt | setup
	cmake -S . -B $(BUILD_DIR) -G Ninja -DCMAKE_BUILD_TYPE=Release -DREGRASP_WERROR=ON

configure: setup $(BUILD_DIR)/build.ninja

build: configure
	cmake --build $(BUILD_DIR) -j $(JOBS)

# Every test on the Release build, then again under the sanitizers.
test: test-release test-sanitize

test-release: build
	ctest --test-dir $(BUILD_DIR) --output-on-failure -j $(JOBS)

# The suite under AddressSanitizer and UndefinedBehaviorSanitizer (its own build directory; -O1
# for the planning layers, -O0 for the cold code, see CMakeLists.txt):
# any report aborts the process that made it, which fails its test. The planning-heavy
# end-to-end tests (label `heavy`: corpus sweeps, every shipped scene, batches, figures; a plan
# takes ten times as long there) run in the Release pass only; every unit test, the fuzz tests
# and the end-to-end tests of the daemon, the logger, the client and the output files run here.
$(SANITIZE_DIR)/build.ninja: CMakeLists.txt | setup
	cmake -S . -B $(SANITIZE_DIR) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" -DREGRASP_WERROR=ON -DREGRASP_SANITIZE=ON

test-sanitize: setup $(SANITIZE_DIR)/build.ninja
	cmake --build $(SANITIZE_DIR) -j $(JOBS)
	ASAN_OPTIONS=abort_on_error=1:detect_leaks=1:strict_string_checks=1 \
	UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  ctest --test-dir $(SANITIZE_DIR) --output-on-failure -j $(JOBS) -LE heavy

# The heptagon's 1 -> 2 roll (the thesis' demonstration) ends `exhausted` with the thesis' moves
# under physics that replays forward (exit 3 is an answer, not a failure); its CF trees are drawn.
# The same roll with the contact method (contact-constrained moves) is found: planned, replayed and
# drawn (the scene taken from the log) and animated (out/heptagon-contact/plan.html); so is the
# irregular hexagon's roll from edge 1 to edge 2. The square's two grasps are drawn first.
demo: build
	$(BUILD_DIR)/bin/regrasp inspect $(SCENE)
	$(BUILD_DIR)/bin/regrasp show scenes/square.yaml --out out/square
	$(BUILD_DIR)/bin/regrasp plan $(SCENE) --out out/$(basename $(notdir $(SCENE))) || test $$? -eq 3
	$(BUILD_DIR)/bin/regrasp-plot out/$(basename $(notdir $(SCENE)))/plan.lcmlog --scene $(SCENE) \
	  --out out/$(basename $(notdir $(SCENE)))/plots
	$(BUILD_DIR)/bin/regrasp plan scenes/heptagon-contact.yaml --out out/heptagon-contact
	$(BUILD_DIR)/bin/regrasp replay scenes/heptagon-contact.yaml out/heptagon-contact/plan.json
	$(BUILD_DIR)/bin/regrasp-plot out/heptagon-contact/plan.lcmlog --out out/heptagon-contact/plots
	$(BUILD_DIR)/bin/regrasp-plot out/heptagon-contact/plan.lcmlog --animate --out out/heptagon-contact
	$(BUILD_DIR)/bin/regrasp plan scenes/hexagon-roll.yaml --out out/hexagon-roll
	$(BUILD_DIR)/bin/regrasp replay scenes/hexagon-roll.yaml out/hexagon-roll/plan.json
	$(BUILD_DIR)/bin/regrasp-plot out/hexagon-roll/plan.lcmlog --scene scenes/hexagon-roll.yaml \
	  --out out/hexagon-roll/plots

# Micro and planner benchmarks (the scaling corpus has its own target below).
bench: build
	$(BUILD_DIR)/bin/regrasp-bench --benchmark_min_time=0.5 --benchmark_filter=-BM_PlanRandomObject

# Planning cost against vertex count on a seeded corpus of random objects, both planner methods
# (docs/corpus.md): out/scaling.json and out/scaling/scaling.{png,svg}; about 9 minutes of CPU on
# one core (the thesis method's 140 searches about 2.4 of them, the contact method's 42 the rest).
scaling: build
	mkdir -p out
	$(BUILD_DIR)/bin/regrasp-bench --benchmark_filter='^BM_PlanRandomObject/' \
	  --benchmark_out=out/scaling.json --benchmark_out_format=json
	$(BUILD_DIR)/bin/regrasp-plot scaling out/scaling.json --out out/scaling

# The fuzz targets (tests/fuzz, README "Fuzzing"): FUZZ_INPUTS inputs in all (10^6), split evenly,
# on seed FUZZ_SEED; reports and any finding's input in out/fuzz/. Fails when anything is found.
# FUZZ_BUILD=$(SANITIZE_DIR) runs them built with ASan and UBSan (slower), so that a sanitizer
# report is a finding too.
FUZZ_BUILD ?= $(BUILD_DIR)
FUZZ_TARGETS := scene experiment study plan_json plan_request cancel plan_status plan_node \
  trajectory evo_progress
FUZZ_INPUTS ?= 1000000
FUZZ_SEED ?= 1
fuzz: configure $(SANITIZE_DIR)/build.ninja
	cmake --build $(FUZZ_BUILD) -j $(JOBS) --target $(addprefix fuzz_,$(FUZZ_TARGETS))
	tools/fuzz.sh $(FUZZ_BUILD) out/fuzz $(FUZZ_INPUTS) $(FUZZ_SEED) $(JOBS) $(FUZZ_TARGETS)

clean:
	rm -rf $(BUILD_DIR) $(SANITIZE_DIR)

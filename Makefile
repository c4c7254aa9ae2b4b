# regrasp — the two commands a user needs are `make demo` and `make test`.
BUILD_DIR ?= build
JOBS ?= $(shell nproc)
SCENE ?= scenes/heptagon.yaml

.PHONY: all setup configure build test demo bench clean

all: build

setup:
	@tools/setup.sh

$(BUILD_DIR)/build.ninja: CMakeLists.txt | setup
	cmake -S . -B $(BUILD_DIR) -G Ninja -DCMAKE_BUILD_TYPE=Release

configure: setup $(BUILD_DIR)/build.ninja

build: configure
	cmake --build $(BUILD_DIR) -j $(JOBS)

test: build
	ctest --test-dir $(BUILD_DIR) --output-on-failure -j $(JOBS)

demo: build
	$(BUILD_DIR)/bin/regrasp inspect $(SCENE)
	$(BUILD_DIR)/bin/regrasp plan $(SCENE) --out out/$(basename $(notdir $(SCENE)))
	$(BUILD_DIR)/bin/regrasp-plot out/$(basename $(notdir $(SCENE)))/plan.lcmlog --scene $(SCENE) \
	  --out out/$(basename $(notdir $(SCENE)))/plots

bench: build
	$(BUILD_DIR)/bin/regrasp-bench --benchmark_min_time=0.5

clean:
	rm -rf $(BUILD_DIR)

# daisy: one entry point for set-up, build, tests, benchmarks and the demo.
# On a fresh Debian 12 machine, as root: `make demo` or `make test` does everything.
BUILD_DIR      ?= build
ASAN_BUILD_DIR ?= build-asan
JOBS           ?= $(shell nproc)
GENERATOR      := $(shell command -v ninja >/dev/null 2>&1 && echo Ninja || echo "Unix Makefiles")
CTEST_ARGS     ?= -LE 'long|acceptance|image_from_source'

.PHONY: all deps configure build test test-long test-acceptance test-image test-asan bench demo paper-experiment format clean

all: build

deps:
	@./scripts/install-deps.sh

$(BUILD_DIR)/CMakeCache.txt:
	cmake -S . -B $(BUILD_DIR) -G "$(GENERATOR)" -DCMAKE_BUILD_TYPE=RelWithDebInfo

configure: $(BUILD_DIR)/CMakeCache.txt

build: deps configure
	cmake --build $(BUILD_DIR) -j $(JOBS)

test: build
	cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS) --repeat until-pass:2 $(CTEST_ARGS)

# The long runs (label `long`, over an hour): 200 generated layouts.
test-long: build
	cd $(BUILD_DIR) && ctest --output-on-failure -L long

# The image built from source by docker/Dockerfile's whole multi-stage build, then deployed (tests/deploy).
test-image: build
	cd $(BUILD_DIR) && ctest --output-on-failure -L image_from_source

# The acceptance tests of open issues that do not hold yet (label `acceptance`).
test-acceptance: build
	cd $(BUILD_DIR) && ctest --output-on-failure -L acceptance

# Unit tests under AddressSanitizer + UndefinedBehaviorSanitizer (no benchmarks, no DDS processes).
test-asan: deps
	cmake -S . -B $(ASAN_BUILD_DIR) -G "$(GENERATOR)" -DCMAKE_BUILD_TYPE=Debug -DDAISY_SANITIZE=ON \
	  -DDAISY_BUILD_BENCHMARKS=OFF
	cmake --build $(ASAN_BUILD_DIR) -j $(JOBS) --target unit-tests
	cd $(ASAN_BUILD_DIR) && ctest --output-on-failure -j $(JOBS) -L unit

bench: build
	mkdir -p $(BUILD_DIR)/bench
	./scripts/run-benchmarks.sh $(BUILD_DIR)

demo: build
	./scripts/demo.sh $(BUILD_DIR)

# The greenhouse paper's experiment (section 4) from the paper's own numbers.
paper-experiment: build
	$(BUILD_DIR)/bin/daisy-paper-experiment

format:
	find common services tools tests -name '*.cpp' -o -name '*.hpp' | xargs clang-format -i

clean:
	rm -rf $(BUILD_DIR) $(ASAN_BUILD_DIR)

# The two commands: `make mission` and `make test` (both install missing Debian packages first).
BUILD_DIR ?= build
BUILD_TYPE ?= RelWithDebInfo
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=
ifeq ($(CI),true)
  CMAKE_FLAGS += -DRESCUE_WERROR=ON
endif

.PHONY: deps build mission test bench sanitize fuzz golden clean

deps:
	./scripts/install-deps

build: deps
	cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) $(CMAKE_FLAGS)
	cmake --build $(BUILD_DIR) -j $(JOBS)

mission: build
	$(BUILD_DIR)/app/rescue mission

test: build
	ctest --test-dir $(BUILD_DIR) --output-on-failure -j $(JOBS)

bench: build
	$(BUILD_DIR)/app/rescue bench

# The test suite under address + undefined-behaviour sanitizers (LeakSanitizer included).
sanitize: deps
	cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRESCUE_SANITIZE=ON $(CMAKE_FLAGS)
	cmake --build build-asan -j $(JOBS)
	UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 ctest --test-dir build-asan --output-on-failure -j $(JOBS)

# libFuzzer on the loaders, FUZZ_SECONDS each (README "Fuzzing"); clang.
FUZZ_SECONDS ?= 600
fuzz: deps
	./scripts/fuzz $(FUZZ_SECONDS)

# Every shipped scenario in full against tests/golden/scenarios.json (README "Determinism").
golden: build
	./scripts/golden check

clean:
	rm -rf $(BUILD_DIR) build-asan build-fuzz

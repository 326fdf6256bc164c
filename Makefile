# Thin wrapper over CMake presets; the real build description is CMakeLists.txt.
JOBS ?= 2
.PHONY: all bootstrap build demo test suite bench asan clean

all: build

bootstrap:
	@scripts/bootstrap.sh

build: bootstrap
	cmake --preset release
	cmake --build --preset release -j $(JOBS)

demo: build
	@mkdir -p out/demo
	rm -f out/demo/results.sqlite out/demo/results.sqlite-wal out/demo/results.sqlite-shm
	build/robocoop run experiments/scenarios/triangle.yaml \
	  --db out/demo/results.sqlite --svg out/demo/trajectories.svg --html out/demo/replay.html

test: build
	ctest --test-dir build --output-on-failure -j $(JOBS)

# The generated benchmark suite (docs/suite.md): 300 scenarios nobody tuned, default settings,
# into out/suite/results.sqlite (the scenario files beside it), then its report per family.
suite: build
	@mkdir -p out/suite
	rm -f out/suite/results.sqlite out/suite/results.sqlite-wal out/suite/results.sqlite-shm
	build/robocoop batch experiments/plans/suite.yaml --db out/suite/results.sqlite -j $(JOBS)
	build/robocoop report out/suite/results.sqlite

bench: build
	build/bench/robocoop_bench_stepping

# The test suite under AddressSanitizer and UndefinedBehaviorSanitizer.
asan: bootstrap
	cmake --preset asan
	cmake --build --preset asan -j $(JOBS)
	ctest --test-dir build-asan --output-on-failure -j $(JOBS)

clean:
	rm -rf build build-asan build-debug

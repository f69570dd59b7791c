# Thin wrapper around CMake. `make run` and `make test` do the whole set-up themselves.
#   make run    dependencies, the fasp executable only, then the paper reproduction
#   make test   dependencies, everything (library, app, tests, benchmarks), then ctest
#   make build  everything, without running anything
BUILD_DIR ?= build
JOBS ?= $(shell nproc)

.PHONY: deps configure build build-app run test clean

deps:
	@bash scripts/install-deps.sh

configure: deps
	@cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=Release >/dev/null

# What `make run` needs: the fasp executable (and the module libraries it links), not the
# tests and benchmarks.
build-app: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS) --target fasp

build: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS)

run: build-app
	@bash scripts/run-main.sh $(BUILD_DIR)

test: build
	@cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS)

clean:
	@rm -rf $(BUILD_DIR)

# Entry points for a fresh Debian 12 machine: `make demo` and `make test`.
BUILD_DIR ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=
# The Python package's virtual environment (python/requirements.txt) and its build directory.
PYTHON ?= $(firstword $(wildcard /usr/bin/python3) python3)
VENV ?= $(BUILD_DIR)/venv

.PHONY: all deps build python test test-long demo clean

all: build

deps:
	@scripts/install-deps

$(BUILD_DIR)/CMakeCache.txt:
	@scripts/install-deps
	cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS)

build: $(BUILD_DIR)/CMakeCache.txt
	cmake --build $(BUILD_DIR) -j $(JOBS)

# The package into $(VENV): its requirements once (again when the file changes), then the extension
# module, built in $(BUILD_DIR) itself: pip reconfigures that build with the module on (and the tests
# and benchmarks kept on) and compiles only the module, linking the layers `make build` compiled.
$(VENV)/requirements.txt: python/requirements.txt
	@scripts/install-deps
	$(PYTHON) -m venv --clear $(VENV)
	$(VENV)/bin/pip install -q --no-deps -r python/requirements.txt
	cp python/requirements.txt $@

python: $(VENV)/requirements.txt build
	CMAKE_GENERATOR="Unix Makefiles" CMAKE_BUILD_PARALLEL_LEVEL=$(JOBS) $(VENV)/bin/pip install -q \
	  --no-build-isolation --no-deps --config-settings=build-dir=$(BUILD_DIR) \
	  --config-settings=cmake.define.SAFESAC_BUILD_TESTS=ON --config-settings=cmake.define.SAFESAC_BUILD_BENCH=ON .

# ctest (without the long runs), then the Python tests; both run, either failing fails.
test: build python
	@status=0; \
	(cd $(BUILD_DIR) && ctest --output-on-failure -LE 'long|slurm' -j $(JOBS)) || status=1; \
	SAFESAC_BINARY=$(abspath $(BUILD_DIR))/safesac $(VENV)/bin/python -m pytest python/tests -q || status=1; \
	exit $$status

# The long learning runs, then the long Python comparisons (docs/fidelity.md); either failing fails.
test-long: build python
	@status=0; \
	(cd $(BUILD_DIR) && ctest --output-on-failure -L long) || status=1; \
	$(VENV)/bin/python -m pytest python/tests -q -m long || status=1; \
	exit $$status

demo: build
	@scripts/demo

clean:
	rm -rf $(BUILD_DIR)

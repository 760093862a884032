# The README's two commands. Everything runs through .venv/bin/python; no activated environment.
PY := .venv/bin/python
BUILD := build/test
JOBS ?= $(shell nproc)

.PHONY: setup demo test sanitize crash-test clean

setup:
	@bash scripts/setup.sh

demo: setup
	$(PY) -m genlfd demo

test: setup
	PYTHONPATH=python .venv/bin/lint-imports --no-logo  # the import contract of pyproject.toml
	cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release -DGENLFD_BUILD_TESTS=ON \
	      -DGENLFD_BUILD_EXAMPLES=ON -DPython_EXECUTABLE=$(abspath $(PY))
	cmake --build $(BUILD) -j $(JOBS)
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS)  # C++ tests, the examples and pytest
	$(PY) tests/crash/crash_test.py --kills 20  # SIGKILLs of teach, train and a model save (make crash-test: 100)

# The C++ tests under AddressSanitizer + UndefinedBehaviorSanitizer, and the concurrency test
# (8 threads on one TaskModel) under ThreadSanitizer. OpenCV's thread pool is set to one thread in
# that test (OpenCV is not instrumented); pytest is left out (GENLFD_PYTEST=OFF).
SAN := -fno-omit-frame-pointer -fno-sanitize-recover=all -g
sanitize: setup
	cmake -S . -B build/asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGENLFD_BUILD_TESTS=ON -DGENLFD_PYTEST=OFF \
	      -DCMAKE_CXX_FLAGS="-fsanitize=address,undefined $(SAN)"
	cmake --build build/asan -j $(JOBS)
	ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
	      ctest --test-dir build/asan --output-on-failure -j $(JOBS)
	cmake -S . -B build/tsan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGENLFD_BUILD_TESTS=ON -DGENLFD_PYTEST=OFF \
	      -DCMAKE_CXX_FLAGS="-fsanitize=thread $(SAN)"
	cmake --build build/tsan -j $(JOBS) --target test_task_model
	TSAN_OPTIONS=halt_on_error=1 ctest --test-dir build/tsan --output-on-failure -R "8 threads"

crash-test: setup
	$(PY) tests/crash/crash_test.py --kills 100

clean:
	rm -rf build .venv/.genlfd-package

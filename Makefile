# The README's two commands. Everything runs through .venv/bin/python; no activated environment.
PY := .venv/bin/python
BUILD := build/test
JOBS ?= $(shell nproc)

.PHONY: setup demo test sanitize crash-test fuzz clean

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
# that test (OpenCV is not instrumented); tests/cpp/tsan.supp names the one library-internal report
# suppressed (GDAL's lock order inside image decoding); pytest is left out (GENLFD_PYTEST=OFF).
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
	TSAN_OPTIONS="halt_on_error=1 suppressions=$(abspath tests/cpp/tsan.supp)" \
	      ctest --test-dir build/tsan --output-on-failure -R "8 threads"

# libFuzzer on the model loaders (clang): FUZZ_SECONDS each from the seed corpus tests/fuzz/corpus/NAME
# (new inputs go to build/fuzz/corpus/NAME); crash reproducers land in tests/fuzz/crashes/, to
# commit with their fix.
FUZZ_SECONDS ?= 300
FUZZERS := fuzz_model fuzz_ring_model fuzz_task_model
fuzz: setup
	@command -v clang++ >/dev/null || { echo "fuzz: installing clang (libFuzzer)"; \
	  $$( [ "$$(id -u)" -ne 0 ] && echo sudo ) apt-get install -y -qq --no-install-recommends clang libclang-rt-14-dev; }
	cmake -S . -B build/fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
	      -DGENLFD_BUILD_FUZZERS=ON
	cmake --build build/fuzz -j $(JOBS) --target $(FUZZERS)
	mkdir -p tests/fuzz/crashes
	for f in $(FUZZERS); do \
	  mkdir -p build/fuzz/corpus/$$f && \
	  build/fuzz/tests/fuzz/$$f -max_total_time=$(FUZZ_SECONDS) -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
	      -artifact_prefix=tests/fuzz/crashes/$$f- build/fuzz/corpus/$$f tests/fuzz/corpus/$$f || exit 1; \
	done

crash-test: setup
	$(PY) tests/crash/crash_test.py --kills 100

clean:
	rm -rf build .venv/.genlfd-package

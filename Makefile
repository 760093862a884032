# The README's two commands. Everything runs through .venv/bin/python; no activated environment.
PY := .venv/bin/python
BUILD := build/test-san
JOBS ?= $(shell nproc)

.PHONY: setup demo test tsan sanitize crash-test fuzz fuzz-run clean

setup:
	@bash scripts/setup.sh

demo: setup
	$(PY) -m genlfd demo

# make test builds the C++ tests once, with clang under AddressSanitizer + UndefinedBehaviorSanitizer
# at -O0 (the Python package, built by setup with g++ -O3, is what pytest tests), and the libFuzzer
# harnesses in that same build: the instrumented libraries serve both. Then, briefly, the fuzzers
# from the committed corpus, the atheris harnesses, the 8-thread test under ThreadSanitizer, and 20
# kills. docs/hardening.md gives what each step costs.
# -O0: Eigen's fixed-size kernels make -O1 cost twice the compile time, which the small tests
# never win back (docs/hardening.md, "What CI runs and what it costs").
SAN_FLAGS := -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O0 -DNDEBUG"
ASAN_ENV := ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1
TSAN_ENV := TSAN_OPTIONS="halt_on_error=1 suppressions=$(abspath tests/cpp/tsan.supp)"
test: setup
	PYTHONPATH=python .venv/bin/lint-imports --no-logo  # the import contract of pyproject.toml
	cmake -S . -B $(BUILD) -G Ninja $(SAN_FLAGS) -DCMAKE_CXX_COMPILER=clang++ -DGENLFD_BUILD_FUZZERS=ON \
	      -DGENLFD_BUILD_TESTS=ON -DGENLFD_BUILD_EXAMPLES=ON -DPython_EXECUTABLE=$(abspath $(PY))
	cmake --build $(BUILD) -j $(JOBS)
	$(ASAN_ENV) ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS)  # C++ tests, the examples and pytest
	$(MAKE) --no-print-directory fuzz-run FUZZ_BUILD=$(BUILD) FUZZ_SECONDS=$(CI_FUZZ_SECONDS) ATHERIS_SECONDS=$(CI_ATHERIS_SECONDS)
	$(MAKE) --no-print-directory tsan
	$(PY) tests/crash/crash_test.py --kills 20  # SIGKILLs of teach, train and a model save (make crash-test: 100)

# The 8-thread TaskModel test under ThreadSanitizer: only that test's target is built, with clang
# (at -O0 it compiles in half the time g++ takes). OpenCV's thread pool is set to one thread in
# the test (OpenCV is not instrumented); tests/cpp/tsan.supp names the one library-internal report
# suppressed (GDAL's lock order inside image decoding).
tsan:
	cmake -S . -B build/tsan -G Ninja $(SAN_FLAGS) -DCMAKE_CXX_COMPILER=clang++ -DGENLFD_SANITIZE=thread \
	      -DGENLFD_BUILD_TESTS=ON -DGENLFD_PYTEST=OFF
	cmake --build build/tsan -j $(JOBS) --target test_task_model
	$(TSAN_ENV) ctest --test-dir build/tsan --output-on-failure -R "8 threads"

# Every C++ test under ASan + UBSan (g++, the compiler of the Python package), and the TSan test.
sanitize: setup
	cmake -S . -B build/asan -G Ninja $(SAN_FLAGS) -DGENLFD_SANITIZE=address,undefined -DGENLFD_BUILD_TESTS=ON \
	      -DGENLFD_PYTEST=OFF
	cmake --build build/asan -j $(JOBS)
	$(ASAN_ENV) ctest --test-dir build/asan --output-on-failure -j $(JOBS)
	$(MAKE) --no-print-directory tsan

# libFuzzer on the model loaders (clang) and atheris on the demonstration-folder reader:
# FUZZ_SECONDS per libFuzzer harness and ATHERIS_SECONDS per atheris one, from the seed corpus
# tests/fuzz/corpus/NAME (new inputs go to build/fuzz-corpus/NAME, the committed seeds stay as they
# are); a crash reproducer lands in tests/fuzz/crashes/, to commit with its fix.
FUZZ_SECONDS ?= 300
ATHERIS_SECONDS ?= 300
CI_FUZZ_SECONDS ?= 8
CI_ATHERIS_SECONDS ?= 5
FUZZ_BUILD ?= build/fuzz
FUZZERS := fuzz_model fuzz_ring_model fuzz_task_model
ATHERIS := task_json demo_folder
fuzz: setup
	cmake -S . -B $(FUZZ_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
	      -DGENLFD_BUILD_FUZZERS=ON
	cmake --build $(FUZZ_BUILD) -j $(JOBS) --target $(FUZZERS)
	$(MAKE) --no-print-directory fuzz-run

fuzz-run:
	mkdir -p tests/fuzz/crashes build/fuzz-logs
	for f in $(FUZZERS); do \
	  mkdir -p build/fuzz-corpus/$$f && \
	  $(FUZZ_BUILD)/tests/fuzz/$$f -max_total_time=$(FUZZ_SECONDS) -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
	      -artifact_prefix=tests/fuzz/crashes/$$f- build/fuzz-corpus/$$f tests/fuzz/corpus/$$f \
	      > build/fuzz-logs/$$f.log 2>&1 || { tail -60 build/fuzz-logs/$$f.log; exit 1; }; \
	  echo "$$f: $$(grep -E '^Done' build/fuzz-logs/$$f.log)"; \
	done
	for f in $(ATHERIS); do \
	  mkdir -p build/fuzz-corpus/atheris_$$f && \
	  $(PY) tests/fuzz/fuzz_demo_folder.py $$f -max_total_time=$(ATHERIS_SECONDS) -timeout=10 -print_final_stats=1 \
	      -dict=tests/fuzz/demo_folder.dict -artifact_prefix=tests/fuzz/crashes/atheris_$$f- \
	      build/fuzz-corpus/atheris_$$f tests/fuzz/corpus/atheris_$$f \
	      > build/fuzz-logs/atheris_$$f.log 2>&1 || { tail -60 build/fuzz-logs/atheris_$$f.log; exit 1; }; \
	  echo "atheris $$f: $$(grep -E '^Done' build/fuzz-logs/atheris_$$f.log)"; \
	done

crash-test: setup
	$(PY) tests/crash/crash_test.py --kills 100

clean:
	rm -rf build .venv/.genlfd-package

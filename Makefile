# The README's two commands. Everything runs through .venv/bin/python; no activated environment.
PY := .venv/bin/python
BUILD := build/test
JOBS ?= $(shell nproc)

.PHONY: setup demo test clean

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

clean:
	rm -rf build .venv/.genlfd-package

#!/usr/bin/env bash
# Installs what genlfd needs on a Debian machine and the package itself into .venv.
# Idempotent: each step leaves a stamp and is skipped while its inputs are unchanged.
set -euo pipefail
cd "$(dirname "$0")/.."

DEB_PACKAGES=(build-essential cmake ninja-build pkg-config libeigen3-dev libopencv-dev
              nlohmann-json3-dev catch2
              clang libclang-rt-dev  # make test: the C++ tests under ASan + UBSan and libFuzzer (docs/hardening.md)
              chromium chromium-driver)  # the workbench's browser tests (tests/python/test_workbench_browser.py)
PYTHON=${PYTHON:-python3}

missing=()
for pkg in "${DEB_PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$pkg")
  fi
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing Debian packages: ${missing[*]}"
  sudo=""
  [ "$(id -u)" -ne 0 ] && sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

if [ ! -x .venv/bin/python ]; then
  echo "setup: creating .venv"
  "$PYTHON" -m venv .venv
fi

# Python dependencies: reinstalled only when pyproject.toml changes.
deps_stamp=.venv/.genlfd-deps
deps_key=$(sha256sum pyproject.toml | cut -d' ' -f1)
if [ "$(cat "$deps_stamp" 2>/dev/null)" != "$deps_key" ]; then
  echo "setup: installing Python dependencies"
  .venv/bin/python -m pip install -q --upgrade pip
  # The build requirements too: the package is built below with --no-build-isolation.
  .venv/bin/python - <<'PY' > .venv/.genlfd-requirements
import tomllib
config = tomllib.load(open("pyproject.toml", "rb"))
project = config["project"]
print("\n".join(config["build-system"]["requires"] + project["dependencies"]
                + project["optional-dependencies"]["test"]))
PY
  .venv/bin/python -m pip install -q -r .venv/.genlfd-requirements
  echo "$deps_key" > "$deps_stamp"
fi

# The package itself: rebuilt only when its sources change.
pkg_stamp=.venv/.genlfd-package
pkg_key=$(git ls-files -co --exclude-standard -- pyproject.toml CMakeLists.txt cmake cpp python \
            | grep -v '\.so$' | sort | xargs sha256sum | sha256sum | cut -d' ' -f1)
if [ "$(cat "$pkg_stamp" 2>/dev/null)" != "$pkg_key" ]; then
  echo "setup: building and installing genlfd"
  .venv/bin/python -m pip install -q --no-build-isolation --no-deps .
  echo "$pkg_key" > "$pkg_stamp"
fi

#!/usr/bin/env bash
# The whole test suite: set up, build, run every test (C++ gtest and pytest) through ctest,
# then install the Python package into a fresh venv and run its tests against it.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
(cd build && ctest --output-on-failure -j "${JOBS:-2}" --timeout 900)
# The Python package as users get it: `pip install .` into a fresh venv, then its tests.
bash scripts/test_python_install.sh

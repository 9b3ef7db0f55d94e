#!/usr/bin/env bash
# The whole test suite: set up, build, run every test (C++ gtest and pytest) through ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
cd build && ctest --output-on-failure -j "${JOBS:-2}" --timeout 900

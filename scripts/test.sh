#!/usr/bin/env bash
# The whole test suite: set up, build, run every test (C++ gtest and pytest) through ctest,
# then install the Python package into a fresh venv and run its tests against it; last, a
# summary of the run with every skip and its reason (scripts/test_summary.py).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
# Blender for the add-on tests (tests/blender): in CI, or when asked for.
if [ "${MICROSCULPT_REQUIRE_SHARED:-}" = "1" ] || [ "${MICROSCULPT_BLENDER:-}" = "1" ]; then
  bash scripts/setup_blender.sh
fi
bash scripts/build.sh
# Every group writes a JUnit report into build/test-results (tests/CMakeLists.txt); the
# summary at the end lists what was skipped and why, whether the run passed or not.
rm -rf build/test-results
status=0
(cd build && ctest --output-on-failure -j "${JOBS:-2}" --timeout 900 \
   --output-junit test-results/ctest.xml) || status=$?
# The Python package as users get it: `pip install .` into a fresh venv, then its tests.
if [ "$status" -eq 0 ]; then bash scripts/test_python_install.sh || status=$?; fi
python3 scripts/test_summary.py build/test-results
exit "$status"

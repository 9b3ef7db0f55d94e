#!/usr/bin/env bash
# The sanitizer lane: builds the C++ suites and the CLI with AddressSanitizer +
# UndefinedBehaviorSanitizer (gcc, -O1 -g, into build-asan/, no Python module) and runs
# them through ctest: every gtest binary and the CLI pytest suite (which runs the
# instrumented executable, so an ASan/UBSan report on stderr fails the one-line checks).
# Any UBSan finding aborts (-fno-sanitize-recover); leaks are reported at exit.
# Usage: scripts/sanitize.sh [ctest args...]   (JOBS=2 default)
set -euo pipefail
cd "$(dirname "$0")/.."
flags="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g -O1"
mkdir -p build-asan
start=$(date +%s)
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=None -DMICROSCULPT_BUILD_PYTHON=OFF \
      -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
      -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=address,undefined" \
      -DPython3_EXECUTABLE="$(command -v "${PYTHON:-python3}")" > build-asan/configure.log 2>&1 ||
  { cat build-asan/configure.log; exit 1; }
cmake --build build-asan -j "${JOBS:-2}"
built=$(date +%s)
# Suppressions: leaks inside uninstrumented libraries' one-time initialisation.
export LSAN_OPTIONS="suppressions=$PWD/scripts/lsan.supp:print_suppressions=0"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:detect_stack_use_after_return=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export MICROSCULPT_SANITIZED=1  # the bad-input runner drops its RLIMIT_AS (ASan's shadow)
# LeakSanitizer's own stop-the-world tracer sometimes crashes at a process's exit on a busy
# machine ("Tracer caught signal 11 ... LeakSanitizer has encountered a fatal error", then
# an abort; google/sanitizers#1353, a race in the runtime with threads that are exiting):
# not a leak report, and the same run passes again. When a failed run printed that line,
# the failed tests run once more and must pass; any other failure fails the lane at once.
status=0
(cd build-asan && ctest --output-on-failure -j "${JOBS:-2}" --timeout 1800 "$@") 2>&1 |
  tee build-asan/ctest.log || status=$?
if [ "$status" -ne 0 ]; then
  if ! grep -q "LeakSanitizer has encountered a fatal error" build-asan/ctest.log; then
    exit "$status"
  fi
  echo "sanitize: LeakSanitizer's tracer crashed in a failed test (a runtime race at exit," \
    "not a leak report): re-running the failed tests once"
  (cd build-asan && ctest --output-on-failure --rerun-failed --timeout 1800)
fi
echo "sanitize: build $((built - start)) s, tests $(($(date +%s) - built)) s"

#!/usr/bin/env bash
# The fuzz lane of CI (.ci/run): builds every libFuzzer target of fuzz/ (scripts/fuzz_lib.sh:
# clang, ASan + UBSan, build-fuzz/), then runs each target once, in a fresh corpus
# (build-fuzz/ci/corpus/TARGET), which
#   1. replays its committed regression inputs (fuzz/regressions/TARGET/: inputs that once
#      crashed) and its seed corpus (build-fuzz/seeds/TARGET), every input whole, however
#      long that takes (libFuzzer runs the corpus before it mutates);
#   2. then fuzzes it until FUZZ_SECONDS (default 45) have passed since the start,
# each input limited to 30 s and 2 GiB.
# First it checks itself: fuzz/fuzz_selftest.cpp crashes on purpose and must be reported
# as a failure. Any crash, sanitizer report (ASan, UBSan, a leak), timeout or out-of-memory
# of a target fails the lane (exit 1) after every target has run: the report and the input that did it
# (build-fuzz/ci/crashes/TARGET/) are printed, with the command that reproduces it.
# Usage: scripts/fuzz_ci.sh [TARGET...]   (default: all; FUZZ_SECONDS, JOBS=2)
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/fuzz_lib.sh
seconds=${FUZZ_SECONDS:-45}
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=("${FUZZ_TARGETS[@]}")
for t in "${targets[@]}"; do
  fuzz_known_target "$t" || { echo "fuzz_ci: unknown target '$t'"; exit 2; }
done

start=$(date +%s)
fuzz_build "${targets[@]}" selftest
built=$(date +%s)
fuzz_sanitizer_env
failed=()

# run TARGET PHASE ARGS...: one libFuzzer run, its log in build-fuzz/ci/TARGET.PHASE.log;
# prints the replay's and the whole run's counts;
# on failure prints the report and the crash input, and records the target.
run() {
  local target=$1 phase=$2
  shift 2
  local log=build-fuzz/ci/$target.$phase.log crashes=build-fuzz/ci/crashes/$target/
  mkdir -p "$crashes"
  local status=0
  "build-fuzz/fuzz/fuzz_$target" -artifact_prefix="$crashes" -timeout=30 -rss_limit_mb=2048 \
    -max_len="$(fuzz_max_len "$target")" -print_final_stats=1 "$@" > "$log" 2>&1 || status=$?
  local execs speed
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  speed=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -n 1)
  if [ "$status" -ne 0 ]; then
    echo "fuzz_ci: FAIL $target ($phase): exit $status"
    grep -n -m 1 -E "ERROR: (AddressSanitizer|LeakSanitizer|UndefinedBehaviorSanitizer|libFuzzer)|runtime error:|==[0-9]+== ?ERROR" "$log" || true
    sed -n '/==[0-9]*==ERROR\|runtime error:\|ALARM\|out-of-memory\|deadly signal/,$p' "$log" |
      head -n 80
    local input
    input=$(sed -n 's/.*Test unit written to \(.*\)$/\1/p' "$log" | tail -n 1)
    [ -z "$input" ] && input=$(sed -n 's/^Running: \(.*\)$/\1/p' "$log" | tail -n 1)
    echo "fuzz_ci: input: ${input:-(none written; see $log)}"
    echo "fuzz_ci: reproduce: build-fuzz/fuzz/fuzz_$target ${input:-INPUT}"
    echo "fuzz_ci: full log: $log"
    failed+=("$target")
    return 1
  fi
  local replayed cov
  replayed=$(sed -n 's/^#\([0-9]*\)[[:space:]]*INITED.*/\1/p' "$log" | tail -n 1)
  cov=$(sed -n 's/.*DONE *cov: \([0-9]*\) .*corp: \([0-9/a-zA-Z]*\).*/cov \1, corpus \2/p' "$log" |
    tail -n 1)
  echo "fuzz_ci: ok   $target ($phase): ${replayed:-?} inputs replayed, ${execs:-?} runs," \
    "${speed:-?} exec/s, ${cov:-?}"
}

# The self-test: fuzz_selftest must fail on its crashing input, with the sanitizer's report
# and the input printed, or the lane cannot see crashes and fails.
mkdir -p build-fuzz/ci
printf 'crash me' > build-fuzz/ci/selftest_input
if run selftest selftest build-fuzz/ci/selftest_input > build-fuzz/ci/selftest.out; then
  echo "fuzz_ci: FAIL the self-test: fuzz_selftest's crash went unnoticed"
  exit 1
fi
if ! grep -q "heap-buffer-overflow" build-fuzz/ci/selftest.out ||
   ! grep -q "fuzz_ci: input: build-fuzz/ci/selftest_input" build-fuzz/ci/selftest.out; then
  echo "fuzz_ci: FAIL the self-test: the crash report or its input was not printed:"
  cat build-fuzz/ci/selftest.out
  exit 1
fi
failed=()
echo "fuzz_ci: self-test: fuzz_selftest's crash was caught and reported"

for t in "${targets[@]}"; do
  fuzz_seeds "$t"
  seeds=build-fuzz/seeds/$t regressions=fuzz/regressions/$t corpus=build-fuzz/ci/corpus/$t
  mkdir -p "$regressions"
  rm -rf "$corpus"
  mkdir -p "$corpus"
  echo "fuzz_ci: $t: $(find "$seeds" -type f | wc -l) seeds," \
    "$(find "$regressions" -type f ! -name '.*' | wc -l) regression inputs"
  run "$t" fuzz -max_total_time="$seconds" "$corpus" "$seeds" "$regressions" || true
done

echo "fuzz_ci: build $((built - start)) s, runs $(($(date +%s) - built)) s" \
  "(${#targets[@]} targets, ${seconds} s each)"
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz_ci: FAILED: ${failed[*]} (each crash input belongs in fuzz/regressions/TARGET/" \
    "once the product is fixed)"
  exit 1
fi
echo "fuzz_ci: passed"

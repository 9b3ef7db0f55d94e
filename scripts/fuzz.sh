#!/usr/bin/env bash
# Runs one libFuzzer target (fuzz/) for a given time: scripts/fuzz.sh TARGET SECONDS
#   TARGET: gltf | export | image | strokes | pickle | serve_request
#           (the executables build-fuzz/fuzz/fuzz_TARGET)
# Builds the target and makes its seeds as scripts/fuzz_lib.sh does (clang, ASan + UBSan,
# into build-fuzz/). The growing corpus stays in build-fuzz/corpus/TARGET; crashes go to
# build-fuzz/crashes/TARGET/ (each one becomes a regression input in
# fuzz/regressions/TARGET/, which the CI lane scripts/fuzz_ci.sh replays). Prints
# libFuzzer's final stats (executions, coverage) at the end.
# Reproduce a crash: build-fuzz/fuzz/fuzz_TARGET CRASH_FILE
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/fuzz_lib.sh
usage="usage: scripts/fuzz.sh $(IFS="|"; echo "${FUZZ_TARGETS[*]}") SECONDS"
target=${1:?$usage}
seconds=${2:?$usage}
fuzz_known_target "$target" || { echo "unknown target '$target' ($usage)"; exit 2; }

fuzz_build "$target"
fuzz_seeds "$target"
corpus=build-fuzz/corpus/$target
crashes=build-fuzz/crashes/$target
mkdir -p "$corpus" "$crashes" "fuzz/regressions/$target"
fuzz_sanitizer_env
cd "$crashes"
# Full log in build-fuzz/crashes/TARGET/fuzz.log; the summary (start and final coverage,
# executions, any crash) is printed. A crash stops the run and leaves crash-<sha1> here.
status=0
"../../fuzz/fuzz_$target" -max_total_time="$seconds" -max_len="$(fuzz_max_len "$target")" \
  -timeout=30 -rss_limit_mb=4096 -print_final_stats=1 "../../corpus/$target" \
  "../../seeds/$target" "../../../fuzz/regressions/$target" > fuzz.log 2>&1 || status=$?
grep -E "INITED|DONE|ERROR|SUMMARY|Test unit written|stat::|libpng" fuzz.log | sort | uniq -c |
  sort -rn | head -n 20
exit $status

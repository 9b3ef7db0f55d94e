#!/usr/bin/env bash
# Runs one libFuzzer target (fuzz/) for a given time: scripts/fuzz.sh TARGET SECONDS
#   TARGET: gltf | export | image | strokes   (the executables build-fuzz/fuzz/fuzz_TARGET)
# Installs clang + libFuzzer (Debian clang, libfuzzer-14-dev) when missing, builds core and
# the target with clang, -fsanitize=fuzzer-no-link,address,undefined into build-fuzz/, and
# seeds the corpus from ../shared/data (read in place, never copied into the repository),
# the bad-input corpus (tests/bad_input/make_corpus.py) and scenes/demo/strokes.json.
# The growing corpus stays in build-fuzz/corpus/TARGET; crashes go to
# build-fuzz/crashes/TARGET/ (each one becomes a regression test). Prints libFuzzer's final
# stats (executions, coverage) at the end.
set -euo pipefail
cd "$(dirname "$0")/.."
target=${1:?usage: scripts/fuzz.sh gltf|export|image|strokes SECONDS}
seconds=${2:?usage: scripts/fuzz.sh TARGET SECONDS}
case "$target" in gltf|export|image|strokes) ;; *) echo "unknown target '$target'"; exit 2;; esac

if ! command -v clang++ >/dev/null 2>&1 ||
   ! ls /usr/lib/llvm-14/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a >/dev/null 2>&1; then
  sudo=""; [ "$(id -u)" -ne 0 ] && sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends \
    clang libfuzzer-14-dev libclang-rt-14-dev
fi

flags="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -g -O1"
if [ ! -f build-fuzz/build.ninja ]; then
  mkdir -p build-fuzz
  CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=None \
    -DMICROSCULPT_BUILD_TESTS=OFF -DMICROSCULPT_BUILD_PYTHON=OFF -DMICROSCULPT_BUILD_FUZZERS=ON \
    -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
    > build-fuzz/configure.log 2>&1 || { cat build-fuzz/configure.log; exit 1; }
fi
cmake --build build-fuzz -j "${JOBS:-2}" --target "fuzz_$target"

seeds=build-fuzz/seeds/$target
corpus=build-fuzz/corpus/$target
crashes=build-fuzz/crashes/$target
mkdir -p "$seeds" "$corpus" "$crashes"
shared=../shared/data
if [ ! -d "$seeds/.done" ]; then
  python3 tests/bad_input/make_corpus.py build-fuzz/bad_input > /dev/null
  case "$target" in
    gltf|export)
      [ -d "$shared" ] && find "$shared" \( -name '*.gltf' -o -name '*.glb' \) -size -2M \
        -exec cp {} "$seeds/" \;
      find build-fuzz/bad_input -type f -name 'scene.gl*' | while read -r f; do
        cp "$f" "$seeds/$(basename "$(dirname "$(dirname "$f")")")_$(basename "$f")"; done ;;
    image)
      # The first byte picks the extension (fuzz_image.cpp): 0 .png 1 .hdr 2 .exr 3 .jpg 4 .pfm
      i=0
      for f in $( ([ -d "$shared" ] && find "$shared" -type f \( -name '*.png' -o -name '*.hdr' \
                    -o -name '*.exr' -o -name '*.jpg' \) -size -600k); \
                  find build-fuzz/bad_input -type f \( -name '*.png' -o -name '*.hdr' \
                    -o -name '*.pfm' -o -name '*.jpg' \)); do
        case "$f" in *.png) b=0;; *.hdr) b=1;; *.exr) b=2;; *.jpg) b=3;; *) b=4;; esac
        { printf "\\x$(printf %02x $b)"; cat "$f"; } > "$seeds/seed$i"; i=$((i + 1))
      done ;;
    strokes)
      cp scenes/demo/strokes.json "$seeds/"
      find build-fuzz/bad_input -name 'strokes.json' -type f -size -64k | while read -r f; do
        cp "$f" "$seeds/$(basename "$(dirname "$(dirname "$f")")").json"; done ;;
  esac
  mkdir -p "$seeds/.done"  # seeds are made once (a folder libFuzzer ignores)
fi

max_len=262144
[ "$target" = strokes ] && max_len=65536
cd "$crashes"
# Full log in build-fuzz/crashes/TARGET/fuzz.log; the summary (start and final coverage,
# executions, any crash) is printed. A crash stops the run and leaves crash-<sha1> here.
status=0
ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1 \
  "../../fuzz/fuzz_$target" -max_total_time="$seconds" -max_len=$max_len -timeout=30 \
  -rss_limit_mb=4096 -print_final_stats=1 "../../corpus/$target" "../../seeds/$target" \
  > fuzz.log 2>&1 || status=$?
grep -E "INITED|DONE|ERROR|SUMMARY|Test unit written|stat::|libpng" fuzz.log | sort | uniq -c |
  sort -rn | head -n 20
exit $status

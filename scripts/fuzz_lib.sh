# scripts/fuzz_lib.sh — what the fuzz scripts share (sourced by scripts/fuzz.sh and
# scripts/fuzz_ci.sh, from the checkout's root): the list of libFuzzer targets (fuzz/),
# installing clang + libFuzzer when missing, configuring and building build-fuzz/ (clang,
# -fsanitize=fuzzer-no-link,address,undefined, ccache when installed; only the fuzz
# targets and what they link are built), making each target's seed corpus once in
# build-fuzz/seeds/TARGET, and the sanitizer settings of a run.
# shellcheck shell=bash

FUZZ_TARGETS=(gltf export image strokes pickle serve_request)

fuzz_known_target() {
  local t
  for t in "${FUZZ_TARGETS[@]}"; do [ "$t" = "$1" ] && return 0; done
  return 1
}

fuzz_install_clang() {
  if ! command -v clang++ >/dev/null 2>&1 ||
     ! ls /usr/lib/llvm-14/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a >/dev/null 2>&1; then
    local sudo=""
    [ "$(id -u)" -ne 0 ] && sudo="sudo"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends \
      clang libfuzzer-14-dev libclang-rt-14-dev
  fi
}

# fuzz_build TARGET...: configures build-fuzz/ when needed and builds fuzz_TARGET for each.
fuzz_build() {
  fuzz_install_clang
  local flags="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -g -O1"
  local launcher=()
  if command -v ccache >/dev/null 2>&1; then
    export CCACHE_BASEDIR="$PWD"
    launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
  fi
  if [ ! -f build-fuzz/build.ninja ]; then
    mkdir -p build-fuzz
    CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=None "${launcher[@]}" \
      -DMICROSCULPT_BUILD_TESTS=OFF -DMICROSCULPT_BUILD_PYTHON=OFF -DMICROSCULPT_BUILD_FUZZERS=ON \
      -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
      > build-fuzz/configure.log 2>&1 || { cat build-fuzz/configure.log; return 1; }
  fi
  local names=() t
  for t in "$@"; do names+=("fuzz_$t"); done
  cmake --build build-fuzz -j "${JOBS:-2}" --target "${names[@]}"
}

# fuzz_seeds TARGET: build-fuzz/seeds/TARGET, made once from ../shared/data (read in place,
# never copied into the repository), the bad-input corpus (tests/bad_input/make_corpus.py),
# scenes/demo/strokes.json, or the target's own seed mode (MICROSCULPT_FUZZ_SEEDS=DIR:
# real scene states for pickle, request sequences for serve_request).
fuzz_seeds() {
  local target=$1
  local seeds=build-fuzz/seeds/$target shared=../shared/data
  [ -d "$seeds/.done" ] && return 0
  mkdir -p "$seeds"
  [ -d build-fuzz/bad_input ] || python3 tests/bad_input/make_corpus.py build-fuzz/bad_input > /dev/null
  case "$target" in
    gltf|export)
      [ -d "$shared" ] && find "$shared" \( -name '*.gltf' -o -name '*.glb' \) -size -2M \
        -exec cp {} "$seeds/" \;
      find build-fuzz/bad_input -type f -name 'scene.gl*' | while read -r f; do
        cp "$f" "$seeds/$(basename "$(dirname "$(dirname "$f")")")_$(basename "$f")"; done ;;
    image)
      # The first byte picks the extension (fuzz_image.cpp): 0 .png 1 .hdr 2 .exr 3 .jpg 4 .pfm
      local i=0 f b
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
    pickle|serve_request)
      MICROSCULPT_FUZZ_SEEDS="$PWD/$seeds" "build-fuzz/fuzz/fuzz_$target" > /dev/null 2>&1 ;;
  esac
  mkdir -p "$seeds/.done"  # seeds are made once (a folder libFuzzer ignores)
}

# The largest input libFuzzer makes for TARGET.
fuzz_max_len() {
  case "$1" in
    strokes|serve_request) echo 65536 ;;
    pickle) echo 1048576 ;;
    *) echo 262144 ;;
  esac
}

# Sanitizers of a run: leaks are findings (suppressions: uninstrumented libraries' one-time
# initialisation), any UBSan report aborts, a huge malloc returns null (the bad_alloc that
# follows is a finding, as libFuzzer's malloc limit is).
fuzz_sanitizer_env() {
  export LSAN_OPTIONS="suppressions=$PWD/scripts/lsan.supp:print_suppressions=0"
  export ASAN_OPTIONS="detect_leaks=1:allocator_may_return_null=1:detect_stack_use_after_return=0"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
}

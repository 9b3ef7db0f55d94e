#!/usr/bin/env bash
# Configures and builds microsculpt (Release) into build/. Run scripts/setup.sh first.
set -euo pipefail
cd "$(dirname "$0")/.."
mkdir -p build
# ccache, when installed, is used as the compiler launcher; paths are hashed relative to the
# checkout so several worktrees of the project share one cache.
launcher=()
if command -v ccache >/dev/null 2>&1; then
  export CCACHE_BASEDIR="$PWD"
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DMICROSCULPT_BUILD_PYTHON=ON "${launcher[@]}" \
      -DPython3_EXECUTABLE="$(command -v "${PYTHON:-python3}")" > build/configure.log 2>&1 ||
  { cat build/configure.log; exit 1; }
cmake --build build -j "${JOBS:-2}"

#!/usr/bin/env bash
# Configures and builds microsculpt (Release) into build/. Run scripts/setup.sh first.
set -euo pipefail
cd "$(dirname "$0")/.."
mkdir -p build
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DMICROSCULPT_BUILD_PYTHON=ON \
      -DPython3_EXECUTABLE="$(command -v "${PYTHON:-python3}")" > build/configure.log 2>&1 ||
  { cat build/configure.log; exit 1; }
cmake --build build -j "${JOBS:-2}"

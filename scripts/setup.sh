#!/usr/bin/env bash
# Installs what microsculpt needs on Debian 12: the libraries of DESIGN §1 (apt) and the
# Python test packages (pip), node and npm for the Khronos glTF Validator the export tests
# run. Idempotent: installs only what is missing.
set -euo pipefail

packages=(build-essential cmake ninja-build pkg-config python3 python3-pip python3-dev python3-venv
          libembree-dev libtbb-dev libopenexr-dev libopenimageio-dev libglm-dev
          libtinygltf-dev nlohmann-json3-dev pybind11-dev libcli11-dev libgtest-dev
          libcpp-httplib-dev libopencolorio-dev libstb-dev chromium)
sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

python=${PYTHON:-python3}
# Test packages: playwright drives Debian's chromium in the editor's browser tests (no browser
# download), dask[distributed] runs the scale-out tests on a LocalCluster.
if ! "$python" -c "import numpy, pytest, playwright, dask.distributed" 2>/dev/null; then
  echo "setup: installing numpy, pytest, playwright and dask[distributed] for $python"
  "$python" -m pip install -q numpy pytest playwright "dask[distributed]" 2>/dev/null ||
    "$python" -m pip install -q --break-system-packages numpy pytest playwright "dask[distributed]"
fi

# node and npm for the validator: Debian's packages when the machine has no npm at all (a
# node from elsewhere, e.g. NodeSource's, which bundles its own npm, is kept as it is).
if ! command -v npm >/dev/null 2>&1; then
  echo "setup: installing nodejs and npm"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends nodejs npm
fi

# The Khronos glTF Validator (npm package gltf-validator) for the export tests
# (tests/cli/validate_gltf.js), installed beside the tests when npm exists.
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
validator_dir="$root/tests/cli/node_modules_root"
if command -v npm >/dev/null 2>&1 &&
   [ ! -f "$validator_dir/node_modules/gltf-validator/package.json" ]; then
  echo "setup: installing gltf-validator (npm) into $validator_dir"
  npm install --prefix "$validator_dir" --no-audit --no-fund --silent gltf-validator ||
    echo "setup: warning: could not install gltf-validator; the validator test will skip (or fail in CI)"
fi

#!/usr/bin/env bash
# Installs what microsculpt needs on Debian 12: the libraries of DESIGN §1 (apt) and the
# Python test packages (pip). Idempotent: installs only what is missing.
set -euo pipefail

packages=(build-essential cmake ninja-build pkg-config python3 python3-pip
          libembree-dev libtbb-dev libopenexr-dev libopenimageio-dev libglm-dev
          libtinygltf-dev nlohmann-json3-dev pybind11-dev libcli11-dev libgtest-dev)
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
if ! "$python" -c "import numpy, pytest" 2>/dev/null; then
  echo "setup: installing numpy and pytest for $python"
  "$python" -m pip install -q numpy pytest 2>/dev/null ||
    "$python" -m pip install -q --break-system-packages numpy pytest
fi

#!/usr/bin/env bash
# The main job on the built-in demo scene: set up, build, run `microsculpt demo`.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
./build/cli/microsculpt demo -o "${1:-demo_out}" --scene-dir scenes/demo

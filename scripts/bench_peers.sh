#!/usr/bin/env bash
# Peer benchmark (issues 9 and 22, not part of CI): Monte Carlo efficiency 1/(relMSE·s) of
# microsculpt against Mitsuba 3 (llvm_ad_rgb) at each of its samplers and against Cycles
# (Blender's, at its default sampling pattern), on an anisotropic GGX mesh sphere under the
# studio environment and under a small emissive softbox, at 64 spp against each tool's
# high-spp reference, all measured in one run (scripts/bench_peers.py).
# Sets up what it needs when missing: Debian's libllvm19 (the LLVM backend of Dr.Jit),
# Mitsuba from PyPI in a venv under build/, and — for Cycles — Blender through
# scripts/setup_blender.sh with the microsculpt add-on installed into a HOME under build/.
# Cycles runs by default when `blender` is on PATH (without it, a note and Mitsuba only);
# --cycles makes it required (setup_blender.sh installs Blender when absent), --no-cycles
# leaves it out. Other arguments go to bench_peers.py
# (--res, --spp, --ref-passes, --rings, --threads, --repeats, --peer-samplers).
set -euo pipefail
cd "$(dirname "$0")/.."
cycles=auto
args=()
for arg in "$@"; do
  case "$arg" in
    --cycles) cycles=yes ;;
    --no-cycles) cycles=no ;;
    *) args+=("$arg") ;;
  esac
done
[ -x build/cli/microsculpt ] || bash scripts/build.sh
sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
if ! ldconfig -p | grep -q 'libLLVM-19\|libLLVM.so.19'; then
  $sudo apt-get install -y libllvm19 >/dev/null || { $sudo apt-get update >/dev/null && $sudo apt-get install -y libllvm19 >/dev/null; }
fi
VENV=build/peers-venv
[ -x "$VENV/bin/python" ] || python3 -m venv "$VENV"
"$VENV/bin/python" -c 'import mitsuba, numpy' 2>/dev/null || "$VENV/bin/pip" install -q mitsuba numpy
ENV_MAP=../shared/data/env/studio_small_03_1k.hdr
[ -f "$ENV_MAP" ] || { echo "bench_peers: $ENV_MAP not found" >&2; exit 1; }
if [ "$cycles" = auto ]; then
  if command -v blender >/dev/null; then cycles=yes; else
    echo "bench_peers: no blender on PATH, Cycles left out (--cycles installs it)" >&2
    cycles=no
  fi
fi
if [ "$cycles" = yes ]; then
  # Blender 3.4 and the python3-numpy its glTF importer needs (idempotent).
  bash scripts/setup_blender.sh
  # The add-on, enabled in the preferences of a HOME of the benchmark's own (as tests/blender
  # does), so the user's Blender set-up is neither used nor changed.
  BLENDER_HOME=$PWD/build/peers-blender-home
  mkdir -p "$BLENDER_HOME"
  HOME="$BLENDER_HOME" PYTHONPATH="$PWD/build/bindings" PATH="/usr/bin:/bin:$PATH" \
    python3 -m microsculpt.blender install --blender "$(command -v blender)" >/dev/null
  args+=(--cycles "$(command -v blender)" --blender-home "$BLENDER_HOME")
fi
# Dr.Jit finds LLVM through DRJIT_LIBLLVM_PATH when it is not on the default search path.
export DRJIT_LIBLLVM_PATH="${DRJIT_LIBLLVM_PATH:-$(ldconfig -p | awk '/libLLVM(-19|\.so\.19)/ {print $NF; exit}')}"
exec "$VENV/bin/python" scripts/bench_peers.py --microsculpt build/cli/microsculpt \
  --env "$ENV_MAP" --out build/peers "${args[@]}"

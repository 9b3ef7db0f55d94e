#!/usr/bin/env bash
# Peer benchmark (issue 9, not part of CI): Monte Carlo efficiency 1/(relMSE·s) of
# microsculpt and Mitsuba 3 (llvm_ad_rgb) on an anisotropic GGX mesh sphere under the
# studio environment and under a small emissive softbox, at 64 spp against each tool's
# high-spp reference, and their ratio, all measured in one run (scripts/bench_peers.py).
# Sets up Mitsuba from PyPI in a venv under build/ and Debian's libllvm19 (the LLVM
# backend of Dr.Jit) when missing. Extra arguments go to bench_peers.py (--res, --spp,
# --ref-passes, --rings, --threads, --mitsuba-sampler).
set -euo pipefail
cd "$(dirname "$0")/.."
[ -x build/cli/microsculpt ] || bash scripts/build.sh
if ! ldconfig -p | grep -q 'libLLVM-19\|libLLVM.so.19'; then
  apt-get install -y libllvm19 >/dev/null || { apt-get update >/dev/null && apt-get install -y libllvm19 >/dev/null; }
fi
VENV=build/peers-venv
[ -x "$VENV/bin/python" ] || python3 -m venv "$VENV"
"$VENV/bin/python" -c 'import mitsuba, numpy' 2>/dev/null || "$VENV/bin/pip" install -q mitsuba numpy
ENV_MAP=../shared/data/env/studio_small_03_1k.hdr
[ -f "$ENV_MAP" ] || { echo "bench_peers: $ENV_MAP not found" >&2; exit 1; }
# Dr.Jit finds LLVM through DRJIT_LIBLLVM_PATH when it is not on the default search path.
export DRJIT_LIBLLVM_PATH="${DRJIT_LIBLLVM_PATH:-$(ldconfig -p | awk '/libLLVM(-19|\.so\.19)/ {print $NF; exit}')}"
exec "$VENV/bin/python" scripts/bench_peers.py --microsculpt build/cli/microsculpt \
  --env "$ENV_MAP" --out build/peers "$@"

#!/usr/bin/env bash
# Installs Debian 12's Blender 3.4 (its Python is the system Python 3.11) and python3-numpy
# for the add-on tests (tests/blender). Kept out of scripts/setup.sh: it is ~340 MB and the
# demo does not need it. scripts/test.sh runs it when MICROSCULPT_REQUIRE_SHARED=1 (CI) or
# MICROSCULPT_BLENDER=1; without Blender the add-on tests skip. Idempotent.
set -euo pipefail
sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
missing=()
for p in blender python3-numpy; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup_blender: installing ${missing[*]}"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

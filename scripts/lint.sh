#!/usr/bin/env bash
# Formatting and lint checks that CI runs (.ci/run): clang-format (Debian 12's clang-format
# 14, .clang-format) over every C++ file, ruff (pyproject.toml [tool.ruff]) over the Python
# package, the tests and the scripts. Installs the two tools when missing. Fails on the
# first file that is not formatted; `bash scripts/lint.sh --fix` formats in place instead.
set -euo pipefail
cd "$(dirname "$0")/.."
sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
if ! command -v clang-format >/dev/null 2>&1; then
  echo "lint: installing clang-format"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends clang-format
fi
python=${PYTHON:-python3}
if ! "$python" -m ruff --version >/dev/null 2>&1; then
  echo "lint: installing ruff for $python"
  "$python" -m pip install -q ruff 2>/dev/null ||
    "$python" -m pip install -q --break-system-packages ruff
fi
mapfile -t cpp < <(git ls-files '*.cpp' '*.h')
py=(bindings blender scripts tests)
if [ "${1:-}" = "--fix" ]; then
  clang-format -i "${cpp[@]}"
  "$python" -m ruff check --fix "${py[@]}"
  "$python" -m ruff format "${py[@]}"
  exit 0
fi
clang-format --dry-run --Werror "${cpp[@]}"
"$python" -m ruff check "${py[@]}"
"$python" -m ruff format --check "${py[@]}"
echo "lint: ${#cpp[@]} C++ files formatted; Python clean"

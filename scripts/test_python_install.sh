#!/usr/bin/env bash
# `pip install .` into a fresh virtual environment (build/venv, no system site-packages, so
# a missing dependency cannot hide), then `import microsculpt` and the Python test suite
# (tests/python) against the INSTALLED package. The wheel compiles the C++ code against the
# system libraries (scripts/setup.sh) and takes a few minutes; CMAKE_BUILD_PARALLEL_LEVEL
# (default 2) sets the build jobs. The CLI-parity tests use build/cli/microsculpt when it
# exists (scripts/build.sh) or MICROSCULPT_EXE, and skip otherwise.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
python=${PYTHON:-python3}
venv=build/venv
mkdir -p build
rm -rf "$venv"
"$python" -m venv "$venv"
vpy="$root/$venv/bin/python"

echo "test_python_install: installing the project with its dask and test extras into $venv"
export CMAKE_BUILD_PARALLEL_LEVEL=${CMAKE_BUILD_PARALLEL_LEVEL:-2}
# .[dask,test]: numpy (the core's only dependency), dask[distributed] for the scale-out
# tests (test_dask_render.py, test_batch.py), pytest.
if ! "$vpy" -m pip install -v ".[dask,test]" > build/pip-install.log 2>&1; then
  tail -n 60 build/pip-install.log
  echo "test_python_install: pip install . failed (full log: build/pip-install.log)"
  exit 1
fi

# Run from outside the source tree, with nothing on PYTHONPATH: only the installed package
# can be imported.
cd "$root/build"
unset PYTHONPATH
"$vpy" -c "import microsculpt as ms; print('microsculpt', ms.__version__, 'from', ms.__file__)"
args=(-q -rs "$root/tests/python" -p no:cacheprovider
      --junitxml="$root/build/test-results/python-installed.xml")
exe=${MICROSCULPT_EXE:-$root/build/cli/microsculpt}
if [ -x "$exe" ]; then args+=(--microsculpt "$exe"); fi
MICROSCULPT_EXPECT_INSTALLED=1 "$vpy" -m pytest "${args[@]}"
# The add-on on the INSTALLED package, as the issue's acceptance runs it: `python -m
# microsculpt.blender install` from this venv into a temporary HOME, then headless Blender
# imports a sculpted glTF and Cycles renders it as microsculpt does; sculpt from Blender
# writes the CLI's bytes. Run where Blender is installed (CI: scripts/setup_blender.sh).
if command -v blender > /dev/null; then
  echo "test_python_install: the Blender add-on on the installed package"
  bargs=(-q -rs "$root/tests/blender" -p no:cacheprovider
         -k "install_puts or sculpted_sphere or sculpt_from_blender"
         --junitxml="$root/build/test-results/blender-installed.xml")
  if [ -x "$exe" ]; then bargs+=(--microsculpt "$exe"); fi
  MICROSCULPT_EXPECT_INSTALLED=1 "$vpy" -m pytest "${bargs[@]}"
fi

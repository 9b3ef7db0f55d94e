"""pytest configuration for the Blender add-on tests: headless Blender (`blender -b`, the
Debian package) with the add-on installed by `python -m microsculpt.blender install` into
a temporary HOME. Without Blender the tests skip with the reason, and fail under
MICROSCULPT_REQUIRE_SHARED=1 (CI installs it: scripts/setup_blender.sh); so do the tests
of shared/data scenes without ../shared/data."""

import json
import os
import pathlib
import shutil
import subprocess
import sys

import pytest

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "support"))
from exe_fixture import ROOT, add_microsculpt_option, exe  # noqa: E402,F401 (fixture)

SHARED = ROOT.parent / "shared" / "data"
MARK = "MICROSCULPT_RESULT "


def pytest_addoption(parser):
    add_microsculpt_option(parser)


def cannot_run(why):
    if os.environ.get("MICROSCULPT_REQUIRE_SHARED") == "1":
        pytest.fail(why + " (required: MICROSCULPT_REQUIRE_SHARED=1)")
    pytest.skip(why)


@pytest.fixture(scope="session")
def ms():
    import microsculpt

    return microsculpt


@pytest.fixture(scope="session")
def blender():
    path = os.environ.get("BLENDER") or shutil.which("blender")
    if not path:
        cannot_run("Blender is not installed (bash scripts/setup_blender.sh installs it)")
    return path


@pytest.fixture
def shared_data():
    if not SHARED.is_dir():
        cannot_run(f"{SHARED} not present")
    return SHARED


def blender_env(home, keep_pythonpath=False):
    """The environment Blender runs in: HOME (its user add-ons and preferences live under
    it) and the system's directories first on PATH, so that Blender's Python is the system
    one (an interpreter found first on PATH, e.g. pyenv's, would become its sys.prefix).
    No PYTHONPATH: in Blender the package is found through the add-on's recorded path."""
    env = dict(os.environ, HOME=str(home))
    if not keep_pythonpath:
        env.pop("PYTHONPATH", None)
    env.pop("XDG_CONFIG_HOME", None)
    env.pop("PYENV_VERSION", None)
    env["PATH"] = "/usr/bin:/bin:" + env.get("PATH", "")
    return env


def install(home, *extra):
    """`python -m microsculpt.blender install` under HOME=home; returns the process."""
    return subprocess.run(
        [sys.executable, "-m", "microsculpt.blender", "install", *extra],
        capture_output=True,
        text=True,
        env=blender_env(home, keep_pythonpath=True),
        timeout=600,
    )


@pytest.fixture(scope="session")
def blender_home(blender, tmp_path_factory):
    """A HOME with the add-on installed and enabled in Blender's user preferences."""
    home = tmp_path_factory.mktemp("home")
    proc = install(home, "--blender", blender)
    assert proc.returncode == 0, proc.stderr
    return home


def run_blender(blender, home, script, *args):
    """Runs a Python file in headless Blender (user preferences, so the add-on is enabled)
    with `args` after `--`; returns (process, [the JSON printed after MARK by the script])."""
    proc = subprocess.run(
        [
            "nice",
            "-n",
            "19",
            blender,
            "-b",
            "--python-exit-code",
            "1",
            "--python",
            str(script),
            "--",
            *map(str, args),
        ],
        capture_output=True,
        text=True,
        env=blender_env(home),
        timeout=600,
    )
    results = [json.loads(l[len(MARK) :]) for l in proc.stdout.splitlines() if l.startswith(MARK)]
    return proc, results

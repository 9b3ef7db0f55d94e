"""Helpers shared by the CLI tests: running the executable and checking clean failures."""

import os
import pathlib
import shutil
import subprocess

import pytest


def run(exe, *args, cwd=None):
    """Runs `exe args...` and returns the CompletedProcess (text output captured)."""
    return subprocess.run(
        [exe, *map(str, args)], capture_output=True, text=True, cwd=cwd, timeout=600
    )


NOBODY = ["setpriv", "--reuid=65534", "--regid=65534", "--clear-groups"]


def cannot_run(why):
    """Fails under MICROSCULPT_REQUIRE_SHARED=1 (CI), skips elsewhere: for a test that cannot
    check what it names on this machine."""
    if os.environ.get("MICROSCULPT_REQUIRE_SHARED") == "1":
        pytest.fail(why + " (required: MICROSCULPT_REQUIRE_SHARED=1)")
    pytest.skip(why)


def run_unprivileged(exe, *args, probe_dir):
    """`run` with permissions enforced. Root writes anywhere, so as root (as CI runs) the
    command runs as `nobody` (uid and gid 65534, through util-linux's setpriv); every path
    it touches must then be reachable by others. `probe_dir` is a folder the command must
    not be able to write: when a test file can be created there, nothing is enforced and
    the test cannot run."""
    prefix = []
    if os.geteuid() == 0:
        if shutil.which("setpriv") is None:
            cannot_run("root, and setpriv (util-linux) is not installed to run as nobody")
        prefix = NOBODY
    probe = subprocess.run(
        [*prefix, "sh", "-c", 'touch "$1/.probe" 2>/dev/null', "sh", str(probe_dir)]
    )
    if probe.returncode == 0:
        (pathlib.Path(probe_dir) / ".probe").unlink()
        cannot_run(f"permissions are not enforced for this user in {probe_dir}")
    return subprocess.run(
        [*prefix, exe, *map(str, args)], capture_output=True, text=True, timeout=600
    )


def assert_one_error(result, needle):
    """Exit 1 and, on stderr, nothing but microsculpt's own lines (no libpng/Embree/sanitizer
    text), exactly one of which is an error, and that one names `needle` (warnings allowed)."""
    assert result.returncode == 1, (result.returncode, result.stdout, result.stderr)
    lines = [l for l in result.stderr.splitlines() if l.strip()]
    assert all(l.startswith("microsculpt:") for l in lines), result.stderr
    errors = [l for l in lines if not l.startswith("microsculpt: warning:")]
    assert len(errors) == 1, result.stderr
    assert needle in errors[0], errors[0]


def assert_clean_failure(result, out_path, needle):
    """Exit 1, one error line that names `needle`, and no output (or temp) file."""
    assert_one_error(result, needle)
    assert not out_path.exists()
    if out_path.parent.exists():
        leftovers = [p for p in out_path.parent.iterdir() if ".tmp" in p.name]
        assert not leftovers, leftovers


def assert_clean_failure_in(result, out_dir, needle):
    """Exit 1, one error line that names `needle`, and nothing at all written into out_dir
    (for commands with several outputs in one folder)."""
    assert_one_error(result, needle)
    assert list(out_dir.iterdir()) == [], list(out_dir.iterdir())

"""Helpers shared by the CLI tests: running the executable and checking clean failures."""

import subprocess


def run(exe, *args, cwd=None):
    """Runs `exe args...` and returns the CompletedProcess (text output captured)."""
    return subprocess.run(
        [exe, *map(str, args)], capture_output=True, text=True, cwd=cwd, timeout=600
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

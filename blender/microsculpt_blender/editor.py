"""The editor started from Blender: `microsculpt serve` on the imported glTF, as a child
process of Blender, with its URL kept on the scene for the sidebar panel. One editor at a
time; it stops with stop(), when the add-on is disabled, or when Blender exits. The
executable is the `microsculpt` CLI: $MICROSCULPT_EXE when set, else the one on PATH (the
Python package carries no CLI). Edits are saved by the page into OUTPUT (default: a
`microsculpt_edits` folder beside the glTF), as `serve -o` does."""

import os
import pathlib
import re
import select
import shutil
import subprocess
import time

URL = re.compile(r"^http://[^/\s]+/\?token=[0-9a-f]{32}$")
_process = None


class EditorError(Exception):
    """A message for the operator's report."""


def default_executable():
    return os.environ.get("MICROSCULPT_EXE") or shutil.which("microsculpt") or ""


def running():
    return _process is not None and _process.poll() is None


def start(source, executable="", output="", timeout=120.0):
    """Starts `microsculpt serve SOURCE -o OUTPUT --port 0` and returns its URL (the first
    line it prints). Raises EditorError with the CLI's own message when it fails."""
    global _process
    if running():
        raise EditorError("the editor is already running; stop it first")
    exe = executable or default_executable()
    if not exe or not (pathlib.Path(exe).is_file() or shutil.which(exe)):
        raise EditorError(
            "no microsculpt executable: set MICROSCULPT_EXE or put `microsculpt` on PATH"
            + (f" ({exe} not found)" if exe else "")
        )
    if not source or not pathlib.Path(source).is_file():
        raise EditorError(f"{source or 'the scene'}: no such file (import a glTF first)")
    out = output or str(pathlib.Path(source).resolve().parent / "microsculpt_edits")
    cmd = [exe, "serve", str(source), "-o", out, "--port", "0"]
    proc = subprocess.Popen(
        cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True
    )
    deadline = time.monotonic() + timeout
    line = ""
    while time.monotonic() < deadline:
        ready, _, _ = select.select([proc.stdout], [], [], 0.2)
        if ready:
            line = proc.stdout.readline().strip()
            break
        if proc.poll() is not None:
            break
    if not URL.match(line):
        if proc.poll() is None:
            proc.terminate()
        _, err = proc.communicate(timeout=30)
        message = (err or "").strip().splitlines()
        raise EditorError(message[-1] if message else f"serve printed no URL ({line!r})")
    _process = proc
    return line


def stop():
    """Stops the editor if it runs; returns whether one was running."""
    global _process
    proc, _process = _process, None
    if proc is None or proc.poll() is not None:
        return False
    proc.terminate()
    try:
        proc.wait(timeout=30)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()
    return True

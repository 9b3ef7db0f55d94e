"""python -m microsculpt.blender install [--blender PATH] | uninstall: puts the add-on
microsculpt_blender (shipped in this package as blender_addon/, from the repository's
blender/) into the user's Blender add-ons under $HOME, records where this package lives so
Blender's Python imports it, and enables it in the user's preferences (DESIGN §8).
Conventions: Blender is asked for its own add-on folder and Python version (it is run
headless, `blender -b`); a missing Blender or a Python version other than this package's
is one message on stderr and exit code 1; usage errors exit 2."""

import argparse
import json
import os
import pathlib
import shutil
import subprocess
import sys

ADDON = "microsculpt_blender"
ADDON_SOURCE = pathlib.Path(__file__).resolve().parent / "blender_addon" / ADDON
PACKAGE_PARENT = pathlib.Path(__file__).resolve().parent.parent

_PROBE = (
    "import bpy, json, sys\n"
    "print('MICROSCULPT_PROBE ' + json.dumps({"
    "'addons': bpy.utils.user_resource('SCRIPTS', path='addons', create=True), "
    "'python': list(sys.version_info[:2]), 'version': bpy.app.version_string}))\n"
)


class InstallError(RuntimeError):
    pass


def find_blender(path=None):
    """The Blender executable: `path`, else $BLENDER, else `blender` on PATH."""
    candidate = path or os.environ.get("BLENDER") or shutil.which("blender")
    if not candidate:
        raise InstallError(
            "no Blender found: install it (Debian: apt-get install blender) or pass --blender PATH"
        )
    resolved = shutil.which(candidate)
    if resolved is None:
        raise InstallError(f"{candidate}: no such Blender executable")
    return resolved


def run_blender(blender, script, factory=True):
    """Runs a Python snippet in headless Blender; returns its stdout."""
    args = [blender, "-b"] + (["--factory-startup"] if factory else [])
    args += ["--python-exit-code", "1", "--python-expr", script]
    proc = subprocess.run(args, capture_output=True, text=True, timeout=300)
    if proc.returncode != 0:
        tail = (proc.stderr or proc.stdout).strip().splitlines()[-5:]
        raise InstallError(f"{blender} failed: " + " | ".join(tail))
    return proc.stdout


def probe(blender):
    """{'addons': user add-on folder, 'python': [major, minor], 'version': Blender's}."""
    for line in run_blender(blender, _PROBE).splitlines():
        if line.startswith("MICROSCULPT_PROBE "):
            return json.loads(line.split(" ", 1)[1])
    raise InstallError(f"{blender}: did not answer the probe (is it Blender?)")


def install(blender_path=None):
    """Installs and enables the add-on; returns the add-on folder."""
    if not ADDON_SOURCE.is_dir():
        raise InstallError(f"{ADDON_SOURCE}: the add-on is missing from this package")
    blender = find_blender(blender_path)
    info = probe(blender)
    ours = list(sys.version_info[:2])
    if info["python"] != ours:
        raise InstallError(
            "Blender {} runs Python {}.{} but this microsculpt package is built for Python "
            "{}.{} ({}): install the package with a Python {}.{}".format(
                info["version"], *info["python"], *ours, sys.executable, *info["python"]
            )
        )
    target = pathlib.Path(info["addons"]) / ADDON
    if target.exists():
        shutil.rmtree(target)
    shutil.copytree(ADDON_SOURCE, target, ignore=shutil.ignore_patterns("__pycache__"))
    (target / "package_path.txt").write_text(str(PACKAGE_PARENT) + "\n")
    check = (
        "import bpy, addon_utils\n"
        f"bpy.ops.preferences.addon_enable(module={ADDON!r})\n"
        "bpy.ops.wm.save_userpref()\n"
        "import microsculpt\n"
        "assert hasattr(bpy.ops.microsculpt, 'import_gltf')\n"
        "print('MICROSCULPT_ENABLED', microsculpt.__file__)\n"
    )
    out = run_blender(blender, check, factory=False)
    if "MICROSCULPT_ENABLED" not in out:
        raise InstallError(f"{blender}: the add-on did not enable")
    return target


def uninstall(blender_path=None):
    """Disables and removes the add-on; returns the removed folder (or None)."""
    blender = find_blender(blender_path)
    info = probe(blender)
    target = pathlib.Path(info["addons"]) / ADDON
    if not target.exists():
        return None
    run_blender(
        blender,
        f"import bpy\nbpy.ops.preferences.addon_disable(module={ADDON!r})\n"
        "bpy.ops.wm.save_userpref()\n",
        factory=False,
    )
    shutil.rmtree(target)
    return target


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m microsculpt.blender", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    for name in ("install", "uninstall"):
        p = sub.add_parser(name)
        p.add_argument("--blender", help="the Blender executable (default: $BLENDER, PATH)")
    args = parser.parse_args(argv)
    try:
        if args.command == "install":
            print(f"installed {ADDON} into {install(args.blender)}")
        else:
            removed = uninstall(args.blender)
            print(f"removed {removed}" if removed else f"{ADDON} was not installed")
    except InstallError as e:
        print(f"microsculpt.blender: error: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())

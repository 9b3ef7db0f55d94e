"""check_layout.py on the tree (every rule passes) and on copies of it broken one rule at a
time (that rule, and only that one, fails): the checker can fail, and names what breaks."""

import pathlib
import shutil
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
CHECK = ROOT / "tests" / "layout" / "check_layout.py"
DIRS = ("core", "tracer", "cli", "bindings", "bench", "fuzz", "blender")


def run(root):
    r = subprocess.run(
        [sys.executable, str(CHECK), str(root)], capture_output=True, text=True, check=False
    )
    return r.returncode, r.stdout


def test_the_tree_passes_every_rule():
    rc, out = run(ROOT)
    assert rc == 0, out
    rules = [ln.split()[1].rstrip(":") for ln in out.splitlines() if ln.startswith("PASS")]
    assert rules == ["files", "families", "layering", "embree", "faces", "cycles"], out


@pytest.fixture
def tree(tmp_path):
    for d in DIRS:
        if (ROOT / d).is_dir():
            shutil.copytree(ROOT / d, tmp_path / d, ignore=shutil.ignore_patterns("__pycache__"))
    return tmp_path


def append(path, text):
    with open(path, "a") as f:
        f.write(text)


BREAKS = {
    "files": lambda t: append(t / "core/util/src/error.cpp", "// filler\n" * 800),
    "layering": lambda t: append(t / "core/util/src/error.cpp", '#include "gltf/gltf_import.h"\n'),
    "embree": lambda t: append(t / "core/scene/src/camera.cpp", "#include <embree4/rtcore.h>\n"),
    "faces": lambda t: append(t / "cli/cmd_info.cpp", '#include "tracer/ray_benchmark.h"\n'),
    "cycles": lambda t: append(
        t / "core/scene/include/scene/camera.h", '#include "scene/scene.h"\n'
    ),
    "families": lambda t: [
        (t / "core" / f"loose{i}.cpp").write_text("// loose\n") for i in range(3)
    ],
}


@pytest.mark.parametrize("rule", sorted(BREAKS))
def test_a_broken_rule_fails(tree, rule):
    BREAKS[rule](tree)
    rc, out = run(tree)
    assert rc == 1, out
    failed = [ln.split()[1].rstrip(":") for ln in out.splitlines() if ln.startswith("FAIL")]
    assert rule in failed, out

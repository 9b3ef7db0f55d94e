"""pytest configuration of the Python API tests (import microsculpt).

The package is whatever `import microsculpt` finds: the build tree's (ctest sets
PYTHONPATH=<build>/bindings) or an installed wheel (scripts/test_python_install.sh). The
CLI-parity tests run the `microsculpt` executable given by --microsculpt; without the
option they look for build/cli/microsculpt and skip when it is absent.
"""

import os
import pathlib
import re
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.append(str(ROOT / "tests" / "cli"))  # gltf_fixtures: small glTF writers


def pytest_addoption(parser):
    try:
        parser.addoption(
            "--microsculpt",
            default=None,
            help="path to the microsculpt executable (CLI-parity tests)",
        )
    except ValueError:
        pass  # tests/cli's conftest registered it already (pytest run on both folders)


@pytest.fixture(scope="session")
def ms():
    import microsculpt

    return microsculpt


@pytest.fixture(scope="session")
def exe(request):
    """The microsculpt executable; fails when --microsculpt names a missing file."""
    given = request.config.getoption("--microsculpt")
    path = given or str(ROOT / "build" / "cli" / "microsculpt")
    if not os.path.exists(path):
        if given:
            pytest.fail(f"microsculpt executable not found at {path}")
        pytest.skip(f"no microsculpt executable at {path} (pass --microsculpt)")
    return path


@pytest.fixture(scope="session")
def cli_commands(exe):
    """The executable's subcommands (sculpt and bake arrive with later issues)."""
    out = subprocess.run([exe, "--help"], capture_output=True, text=True).stdout
    listed = out.split("Subcommands:", 1)[-1]
    return set(re.findall(r"^\s+([a-z][a-z-]*)\s", listed, re.MULTILINE))


@pytest.fixture
def run_cli(exe):
    def run(*args):
        proc = subprocess.run([exe, *map(str, args)], capture_output=True, text=True)
        assert proc.returncode == 0, f"microsculpt {' '.join(map(str, args))}: {proc.stderr}"
        return proc

    return run


@pytest.fixture(scope="session")
def demo_dir(ms, tmp_path_factory):
    """The built-in demo scene (sphere, disc, torus, studio.exr) written once."""
    d = tmp_path_factory.mktemp("demo")
    return ms.write_demo_scene(d)


@pytest.fixture
def demo(ms, demo_dir):
    """A freshly loaded demo scene with its studio environment."""
    scene = ms.Scene.load(demo_dir["gltf"])
    scene.environment = ms.Environment(demo_dir["environment"])
    return scene


@pytest.fixture
def quad_path(tmp_path):
    """A 2x2 quad facing +Z at the origin with UVs and a camera at z = 4."""
    import gltf_fixtures

    p, n, uv, idx = gltf_fixtures.quad_arrays()
    material = {
        "name": "metal",
        "pbrMetallicRoughness": {
            "baseColorFactor": [0.9, 0.9, 0.9, 1],
            "metallicFactor": 1.0,
            "roughnessFactor": 0.3,
        },
        "extensions": {"KHR_materials_anisotropy": {"anisotropyStrength": 0.8}},
    }
    return gltf_fixtures.write_gltf(
        tmp_path / "quad.gltf",
        p,
        n,
        uv,
        idx,
        material=material,
        extensions_used=["KHR_materials_anisotropy"],
    )


@pytest.fixture
def quad(ms, quad_path):
    scene = ms.Scene.load(quad_path)
    scene.lights.append(ms.Light.point((1.0, 1.0, 2.0), (20.0, 20.0, 20.0)))
    return scene


STROKE_W, STROKE_H = 64, 48
SPHERE_CENTRE = (-1.25, 0.5, 0.0)  # the demo sphere's world centre (its node translation)


@pytest.fixture(scope="session")
def stroke_doc():
    """Makes a stroke dict: two highlight strokes over the demo sphere in the 'front' view."""

    def make(scene):
        x, y, _ = scene.cameras["front"].project(SPHERE_CENTRE, STROKE_W, STROKE_H)
        return {
            "microsculpt_strokes": 1,
            "views": [
                {
                    "name": "front",
                    "camera": "front",
                    "width": STROKE_W,
                    "height": STROKE_H,
                    "strokes": [
                        {
                            "tool": "highlight",
                            "light": 0,
                            "radius": 6,
                            "points": [[x - 4, y], [x + 4, y + 2, 0.5]],
                        },
                        {"tool": "highlight", "light": "auto", "radius": 5, "points": [[x, y - 5]]},
                    ],
                }
            ],
        }

    return make

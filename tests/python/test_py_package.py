"""The package itself: what it exports, its stubs and version, where it was imported from
(the installed wheel under scripts/test_python_install.sh), and the exception types."""

import ast
import os
import pathlib
import re

import pytest

# Warnings are errors here: an expected one is asserted with pytest.warns.
pytestmark = pytest.mark.filterwarnings("error")

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_exports_and_stubs_agree(ms):
    pkg = pathlib.Path(ms.__file__).parent
    assert (pkg / "py.typed").exists()
    stub = ast.parse((pkg / "__init__.pyi").read_text())
    stubbed = {n.name for n in stub.body if isinstance(n, (ast.ClassDef, ast.FunctionDef))}
    stubbed |= {
        t.id
        for n in stub.body
        if isinstance(n, (ast.AnnAssign, ast.Assign))
        for t in ([n.target] if isinstance(n, ast.AnnAssign) else n.targets)
        if isinstance(t, ast.Name)
    }
    for name in ms.__all__:
        assert hasattr(ms, name), name
        assert name in stubbed, f"{name} is exported but not in __init__.pyi"
    public = {n for n in dir(ms._core) if not n.startswith("_")}
    assert public <= set(ms.__all__), public - set(ms.__all__)


def test_stub_methods_exist(ms):
    """Every method and property a class stub names exists on the real class."""
    pkg = pathlib.Path(ms.__file__).parent
    stub = ast.parse((pkg / "__init__.pyi").read_text())
    for cls in (n for n in stub.body if isinstance(n, ast.ClassDef)):
        real = getattr(ms, cls.name)
        for item in cls.body:
            name = (
                item.name
                if isinstance(item, ast.FunctionDef)
                else item.target.id
                if isinstance(item, ast.AnnAssign)
                else None
            )
            if name and (not name.startswith("__") or name in ("__len__", "__getitem__")):
                assert hasattr(real, name), f"{cls.name}.{name}"


def test_version_comes_from_cmake(ms):
    cmake = (ROOT / "CMakeLists.txt").read_text()
    version = re.search(r"project\(microsculpt VERSION ([0-9.]+)", cmake).group(1)
    assert ms.__version__ == version


def test_imported_from_the_expected_place(ms):
    where = pathlib.Path(ms.__file__).resolve()
    native = list(where.parent.glob("_core*.so"))
    assert len(native) == 1, native
    if os.environ.get("MICROSCULPT_EXPECT_INSTALLED") == "1":
        assert "site-packages" in where.parts, where
    else:
        assert ROOT in where.parents, where


def test_exception_types(ms):
    assert issubclass(ms.Error, RuntimeError) and ms.Error.__module__ == "microsculpt"
    assert issubclass(ms.MicrosculptWarning, UserWarning)
    with pytest.raises(ms.Error) as info:
        ms.Scene.load("/nonexistent/scene.gltf")
    assert str(info.value).startswith("/nonexistent/scene.gltf")


def test_reprs(ms, quad):
    assert repr(quad).startswith("Scene('") and "1 mesh," in repr(quad)
    assert repr(quad.meshes[0]).startswith("Mesh('quad/0', 4 vertices, 2 triangles, field ")
    assert repr(quad.lights[0]).startswith("Light('point'")
    assert "yfov_deg=30" in repr(ms.Camera.look_at((0, 0, 1), (0, 0, 0), yfov_deg=30))
    assert repr(quad.meshes) == "MeshList(['quad/0'])"
    assert repr(ms.Environment.constant((1, 1, 1))).startswith("Environment(1x1")

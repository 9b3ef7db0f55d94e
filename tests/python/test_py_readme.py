"""The README's Python pipeline runs as written (at a smaller image size): on a folder with
two glTF scenes it writes the saved scenes, the tangent maps and the contact sheet."""

import json
import os
import pathlib
import re
import shutil

import numpy as np
import pytest

# Warnings are errors here: an expected one is asserted with pytest.warns.
pytestmark = pytest.mark.filterwarnings("error")

README = pathlib.Path(__file__).resolve().parents[2] / "README.md"


def readme_pipeline():
    text = README.read_text()
    section = text.split("\n## Python\n", 1)[1]
    return re.search(r"```python\n(.*?)```", section, re.DOTALL).group(1)


def test_readme_pipeline(ms, demo_dir, demo, stroke_doc, tmp_path, monkeypatch):
    code = readme_pipeline()
    assert "SIZE, SPP = " in code
    code = re.sub(r"SIZE, SPP = .*", "SIZE, SPP = 48, 2", code, count=1)
    for big, small in [
        ("size=1024", "size=64"),
        ("scene.save(out / path.name)", "scene.save(out / path.name, texture_size=64)"),
    ]:
        assert big in code
        code = code.replace(big, small)
    models = tmp_path / "models"
    models.mkdir()
    for name in ("a", "b"):  # two copies of the demo scene, each with its buffer
        gltf = json.loads(pathlib.Path(demo_dir["gltf"]).read_text())
        gltf["buffers"][0]["uri"] = f"{name}.bin"
        (models / f"{name}.gltf").write_text(json.dumps(gltf))
        shutil.copy(pathlib.Path(demo_dir["gltf"]).with_suffix(".bin"), models / f"{name}.bin")
    shutil.copy(demo_dir["environment"], tmp_path / "studio.exr")
    (tmp_path / "strokes.json").write_text(json.dumps(stroke_doc(demo)))
    monkeypatch.chdir(tmp_path)
    exec(compile(code, str(README) + ":Python", "exec"), {"__name__": "readme"})
    out = tmp_path / "out"
    sheet = ms.read_image(out / "contact_sheet.png")
    assert sheet.shape[:2] == (2 * 48, 2 * 48)
    # The strokes changed the image: the "after" half differs from the "before" half.
    assert np.abs(sheet[:48, :48] - sheet[:48, 48:]).max() > 0
    for name in ("a", "b"):
        saved = ms.Scene.load(out / f"{name}.gltf").meshes["sphere/0"]
        # The demo sphere's UVs do not overlap: its field was edited in a texture and
        # saved as the KHR texture it reloads from.
        assert saved.field_source == "khr_anisotropy" and saved.field_kind == "texture"
        assert (out / f"{name}_sphere_0.png").exists()
    assert sorted(os.listdir(out))[0] == "a.bin"

"""apply_strokes() from Python: a stroke dict edits the field exactly as the same strokes
in a file (and as `microsculpt sculpt`), the report, and bad strokes that raise the right
exception and leave the scene unchanged (DESIGN §5, §8)."""

import json

import numpy as np
import pytest
from conftest import SPHERE_CENTRE

# Warnings are errors here: an expected one is asserted with pytest.warns.
pytestmark = pytest.mark.filterwarnings("error")


def fields(scene):
    return [(m.direction, m.strength, m.field_edited, m.texture_field) for m in scene.meshes]


def assert_same_fields(a, b):
    for (da, sa, ea, ta), (db, sb, eb, tb) in zip(fields(a), fields(b)):
        assert np.array_equal(da, db) and np.array_equal(sa, sb) and ea == eb
        assert (ta is None) == (tb is None)
        assert ta is None or np.array_equal(ta, tb)


def without_times(report):
    strokes = [
        {k: v for k, v in s.items() if k != "seconds" and k != "summary"} for s in report["strokes"]
    ]
    return strokes, report["candidates"]


def test_dict_gives_the_same_field_as_the_file(ms, demo_dir, tmp_path, stroke_doc):
    a = ms.Scene.load(demo_dir["gltf"])
    a.environment = ms.Environment(demo_dir["environment"])
    b = a.copy()
    doc = stroke_doc(a)
    path = tmp_path / "strokes.json"
    path.write_text(json.dumps(doc))
    before = a.meshes["sphere/0"].direction
    rep_file = ms.apply_strokes(a, path, field="vertex")
    rep_dict = ms.apply_strokes(b, doc, field="vertex")
    assert_same_fields(a, b)
    assert without_times(rep_file) == without_times(rep_dict)
    # The strokes edited the sphere, not the torus on the far side of the view.
    sphere = a.meshes["sphere/0"]
    changed = np.any(sphere.direction != before, axis=1)
    assert sphere.field_edited and changed.sum() > 50
    assert not a.meshes["torus/0"].field_edited
    s0, s1 = rep_dict["strokes"]
    assert s0["tool"] == "highlight" and s0["light"] == 0 and s0["stamps"] >= 2
    assert s0["vertices_touched"] > 0 and "key_light" in s0["light_description"]
    assert s1["light_kind"] == "auto" and len(s1["scores"]) == len(rep_dict["candidates"])
    assert s1["score"] == max(s1["scores"])


def test_numpy_values_in_a_dict(ms, demo, stroke_doc):
    doc = stroke_doc(demo)
    other = demo.copy()
    pts = doc["views"][0]["strokes"][0]["points"]
    doc_np = json.loads(json.dumps(doc))
    doc_np["views"][0]["strokes"][0]["points"] = np.array([p[:2] for p in pts], np.float64)
    doc_np["views"][0]["strokes"][0]["radius"] = np.float32(6)
    doc["views"][0]["strokes"][0]["points"] = [p[:2] for p in pts]
    ms.apply_strokes(demo, doc)
    ms.apply_strokes(other, doc_np)
    assert_same_fields(demo, other)


@pytest.mark.parametrize(
    "edit, exc, needle",
    [
        (
            lambda s: s.update(radius=-1),
            "Error",
            "strokes: views[0].strokes[1].radius: must be > 0",
        ),
        (
            lambda s: s.update(tool="paint"),
            "Error",
            "views[0].strokes[1].tool: unknown tool 'paint'",
        ),
        (lambda s: s.update(colour=1), "Error", "views[0].strokes[1]"),
        (lambda s: s.update(light=7), "Error", "light"),
        (lambda s: s.update(points={1, 2}), ValueError, "not valid JSON data"),
        (lambda s: s.update(radius=float("nan")), ValueError, "not valid JSON data"),
    ],
)
def test_bad_stroke_dict_leaves_the_scene_unchanged(ms, demo, stroke_doc, edit, exc, needle):
    doc = stroke_doc(demo)
    edit(doc["views"][0]["strokes"][1])  # the second stroke: the first must not stick
    before = demo.copy()
    with pytest.raises(ms.Error if exc == "Error" else exc) as info:
        ms.apply_strokes(demo, doc)
    assert needle in str(info.value)
    assert_same_fields(demo, before)
    assert not demo.meshes["sphere/0"].field_edited


def test_missing_stroke_file_and_bad_arguments(ms, demo, tmp_path, stroke_doc):
    with pytest.raises(ms.Error, match="nope.json"):
        ms.apply_strokes(demo, tmp_path / "nope.json")
    with pytest.raises(TypeError, match="stroke-file path or a dict"):
        ms.apply_strokes(demo, 3)
    for threads in (-1, ms.MAX_THREADS + 1):
        with pytest.raises(ValueError, match=f"threads must be in 0..{ms.MAX_THREADS}"):
            ms.apply_strokes(demo, stroke_doc(demo), threads=threads)
    bad = tmp_path / "bad.json"
    bad.write_text('{"microsculpt_strokes": 1, "views": [')
    with pytest.raises(ms.Error, match="bad.json"):
        ms.apply_strokes(demo, bad)


def test_mesh_handles_see_the_edit(ms, demo, stroke_doc):
    sphere = demo.meshes["sphere/0"]
    before = sphere.direction
    ms.apply_strokes(demo, stroke_doc(demo), field="vertex")
    assert sphere.field_edited and not np.array_equal(sphere.direction, before)


def test_texture_field_by_default(ms, demo, stroke_doc):
    """The demo meshes have non-overlapping UVs: their fields move to 1024² textures and
    the strokes edit texels, not vertices (DESIGN §3)."""
    sphere = demo.meshes["sphere/0"]
    before = sphere.direction
    rep = ms.apply_strokes(demo, stroke_doc(demo))
    assert sphere.field_kind == "texture" and sphere.field_edited
    assert np.array_equal(sphere.direction, before)
    tf = sphere.texture_field
    assert tf.shape == (1024, 1024, 3)
    s0 = rep["strokes"][0]
    assert s0["vertices_touched"] == 0 and s0["texels_touched"] > 1000
    # Edited texels hold unit doubled angles.
    norm = np.hypot(tf[..., 0], tf[..., 1])
    assert np.all((np.abs(norm - 1) < 1e-5) | (norm == 0))


@pytest.mark.parametrize(
    "kwargs, exc, needle",
    [
        (dict(field="pixels"), ValueError, "field must be"),
        (dict(field=3), TypeError, "field must be"),
        (dict(field="vertex", field_size=64), ValueError, "field_size needs"),
        (dict(field="texture", field_size=0), ValueError, "field_size must be"),
        (dict(field="texture", field_size=65536), ValueError, "field_size must be"),
    ],
)
def test_bad_field_options(ms, demo, stroke_doc, kwargs, exc, needle):
    with pytest.raises(exc, match=needle):
        ms.apply_strokes(demo, stroke_doc(demo), **kwargs)
    assert not demo.meshes["sphere/0"].field_edited


def test_thread_count_does_not_change_the_field(ms, demo, stroke_doc):
    other = demo.copy()
    ms.apply_strokes(demo, stroke_doc(demo), threads=1)
    ms.apply_strokes(other, stroke_doc(other), threads=2)
    assert_same_fields(demo, other)


def test_dict_equals_cli_sculpt(ms, cli_commands, run_cli, demo_dir, tmp_path, stroke_doc):
    if "sculpt" not in cli_commands:
        pytest.skip("this microsculpt has no `sculpt` command yet")
    scene = ms.Scene.load(demo_dir["gltf"])
    scene.environment = ms.Environment(demo_dir["environment"])
    doc = stroke_doc(scene)
    (tmp_path / "strokes.json").write_text(json.dumps(doc))
    cli_out = tmp_path / "cli" / "out.gltf"
    cli_out.parent.mkdir()
    run_cli(
        "sculpt",
        demo_dir["gltf"],
        "--env",
        demo_dir["environment"],
        "--strokes",
        tmp_path / "strokes.json",
        "-o",
        cli_out,
    )
    ms.apply_strokes(scene, doc)
    py_out = tmp_path / "py" / "out.gltf"
    py_out.parent.mkdir()
    scene.save(py_out)
    assert_same_fields(ms.Scene.load(cli_out), ms.Scene.load(py_out))


def test_udim_texture_field_tiles(ms, tmp_path):
    """A grid whose uvs span tiles 1001 and 1002: a stroke on the right (1002) half changes
    tile 1002's texels only; every tile is readable from Python."""
    from gltf_fixtures import write_gltf
    from test_sculpt import grid_arrays

    positions, normals, uvs, indices = grid_arrays(8)
    path = write_gltf(
        tmp_path / "udim.gltf", positions, normals, [(2.0 * u, v) for u, v in uvs], indices
    )
    scene = ms.Scene.load(path)
    assert scene.meshes[0].texture_field_tiles is None  # a vertex field until a texture one
    scene.lights.append(ms.parse_light_spec("point:0,1,3"))

    def doc(*strokes):
        return {
            "microsculpt_strokes": 1,
            "views": [
                {
                    "name": "front",
                    "camera": "cam",
                    "width": 64,
                    "height": 48,
                    "strokes": list(strokes),
                }
            ],
        }

    # The same field placed in texels, once without an edit (a stamp outside the image).
    outside = {"tool": "strength", "value": 1, "points": [[-50, -50]]}
    before = scene.copy()
    ms.apply_strokes(before, doc(outside), field="texture", field_size=32)
    ms.apply_strokes(
        scene,
        doc(
            outside, {"tool": "highlight", "light": 0, "radius": 4, "points": [[40, 18], [50, 30]]}
        ),
        field="texture",
        field_size=32,
    )
    tiles, base = scene.meshes[0].texture_field_tiles, before.meshes[0].texture_field_tiles
    assert list(tiles) == [1001, 1002] and list(base) == [1001, 1002]
    assert all(t.shape == (32, 32, 3) and t.dtype == np.float32 for t in tiles.values())
    assert np.array_equal(tiles[1001], base[1001])
    changed = np.any(tiles[1002] != base[1002], axis=2).sum()
    assert changed > 10, changed
    assert np.array_equal(scene.meshes[0].texture_field, tiles[1001])


def test_a_chosen_light_with_nothing_to_choose_is_none(ms, demo, stroke_doc):
    """ "auto" over no field sample (outside the image) chooses nothing: no light, no
    description, and the summary says so."""
    doc = stroke_doc(demo)
    doc["views"][0]["strokes"] = [
        {"tool": "highlight", "light": "auto", "radius": 4, "points": [[-500, -500]]}
    ]
    s = ms.apply_strokes(demo, doc, field="vertex")["strokes"][0]
    assert s["light_kind"] == "auto" and s["light"] is None
    assert s["light_description"] is None
    assert "light auto: nothing chosen" in s["summary"]


def test_run_asset_job_reports_instead_of_raising(ms, demo_dir, tmp_path, stroke_doc):
    """The batch's task: a bad input ends the job with its message and stage (nothing
    written); a good one lists what it wrote and why a mesh was not baked."""
    scene = ms.Scene.load(demo_dir["gltf"])
    strokes = tmp_path / "strokes.json"
    strokes.write_text(json.dumps(stroke_doc(scene)))
    env = ms.Environment(demo_dir["environment"])
    out = tmp_path / "out"
    out.mkdir()
    broken = tmp_path / "broken.gltf"
    broken.write_text('{"asset": {"version": "2.0"}, "meshes": [')
    r = ms.run_asset_job(broken, out / "b.gltf", strokes, environment=env)
    assert r["failed_in"] == "load" and "broken.gltf" in r["error"]
    assert list(r["seconds"]) == ["load"] and r["outputs"] == [] and not any(out.iterdir())
    r = ms.run_asset_job(demo_dir["gltf"], out / "b.gltf", strokes, lights=["point:1,2"])
    assert r["failed_in"] == "load" and "point:1,2" in r["error"]

    r = ms.run_asset_job(
        demo_dir["gltf"],
        out / "a.gltf",
        strokes,
        environment=env,
        field="texture",
        field_size=64,
        bake_size=32,
        bake_format="exr",
    )
    assert r["error"] is None and r["failed_in"] is None, r["error"]
    assert list(r["seconds"]) == ["load", "strokes", "save", "bake"]
    assert sorted(r["outputs"]) == sorted(p.name for p in out.iterdir())
    assert [s["light_kind"] for s in r["strokes"]] == ["index", "auto"]
    assert r["strokes"][0]["light_description"].startswith("light 0 ")
    # The strokes touch the sphere, the plane under it and the disc behind.
    baked = {b["mesh"]: b["path"] for b in r["baked"]}
    assert baked == {m: f"a.{m.replace('/', '_')}.tangent.exr" for m in baked}
    assert {"sphere/0", "plane/0"} <= set(baked) and r["not_baked"] == []
    assert "torus/0" not in baked
    assert ms.read_image(out / "a.sphere_0.tangent.exr").shape[:2] == (32, 32)
    with pytest.raises(ValueError, match=r"run_asset_job: threads must be in 0\.\."):
        ms.run_asset_job(demo_dir["gltf"], out / "c.gltf", strokes, threads=-1)
    with pytest.raises(ValueError, match="run_asset_job: field_size needs"):
        ms.run_asset_job(demo_dir["gltf"], out / "c.gltf", strokes, field_size=8)


def curve_doc(scene, width=1.5):
    """A curve stroke across the demo sphere in the 'front' view (256 x 192)."""
    x, y, _ = scene.cameras["front"].project(SPHERE_CENTRE, 256, 192)
    pts = [[x - 20 + 2 * i, y - 6 + 0.3 * i] for i in range(21)]
    stroke = {"tool": "curve", "light": "auto", "width": width, "points": pts}
    view = {"name": "front", "camera": "front", "width": 256, "height": 192}
    return {"microsculpt_strokes": 1, "views": [{**view, "strokes": [stroke]}]}


def test_curve_stroke_report_and_cli_agreement(ms, cli_commands, run_cli, demo_dir, tmp_path):
    """A curve stroke through apply_strokes reports its band and solve, edits only the sphere,
    and gives the field `sculpt` gives for the same file."""
    scene = ms.Scene.load(demo_dir["gltf"])
    scene.environment = ms.Environment(demo_dir["environment"])
    doc = curve_doc(scene)
    before = {m.name: np.array(m.direction) for m in scene.meshes}
    report = ms.apply_strokes(scene, doc)
    (s0,) = report["strokes"]
    assert s0["tool"] == "curve" and s0["run_strokes"] == 1
    assert s0["curve_samples"] > s0["curve_constrained"] > 0
    assert s0["run_unknowns"] == s0["curve_samples"]  # a run of one: its band
    assert 0 <= s0["residual_deg"] < 20 and s0["solve_iterations"] > 0
    assert s0["light_description"] and "residual" in s0["summary"]
    changed = {n for n, d in before.items() if not np.array_equal(scene.meshes[n].direction, d)}
    sphere = scene.meshes["sphere/0"]
    assert sphere.field_edited and (changed == {"sphere/0"} or sphere.field_kind == "texture")
    (tmp_path / "curve.json").write_text(json.dumps(doc))
    cli_out = tmp_path / "cli" / "out.gltf"
    cli_out.parent.mkdir()
    run_cli(
        "sculpt",
        demo_dir["gltf"],
        "--env",
        demo_dir["environment"],
        "--strokes",
        tmp_path / "curve.json",
        "-o",
        cli_out,
    )
    py_out = tmp_path / "py" / "out.gltf"
    py_out.parent.mkdir()
    scene.save(py_out)
    assert_same_fields(ms.Scene.load(cli_out), ms.Scene.load(py_out))

"""Scenes that travel (DESIGN §9, issue 12): pickle.dumps(scene) carries the glTF document with
the in-memory state the document does not hold exactly (core's gltf/scene_state.h), so the
unpickled scene renders (beauty and every AOV), bakes and sculpts bit-identically — unedited,
with an edited vertex field and with an edited texture field; environment (rotation, intensity,
MIS flag), added lights and cameras included."""

import pickle

import numpy as np
import pytest

W, H, SPP = 40, 30, 2


def renders(ms, scene, camera=None):
    return ms.render(scene, camera=camera, width=W, height=H, spp=SPP, aovs="all")


def assert_same_render(ms, a, b, camera=None):
    ra, rb = renders(ms, a, camera), renders(ms, b, camera)
    assert set(ra) == set(rb) == {"beauty", *ms.aov_names()}
    for name in ra:
        assert ra[name].dtype == rb[name].dtype and ra[name].shape == rb[name].shape, name
        assert np.array_equal(ra[name], rb[name]), name
    return ra


@pytest.fixture
def rich(ms, demo_dir):
    """The demo scene with an environment rotated and scaled, an added light and camera."""
    scene = ms.Scene.load(demo_dir["gltf"])
    scene.environment = ms.Environment(
        demo_dir["environment"], rotation_deg=37.5, intensity=0.8, mis_compensation=True
    )
    scene.lights.append(ms.parse_light_spec("point:1,2.5,3:6,5,4"))
    scene.lights.append(ms.parse_light_spec("spot:0,3,2:0,-1,-0.5:10,25:9,9,9"))
    scene.cameras.append(
        ms.Camera(eye=(2.0, 1.5, 4.0), target=(0, 0.3, 0), yfov_deg=33, name="extra")
    )
    scene.materials[0].roughness_factor = 0.41
    return scene


def roundtrip(scene):
    return pickle.loads(pickle.dumps(scene, protocol=pickle.HIGHEST_PROTOCOL))


def test_unedited_scene_renders_bit_identically(ms, rich):
    back = roundtrip(rich)
    assert back.path == rich.path
    assert [m.name for m in back.meshes] == [m.name for m in rich.meshes]
    assert len(back.lights) == len(rich.lights) and back.lights[-1].type == "spot"
    assert back.cameras.names() == rich.cameras.names()
    assert back.environment.rotation == rich.environment.rotation
    assert back.environment.intensity == rich.environment.intensity
    assert back.materials[0].roughness_factor == pytest.approx(0.41)
    assert_same_render(ms, rich, back)
    assert_same_render(ms, rich, back, camera="extra")
    # Without the environment the added lights alone light the scene: still exact.
    rich.environment = None
    assert_same_render(ms, rich, roundtrip(rich))


@pytest.mark.parametrize("field", ["vertex", "texture"])
def test_edited_field_renders_and_bakes_bit_identically(ms, rich, stroke_doc, field, tmp_path):
    size = 64 if field == "texture" else None
    report = ms.apply_strokes(rich, stroke_doc(rich), field=field, field_size=size)
    assert sum(s["vertices_touched"] + s["texels_touched"] for s in report["strokes"]) > 0
    sphere = rich.meshes["sphere/0"]
    assert sphere.field_edited and sphere.field_kind == field
    back = roundtrip(rich)
    b = back.meshes["sphere/0"]
    assert b.field_edited and b.field_kind == field
    assert np.array_equal(b.direction, sphere.direction)
    assert np.array_equal(b.loaded_direction, sphere.loaded_direction)
    if field == "texture":
        assert np.array_equal(b.texture_field, sphere.texture_field)
    ra = assert_same_render(ms, rich, back)
    for name in ("beauty", "direction"):
        assert np.isfinite(ra[name]).all()
    baked = ms.bake(rich, "sphere/0", size=32)
    assert np.array_equal(ms.bake(back, "sphere/0", size=32), baked)

    # The state carried beside the files matters: a plain save/load round trip of this
    # scene does not render the same (texture fields are 16-bit PNGs in the file; vertex
    # fields are projected onto the tangent plane on load).
    rich.save(tmp_path / "plain.gltf")
    plain = ms.Scene.load(tmp_path / "plain.gltf")
    plain.environment = rich.environment
    plain.lights = list(rich.lights)
    assert not np.array_equal(ms.render(plain, width=W, height=H, spp=SPP), ra["beauty"])


def test_unpickled_scene_sculpts_and_saves_like_the_original(ms, demo, stroke_doc, tmp_path):
    back = roundtrip(demo)
    doc = stroke_doc(demo)
    ra = ms.apply_strokes(demo, doc)
    rb = ms.apply_strokes(back, doc)
    assert [s["light"] for s in ra["strokes"]] == [s["light"] for s in rb["strokes"]]
    for m, n in zip(demo.meshes, back.meshes):
        assert np.array_equal(m.direction, n.direction), m.name
        if m.texture_field is not None:
            assert np.array_equal(m.texture_field, n.texture_field), m.name
    # A second trip of the edited scene, then both saved: the files load as equal scenes.
    again = roundtrip(back)
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    demo.save(tmp_path / "a" / "s.gltf")
    again.save(tmp_path / "b" / "s.gltf")
    la, lb = ms.Scene.load(tmp_path / "a" / "s.gltf"), ms.Scene.load(tmp_path / "b" / "s.gltf")
    for m, n in zip(la.meshes, lb.meshes):
        assert np.array_equal(m.direction, n.direction), m.name
        assert (m.texture_field is None) == (n.texture_field is None)
        if m.texture_field is not None:
            assert np.array_equal(m.texture_field, n.texture_field), m.name


def test_values_pickle(ms, demo_dir):
    env = ms.Environment(demo_dir["environment"], rotation_deg=-20, intensity=2)
    e = pickle.loads(pickle.dumps(env))
    assert (e.width, e.height, e.rotation, e.intensity) == (
        env.width,
        env.height,
        env.rotation,
        env.intensity,
    )
    assert np.array_equal(e.image, env.image)
    d = (0.3, 0.5, -0.8)
    assert e.eval(d) == env.eval(d) and e.pdf(d) == env.pdf(d)
    cam = ms.Camera(eye=(1, 2, 3), target=(0, 0.5, 0), yfov_deg=50, name="c")
    c = pickle.loads(pickle.dumps(cam))
    assert (c.eye, c.target, c.up, c.yfov, c.name) == (
        cam.eye,
        cam.target,
        cam.up,
        cam.yfov,
        cam.name,
    )
    light = ms.parse_light_spec("spot:0,3,2:0,-1,0:10,25:9,8,7")
    lb = pickle.loads(pickle.dumps(light))
    assert (lb.type, lb.position, lb.direction, lb.intensity, lb.cos_inner, lb.cos_outer) == (
        light.type,
        light.position,
        light.direction,
        light.intensity,
        light.cos_inner,
        light.cos_outer,
    )


def test_damaged_pickle_is_refused(ms, demo):
    version, state = demo.__getstate__()
    assert version == 3 and isinstance(state, bytes)
    with pytest.raises(ms.Error, match="damaged or truncated"):
        ms.Scene.__new__(ms.Scene).__setstate__((version, state[:-3]))
    with pytest.raises(ms.Error, match="damaged or truncated"):
        ms.Scene.__new__(ms.Scene).__setstate__((version, state + b"x"))
    with pytest.raises(ms.Error, match="not a microsculpt scene state"):
        ms.Scene.__new__(ms.Scene).__setstate__((version, b"XXXX" + state[4:]))
    with pytest.raises(ValueError, match="not a microsculpt"):
        ms.Scene.__new__(ms.Scene).__setstate__((99, state))
    with pytest.raises(ValueError, match="not a microsculpt"):
        ms.Scene.__new__(ms.Scene).__setstate__((version, {"scene.glb": state}))


def test_pickling_repeats_no_load_warning(ms, tmp_path):
    """The warning of the load (an extension that is not rendered, missing normals) was
    given once; the pickle's internal save and load do not give it again (on workers)."""
    import warnings

    import gltf_fixtures

    p, _, uv, idx = gltf_fixtures.quad_arrays()
    material = {"name": "m", "extensions": {"KHR_materials_sheen": {}}}
    path = gltf_fixtures.write_gltf(
        tmp_path / "warns.gltf",
        p,
        None,
        uv,
        idx,
        material=material,
        extensions_used=["KHR_materials_sheen"],
    )
    with pytest.warns(ms.MicrosculptWarning):
        scene = ms.Scene.load(path)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        back = roundtrip(scene)
    assert np.array_equal(back.meshes[0].normals, scene.meshes[0].normals)
    assert not back.meshes[0].had_normals


def test_udim_texture_field_travels_with_every_tile(ms, tmp_path):
    """A grid whose uvs span UDIM tiles 1001 and 1002, sculpted on the 1002 half: both tiles
    come back (render from its camera and bake --udim equal, tile by tile)."""
    from gltf_fixtures import write_gltf
    from test_sculpt import grid_arrays

    positions, normals, uvs, indices = grid_arrays(8)
    path = write_gltf(
        tmp_path / "udim.gltf", positions, normals, [(2.0 * u, v) for u, v in uvs], indices
    )
    scene = ms.Scene.load(path)
    scene.lights.append(ms.parse_light_spec("point:0,1,3"))
    doc = {
        "microsculpt_strokes": 1,
        "views": [
            {
                "name": "front",
                "camera": "cam",
                "width": 64,
                "height": 48,
                "strokes": [
                    {"tool": "highlight", "light": 0, "radius": 4, "points": [[40, 18], [50, 30]]}
                ],
            }
        ],
    }
    ms.apply_strokes(scene, doc, field="texture", field_size=32)
    assert scene.meshes[0].field_edited and scene.meshes[0].field_kind == "texture"
    back = roundtrip(scene)
    assert_same_render(ms, scene, back, camera="cam")
    tiles = ms.bake(scene, 0, size=16, udim=True)
    assert sorted(tiles) == [1001, 1002]
    back_tiles = ms.bake(back, 0, size=16, udim=True)
    assert sorted(back_tiles) == [1001, 1002]
    for udim, image in tiles.items():
        assert np.array_equal(back_tiles[udim], image), udim

"""bake() and Scene.save() from Python: the tangent map equals `microsculpt bake`'s, the
saved glTF reloads to the same field, and bad arguments raise the right exception
(DESIGN §6, §8)."""

import numpy as np
import pytest

# Warnings are errors here: an expected one is asserted with pytest.warns.
pytestmark = pytest.mark.filterwarnings("error")

SIZE = 64


@pytest.fixture
def bake_cli(cli_commands):
    if "bake" not in cli_commands:
        pytest.skip("this microsculpt has no `bake` command yet")


@pytest.mark.parametrize("encoding, channels", [("khr", 3), ("rotation", 1), ("object", 3)])
def test_bake_equals_cli(ms, bake_cli, run_cli, demo_dir, tmp_path, encoding, channels):
    out = tmp_path / f"disc_{encoding}.exr"
    run_cli(
        "bake",
        demo_dir["gltf"],
        "--mesh",
        "disc",
        "--size",
        SIZE,
        "--encoding",
        encoding,
        "--exr-type",
        "float",
        "-o",
        out,
    )
    scene = ms.Scene.load(demo_dir["gltf"])
    img = ms.bake(scene, scene.meshes["disc/0"], size=SIZE, encoding=encoding)
    assert img.shape == (SIZE, SIZE, channels) and img.dtype == np.float32
    ref = ms.read_image(out)
    assert np.array_equal(img, ref), f"max |diff| {np.abs(img - ref).max()}"
    if encoding == "khr":
        assert (img[..., 2] > 0).mean() > 0.5  # strength where the disc covers the map


def test_write_tangent_map_equals_cli_file(ms, bake_cli, run_cli, demo_dir, tmp_path):
    cli_png = tmp_path / "cli.png"
    run_cli("bake", demo_dir["gltf"], "--mesh", "sphere", "--size", SIZE, "-o", cli_png)
    scene = ms.Scene.load(demo_dir["gltf"])
    img = ms.bake(scene, "sphere", size=SIZE)
    written = ms.write_tangent_map(tmp_path / "py.png", img)
    assert written == [str(tmp_path / "py.png")]
    assert np.array_equal(ms.read_image(tmp_path / "py.png"), ms.read_image(cli_png))


def test_mesh_by_handle_name_or_index(ms, demo):
    a = ms.bake(demo, demo.meshes["disc/0"], size=32)
    assert np.array_equal(a, ms.bake(demo, "disc", size=32))
    assert np.array_equal(a, ms.bake(demo, 2, size=32))


def test_edited_field_changes_the_bake(ms, demo):
    disc = demo.meshes["disc/0"]
    before = ms.bake(demo, disc, size=32, encoding="rotation")
    d = np.cross(disc.normals, np.array([1, 0, 0], np.float32)).astype(np.float32)
    disc.direction = d  # straight grooves instead of concentric ones
    after = ms.bake(demo, disc, size=32, encoding="rotation")
    assert np.abs(after - before).mean() > 0.01


def test_udim_returns_tiles(ms, demo):
    tiles = ms.bake(demo, "disc", size=16, udim=True)
    assert list(tiles) == [1001] and tiles[1001].shape == (16, 16, 3)


@pytest.mark.parametrize(
    "kwargs, exc, needle",
    [
        ({"mesh": "nope"}, "Error", "nope"),
        ({"mesh": 17}, IndexError, "mesh index out of range"),
        ({"mesh": 1.5}, TypeError, "mesh must be a Mesh"),
        ({"size": 0}, ValueError, "size must be in 1..32768"),
        ({"encoding": "polar"}, "Error", "polar"),
        ({"field_source": "x"}, ValueError, "field_source must be"),
    ],
)
def test_bad_bake_arguments(ms, demo, kwargs, exc, needle):
    args = {"mesh": "disc", "size": 16, **kwargs}
    with pytest.raises(ms.Error if exc == "Error" else exc, match=needle):
        ms.bake(demo, **args)


def test_bake_needs_uvs(ms, tmp_path):
    import gltf_fixtures

    p, n, _, idx = gltf_fixtures.quad_arrays()
    scene = ms.Scene.load(gltf_fixtures.write_gltf(tmp_path / "nouv.gltf", p, n, None, idx))
    with pytest.raises(ms.Error, match="TEXCOORD_0|UV"):
        ms.bake(scene, 0, size=16)


def test_mesh_of_another_scene_is_refused(ms, demo, demo_dir):
    other = ms.Scene.load(demo_dir["gltf"])
    with pytest.raises(ValueError, match="another scene"):
        ms.bake(demo, other.meshes[0], size=16)


def test_save_reloads_the_edited_field(ms, demo, tmp_path):
    disc = demo.meshes["disc/0"]
    disc.strength = np.linspace(0, 1, disc.vertex_count, dtype=np.float32)
    out = tmp_path / "out" / "scene.gltf"
    out.parent.mkdir()
    demo.save(out, texture_size=SIZE)
    again = ms.Scene.load(out)
    d2 = again.meshes["disc/0"]
    assert d2.field_source == "microsculpt_attribute"
    np.testing.assert_array_equal(d2.direction, disc.direction)
    np.testing.assert_array_equal(d2.strength, disc.strength)
    # Unedited meshes keep their KHR data.
    assert again.meshes["torus/0"].field_source == "khr_anisotropy"


def test_save_to_a_missing_folder_writes_nothing(ms, demo, tmp_path):
    with pytest.raises(ms.Error, match="missing"):
        demo.save(tmp_path / "missing" / "scene.gltf", texture_size=16)
    assert not (tmp_path / "missing").exists()
    with pytest.raises(ValueError, match="texture_size"):
        demo.save(tmp_path / "scene.gltf", texture_size=0)
    assert list(tmp_path.iterdir()) == []

"""Scene, meshes, materials, lights, cameras and environment from Python: loading, the
numpy views of vertex data and the field, editing, and errors that leave the scene as it
was (DESIGN §8)."""

import math

import gltf_fixtures
import numpy as np
import pytest

# Warnings are errors here: an expected one is asserted with pytest.warns.
pytestmark = pytest.mark.filterwarnings("error")


def test_load_lists_everything(ms, demo):
    assert demo.meshes.names() == ["plane/0", "sphere/0", "disc/0", "torus/0"]
    assert len(demo.materials) == 4 and demo.materials["brushed_silver"].metallic_factor == 1
    assert [l.type for l in demo.lights] == ["point"]
    assert demo.cameras[0].name == "front" and demo.find_camera("front") == 0
    assert demo.environment.width == 512 and demo.environment.height == 256
    assert "4 meshes" in repr(demo) and "environment 512x256" in repr(demo)
    lo, hi = demo.bounds()
    assert all(a < b for a, b in zip(lo, hi))
    assert demo.material_of(demo.meshes["sphere/0"]).name == "brushed_silver"


def test_mesh_arrays_are_float32_copies(ms, demo):
    m = demo.meshes["sphere/0"]
    n = m.vertex_count
    for name, shape in [
        ("positions", (n, 3)),
        ("normals", (n, 3)),
        ("uvs", (n, 2)),
        ("direction", (n, 3)),
        ("strength", (n,)),
        ("tangents", (n, 4)),
    ]:
        a = getattr(m, name)
        assert a.dtype == np.float32 and a.shape == shape, name
        assert not a.flags.writeable, name
    assert m.indices.dtype == np.uint32 and m.indices.shape == (m.triangle_count, 3)
    assert m.indices.max() < n
    # The field invariant: unit grooves in the tangent plane.
    d, nrm = m.direction, m.normals
    np.testing.assert_allclose(np.linalg.norm(d, axis=1), 1, atol=1e-5)
    assert np.abs(np.sum(d * nrm, axis=1)).max() < 1e-4
    with pytest.raises(ValueError, match="read-only"):
        m.positions[0, 0] = 1


def test_positions_write_and_read_back(ms, quad):
    m = quad.meshes[0]
    p = m.positions.copy()
    p[:, 2] += 0.25
    m.positions = p
    np.testing.assert_array_equal(m.positions, p)
    assert quad.bounds()[0][2] == pytest.approx(0.25)


def test_direction_assignment_projects_and_marks_edited(ms, quad):
    m = quad.meshes[0]
    assert not m.field_edited
    d = np.tile(np.array([[3.0, 4.0, 2.0]], np.float32), (m.vertex_count, 1))
    m.direction = d
    assert m.field_edited
    # The quad's normal is +Z: the z part is removed and the rest normalised.
    np.testing.assert_allclose(m.direction, np.tile([[0.6, 0.8, 0.0]], (4, 1)), atol=1e-6)
    m.strength = np.full(m.vertex_count, 0.5, np.float32)
    np.testing.assert_array_equal(m.strength, np.full(4, 0.5, np.float32))


@pytest.mark.parametrize(
    "value, exc, needle",
    [
        (np.zeros((4, 3), np.float64), TypeError, "expected dtype float32, got float64"),
        ([[1.0, 0.0, 0.0]] * 4, TypeError, "expected a numpy.ndarray"),
        (
            np.zeros((3, 3), np.float32),
            ValueError,
            "expected shape (4, 3), got float32 array of shape (3, 3)",
        ),
        (np.zeros((4, 2), np.float32), ValueError, "expected shape (4, 3)"),
        (np.zeros(12, np.float32), ValueError, "expected shape (4, 3)"),
    ],
)
def test_bad_arrays_raise_and_leave_the_mesh(ms, quad, value, exc, needle):
    m = quad.meshes[0]
    before = m.direction.copy()
    with pytest.raises(exc) as info:
        m.direction = value
    assert needle in str(info.value) and "Mesh 'quad/0'.direction" in str(info.value)
    np.testing.assert_array_equal(m.direction, before)
    assert not m.field_edited


def test_non_finite_and_degenerate_values_are_rejected(ms, quad):
    m = quad.meshes[0]
    before_p, before_d = m.positions.copy(), m.direction.copy()
    bad = before_p.copy()
    bad[2, 1] = np.nan
    with pytest.raises(ValueError, match=r"positions\[2, 1\]: value is not finite"):
        m.positions = bad
    along_normal = np.tile(np.array([[0, 0, 1]], np.float32), (4, 1))
    with pytest.raises(ValueError, match=r"direction\[0\]: zero or parallel to the vertex"):
        m.direction = along_normal
    with pytest.raises(ValueError, match=r"strength\[1\]: must be >= 0"):
        m.strength = np.array([1, -1, 1, 1], np.float32)
    np.testing.assert_array_equal(m.positions, before_p)
    np.testing.assert_array_equal(m.direction, before_d)
    assert not m.field_edited


def test_materials_are_editable_and_checked(ms, demo):
    mat = demo.materials["brushed_gold"]
    mat.roughness_factor = 0.125
    mat.anisotropy_rotation = 0.5
    mat.base_color_factor = (0.5, 0.25, 0.125, 1.0)
    again = demo.materials[mat.index]
    assert again.roughness_factor == 0.125 and again.anisotropy_rotation == 0.5
    assert again.base_color_factor == (0.5, 0.25, 0.125, 1.0)
    with pytest.raises(ValueError, match=r"roughness_factor: must be in \[0, 1\], got 1.5"):
        mat.roughness_factor = 1.5
    with pytest.raises(ValueError, match="must be finite"):
        mat.metallic_factor = float("nan")
    assert mat.roughness_factor == 0.125


def test_lights_are_a_live_list(ms, quad):
    assert len(quad.lights) == 1
    quad.lights.append(ms.Light.directional((0, 1, 0), (2, 2, 2)))
    quad.lights.append(ms.parse_light_spec("spot:0,2,0:0,-1,0:10,20:5,5,5"))
    assert [l.type for l in quad.lights] == ["point", "directional", "spot"]
    spot = quad.lights[-1]
    assert spot.cos_outer == pytest.approx(math.cos(math.radians(20)))
    spot.intensity = (1.0, 2.0, 3.0)
    assert quad.lights[2].intensity == (1.0, 2.0, 3.0)
    del quad.lights[0]
    assert [l.type for l in quad.lights] == ["directional", "spot"]
    quad.lights = [ms.Light.point((0, 0, 1), (1, 1, 1))]
    assert len(quad.lights) == 1
    with pytest.raises(IndexError):
        quad.lights[5]
    with pytest.raises(ValueError, match="intensity: must be >= 0"):
        ms.Light.point((0, 0, 0), (-1, 0, 0))
    with pytest.raises(ms.Error, match="--light bogus"):
        ms.parse_light_spec("bogus")


def test_handles_detect_removed_elements(ms, quad):
    light = quad.lights[0]
    quad.lights.clear()
    with pytest.raises(IndexError, match="no longer exists"):
        light.intensity


def test_cameras_and_look_at(ms, quad):
    cam = ms.Camera.look_at((0, 0, 5), (0, 0, 0), yfov_deg=30)
    assert cam.yfov == pytest.approx(math.radians(30)) and not cam.in_scene
    x, y, depth = cam.project((0, 0, 0), 64, 32)
    assert (x, y, depth) == pytest.approx((32, 16, 5))
    assert cam.project((0, 0, 10), 64, 32) is None
    quad.cameras.append(cam)
    assert quad.cameras[-1].in_scene and quad.cameras[-1].eye == (0, 0, 5)
    with pytest.raises(ValueError, match="eye and target coincide"):
        ms.Camera.look_at((1, 1, 1), (1, 1, 1))
    with pytest.raises(ValueError, match=r"yfov_deg must be in \(0, 180\)"):
        ms.Camera.look_at((0, 0, 1), (0, 0, 0), yfov_deg=0)
    with pytest.raises(TypeError):
        ms.Camera.look_at((0, 0), (0, 0, 0))


def test_environment(ms, demo_dir, demo):
    env = ms.Environment(demo_dir["environment"], rotation_deg=90, intensity=2)
    assert env.rotation == pytest.approx(math.pi / 2) and env.intensity == 2
    assert env.image.shape == (256, 512, 3) and env.image.dtype == np.float32
    demo.environment = env
    assert demo.environment.rotation_deg == pytest.approx(90)
    demo.environment = None
    assert demo.environment is None
    const = ms.Environment.constant((0.5, 0.5, 0.5))
    assert const.eval((0, 1, 0)) == pytest.approx((0.5, 0.5, 0.5))
    img = np.ones((8, 16, 3), np.float32)
    assert ms.Environment.from_array(img).power == pytest.approx(4 * math.pi, rel=1e-3)
    with pytest.raises(ms.Error, match="no-such.hdr"):
        ms.Environment("/nonexistent/no-such.hdr")
    with pytest.raises(ValueError, match="intensity must be >= 0"):
        ms.Environment(demo_dir["environment"], intensity=-1)


def test_missing_and_malformed_files_raise_microsculpt_error(ms, tmp_path):
    missing = tmp_path / "missing.gltf"
    with pytest.raises(ms.Error, match="missing.gltf") as info:
        ms.Scene.load(missing)
    assert isinstance(info.value, RuntimeError)
    bad = tmp_path / "bad.gltf"
    bad.write_text("{ not json")
    with pytest.raises(ms.Error, match="bad.gltf"):
        ms.Scene.load(str(bad))
    with pytest.raises(TypeError, match="expected a path"):
        ms.Scene.load(42)


def test_loader_warnings_become_python_warnings(ms, tmp_path):
    p, _, uv, idx = gltf_fixtures.quad_arrays()
    path = gltf_fixtures.write_gltf(tmp_path / "no_normals.gltf", p, None, uv, idx)
    with pytest.warns(ms.MicrosculptWarning, match="normal"):
        scene = ms.Scene.load(path)
    assert not scene.meshes[0].had_normals
    np.testing.assert_allclose(scene.meshes[0].normals, np.tile([[0, 0, 1]], (4, 1)), atol=1e-6)


def test_copy_is_independent(ms, quad):
    other = quad.copy()
    other.lights.clear()
    other.meshes[0].strength = np.zeros(4, np.float32)
    assert len(quad.lights) == 1
    np.testing.assert_array_equal(quad.meshes[0].strength, np.ones(4, np.float32))


def test_image_round_trip(ms, tmp_path):
    img = np.random.default_rng(1).random((5, 7, 3), dtype=np.float32)
    ms.write_image(tmp_path / "a.exr", img)
    np.testing.assert_array_equal(ms.read_image(tmp_path / "a.exr"), img)
    ms.write_exr(tmp_path / "b.exr", {"beauty": img, "albedo": img[:, :, ::-1].copy()})
    np.testing.assert_array_equal(ms.read_image(tmp_path / "b.exr"), img)  # the beauty
    np.testing.assert_array_equal(
        ms.read_image(tmp_path / "b.exr", layer="albedo"), img[:, :, ::-1]
    )
    with pytest.raises(ms.Error, match="no layer 'normal'"):
        ms.read_image(tmp_path / "b.exr", layer="normal")
    with pytest.raises(ms.Error, match="nothing.png"):
        ms.read_image(tmp_path / "nothing.png")
    with pytest.raises(ValueError, match=r"shape \(H, W\) or \(H, W, C\)"):
        ms.write_image(tmp_path / "c.exr", np.zeros((2, 2, 7), np.float32))
    assert not (tmp_path / "c.exr").exists()

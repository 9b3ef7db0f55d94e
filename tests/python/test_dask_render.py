"""microsculpt.dask.render (DESIGN §9, issue 12): crop tiles rendered on a LocalCluster of 2
worker processes and assembled equal ms.render bit for bit — beauty and every AOV, tile sizes
that do not divide the image, a crop window, an edited texture field, a named camera, and a
worker that dies in the middle of the render holding the scene."""

import inspect
import re

import numpy as np
import pytest
from dask_cluster import Sabotage, local_cluster, require_distributed

require_distributed()

W, H, SPP = 70, 45, 3


@pytest.fixture(scope="module")
def client():
    with local_cluster() as (_, c):
        yield c


@pytest.fixture(scope="module")
def scene(ms, demo_dir):
    """The demo scene, sculpted (a 64² texture field on the sphere), rotated environment,
    an added light: everything the workers must get exactly."""
    import json

    s = ms.Scene.load(demo_dir["gltf"])
    s.environment = ms.Environment(demo_dir["environment"], rotation_deg=25, intensity=0.9)
    s.lights.append(ms.parse_light_spec("dir:1,1,0.5:0.5,0.5,0.5"))
    x, y, _ = s.cameras["front"].project((-1.25, 0.5, 0.0), 64, 48)
    doc = {
        "microsculpt_strokes": 1,
        "views": [
            {
                "name": "front",
                "camera": "front",
                "width": 64,
                "height": 48,
                "strokes": [
                    {
                        "tool": "highlight",
                        "light": 0,
                        "radius": 6,
                        "points": [[x - 4, y], [x + 4, y + 2, 0.5]],
                    }
                ],
            }
        ],
    }
    ms.apply_strokes(s, json.loads(json.dumps(doc)), field="texture", field_size=64)
    assert s.meshes["sphere/0"].field_edited
    return s


def assert_equal_results(ref, got):
    if isinstance(ref, dict):
        assert list(got) == list(ref)
        for name in ref:
            assert_equal_results(ref[name], got[name])
        return
    assert got.dtype == ref.dtype == np.float32
    assert got.shape == ref.shape
    assert not got.flags.writeable
    assert np.array_equal(got, ref)


def test_a_worker_dying_mid_render_changes_no_pixel(ms, scene, tmp_path):
    """The one worker of a cluster dies (os._exit, Sabotage) as it starts the middle tile,
    holding the scene (the log shows the scene's key in its data): the nanny starts a new
    worker, the scheduler computes the scene again from its task (a second call of _shared,
    by the new process) and every tile whose result died with the worker again. The image
    equals ms.render's bit for bit."""
    opts = dict(width=W, height=H, spp=SPP, seed=3)
    windows = ms.dask.tiles(16, W, H)
    middle = windows[len(windows) // 2]
    ref = ms.render(scene, **opts)
    with local_cluster(1) as (_, client):
        die = Sabotage(
            "microsculpt.dask",
            "_render_tile",
            tmp_path / "tiles.log",
            when=middle,
            arg=1,
            deaths=1,
            held=("_shared-",),
        )
        shared = Sabotage("microsculpt.dask", "_shared", tmp_path / "scene.log")
        for plugin in (die, shared):
            client.register_plugin(plugin, name=plugin.name)
        got = ms.dask.render(scene, client, tile=16, progress=False, **opts)
    assert_equal_results(ref, got)
    calls = die.calls()
    deaths = [c for c in calls if c["dies"]]
    assert len(deaths) == 1 and deaths[0]["arg"] == repr(middle), calls
    assert len(deaths[0]["held"]) == 1, deaths  # the scene
    again = [c for c in calls if c["arg"] == repr(middle) and not c["dies"]]
    assert len(again) == 1 and again[0]["pid"] != deaths[0]["pid"]
    # Every window was rendered by the new worker (the old one's results died with it).
    assert {c["arg"] for c in calls if c["pid"] == again[0]["pid"]} == set(map(repr, windows))
    pids = [c["pid"] for c in shared.calls()]
    assert len(pids) == 2 and pids[0] == deaths[0]["pid"] and pids[1] == again[0]["pid"], pids


@pytest.mark.parametrize("tile", [16, 23, 64])
def test_tiles_equal_the_full_render(ms, client, scene, tile):
    opts = dict(width=W, height=H, spp=SPP, aovs="all", seed=7)
    ref = ms.render(scene, **opts)
    assert set(ref) == {"beauty", *ms.aov_names()}
    got = ms.dask.render(scene, client, tile=tile, progress=False, **opts)
    assert_equal_results(ref, got)
    assert got["beauty"].max() > 0  # the scene is lit: equality is not of two black frames


def test_beauty_only_crop_and_named_camera(ms, client, scene):
    opts = dict(width=W, height=H, spp=SPP, camera="front", crop=(5, 3, 61, 40))
    ref = ms.render(scene, **opts)
    assert ref.shape == (37, 56, 3)
    assert_equal_results(ref, ms.dask.render(scene, client, tile=17, progress=True, **opts))
    cam = ms.Camera(eye=(1.5, 2.0, 4.0), target=(0, 0.4, 0), yfov_deg=35)
    ref = ms.render(scene, camera=cam, width=33, height=21, spp=2)
    assert_equal_results(
        ref,
        ms.dask.render(
            scene, client, tile=10, camera=cam, width=33, height=21, spp=2, progress=False
        ),
    )


def test_bad_arguments(ms, client, scene):
    with pytest.raises(ValueError, match="tile"):
        ms.dask.render(scene, client, tile=0, width=8, height=8)
    with pytest.raises(ValueError, match="crop"):
        ms.dask.render(scene, client, width=8, height=8, crop=(0, 0, 9, 8))
    with pytest.raises(ValueError, match="no camera named 'nope'"):  # raised on a worker
        ms.dask.render(scene, client, width=8, height=8, aovs=["albedo"], camera="nope")


def test_checks_are_the_renderer_s(ms, quad):
    """The size, crop and tile checks are the C++ ones, with render()'s own messages."""
    with pytest.raises(ms.Error) as info:
        ms.render(quad, width=8, height=8, crop=(0, 0, 9, 8))
    with pytest.raises(ValueError) as same:
        ms.dask.tiles(4, width=8, height=8, crop=(0, 0, 9, 8))
    assert str(same.value) == str(info.value)
    assert str(info.value).startswith("crop window 0,0,9,8 is not inside the 8x8 frame")
    with pytest.raises(ValueError, match=r"^tile size 0 must be >= 1$"):
        ms.dask.tiles(0, width=8, height=8)
    with pytest.raises(ValueError, match=r"^resolution 0x8 is out of range \(1\.\.32768 "):
        ms.dask.tiles(4, width=0, height=8)


def test_default_size_is_ms_render_s(ms):
    """Without a size, the tiles cover ms.render's default frame (both from C++'s
    RenderOptions: nothing in Python repeats it)."""
    sig = ms.render.__doc__.splitlines()[0]
    width = int(re.search(r"width: [^=,]* = (\d+)", sig).group(1))
    height = int(re.search(r"height: [^=,]* = (\d+)", sig).group(1))
    windows = ms.dask.tiles(64)
    assert (windows[0][:2], windows[-1][2:]) == ((0, 0), (width, height))
    assert "progress" in inspect.signature(ms.dask.render).parameters
    assert not hasattr(ms.dask, "DEFAULT_WIDTH")


def test_tiles_cover_the_window_once(ms):
    for w, h, crop, t in [(70, 45, None, 16), (70, 45, (5, 3, 61, 40), 17), (1, 1, None, 64)]:
        x0, y0, x1, y1 = crop or (0, 0, w, h)
        cover = np.zeros((h, w), int)
        for a, b, c, d in ms.dask.tiles(t, width=w, height=h, crop=crop):
            assert c - a <= t and d - b <= t
            cover[b:d, a:c] += 1
        assert (cover[y0:y1, x0:x1] == 1).all() and cover.sum() == (x1 - x0) * (y1 - y0)


def test_readme_example(ms, client, demo_dir, tmp_path, monkeypatch):
    """The README's Scale-out example runs as written (on the demo, at a small size, with
    this module's cluster) and gives ms.render's result."""
    import pathlib

    text = (pathlib.Path(__file__).resolve().parents[2] / "README.md").read_text()
    section = text.split("\n### Scale-out on Dask\n", 1)[1]
    code = re.search(r"```python\n(.*?)```", section, re.DOTALL).group(1)
    for big, small in [
        ("Client(LocalCluster(n_workers=2, threads_per_worker=1))", "CLIENT"),
        ('"model.gltf"', repr(demo_dir["gltf"])),
        ('"studio.exr"', repr(demo_dir["environment"])),
        ("width=1920, height=1080, spp=64", "width=50, height=30, spp=2"),
    ]:
        assert big in code
        code = code.replace(big, small)
    env = {"__name__": "readme", "CLIENT": client}
    exec(compile(code, "README.md:Scale-out", "exec"), env)
    ref = ms.render(env["scene"], width=50, height=30, spp=2, aovs=["albedo"])
    assert_equal_results(ref, env["image"])


def _worker_cache(dask_worker=None):
    """(PreparedScenes built so far by the process: the tracer's own statistic,
    PreparedScenes held by microsculpt.dask) in one worker process."""
    import microsculpt as ms
    import microsculpt.dask as md

    return ms.PreparedScene.build_count(), len(md._prepared)


def test_each_worker_builds_the_scene_once(ms, client, scene):
    """A render of many tiles prepares the scene (BVH) once per worker, not once per tile,
    and the worker lets the prepared scene go when the render is over."""
    before = client.run(_worker_cache)
    opts = dict(width=W, height=H, spp=1, seed=3)
    got = ms.dask.render(scene, client, tile=12, progress=False, **opts)
    tiles = len(ms.dask.tiles(12, width=W, height=H))
    after = client.run(_worker_cache)
    built = {w: after[w][0] - before[w][0] for w in after}
    assert tiles == 24
    assert all(b <= 1 for b in built.values()), built
    assert 1 <= sum(built.values()) <= len(built), built
    assert np.array_equal(got, ms.render(scene, **opts))
    # The scattered scene is released after the render; its PreparedScene goes with it.
    import time

    deadline = time.monotonic() + 20
    while any(held for _, held in client.run(_worker_cache).values()):
        assert time.monotonic() < deadline, client.run(_worker_cache)
        time.sleep(0.1)

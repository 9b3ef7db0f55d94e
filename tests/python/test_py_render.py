"""render() from Python: bit-identical to `microsculpt render`, the field round trip
numpy → render → numpy, AOVs, progress callbacks, argument errors, and the GIL released
while rendering (DESIGN §7, §8)."""

import os
import signal
import sys
import threading
import time

import numpy as np
import pytest

# Warnings are errors here: an expected one is asserted with pytest.warns.
pytestmark = pytest.mark.filterwarnings("error")

W, H, SPP = 48, 32, 4


def test_render_equals_cli_bit_for_bit(ms, demo_dir, run_cli, tmp_path):
    out = tmp_path / "cli.exr"
    run_cli(
        "render",
        demo_dir["gltf"],
        "--env",
        demo_dir["environment"],
        "--env-rotate",
        30,
        "--light",
        "point:1,2,3:4,5,6",
        "--res",
        f"{W}x{H}",
        "--spp",
        SPP,
        "--seed",
        7,
        "--max-depth",
        4,
        "-o",
        out,
    )
    scene = ms.Scene.load(demo_dir["gltf"])
    scene.environment = ms.Environment(demo_dir["environment"], rotation_deg=30)
    scene.lights.append(ms.Light.point((1, 2, 3), (4, 5, 6)))
    img = ms.render(scene, width=W, height=H, spp=SPP, seed=7, max_depth=4)
    ref = ms.read_image(out)
    assert img.shape == ref.shape == (H, W, 3) and img.dtype == np.float32
    assert img.mean() > 0.01
    assert np.array_equal(img, ref), f"max |diff| {np.abs(img - ref).max()}"


def test_look_at_camera_and_aovs_equal_cli(ms, demo_dir, run_cli, tmp_path):
    out = tmp_path / "cli.exr"
    run_cli(
        "render",
        demo_dir["gltf"],
        "--lookat",
        "0.5,1.5,6:0,0.5,0",
        "--fov",
        30,
        "--res",
        f"{W}x{H}",
        "--spp",
        2,
        "--aov",
        "albedo,depth",
        "-o",
        out,
    )
    scene = ms.Scene.load(demo_dir["gltf"])
    cam = ms.Camera.look_at((0.5, 1.5, 6), (0, 0.5, 0), yfov_deg=30)
    r = ms.render(scene, cam, width=W, height=H, spp=2, aovs=["albedo", "depth"])
    assert sorted(r) == ["albedo", "beauty", "depth"]
    assert r["albedo"].shape == (H, W, 3) and r["depth"].shape == (H, W, 1)
    # Every layer of the CLI's EXR, read by name, equals the Python render bit for bit.
    assert np.array_equal(r["beauty"], ms.read_image(out))
    assert np.array_equal(r["albedo"], ms.read_image(out, layer="albedo"))
    assert np.array_equal(r["depth"], ms.read_image(out, layer="depth"))
    assert (r["depth"] > 0).mean() > 0.5


def test_thread_count_does_not_change_the_image(ms, demo):
    a = ms.render(demo, width=W, height=H, spp=2, threads=1)
    b = ms.render(demo, width=W, height=H, spp=2, threads=2)
    assert np.array_equal(a, b)
    c = ms.render(demo, "front", width=W, height=H, spp=2, crop=(8, 4, 40, 20))
    assert np.array_equal(c, a[4:20, 8:40])


def test_field_round_trip_numpy_render_numpy(ms, quad):
    """A field set from numpy is the field the renderer shades with (direction AOV), and a
    different field changes the specular highlight."""
    m = quad.meshes[0]
    images = []
    for angle in (0.3, 1.6):
        d = np.tile(np.array([[np.cos(angle), np.sin(angle), 0]], np.float32), (4, 1))
        m.direction = d
        np.testing.assert_array_equal(m.direction, d)
        r = ms.render(quad, width=32, height=32, spp=1, aovs=["direction", "depth", "specular"])
        hit = r["depth"][..., 0] > 0
        assert hit.mean() > 0.2
        out = r["direction"][hit]
        # A line field: the AOV's sign is arbitrary, its line must be the input's.
        np.testing.assert_allclose(np.abs(out @ d[0]), 1, atol=1e-5)
        images.append(r["specular"])
    assert np.abs(images[0] - images[1]).mean() > 1e-3


def test_progress_callback(ms, quad):
    calls = []
    ms.render(
        quad,
        width=64,
        height=32,
        spp=1,
        tile_size=16,
        progress=lambda done, total: calls.append((done, total)),
    )
    assert len(calls) == 8 and all(t == 8 for _, t in calls)
    assert sorted(d for d, _ in calls) == list(range(1, 9))


def test_progress_exception_stops_the_render(ms, quad):
    def fail(done, total):
        raise KeyError("stop here")

    with pytest.raises(KeyError, match="stop here"):
        ms.render(quad, width=64, height=64, spp=1, progress=fail)
    with pytest.raises(TypeError, match="progress must be callable"):
        ms.render(quad, width=8, height=8, progress=3)


@pytest.mark.parametrize(
    "kwargs, needle",
    [
        ({"width": 0}, "width must be in 1..32768"),
        ({"spp": 0}, "spp must be in"),
        ({"max_depth": 0}, "max_depth must be in"),
        ({"aovs": ["albedo", "glow"]}, "glow"),
        ({"sampler": "halton"}, "sampler must be"),
        ({"env_strategy": "x"}, "env_strategy must be"),
        ({"camera": "nope"}, "no camera named 'nope'"),
    ],
)
def test_bad_render_arguments_are_value_errors(ms, quad, kwargs, needle):
    with pytest.raises(ValueError, match=needle):
        ms.render(quad, **{"width": 8, "height": 8, **kwargs})


def test_bad_crop_is_a_microsculpt_error(ms, quad):
    with pytest.raises(ms.Error, match="crop window"):
        ms.render(quad, width=8, height=8, crop=(4, 4, 2, 2))


def test_render_releases_the_gil(ms, demo):
    """Another Python thread runs while a render is in progress. With the switch interval
    raised to minutes the interpreter never preempts a thread that holds the GIL, so the
    watcher can only see `rendering` set if ms.render released the GIL (no timing)."""
    state = {"rendering": False, "seen": False}
    wake = threading.Event()
    stop = threading.Event()

    def watcher():
        wake.wait()  # blocks without the GIL until the worker is about to render
        while not stop.is_set() and not state["seen"]:
            if state["rendering"]:
                state["seen"] = True
            time.sleep(0.0005)  # gives the GIL back so the render can return

    def work():
        state["rendering"] = True
        wake.set()  # the watcher becomes runnable but cannot take the GIL from us...
        # ...unless render releases it: a few seconds of work on one thread.
        ms.render(demo, width=256, height=256, spp=16, threads=1)
        state["rendering"] = False

    old = sys.getswitchinterval()
    sys.setswitchinterval(300)
    try:
        t = threading.Thread(target=watcher)
        t.start()
        w = threading.Thread(target=work)
        w.start()
        w.join()
        stop.set()
        wake.set()
        t.join()
    finally:
        sys.setswitchinterval(old)
    assert state["seen"], "no other Python thread ran while ms.render was running"


def test_a_signal_stops_a_render_in_the_main_thread(ms, demo):
    """SIGINT (Ctrl-C) during a long render raises promptly instead of waiting for it."""

    class Stop(Exception):
        pass

    def handler(signum, frame):
        raise Stop()

    old = signal.signal(signal.SIGINT, handler)
    timer = threading.Timer(0.3, os.kill, (os.getpid(), signal.SIGINT))
    try:
        with pytest.raises(Stop):
            # Started inside the check: a signal that came before it (a main thread held up
            # for 0.3 s on a loaded machine) would fail the test with Stop itself.
            timer.start()
            # Hours of work on one thread if the signal were not seen (the suite's
            # timeout would fail the test); no wall-clock assertion.
            ms.render(demo, width=512, height=512, spp=1024, threads=1)
    finally:
        timer.join()
        signal.signal(signal.SIGINT, old)

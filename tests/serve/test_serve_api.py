"""`microsculpt serve` over plain HTTP: the security checks (foreign Host, token, Origin,
body size, paths outside DIR, symlinks out of it), malformed requests (4xx with a message,
the session goes on), the API's values (undo bit for bit, on UDIM tiles too; frames equal
to `microsculpt render`; a stroke cancelling the running pass) and bad scenes (exit 1, one
line)."""

import http.client
import json
import os
import pathlib
import subprocess
import sys
import time

import numpy as np
import pytest
from png_reader import decode_png, read_png  # tests/support: the suites' own PNG decoder

W, H = 96, 54
# A small texture field keeps start-up short (the default 1024² one is exercised by the
# browser test); sculpt is given the same choice when it replays.
FIELD = ["--field", "texture:256"]
STROKE = {
    "tool": "highlight",
    "radius": 3,
    "points": [[29.7, 23.7], [31.2, 25.65], [33.3, 26.85], [35.7, 26.4], [37.2, 24.75]],
}


@pytest.fixture
def server(start_server, demo_scene):
    return start_server(demo_scene, "--res", f"{W}x{H}", "--spp", "4", *FIELD)


def raw(server, method, path, body=b"", headers=None):
    """One request with exactly the given headers (http.client adds none but Host when
    `headers` has one)."""
    conn = http.client.HTTPConnection("127.0.0.1", server.port, timeout=60)
    h = dict(headers or {})
    skip_host = "Host" in h
    conn.putrequest(method, path, skip_host=skip_host, skip_accept_encoding=True)
    for k, v in h.items():
        conn.putheader(k, v)
    if method == "POST":
        conn.putheader("Content-Length", str(len(body)))
    conn.endheaders()
    if body:
        conn.send(body)
    r = conn.getresponse()
    data = r.read()
    conn.close()
    return r.status, data, r


def error_of(data):
    msg = json.loads(data)["error"]
    assert msg
    return msg


def still_serving(server, strokes=0):
    st = server.state()
    assert len(st["strokes"]) == strokes
    return st


def test_foreign_host_is_refused(server):
    tok = server.token
    for host in (
        "evil.example:%d" % server.port,
        "127.0.0.1:1",
        "localhost",
        "127.0.0.1.evil.example:%d" % server.port,
    ):
        status, data, _ = raw(server, "GET", f"/api/state?token={tok}", headers={"Host": host})
        assert status == 403, host
        assert "is not this server" in error_of(data)
    for host in (f"127.0.0.1:{server.port}", f"localhost:{server.port}"):
        status, _, _ = raw(server, "GET", f"/api/state?token={tok}", headers={"Host": host})
        assert status == 200, host
    still_serving(server)


def test_token_is_required(server):
    for path in (
        "/",
        "/api/state",
        "/api/frame.png",
        "/api/state?token=0123",
        "/api/state?token=" + "0" * 32,
        "/?token=" + server.token[::-1],
    ):
        status, data, _ = raw(server, "GET", path)
        assert status == 403, path
        assert "token" in error_of(data)
    status, data, _ = server.request("GET", "/api/state", headers={"X-Microsculpt-Token": "x"})
    assert status == 403
    # The first visit with the token sets a cookie; the cookie alone then suffices.
    status, page, r = raw(server, "GET", f"/?token={server.token}")
    assert status == 200 and b'<canvas id="view"' in page
    cookie = r.getheader("Set-Cookie")
    assert cookie.startswith(f"microsculpt_token_{server.port}={server.token};")
    assert "HttpOnly" in cookie and "SameSite=Strict" in cookie
    status, data, _ = raw(server, "GET", "/api/state", headers={"Cookie": cookie.split(";")[0]})
    assert status == 200 and json.loads(data)["width"] == W
    status, _, _ = raw(
        server, "GET", "/api/state", headers={"Cookie": f"microsculpt_token_{server.port}=nope"}
    )
    assert status == 403
    still_serving(server)


def test_cross_origin_writes_are_refused(server):
    body = json.dumps(STROKE).encode()
    for origin in (
        "http://evil.example",
        f"http://localhost:{server.port + 1}",
        "null",
        f"https://127.0.0.1:{server.port}",
        None,
    ):
        headers = {"X-Microsculpt-Token": server.token}
        if origin:
            headers["Origin"] = origin
        for path in ("/api/strokes", "/api/save", "/api/undo", "/api/view"):
            status, data, _ = raw(server, "POST", path, body, headers)
            assert status == 403, (origin, path)
            assert "Origin" in error_of(data)
    still_serving(server, 0)
    assert not (server.out_dir / "strokes.json").exists()
    # The same stroke with this server's own Origin is applied.
    status, rep, _ = server.request("POST", "/api/strokes", STROKE)
    assert status == 200, rep
    still_serving(server, 1)


def test_oversized_body_is_refused(server):
    big = json.dumps(dict(STROKE, points=[[10.0, 10.0]] * 200000)).encode()
    assert len(big) > (1 << 20)
    status, _, _ = raw(
        server,
        "POST",
        "/api/strokes",
        big,
        {"X-Microsculpt-Token": server.token, "Origin": server.origin},
    )
    assert status == 413
    still_serving(server, 0)


def test_paths_outside_dir_are_refused(server, tmp_path):
    status, rep, _ = server.request("POST", "/api/strokes", STROKE)
    assert status == 200, rep
    outside = tmp_path / "outside"
    for d in ("../outside", "sub/../../outside", str(outside), "/tmp/x", ".."):
        status, data, _ = server.request("POST", "/api/save", {"dir": d})
        assert status == 400, d
        assert "dir" in data["error"]
    assert not outside.exists() and not (tmp_path / "strokes.json").exists()
    # A stroke's mask would read a file: refused.
    status, data, _ = server.request(
        "POST", "/api/strokes", {"tool": "highlight", "mask": "../../etc/passwd"}
    )
    assert status == 400 and "mask" in data["error"]
    # Inside DIR is fine.
    status, data, _ = server.request("POST", "/api/save", {"dir": "sub/take1"})
    assert status == 200, data
    assert pathlib.Path(data["gltf"]) == server.out_dir / "sub" / "take1" / "edited.gltf"
    assert json.loads((server.out_dir / "sub/take1/strokes.json").read_text())["views"][0][
        "strokes"
    ] == [STROKE]
    still_serving(server, 1)


def tree(folder):
    """{relative path: bytes, or the link's target for a symlink} of everything under
    folder, symlinks not followed."""
    out = {}
    for p in sorted(folder.rglob("*")):
        rel = str(p.relative_to(folder))
        if p.is_symlink():
            out[rel] = ("link", os.readlink(p))
        else:
            out[rel] = p.read_bytes() if p.is_file() else "dir"
    return out


def test_a_symlink_out_of_dir_is_refused_by_the_containment_check(server, tmp_path):
    """The cases above are refused by save's textual checks (absolute, '..'). A plain
    relative "dir" whose first part is a symlink in DIR to a folder outside it passes
    those; only the containment test on the canonical paths (session.cpp save:
    weakly_canonical, then a component-wise prefix) refuses it. The outside folder is
    named so that DIR's path is a string prefix of it (out → outside): a string-prefix
    test would let it through."""
    assert server.request("POST", "/api/strokes", STROKE)[0] == 200
    outside = tmp_path / "outside"
    (outside / "x").mkdir(parents=True)
    (outside / "keep.txt").write_bytes(b"not microsculpt's\n")
    server.out_dir.mkdir(parents=True, exist_ok=True)
    os.symlink(outside, server.out_dir / "link")
    os.symlink("../outside/x", server.out_dir / "rel_link")
    assert str(server.out_dir.resolve()) + "side" == str(outside.resolve())
    before = tree(outside)
    for d in ("link", "link/x", "link/new/deeper", "rel_link", "./link"):
        status, data, _ = server.request("POST", "/api/save", {"dir": d})
        assert status == 400, (d, data)
        assert data["error"] == 'save: "dir" lies outside the output folder', d
    assert tree(outside) == before
    # A symlink that stays inside DIR is followed: the files land in its target.
    (server.out_dir / "real").mkdir()
    os.symlink("real", server.out_dir / "alias")
    status, data, _ = server.request("POST", "/api/save", {"dir": "alias"})
    assert status == 200, data
    assert pathlib.Path(data["dir"]) == (server.out_dir / "real").resolve()
    assert json.loads((server.out_dir / "real" / "strokes.json").read_text())["views"][0][
        "strokes"
    ] == [STROKE]
    assert tree(outside) == before
    still_serving(server, 1)


def test_saved_files_replace_symlinks_instead_of_writing_through_them(server, tmp_path):
    """Every file save writes (the glTF, its buffer and images, strokes.json) is, in DIR,
    a symlink to a file outside: save replaces the links with its files (util/atomic_file.h:
    a temporary renamed over the target) and the outside files keep their bytes."""
    assert server.request("POST", "/api/strokes", STROKE)[0] == 200
    status, data, _ = server.request("POST", "/api/save", {"dir": "probe"})
    assert status == 200, data
    names = sorted(p.name for p in (server.out_dir / "probe").iterdir())
    assert {"edited.gltf", "strokes.json"} <= set(names) and len(names) >= 3, names
    outside = tmp_path / "outside"
    outside.mkdir()
    (server.out_dir / "take").mkdir()
    for name in names:
        (outside / name).write_bytes(b"victim " + name.encode())
        os.symlink(outside / name, server.out_dir / "take" / name)
    before = tree(outside)
    status, data, _ = server.request("POST", "/api/save", {"dir": "take"})
    assert status == 200, data
    assert tree(outside) == before
    for name in names:
        p = server.out_dir / "take" / name
        assert not p.is_symlink(), name
        assert p.read_bytes() == (server.out_dir / "probe" / name).read_bytes(), name


def test_malformed_requests_get_4xx_and_the_session_goes_on(server):
    cases = [
        ("/api/strokes", b"{not json", "not valid JSON"),
        ("/api/strokes", b"[1, 2]", "JSON object"),
        ("/api/strokes", json.dumps({"tool": "paint", "points": [[1, 2]]}).encode(), "tool"),
        ("/api/strokes", json.dumps(dict(STROKE, radius=-1)).encode(), "radius: must be > 0"),
        # JSON carries no NaN (json.dumps's NaN is not JSON) and 1e999 overflows the parser:
        # the radius check's own refusal is reached by a value past its range.
        ("/api/strokes", json.dumps(dict(STROKE, radius=1e39)).encode(), "radius: must be <= "),
        (
            "/api/strokes",
            json.dumps(dict(STROKE, radius=1)).replace('"radius": 1', '"radius": 1e999').encode(),
            "number overflow parsing '1e999'",
        ),
        ("/api/strokes", json.dumps(dict(STROKE, light=7)).encode(), "light"),
        (
            "/api/strokes",
            json.dumps({"tool": "comb", "light": 0, "points": [[1, 2]]}).encode(),
            "does not apply",
        ),
        ("/api/view", json.dumps({"camera": "no such camera"}).encode(), "no such camera"),
        (
            "/api/view",
            json.dumps(
                {"camera": {"eye": [0, 0, 1], "target": [0, 0, 1], "up": [0, 1, 0], "yfov_deg": 40}}
            ).encode(),
            "",
        ),
        ("/api/view", json.dumps({"zoom": 2}).encode(), "unknown key"),
        ("/api/save", json.dumps({"dir": 3}).encode(), "string"),
        ("/api/save", b"{}", "no strokes"),
        # Found by fuzz_serve_request: the parse error quotes the bytes that are not UTF-8;
        # the reply is still JSON (they become U+FFFD), not a 500.
        ("/api/strokes", b'{"tool": "highlight", "light": "brighte\x8e\x8b"}', "\ufffd"),
    ]
    for path, body, needle in cases:
        status, data, _ = server.request("POST", path, body)
        assert 400 <= status < 500, (path, body, status)
        assert needle in data["error"], (path, body, data)
    status, data, _ = server.request("POST", "/api/undo", {})
    assert status == 409 and data["done"] is False
    status, data, _ = server.request("GET", "/api/nope")
    assert status == 404
    still_serving(server, 0)
    status, rep, _ = server.request("POST", "/api/strokes", STROKE)
    assert status == 200
    still_serving(server, 1)


def test_undo_redo_are_bit_exact_and_saves_agree(server):
    st = server.wait_frame()
    hash0 = st["field_hash"]
    _, first_frame, _ = server.request("GET", "/api/frame.png")
    status, rep1, _ = server.request("POST", "/api/strokes", STROKE)
    assert status == 200 and rep1["field_hash"] != hash0
    status, data, _ = server.request("POST", "/api/save", {"dir": "one"})
    assert status == 200
    second = {"tool": "comb", "radius": 4, "points": [[50, 30], [60, 34], [70, 30]]}
    status, rep2, _ = server.request("POST", "/api/strokes", second)
    assert status == 200 and rep2["field_hash"] not in (hash0, rep1["field_hash"])
    status, _, _ = server.request("POST", "/api/undo", {})
    assert status == 200
    assert server.state()["field_hash"] == rep1["field_hash"]
    status, data, _ = server.request("POST", "/api/save", {"dir": "undone"})
    assert status == 200
    # The saved outputs after undo are the outputs saved before the second stroke.
    one, undone = server.out_dir / "one", server.out_dir / "undone"
    names = sorted(p.name for p in one.iterdir())
    assert "edited.gltf" in names and sorted(p.name for p in undone.iterdir()) == names
    for name in names:
        assert (one / name).read_bytes() == (undone / name).read_bytes(), name
    status, _, _ = server.request("POST", "/api/redo", {})
    assert server.state()["field_hash"] == rep2["field_hash"]
    for _ in range(2):
        assert server.request("POST", "/api/undo", {})[0] == 200
    st = server.wait_frame()
    assert st["field_hash"] == hash0 and st["redo"] == 2
    _, frame, _ = server.request("GET", "/api/frame.png")
    assert frame == first_frame


def test_the_saved_stroke_file_has_the_strokes_as_posted(server):
    """strokes.json (written by core, edit/stroke.h write_strokes) holds one line per stroke,
    each the posted JSON as it came (keys sorted, integers kept, no defaults added), the
    strokes of one view grouped under it."""
    second = {"tool": "comb", "hardness": 0.25, "radius": 4, "points": [[50, 30], [70, 34]]}
    for stroke in (STROKE, second):
        assert server.request("POST", "/api/strokes", stroke)[0] == 200
    status, data, _ = server.request("POST", "/api/save", {})
    assert status == 200, data
    text = (server.out_dir / "strokes.json").read_text()
    lines = text.splitlines()
    assert lines[:3] == ["{", '  "microsculpt_strokes": 1,', '  "views": [']
    assert lines[3].startswith('    {"name": "view0", "camera": "front", "width": 96, "height": 54')
    compact = [json.dumps(s, sort_keys=True, separators=(",", ":")) for s in (STROKE, second)]
    assert lines[5:7] == ["       " + compact[0] + ",", "       " + compact[1]]
    assert lines[7:] == ["     ]}", "  ]", "}"] and text.endswith("}\n")
    assert '"radius":3,' in lines[5]


def empty_strokes(folder):
    """A stroke file of the front view with no strokes: sculpt renders the loaded field."""
    path = folder / "empty.json"
    path.write_text(
        json.dumps(
            {
                "microsculpt_strokes": 1,
                "views": [{"camera": "front", "width": W, "height": H, "strokes": []}],
            }
        )
    )
    return path


# serve's default display exposure: the demo's (cli/commands.h kDemoExposure).
EXPOSURE = -1.5


def sculpt_render(exe, demo_scene, strokes, spp, out_dir, exposure=EXPOSURE, extra=()):
    """The image `microsculpt sculpt --render --spp spp --exposure E` makes of the stroke
    file."""
    out = out_dir / f"sculpted-{spp}.png"
    subprocess.run(
        [
            exe,
            "sculpt",
            str(demo_scene["gltf"]),
            "--env",
            str(demo_scene["env"]),
            "--strokes",
            str(strokes),
            "-o",
            str(out_dir / "sculpted.gltf"),
            "--render",
            str(out),
            "--spp",
            str(spp),
            "--exposure",
            str(exposure),
            *FIELD,
            *extra,
        ],
        check=True,
        capture_output=True,
        timeout=300,
    )
    return read_png(out.read_bytes())


def test_frames_are_the_renders_of_sculpt(server, exe, demo_scene, tmp_path):
    """The refined frame is, pixel for pixel, what `sculpt --render --spp N` makes of the
    same strokes from the same view (DESIGN §7: samples depend on the pixel and the sample
    index only), before any stroke and after one."""
    empty = empty_strokes(tmp_path)
    for strokes in (empty, None):
        if strokes is None:
            assert server.request("POST", "/api/strokes", STROKE)[0] == 200
            assert server.request("POST", "/api/save", {})[0] == 200
            strokes = server.out_dir / "strokes.json"
        server.wait_frame(4)
        status, png, h = server.request("GET", "/api/frame.png")
        assert status == 200 and h["X-Frame-Spp"] == "4"
        mine, theirs = read_png(png), sculpt_render(exe, demo_scene, strokes, 4, tmp_path)
        assert mine.shape == (H, W, 3)
        assert np.array_equal(mine, theirs)


def test_overlay_and_views(start_server, demo_scene):
    server = start_server(
        demo_scene, "--res", f"{W}x{H}", "--spp", "4", "--field-spacing", "3", *FIELD
    )
    status, _, _ = server.request("GET", "/api/overlay.png")
    assert status == 404
    assert server.request("POST", "/api/view", {"overlay": True})[0] == 200
    st = server.wait_frame(1)
    status, png, _ = server.request("GET", "/api/overlay.png")
    assert status == 200
    rgba = read_png(png)
    assert rgba.shape == (H, W, 4)
    drawn = rgba[:, :, 3] > 0
    assert drawn.sum() > 50
    # The segments lie on the anisotropic objects, not on the background above them.
    assert not drawn[:10].any()
    # A stroke in the glTF camera, then one from an orbited look-at: two views, in order.
    assert server.request("POST", "/api/strokes", STROKE)[0] == 200
    look = st["views"][0]["lookat"]
    cam = {
        "eye": [look["eye"][0] + 1.0, look["eye"][1], look["eye"][2]],
        "target": look["target"],
        "up": [0, 1, 0],
        "yfov_deg": 35,
    }
    assert server.request("POST", "/api/view", {"camera": cam})[0] == 200
    assert server.request("POST", "/api/strokes", STROKE)[0] == 200
    _, f, _ = server.request("GET", "/api/strokes.json")
    assert [v["camera"] for v in f["views"]] == ["front", cam]
    assert [len(v["strokes"]) for v in f["views"]] == [1, 1]


def test_a_stroke_cancels_the_running_pass(start_server, exe, demo_scene, tmp_path):
    """A stroke posted while the 1024-spp pass renders (state: rendering_spp, seen before
    posting; the pass takes seconds) stops it: the stroke's reply comes before the pass
    could have ended (it waits only for the tiles in flight; the bound is the 256-spp
    pass's duration, a quarter of the stopped one's), the state counts one cancelled pass,
    no 1024-spp frame of the old generation appears, and the next frames are, pixel for
    pixel, sculpt's renders of the edited field (and not of the field before)."""
    server = start_server(demo_scene, "--res", f"{W}x{H}", "--spp", "1024", *FIELD)
    assert server.state()["schedule"] == [1, 4, 16, 64, 256, 1024]
    deadline = time.monotonic() + 120
    while True:
        st = server.state()
        if st["rendering_spp"] == 1024:
            break
        assert "frame" not in st or st["frame"]["spp"] <= 256, st
        assert time.monotonic() < deadline, "the 1024-spp pass never started"
        time.sleep(0.02)
    assert st["frame"]["spp"] == 256 and st["passes_cancelled"] == 0 and st["generation"] == 0
    pass_256 = st["frame"]["pass_ms"] / 1000
    t0 = time.monotonic()
    status, rep, _ = server.request("POST", "/api/strokes", STROKE)
    waited = time.monotonic() - t0
    print(f"the stroke waited {waited:.3f} s; the 256-spp pass took {pass_256:.3f} s")
    assert status == 200, rep
    assert waited < pass_256, (waited, pass_256)
    st = server.state()
    assert st["passes_cancelled"] == 1 and st["generation"] == 1, st
    # The frame shown is the old generation's 256-spp one, or already a frame of the new
    # generation (a fast machine renders its 1-spp pass before this request): never the
    # stopped 1024-spp pass.
    shown = (st["frame"]["generation"], st["frame"]["spp"])
    assert shown == (0, 256) or shown[0] == 1, st
    assert server.request("POST", "/api/save", {})[0] == 200
    empty = empty_strokes(tmp_path)
    server.wait_frame(16)
    status, png, h = server.request("GET", "/api/frame.png")
    assert status == 200 and h["X-Frame-Generation"] == "1"
    spp = int(h["X-Frame-Spp"])
    assert spp in (16, 64, 256), spp
    frame = read_png(png)
    edited = sculpt_render(exe, demo_scene, server.out_dir / "strokes.json", spp, tmp_path)
    before = sculpt_render(exe, demo_scene, empty, spp, tmp_path)
    assert np.array_equal(frame, edited)
    # The stroke's region (its points, radius 3) shows the edit.
    xs, ys = zip(*STROKE["points"])
    region = (slice(int(min(ys)) - 3, int(max(ys)) + 4), slice(int(min(xs)) - 3, int(max(xs)) + 4))
    assert not np.array_equal(frame[region], before[region])
    assert server.state()["passes_cancelled"] == 1


def test_undo_on_udim_tiles_restores_every_tile(start_server, demo_scene, tmp_path):
    """On the UDIM grid (u over 0-2: tiles 1001 and 1002, tests/cli/test_udim.py), stroke A
    on tile 1001 only, then B across both tiles, then undo: the saved tiles after the undo
    have the texels of the tiles saved after A, on both tiles, and B had changed both."""
    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "cli"))
    from test_udim import udim_grid

    scene = {"gltf": udim_grid(tmp_path), "env": demo_scene["env"]}
    server = start_server(
        scene, "--res", "64x48", "--spp", "1", "--light", "point:0,1,3", "--field", "texture:32"
    )
    a = {"tool": "highlight", "light": 0, "radius": 4, "points": [[14, 18], [24, 30]]}
    b = {"tool": "comb", "radius": 4, "points": [[12, 24], [52, 26]]}
    tiles = {}

    def save(name):
        status, data, _ = server.request("POST", "/api/save", {"dir": name})
        assert status == 200, data
        folder = server.out_dir / name
        found = sorted(p.name for p in folder.glob("edited_anisotropy_*.png"))
        assert found == ["edited_anisotropy_0.1001.png", "edited_anisotropy_0.1002.png"], found
        tiles[name] = {}
        for udim in (1001, 1002):
            png = decode_png(folder / f"edited_anisotropy_0.{udim}.png")
            assert (png.width, png.height, png.depth) == (32, 32, 16)
            tiles[name][udim] = png.pixels

    assert server.request("POST", "/api/strokes", a)[0] == 200
    save("a")
    assert server.request("POST", "/api/strokes", b)[0] == 200
    save("ab")
    assert server.request("POST", "/api/undo", {})[0] == 200
    save("undone")
    for udim in (1001, 1002):
        assert not np.array_equal(tiles["ab"][udim], tiles["a"][udim]), udim  # B: both
        assert np.array_equal(tiles["undone"][udim], tiles["a"][udim]), udim
    assert server.request("POST", "/api/redo", {})[0] == 200
    save("redone")
    for udim in (1001, 1002):
        assert np.array_equal(tiles["redone"][udim], tiles["ab"][udim]), udim


@pytest.mark.parametrize("case", ["missing_scene", "bad_env", "bad_res", "bad_light"])
def test_bad_input_exits_1_with_one_line(exe, demo_scene, tmp_path, case):
    scene, env = str(demo_scene["gltf"]), str(demo_scene["env"])
    args = {
        "missing_scene": [str(tmp_path / "nope.gltf"), "--env", env],
        "bad_env": [scene, "--env", str(tmp_path / "nope.exr")],
        "bad_res": [scene, "--env", env, "--res", "0x10"],
        "bad_light": [scene, "--env", env, "--light", "point:1,2"],
    }[case]
    r = subprocess.run(
        [exe, "serve", *args, "--port", "0", "-o", str(tmp_path / "out")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 1, r
    assert r.stdout == ""
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("microsculpt: "), r.stderr
    if case in ("missing_scene", "bad_env"):
        assert "nope." in lines[0]

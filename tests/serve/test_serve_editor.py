"""`microsculpt serve`'s editing features over plain HTTP (issue 21 item 4): the default
exposure against the demo's PNG and the exposure control (exact, no re-render), the before
view of the loaded field, the tools of /api/state, polling that leaves out an unchanged
stroke list, and curve strokes solved jointly as `sculpt` replays them."""

import json
import subprocess

import numpy as np
import pytest
from png_reader import read_png  # tests/support: the suites' own PNG decoder
from test_serve_api import EXPOSURE, FIELD, STROKE, H, W, empty_strokes, raw, sculpt_render


@pytest.fixture
def server(start_server, demo_scene):
    return start_server(demo_scene, "--res", f"{W}x{H}", "--spp", "4", *FIELD)


def luminance(rgb):
    """Rec. 709 luminance of 8-bit codes."""
    return rgb[:, :, :3].astype(np.float64) @ np.array([0.2126, 0.7152, 0.0722])


def test_default_exposure_reads_as_the_demo_png(start_server, demo_scene):
    """`serve` on the demo scene with its own studio.exr and no --exposure shows what the
    demo's PNG shows: the same mean luminance within 2% (at exposure 0 the frame was 32%
    brighter, the floor blown out white)."""
    demo = read_png(demo_scene["before"].read_bytes())
    h, w = demo.shape[:2]
    server = start_server(demo_scene, "--res", f"{w}x{h}", "--spp", "1", *FIELD)
    st = server.wait_frame(1)
    assert st["exposure"] == EXPOSURE
    _, png, _ = server.request("GET", "/api/frame.png")
    mine = read_png(png)
    ratio = luminance(mine).mean() / luminance(demo).mean()
    assert abs(ratio - 1) < 0.02, ratio
    white = (mine[:, :, :3] == 255).all(axis=2).mean()
    assert white <= (demo[:, :, :3] == 255).all(axis=2).mean() + 0.01, white


def test_exposure_control_reencodes_the_shown_frame_exactly(server, exe, demo_scene, tmp_path):
    """POST /api/view {"exposure": E} re-encodes the shown frame (same generation and spp, a
    new serial: no re-render) into exactly the PNG `sculpt --render --exposure E` writes."""
    st = server.wait_frame(4)
    status, data, _ = server.request("POST", "/api/view", {"exposure": 0.75})
    assert status == 200 and data["generation"] == st["generation"]
    st1 = server.state()
    assert st1["exposure"] == 0.75 and st1["generation"] == st["generation"]
    assert st1["frame"]["spp"] == 4 and st1["frame"]["serial"] > st["frame"]["serial"]
    status, png, h = server.request("GET", "/api/frame.png")
    assert status == 200 and h["X-Frame-Spp"] == "4"
    expected = sculpt_render(exe, demo_scene, empty_strokes(tmp_path), 4, tmp_path, exposure=0.75)
    assert np.array_equal(read_png(png), expected)
    for bad in ("bright", None, True, 1e9):
        status, data, _ = server.request("POST", "/api/view", {"exposure": bad})
        assert status == 400 and "exposure" in data["error"], (bad, data)
    assert server.state()["exposure"] == 0.75


def test_an_unchanged_poll_carries_no_stroke_list(server):
    """/api/state?since=N (the page's 100 ms poll) leaves out the stroke list while its
    strokes_serial is N, and the tools and lights always: with 100 strokes applied an
    unchanged poll stays small; a change (undo) brings the list back."""
    full = server.state()
    assert "strokes" in full and "tools" in full and "lights" in full
    for i in range(100):
        stroke = {"tool": "comb", "radius": 2, "points": [[10 + 0.7 * i, 20], [12 + 0.7 * i, 23]]}
        status, rep, _ = server.request("POST", "/api/strokes", stroke)
        assert status == 200, rep
    token = {"X-Microsculpt-Token": server.token}
    status, body_full, _ = raw(server, "GET", "/api/state", headers=token)
    full = json.loads(body_full)
    assert status == 200 and len(full["strokes"]) == 100 and full["applied"] == 100
    serial = full["strokes_serial"]
    status, body, _ = raw(server, "GET", f"/api/state?since={serial}", headers=token)
    poll = json.loads(body)
    assert status == 200
    assert "strokes" not in poll and "tools" not in poll and "lights" not in poll
    assert poll["applied"] == 100 and poll["strokes_serial"] == serial
    print(f"poll {len(body)} bytes, full state {len(body_full)} bytes")
    assert len(body) < 2000 and len(body_full) > 10 * len(body)
    assert server.request("POST", "/api/undo", {})[0] == 200
    status, body, _ = raw(server, "GET", f"/api/state?since={serial}", headers=token)
    poll = json.loads(body)
    assert poll["strokes_serial"] != serial and len(poll["strokes"]) == 99
    assert "tools" not in poll
    for bad in ("-1", "x", "1e3", "9" * 40):
        status, data, _ = server.request("GET", f"/api/state?since={bad}")
        assert status == 400 and "since" in data["error"], bad


def test_state_lists_the_tools_of_the_stroke_format(server):
    """The tools, their keys and which take a light come from edit/stroke.h's table (the page
    builds its tool list and controls from them), the curve tool included."""
    tools = {t["name"]: t for t in server.state()["tools"]}
    names = ["highlight", "align_all", "suppress", "comb", "smooth", "erase", "strength", "curve"]
    assert list(tools) == names
    assert {n for n, t in tools.items() if t["uses_light"]} == {
        "highlight",
        "align_all",
        "suppress",
        "curve",
    }
    assert sorted(tools["curve"]["keys"]) == ["light", "points", "radius", "width"]
    assert "points" not in tools["align_all"]["keys"] and "value" in tools["strength"]["keys"]
    assert server.state()["curve_defaults"] == {"width": 3.0, "radius_per_width": 8.0}


def test_before_shows_the_loaded_field_and_after_the_edited_one(server, exe, demo_scene, tmp_path):
    """{"before": true} renders the field as loaded (the frame of sculpt's empty stroke file),
    {"before": false} the edited one again; the strokes and the field hash stay the edited
    ones; a save (or a stroke) while before is on saves (edits) the edited field."""
    status, rep, _ = server.request("POST", "/api/strokes", STROKE)
    assert status == 200
    edited_hash = rep["field_hash"]
    assert server.request("POST", "/api/save", {"dir": "a"})[0] == 200
    edited = sculpt_render(exe, demo_scene, server.out_dir / "a" / "strokes.json", 4, tmp_path)
    loaded = sculpt_render(exe, demo_scene, empty_strokes(tmp_path), 4, tmp_path)
    assert not np.array_equal(edited, loaded)

    def shown():
        server.wait_frame(4)
        _, png, _ = server.request("GET", "/api/frame.png")
        return read_png(png)

    assert np.array_equal(shown(), edited)
    assert server.request("POST", "/api/view", {"before": True})[0] == 200
    st = server.state()
    assert st["before"] is True and st["field_hash"] == edited_hash and st["applied"] == 1
    assert np.array_equal(shown(), loaded)
    assert server.request("POST", "/api/view", {"before": False})[0] == 200
    assert server.state()["before"] is False
    assert np.array_equal(shown(), edited)
    # Saving while the loaded field is shown saves the edited one.
    assert server.request("POST", "/api/view", {"before": True})[0] == 200
    status, data, _ = server.request("POST", "/api/save", {"dir": "b"})
    assert status == 200 and data["field_hash"] == edited_hash
    for name in ("strokes.json", "edited.gltf"):
        assert (server.out_dir / "b" / name).read_bytes() == (
            server.out_dir / "a" / name
        ).read_bytes()
    assert server.state()["before"] is False
    # A stroke while before is on edits the edited field: undo returns to it.
    assert server.request("POST", "/api/view", {"before": True})[0] == 200
    second = {"tool": "comb", "radius": 4, "points": [[50, 30], [60, 34], [70, 30]]}
    assert server.request("POST", "/api/strokes", second)[0] == 200
    assert server.state()["before"] is False
    assert server.request("POST", "/api/undo", {})[0] == 200
    assert server.state()["field_hash"] == edited_hash
    status, data, _ = server.request("POST", "/api/view", {"before": 1})
    assert status == 400 and "before" in data["error"]


def test_curve_strokes_in_two_views_are_solved_jointly_as_sculpt_replays_them(
    start_server, demo_scene, exe, tmp_path
):
    """Two curve strokes on the sphere, in two views: serve solves the second together with
    the first (the run replayed as one stroke file), so the saved strokes.json replayed by
    `sculpt` gives the field bits serve holds; undo of the second restores the field after
    the first alone, redo the joint one. Needs the curve engine (issue 21): until it lands,
    the first curve is refused and the test is an expected failure."""
    from gltf_field import field_payload

    server = start_server(demo_scene, "--res", f"{W}x{H}", "--spp", "1", *FIELD)
    first = {"tool": "curve", "light": 0, "width": 1.5, "points": [[26, 22], [30, 25], [35, 25]]}
    status, rep1, _ = server.request("POST", "/api/strokes", first)
    if status == 400 and "not built yet" in rep1.get("error", ""):
        pytest.xfail("the curve engine has not landed: " + rep1["error"])
    assert status == 200, rep1
    look = server.state()["views"][0]["lookat"]
    cam = {
        "eye": [look["eye"][0] + 0.8, look["eye"][1], look["eye"][2]],
        "target": look["target"],
        "up": [0, 1, 0],
        "yfov_deg": 35,
    }
    assert server.request("POST", "/api/view", {"camera": cam})[0] == 200
    second = {"tool": "curve", "light": 0, "width": 1.5, "points": [[24, 26], [29, 27], [34, 25]]}
    status, rep2, _ = server.request("POST", "/api/strokes", second)
    assert status == 200, rep2
    assert rep2["solved_with"] == 1 and rep2["field_hash"] != rep1["field_hash"]
    st = server.state()
    reports = [s["report"] for s in st["strokes"]]
    assert [r["tool"] for r in reports] == ["curve", "curve"]
    # Both strokes show their reports in the joint solve (the first one's re-solved).
    assert [r["run_strokes"] for r in reports] == [2, 2], reports
    assert all(r["residual_deg"] >= 0 and r["curve_constrained"] > 0 for r in reports)
    # The run's unknowns: the union of both bands (the key list of edit/stroke_report.h).
    assert all(r["run_unknowns"] >= r["curve_samples"] > 0 for r in reports), reports
    assert rep1["run_strokes"] == 1
    status, saved, _ = server.request("POST", "/api/save", {})
    assert status == 200, saved
    _, f, _ = server.request("GET", "/api/strokes.json")
    assert [v["camera"] for v in f["views"]] == ["front", cam]
    subprocess.run(
        [
            exe,
            "sculpt",
            str(demo_scene["gltf"]),
            "--env",
            str(demo_scene["env"]),
            "--strokes",
            str(server.out_dir / "strokes.json"),
            "-o",
            str(tmp_path / "replayed.gltf"),
            *FIELD,
        ],
        check=True,
        capture_output=True,
        timeout=300,
    )
    mine, theirs = (
        field_payload(server.out_dir / "edited.gltf"),
        field_payload(tmp_path / "replayed.gltf"),
    )
    assert mine and sorted(mine) == sorted(theirs)
    for key in mine:
        assert mine[key] == theirs[key], key
    assert server.request("POST", "/api/undo", {})[0] == 200
    st = server.state()
    assert st["field_hash"] == rep1["field_hash"]
    assert st["strokes"][0]["report"]["run_strokes"] == 1
    assert server.request("POST", "/api/redo", {})[0] == 200
    st = server.state()
    assert st["field_hash"] == rep2["field_hash"]
    assert [s["report"]["run_strokes"] for s in st["strokes"]] == [2, 2]


def test_a_refused_curve_after_a_run_changes_nothing(start_server, demo_scene):
    """A curve that joins a run is solved with it from the field before the run; when the
    engine refuses it (here: off the mesh) the field is put back as it was — the saved
    files are those saved before — and the redo stack is kept."""
    server = start_server(demo_scene, "--res", f"{W}x{H}", "--spp", "1", *FIELD)
    a = {"tool": "curve", "light": 0, "width": 1.5, "points": [[26, 22], [30, 25], [35, 25]]}
    b = {"tool": "curve", "light": 0, "width": 1.5, "points": [[28, 27], [32, 28], [36, 27]]}
    status, rep_a, _ = server.request("POST", "/api/strokes", a)
    if status == 400 and "not built yet" in rep_a.get("error", ""):
        pytest.xfail("the curve engine has not landed: " + rep_a["error"])
    assert status == 200, rep_a
    status, rep_b, _ = server.request("POST", "/api/strokes", b)
    assert status == 200 and rep_b["solved_with"] == 1, rep_b
    assert server.request("POST", "/api/undo", {})[0] == 200
    assert server.request("POST", "/api/save", {"dir": "a"})[0] == 200
    off = {"tool": "curve", "light": 0, "width": 1.5, "points": [[5, 2], [20, 2], [40, 3]]}
    status, data, _ = server.request("POST", "/api/strokes", off)
    assert status == 400, data
    print("refused:", data["error"])
    st = server.state()
    assert st["applied"] == 1 and st["redo"] == 1 and st["field_hash"] == rep_a["field_hash"]
    assert server.request("POST", "/api/save", {"dir": "after"})[0] == 200
    for name in sorted(p.name for p in (server.out_dir / "a").iterdir()):
        assert (server.out_dir / "after" / name).read_bytes() == (
            server.out_dir / "a" / name
        ).read_bytes(), name
    assert server.request("POST", "/api/redo", {})[0] == 200
    assert server.state()["field_hash"] == rep_b["field_hash"]

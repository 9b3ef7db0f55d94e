"""`microsculpt serve`'s undo history (issue 22 item 4; cli/serve/history.h: each state
keeps only the chunks a stroke changed): the peak resident set of 120 small strokes on
1024² texture fields, undo/redo walking through every earlier state bit for bit (texture
field with partial edge chunks, vertex field, UDIM tiles), the before view and save on a
restored state, and a curve run re-solved from a restored state equal to `sculpt`'s replay
of the saved file.

Oracles: the field hash serve reports after each stroke is computed on the field the
stroke's solve left in the scene (core's field_hash), before the history stores it; an
undo or redo reports the hash of the field the history put back. The saved files are
compared with `microsculpt sculpt`'s replay of the saved strokes.json (field payloads read
without microsculpt, gltf_field.py)."""

import os
import pathlib
import subprocess
import sys

import pytest
from gltf_field import field_payload

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[1] / "scripts"))
sys.path.insert(0, str(HERE.parents[0] / "cli"))
from bench_serve_memory import RES, small_strokes, sphere_scene, status_kib  # noqa: E402

# On the demo's sphere, torus and floor in the 96x54 view, several tools.
DEMO_STROKES = [
    {"tool": "highlight", "radius": 3, "points": [[29.7, 23.7], [33.3, 26.85], [37.2, 24.75]]},
    {"tool": "comb", "radius": 4, "points": [[50, 30], [60, 34], [70, 30]]},
    {"tool": "smooth", "radius": 5, "points": [[28, 20], [40, 28]]},
    {"tool": "strength", "radius": 3, "value": 0.5, "points": [[45, 40], [55, 42]]},
    {"tool": "erase", "radius": 3, "points": [[30, 23], [34, 24]]},
    {"tool": "highlight", "radius": 2, "points": [[55, 32], [58, 33]]},
    {"tool": "comb", "radius": 3, "points": [[20, 44], [40, 46]]},
    {"tool": "highlight", "radius": 3, "points": [[26, 30], [32, 33]]},
]
UDIM_LIGHT = ["--light", "point:0,1,3"]
UDIM_STROKES = [
    {"tool": "highlight", "light": 0, "radius": 4, "points": [[14, 18], [24, 30]]},
    {"tool": "comb", "radius": 4, "points": [[12, 24], [52, 26]]},
    {"tool": "highlight", "light": 0, "radius": 3, "points": [[40, 18], [50, 30]]},
    {"tool": "smooth", "radius": 5, "points": [[20, 20], [44, 28]]},
    {"tool": "strength", "radius": 3, "value": 0.5, "points": [[30, 12], [34, 36]]},
    {"tool": "erase", "radius": 3, "points": [[16, 20], [22, 28]]},
]


def udim_scene(tmp_path, demo_scene):
    from test_udim import udim_grid

    return {"gltf": udim_grid(tmp_path), "env": demo_scene["env"]}


def post(server, path, body=None):
    status, data, _ = server.request("POST", path, {} if body is None else body)
    assert status == 200, (path, body, data)
    return data


def field_hash(server):
    return server.state()["field_hash"]


def sculpt(exe, scene, strokes, out, *args):
    """`sculpt`'s replay of `strokes` on `scene` into the glTF `out`; returns `out`."""
    proc = subprocess.run(
        [exe, "sculpt", str(scene["gltf"]), "--env", str(scene["env"]), "--strokes", str(strokes)]
        + ["-o", str(out), *args],
        capture_output=True,
        text=True,
        timeout=600,
    )
    # The replay's own report when it fails (a sanitizer's, say), not just its exit status.
    assert proc.returncode == 0, (proc.returncode, proc.stderr[-4000:])
    return out


def assert_same_field(mine, theirs):
    """The two glTFs hold the same field bits (and some)."""
    mine, theirs = field_payload(mine), field_payload(theirs)
    assert mine and sorted(mine) == sorted(theirs)
    for key in mine:
        assert mine[key] == theirs[key], key


def test_peak_rss_of_120_small_strokes_on_a_1024_texture_field(start_server, exe, tmp_path):
    """120 small strokes on a sphere with a 1024² texture field (12 MiB of texels): the
    server's peak resident set stays under 512 MiB (whole-field states, within their
    1 GiB budget, reached ~1.4 GiB), every stroke was applied and most changed the
    field, and undo still gives the states before bit for bit. Two worker threads, so the
    figure does not depend on the machine's cores (8 workers measured 388 MiB, 2 ~392)."""
    scene = sphere_scene(exe, tmp_path / "scene")
    args = ["--field", "texture:1024", "--threads", "2"]
    server = start_server(scene, "--res", f"{RES[0]}x{RES[1]}", "--spp", "1", *args)
    hashes = [field_hash(server)]
    for stroke in small_strokes(120):
        hashes.append(post(server, "/api/strokes", stroke)["field_hash"])
    peak_mib = status_kib(server.proc.pid, "VmHWM") / 1024
    print(f"peak RSS after 120 strokes: {peak_mib:.0f} MiB")
    changed = sum(a != b for a, b in zip(hashes, hashes[1:]))
    assert changed >= 100, changed
    if os.environ.get("MICROSCULPT_SANITIZED") == "1":
        # ASan's shadow memory and its 256 MiB quarantine of freed blocks are not the
        # editor's: the figure is asserted in the normal lane (scripts/test.sh), and here
        # only the undo walk below runs.
        print("sanitized build: the peak RSS is not compared with 512 MiB")
    else:
        assert peak_mib < 512, peak_mib
    for k in range(119, 114, -1):
        post(server, "/api/undo")
        assert field_hash(server) == hashes[k], k


SCENES = {
    # 200 = 6 × 32 + 8: the last chunk of every row and column of chunks is partial.
    "texture": ("demo", ["--field", "texture:200"]),
    "vertex": ("demo", ["--field", "vertex"]),
    "udim": ("udim", ["--field", "texture:72", *UDIM_LIGHT]),
}


@pytest.mark.parametrize("case", sorted(SCENES))
def test_undo_redo_walks_through_every_state_bit_for_bit(
    case, start_server, demo_scene, exe, tmp_path
):
    """N strokes of several tools, then undo to the loaded field and redo to the last one:
    each step reports the hash of that state; a new stroke after undos drops the redo stack
    and later undos still find the states before it. On a state reached by undo, the before
    view and save give the files `sculpt` writes replaying the saved strokes.json."""
    kind, args = SCENES[case]
    if kind == "demo":
        scene, strokes = demo_scene, DEMO_STROKES
        server = start_server(scene, "--res", f"{RES[0]}x{RES[1]}", "--spp", "1", *args)
    else:
        scene, strokes = udim_scene(tmp_path, demo_scene), UDIM_STROKES
        server = start_server(scene, "--res", "64x48", "--spp", "1", *args)
    n = len(strokes)
    hashes = [field_hash(server)]
    for stroke in strokes:
        hashes.append(post(server, "/api/strokes", stroke)["field_hash"])
    assert len(set(hashes)) == n + 1, str([hashes.index(h) for h in hashes])  # all changed it
    for k in range(n - 1, -1, -1):
        post(server, "/api/undo")
        assert field_hash(server) == hashes[k], ("undo to", k)
    for k in range(1, n + 1):
        post(server, "/api/redo")
        assert field_hash(server) == hashes[k], ("redo to", k)
    # Back to state n − 3 and a different stroke there: the redo stack is gone.
    for _ in range(3):
        post(server, "/api/undo")
    other = post(server, "/api/strokes", strokes[0])["field_hash"]
    st = server.state()
    assert st["redo"] == 0 and st["applied"] == n - 2 and other not in hashes
    post(server, "/api/undo")
    post(server, "/api/undo")
    mid = n - 4
    assert field_hash(server) == hashes[mid]
    # The before view shows the loaded field; leaving it (save does) puts state `mid` back.
    post(server, "/api/view", {"before": True})
    saved = post(server, "/api/save", {"dir": "mid"})
    assert saved["field_hash"] == hashes[mid] and not server.state()["before"]
    theirs = sculpt(
        exe, scene, server.out_dir / "mid" / "strokes.json", tmp_path / "replayed.gltf", *args
    )
    assert_same_field(server.out_dir / "mid" / "edited.gltf", theirs)


def test_a_curve_run_after_a_stroke_is_solved_from_the_state_before_it(
    start_server, demo_scene, exe, tmp_path
):
    """A highlight stroke, then two curves: the second curve restores the field after the
    highlight (a history state) and solves both curves as one file, so the saved files are
    `sculpt`'s replay of the saved strokes.json; undo and redo walk through the states."""
    args = ["--field", "texture:200"]
    server = start_server(demo_scene, "--res", f"{RES[0]}x{RES[1]}", "--spp", "1", *args)
    strokes = [
        {"tool": "highlight", "radius": 4, "points": [[28, 20], [32, 24], [36, 24]]},
        {"tool": "curve", "light": 0, "width": 1.5, "points": [[26, 22], [30, 25], [35, 25]]},
        {"tool": "curve", "light": 0, "width": 1.5, "points": [[24, 26], [29, 27], [34, 25]]},
    ]
    hashes = [field_hash(server)]
    reports = []
    for stroke in strokes:
        status, rep, _ = server.request("POST", "/api/strokes", stroke)
        if status == 400 and "not built yet" in rep.get("error", ""):
            pytest.xfail("the curve engine has not landed: " + rep["error"])
        assert status == 200, rep
        hashes.append(rep["field_hash"])
        reports.append(rep)
    assert reports[2]["solved_with"] == 1 and len(set(hashes)) == 4, hashes
    post(server, "/api/save", {"dir": "run"})
    theirs = sculpt(
        exe, demo_scene, server.out_dir / "run" / "strokes.json", tmp_path / "run.gltf", *args
    )
    assert_same_field(server.out_dir / "run" / "edited.gltf", theirs)
    for k in (2, 1, 0):
        post(server, "/api/undo")
        assert field_hash(server) == hashes[k], ("undo to", k)
    for k in (1, 2, 3):
        post(server, "/api/redo")
        assert field_hash(server) == hashes[k], ("redo to", k)

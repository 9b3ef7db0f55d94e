"""`microsculpt serve` driven by a browser (Playwright on Debian's chromium, headless):
paint a highlight stroke on the canvas, see the highlight appear in the re-rendered frame,
save, and check that `microsculpt sculpt` replaying the saved strokes.json gives the same
field bits as the saved edited.gltf; the canvas scaled to the window with strokes mapped
back to render pixels; the tool list and controls from /api/state; the stroke list, the
before/after toggle, the exposure control and the polling; camera updates one at a time.
Waits are for conditions (a generation shown, a camera reached, a response received), not
for "it stopped changing" or a fixed time. A screenshot is kept in the artefacts folder."""

import json
import math
import os
import subprocess
import time

import numpy as np
import pytest
from gltf_field import field_payload

CHROMIUM = "/usr/bin/chromium"
W, H = 160, 90
# The demo's drawn highlight on the sphere (scenes/demo/strokes.json, 640x360) at 160x90.
STROKE = [(49.5, 39.5), (52.0, 42.75), (55.5, 44.75), (59.5, 44.0), (62.0, 41.25)]
RADIUS = 4.0


def canvas_pixels(page):
    data = page.evaluate("""() => {
        const c = document.getElementById('view');
        return Array.from(c.getContext('2d').getImageData(0, 0, c.width, c.height).data);
    }""")
    return np.array(data, np.float64).reshape(H, W, 4)[:, :, :3]


def distance_to_stroke(points):
    """(H, W) distance of every pixel centre to the polyline."""
    ys, xs = np.mgrid[0:H, 0:W] + 0.5
    d = np.full((H, W), np.inf)
    for (x0, y0), (x1, y1) in zip(points, points[1:]):
        vx, vy = x1 - x0, y1 - y0
        t = np.clip(((xs - x0) * vx + (ys - y0) * vy) / (vx * vx + vy * vy), 0, 1)
        d = np.minimum(d, np.hypot(xs - x0 - t * vx, ys - y0 - t * vy))
    return d


def canvas_box(page):
    """The canvas's on-screen box; it keeps the render's aspect."""
    box = page.locator("#view").bounding_box()
    assert abs(box["width"] / box["height"] - W / H) < 0.02, box
    return box


def on_screen(box, x, y):
    """The CSS position of render pixel position (x, y) on the scaled canvas."""
    return box["x"] + x * box["width"] / W, box["y"] + y * box["height"] / H


def drag(page, box, points, steps=4):
    """A left drag through render-pixel `points`, `steps` moves per segment."""
    page.mouse.move(*on_screen(box, *points[0]))
    page.mouse.down()
    for (xa, ya), (xb, yb) in zip(points, points[1:]):
        for k in range(1, steps + 1):
            t = k / steps
            page.mouse.move(*on_screen(box, xa + t * (xb - xa), ya + t * (yb - ya)))
    page.mouse.up()


def wait_until(predicate, timeout=60):
    deadline = time.time() + timeout
    while not predicate():
        assert time.time() < deadline, "timed out"
        time.sleep(0.05)


def wait_canvas(page, server, spp):
    """Waits until the canvas shows the frame of the server's current generation."""
    from playwright.sync_api import TimeoutError as PlaywrightTimeout

    st = server.wait_frame(spp)
    try:
        page.wait_for_function(
            "([g, s]) => { const v = document.getElementById('view');"
            " return v.dataset.generation === String(g) && v.dataset.spp === String(s); }",
            arg=[st["generation"], spp],
            timeout=60000,
        )
    except PlaywrightTimeout:
        shown = page.evaluate("() => Object.assign({}, document.getElementById('view').dataset)")
        now = server.state()
        raise AssertionError(
            f"the canvas never showed generation {st['generation']} at {spp} spp: it shows "
            f"{shown}; the server is now at generation {now['generation']}, "
            f"frame {now.get('frame')}"
        ) from None
    return st


@pytest.fixture
def browser():
    if not os.path.exists(CHROMIUM):
        pytest.fail(f"{CHROMIUM} is not installed (scripts/setup.sh installs it)")
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(
            executable_path=CHROMIUM, headless=True, args=["--no-sandbox", "--disable-gpu"]
        )
        new_page = b.new_page

        def new_page_60s(**kwargs):
            # Every wait without its own timeout gets 60 s, not Playwright's 30: the suite
            # runs in the sanitizer lane too, several times slower, on a shared machine.
            page = new_page(**kwargs)
            page.set_default_timeout(60000)
            return page

        b.new_page = new_page_60s
        yield b
        b.close()


def test_paint_highlight_save_replay(browser, start_server, demo_scene, exe, tmp_path, artefacts):
    server = start_server(demo_scene, "--res", f"{W}x{H}", "--spp", "4")
    page = browser.new_page(viewport={"width": 900, "height": 400})
    page.goto(server.url)
    st0 = wait_canvas(page, server, 4)
    assert st0["strokes"] == [] and st0["width"] == W and st0["height"] == H
    hash0 = st0["field_hash"]
    before = canvas_pixels(page)

    # One canvas pixel per render pixel, the canvas scaled on screen.
    box = canvas_box(page)
    page.fill("#radius", str(RADIUS))
    drag(page, box, STROKE)
    page.wait_for_function(
        "() => document.getElementById('light-used').textContent !== ''", timeout=60000
    )

    # The stroke arrived as drawn: default tool and light, the radius typed in.
    st1 = server.state()
    assert len(st1["strokes"]) == 1
    stroke = st1["strokes"][0]["stroke"]
    assert stroke["tool"] == "highlight" and stroke["light"] == "auto"
    assert stroke["radius"] == RADIUS
    pts = stroke["points"]
    assert len(pts) >= 5
    assert math.hypot(pts[0][0] - STROKE[0][0], pts[0][1] - STROKE[0][1]) < 1.0
    assert math.hypot(pts[-1][0] - STROKE[-1][0], pts[-1][1] - STROKE[-1][1]) < 1.0
    report = st1["strokes"][0]["report"]
    assert report["texels_touched"] + report["vertices_touched"] > 0
    assert "light" in report and report["light"] != "none"
    assert page.text_content("#light-used") == "light: " + report["light"]
    hash1 = st1["field_hash"]
    assert hash1 != hash0

    wait_canvas(page, server, 4)
    after = canvas_pixels(page)
    page.screenshot(path=str(artefacts / "serve_after_stroke.png"))

    # The stroke list: the stroke's tool and the light its report names.
    page.wait_for_function("() => document.querySelectorAll('#strokes li').length === 1")
    assert page.text_content("#strokes li") == "highlight — " + report["light"]
    # The before toggle shows the field as loaded, bit for bit the frame before the stroke;
    # unchecked, the edited one again.
    for checked, expected in ((True, before), (False, after)):
        page.set_checked("#before", checked)
        wait_until(lambda c=checked: server.state()["before"] is c)
        wait_canvas(page, server, 4)
        assert np.array_equal(canvas_pixels(page), expected), checked
    assert server.state()["field_hash"] == hash1

    # The highlight appeared in the stroke: brighter there; far away the frame is the same.
    d = distance_to_stroke(pts)
    lum_before, lum_after = before.mean(axis=2), after.mean(axis=2)
    inside = d < 0.5 * RADIUS
    rise = lum_after[inside].mean() - lum_before[inside].mean()
    assert rise > 15.0, f"mean brightness in the stroke rose by {rise:.2f} codes only"
    far = d > 4 * RADIUS
    unchanged = np.mean(np.abs(lum_after[far] - lum_before[far]) < 1e-9)
    assert unchanged > 0.9, f"only {unchanged:.1%} of the far pixels are unchanged"

    # Save from the page.
    page.click("#save")
    page.wait_for_function(
        "() => document.getElementById('status').textContent.startsWith('saved')", timeout=60000
    )
    out = server.out_dir
    status_text = page.text_content("#status")
    assert str(out / "strokes.json") in status_text and str(out / "edited.gltf") in status_text

    # `sculpt` replaying DIR/strokes.json gives the field bits of DIR/edited.gltf.
    replay = tmp_path / "replay"
    replay.mkdir()
    subprocess.run(
        [
            exe,
            "sculpt",
            str(demo_scene["gltf"]),
            "--env",
            str(demo_scene["env"]),
            "--strokes",
            str(out / "strokes.json"),
            "-o",
            str(replay / "edited.gltf"),
        ],
        check=True,
        capture_output=True,
        timeout=300,
    )
    saved, replayed = field_payload(out / "edited.gltf"), field_payload(replay / "edited.gltf")
    assert saved, "the saved glTF carries no field data"
    assert sorted(saved) == sorted(replayed)
    for key in saved:
        assert saved[key] == replayed[key], f"{key} differs between serve and sculpt"
    # And the field is not the unedited one: sculpt with an empty stroke list differs.
    (tmp_path / "none.json").write_text(
        '{"microsculpt_strokes": 1, "views": [{"camera": '
        '"front", "width": 160, "height": 90, "strokes": []}]}'
    )
    subprocess.run(
        [
            exe,
            "sculpt",
            str(demo_scene["gltf"]),
            "--env",
            str(demo_scene["env"]),
            "--strokes",
            str(tmp_path / "none.json"),
            "-o",
            str(tmp_path / "none.gltf"),
        ],
        check=True,
        capture_output=True,
        timeout=300,
    )
    unedited = field_payload(tmp_path / "none.gltf")
    assert any(unedited.get(k) != saved[k] for k in saved)

    # Ctrl+Z returns the field as it was, bit for bit; Ctrl+Shift+Z brings the stroke back.
    page.evaluate("() => document.activeElement && document.activeElement.blur()")
    page.keyboard.press("Control+z")
    page.wait_for_function(
        "() => document.getElementById('redo').disabled === false", timeout=60000
    )
    st2 = wait_canvas(page, server, 4)
    assert st2["strokes"] == [] and st2["redo"] == 1
    assert st2["field_hash"] == hash0
    assert np.array_equal(canvas_pixels(page), before)
    page.keyboard.press("Control+Shift+Z")
    page.wait_for_function("() => document.getElementById('redo').disabled === true", timeout=60000)
    st3 = wait_canvas(page, server, 4)
    assert st3["field_hash"] == hash1
    assert np.array_equal(canvas_pixels(page), after)


def test_orbit_dolly_overlay(browser, start_server, demo_scene):
    """Right drag orbits about the pivot (distance kept), the wheel dollies, a stroke then
    belongs to the orbited view, and the field-lines toggle shows the overlay."""
    server = start_server(demo_scene, "--res", f"{W}x{H}", "--spp", "1", "--field", "texture:256")
    page = browser.new_page(viewport={"width": 900, "height": 400})
    page.goto(server.url)
    st0 = wait_canvas(page, server, 1)
    look0 = st0["views"][0]["lookat"]
    box = canvas_box(page)
    cx, cy = on_screen(box, W / 2, H / 2)
    page.mouse.move(cx, cy)
    page.mouse.down(button="right")
    for k in range(1, 7):
        page.mouse.move(cx + 5 * k, cy)
    page.mouse.up(button="right")

    # The drag went 30 CSS pixels right: the page turns the eye 0.01 rad per pixel about
    # the target's vertical. Wait for that camera, not for the camera to stop changing: a
    # camera that stays put for a while can still be an intermediate one on a slow machine.
    st, cam = camera_when(page, server, lambda c: abs(orbit_angle(look0, c) - 0.3) < 0.02)
    wait_canvas(page, server, 1)
    e0, t0 = np.array(look0["eye"]), np.array(look0["target"])
    e1, t1 = np.array(cam["eye"]), np.array(cam["target"])
    assert np.allclose(t1, t0, atol=1e-4)
    assert np.linalg.norm(e1 - e0) > 0.05
    assert abs(np.linalg.norm(e1 - t1) - np.linalg.norm(e0 - t0)) < 1e-3
    assert len(st["views"]) == 1  # a view without strokes is moved, not kept

    page.mouse.wheel(0, 200)

    def ratio(c):
        return np.linalg.norm(np.array(c["eye"]) - t1) / np.linalg.norm(e1 - t1)

    st, cam2 = camera_when(page, server, lambda c: c != cam)
    assert abs(ratio(cam2) - math.exp(0.2)) < 0.05, (cam, cam2)
    wait_canvas(page, server, 1)

    # A stroke now belongs to the dollied view.
    drag(page, box, [(60, 40), (75, 45)], steps=1)
    page.wait_for_function(
        "() => document.getElementById('light-used').textContent !== ''", timeout=60000
    )
    _, f, _ = server.request("GET", "/api/strokes.json")
    assert [v["camera"] for v in f["views"]] == [cam2]

    page.check("#overlay-toggle")
    page.wait_for_function(
        "() => { const o = document.getElementById('overlay');"
        " return o.style.display === 'block' && o.naturalWidth > 0; }",
        timeout=60000,
    )
    assert server.state()["overlay"] is True


def camera_when(page, server, predicate, timeout=60):
    """(state, camera) once the server's current camera satisfies `predicate`. It waits
    through the page, so that the page's events (and routes) are handled meanwhile."""
    deadline, cam = time.time() + timeout, None
    while time.time() < deadline:
        st = server.state()
        cam = st["views"][st["view"]]["camera"]
        if isinstance(cam, dict) and predicate(cam):
            return st, cam
        page.wait_for_timeout(50)
    raise AssertionError(f"the server's camera never got there; it is {cam}")


def orbit_angle(look0, cam):
    """The angle (radians) between the horizontal offsets eye - target of `look0` and `cam`:
    how far an orbit turned the eye about the vertical through the target."""
    a = np.array(look0["eye"]) - np.array(look0["target"])
    b = np.array(cam["eye"]) - np.array(cam["target"])
    a, b = a[[0, 2]], b[[0, 2]]
    return math.acos(np.clip(a @ b / (np.linalg.norm(a) * np.linalg.norm(b)), -1, 1))


def test_a_camera_update_in_flight_is_not_overtaken(browser, start_server, demo_scene):
    """An orbit's camera updates go one at a time: while the first is unanswered (held
    here before it reaches the server) the page sends no other, and once it is answered
    the drag's last camera follows, so the server ends on it. Two requests in flight could
    be applied by the server's threads in either order, leaving an older camera."""
    server = start_server(demo_scene, "--res", f"{W}x{H}", "--spp", "1")
    page = browser.new_page(viewport={"width": 900, "height": 400})
    page.goto(server.url)
    look0 = wait_canvas(page, server, 1)["views"][0]["lookat"]
    held, sent = [], []

    def hold_the_first(route):
        sent.append(route.request.post_data_json)
        if len(sent) == 1:
            held.append(route)
        else:
            route.continue_()

    page.route("**/api/view", hold_the_first)
    box = canvas_box(page)
    cx, cy = on_screen(box, W / 2, H / 2)
    page.mouse.move(cx, cy)
    page.mouse.down(button="right")
    page.mouse.move(cx + 10, cy)
    deadline = time.time() + 60
    while not held:  # the drag's first update, sent 120 ms after the first move
        assert time.time() < deadline, "the page sent no camera update while dragging"
        page.wait_for_timeout(50)
    for k in range(2, 7):
        page.mouse.move(cx + 10 * k, cy)
    page.mouse.up(button="right")
    # A page that sends the last camera at once would have sent it by now.
    page.wait_for_timeout(2000)
    assert len(sent) == 1, f"a second camera update went out before the first was answered: {sent}"
    with page.expect_response(lambda r: r.url.endswith("/api/view"), timeout=60000) as res:
        held[0].continue_()
    assert res.value.ok, res.value.status
    # 60 CSS pixels to the right in all: 0.6 rad.
    st, cam = camera_when(page, server, lambda c: abs(orbit_angle(look0, c) - 0.6) < 0.02)
    assert len(sent) == 2, sent
    for key in ("eye", "target"):
        assert np.allclose(sent[-1]["camera"][key], cam[key], atol=1e-4), (sent, cam)


def test_edits_reach_the_server_in_the_order_made(browser, start_server, demo_scene):
    """A Ctrl+Z pressed while the stroke before it is unanswered (held here before it
    reaches the server) waits for it: the page sends no undo meanwhile, and then the undo
    takes that stroke back (no stroke applied, one to redo). Sent at once, the undo could
    be applied first, undoing nothing, and the stroke would stay."""
    server = start_server(demo_scene, "--res", f"{W}x{H}", "--spp", "1", "--field", "texture:256")
    page = browser.new_page(viewport={"width": 900, "height": 400})
    page.goto(server.url)
    wait_canvas(page, server, 1)
    held, undos = [], []
    page.route("**/api/strokes", lambda route: held.append(route))
    page.on("request", lambda r: undos.append(r.url) if r.url.endswith("/api/undo") else None)
    drag(page, canvas_box(page), [(60, 40), (75, 45)], steps=1)
    deadline = time.time() + 60
    while not held:
        assert time.time() < deadline, "the page posted no stroke"
        page.wait_for_timeout(50)
    page.evaluate("() => document.activeElement && document.activeElement.blur()")
    page.keyboard.press("Control+z")
    # A page that sends the undo at once would have sent it by now.
    page.wait_for_timeout(2000)
    assert undos == [], "the undo went out before the stroke before it was answered"
    held[0].continue_()
    deadline = time.time() + 60
    while True:
        st = server.state()
        if len(undos) == 1 and st["applied"] == 0 and st["redo"] == 1:
            break
        assert time.time() < deadline, (undos, st["applied"], st["redo"])
        page.wait_for_timeout(50)
    assert len(st["strokes"]) == 0


def posted_stroke(page, action):
    """The JSON body of the stroke the page posts while `action` runs, once the server has
    answered it. Waiting for the answer, not only the request, matters: until then the
    server's generation may still be the one before the stroke, and a wait_canvas that read
    it would wait for a frame the page has already moved past."""
    with page.expect_response(
        lambda r: r.url.endswith("/api/strokes") and r.request.method == "POST", timeout=60000
    ) as res:
        action()
    assert res.value.ok, res.value.status
    return json.loads(res.value.request.post_data)


def test_canvas_fits_the_window_and_strokes_map_to_render_pixels(browser, start_server, demo_scene):
    """The canvas keeps one pixel per render pixel and is scaled by CSS to fit the window,
    keeping the aspect; a drag at CSS positions posts its points in render pixels, at two
    window sizes. The EV control re-encodes the frame server side (state's exposure, a new
    frame, brighter)."""
    server = start_server(demo_scene, "--res", f"{W}x{H}", "--spp", "1", "--field", "texture:256")
    page = browser.new_page(viewport={"width": 900, "height": 400})
    page.goto(server.url)
    wait_canvas(page, server, 1)
    scales = []
    for vw, vh in ((900, 400), (1500, 900)):
        page.set_viewport_size({"width": vw, "height": vh})
        # Until the page has refitted the canvas (its ResizeObserver), the box is the one of
        # the window before: the canvas fills the free space in one direction once fitted.
        page.wait_for_function("""() => {
            const f = document.getElementById('fit'), cs = getComputedStyle(f);
            const w = f.clientWidth - parseFloat(cs.paddingLeft) - parseFloat(cs.paddingRight);
            const h = f.clientHeight - parseFloat(cs.paddingTop) - parseFloat(cs.paddingBottom);
            const r = document.getElementById('view').getBoundingClientRect();
            return Math.abs(r.width - w) < 1 || Math.abs(r.height - h) < 1;
        }""")
        box = canvas_box(page)
        size = page.evaluate(
            "() => [document.getElementById('view').width, document.getElementById('view').height]"
        )
        assert size == [W, H]
        assert box["x"] >= 0 and box["y"] >= 0
        assert box["x"] + box["width"] <= vw and box["y"] + box["height"] <= vh
        scales.append(box["width"] / W)
        points = [(20.25, 30.5), (80.75, 44.25), (140.5, 60.0)]
        stroke = posted_stroke(page, lambda b=box, p=points: drag(page, b, p, steps=1))
        # Half a CSS pixel (1/scale render pixels each) of slack for the event positions.
        tol = 0.5 / scales[-1] + 0.01
        assert len(stroke["points"]) == len(points), stroke
        for (x, y), got in zip(points, stroke["points"]):
            assert abs(got[0] - x) <= tol and abs(got[1] - y) <= tol, (got, (x, y), tol)
    print(f"canvas scales {scales[0]:.2f} and {scales[1]:.2f} on screen")
    assert scales[0] > 2 and scales[1] > scales[0] * 1.3

    wait_canvas(page, server, 1)
    dark = canvas_pixels(page)
    page.evaluate("""() => { const e = document.getElementById('exposure');
                             e.value = '0.5'; e.dispatchEvent(new Event('input')); }""")
    wait_until(lambda: server.state()["exposure"] == 0.5)
    st = server.state()
    page.wait_for_function(
        "s => Number(document.getElementById('view').dataset.serial) >= s",
        arg=st["frame"]["serial"],
        timeout=60000,
    )
    bright = canvas_pixels(page)
    assert bright.mean() > dark.mean() + 20, (bright.mean(), dark.mean())


def test_tools_and_their_controls_come_from_the_state(browser, start_server, demo_scene):
    """#tool lists /api/state's tools, in order; each tool shows the controls of its keys
    (the light select only for tools that take a light); a curve stroke posts exactly the
    curve's keys with the width typed in. The page's polls after the first ask only for
    what changed (?since=)."""
    server = start_server(demo_scene, "--res", f"{W}x{H}", "--spp", "1", "--field", "texture:256")
    page = browser.new_page(viewport={"width": 900, "height": 400})
    polls = []
    page.on("request", lambda r: polls.append(r.url) if "/api/state" in r.url else None)
    page.goto(server.url)
    wait_canvas(page, server, 1)
    tools = server.state()["tools"]
    assert page.eval_on_selector_all("#tool option", "os => os.map(o => o.value)") == [
        t["name"] for t in tools
    ]
    assert "curve" in [t["name"] for t in tools]
    controls = set(
        page.eval_on_selector_all("#bar label[data-key]", "ls => ls.map(l => l.dataset.key)")
    )
    for t in tools:
        page.select_option("#tool", t["name"])
        shown = set(
            page.eval_on_selector_all(
                "#bar label[data-key]",
                "ls => ls.filter(l => l.offsetParent !== null).map(l => l.dataset.key)",
            )
        )
        want = controls & set(t["keys"])
        if not t["uses_light"]:
            want.discard("light")
        assert shown == want, (t["name"], shown)
    page.select_option("#tool", "curve")
    # The curve's radius follows its width (8 x width) until typed in, and the stamping
    # tools get their own radius back.
    assert page.input_value("#radius") == "24"
    page.fill("#width", "2")
    assert page.input_value("#radius") == "16"
    page.select_option("#tool", "highlight")
    assert page.input_value("#radius") == "20"
    page.select_option("#tool", "curve")
    page.fill("#width", "2")
    page.fill("#radius", "12")
    box = canvas_box(page)
    stroke = posted_stroke(page, lambda: drag(page, box, [(50, 40), (60, 44), (70, 42)], steps=2))
    assert sorted(stroke) == ["light", "points", "radius", "tool", "width"], stroke
    assert stroke["tool"] == "curve" and stroke["width"] == 2 and stroke["radius"] == 12
    assert stroke["light"] == "auto"
    deadline = time.time() + 60
    while len(polls) <= 3:  # the page polls every 100 ms; events arrive while Playwright waits
        assert time.time() < deadline, polls
        page.wait_for_timeout(50)
    assert "since=" not in polls[0]
    assert all("since=" in u for u in polls[1:]), polls


def test_the_stroke_list_shows_tool_light_and_residual(browser, start_server, demo_scene):
    """#strokes has one line per applied stroke: its tool, the light its report names, and a
    curve's residual_deg when the report carries it (here put into the second stroke's
    report on its way to the page: the engine's curve solve is not needed)."""
    server = start_server(demo_scene, "--res", f"{W}x{H}", "--spp", "1", "--field", "texture:256")
    comb = {"tool": "comb", "radius": 4, "points": [[60, 40], [75, 45]]}
    high = {"tool": "highlight", "light": 0, "radius": 4, "points": [[50, 40], [60, 44]]}
    for stroke in (comb, high):
        assert server.request("POST", "/api/strokes", stroke)[0] == 200
    light = server.state()["strokes"][1]["report"]["light"]
    page = browser.new_page(viewport={"width": 900, "height": 400})

    def add_residual(route):
        response = route.fetch()
        body = response.json()
        for s in body.get("strokes", [])[1:]:
            s["report"]["residual_deg"] = 1.234
        route.fulfill(response=response, json=body)

    page.route("**/api/state*", add_residual)
    page.goto(server.url)
    page.wait_for_function("() => document.querySelectorAll('#strokes li').length === 2")
    items = page.eval_on_selector_all("#strokes li", "ls => ls.map(l => l.textContent)")
    assert items == ["comb", f"highlight — {light} — residual 1.23°"], items
    assert server.request("POST", "/api/undo", {})[0] == 200
    page.wait_for_function("() => document.querySelectorAll('#strokes li').length === 1")

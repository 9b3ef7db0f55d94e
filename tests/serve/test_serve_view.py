"""The editor's view selector (docs/color.md): POST /api/view {"display_view": V} re-encodes the
shown frame (same generation and spp: no re-render) into exactly the PNG
`sculpt --render --view V` writes at the same exposure; /api/state lists the views; an
unknown view is a 400 that changes nothing; in the browser, the selector beside the EV."""

import numpy as np
import pytest
from png_reader import read_png  # tests/support: the suites' own PNG decoder
from test_serve_api import EXPOSURE, FIELD, H, W, empty_strokes, sculpt_render
from test_serve_browser import H as BH
from test_serve_browser import W as BW
from test_serve_browser import browser, canvas_pixels, wait_canvas, wait_until  # noqa: F401


@pytest.fixture
def server(start_server, demo_scene):
    return start_server(demo_scene, "--res", f"{W}x{H}", "--spp", "4", *FIELD)


def test_view_selector_reencodes_the_shown_frame_exactly(server, exe, demo_scene, tmp_path):
    st = server.wait_frame(4)
    assert st["display_view"] == "standard" and st["display_views"] == ["standard", "filmic", "agx"]
    for view in ("agx", "filmic"):
        status, data, _ = server.request("POST", "/api/view", {"display_view": view})
        assert status == 200 and data["generation"] == st["generation"], data
        st1 = server.state()
        assert st1["display_view"] == view and st1["frame"]["spp"] == 4
        status, png, _ = server.request("GET", "/api/frame.png")
        assert status == 200
        strokes = empty_strokes(tmp_path)
        expected = sculpt_render(exe, demo_scene, strokes, 4, tmp_path, extra=("--view", view))
        assert np.array_equal(read_png(png), expected), view
    for bad in ("aces", "ocio:Filmic", 3):
        status, data, _ = server.request("POST", "/api/view", {"display_view": bad, "exposure": 1})
        assert status == 400 and "display_view" in data["error"], (bad, data)
    st2 = server.state()
    assert st2["display_view"] == "filmic" and st2["exposure"] == EXPOSURE


def test_page_view_selector(browser, start_server, demo_scene):
    """In the page, the selector beside the EV lists /api/state's views and starts at the
    server's view; choosing agx posts it and the canvas shows the re-encoded frame, which
    is /api/frame.png's pixels."""
    server = start_server(demo_scene, "--res", f"{BW}x{BH}", "--spp", "1", *FIELD)
    page = browser.new_page(viewport={"width": 900, "height": 500})
    page.goto(server.url)
    wait_canvas(page, server, 1)
    options = page.evaluate(
        "() => Array.from(document.getElementById('display-view').options, o => o.value)"
    )
    assert options == ["standard", "filmic", "agx"]
    assert page.locator("#display-view").input_value() == "standard"
    # Beside the exposure control: the next label of the same toolbar.
    assert page.evaluate(
        "() => document.getElementById('exposure').parentElement.nextElementSibling"
        " === document.getElementById('display-view').parentElement"
    )
    standard = canvas_pixels(page)
    page.select_option("#display-view", "agx")
    wait_until(lambda: server.state()["display_view"] == "agx")
    st = server.state()
    page.wait_for_function(
        "s => Number(document.getElementById('view').dataset.serial) >= s",
        arg=st["frame"]["serial"],
        timeout=60000,
    )
    shown = canvas_pixels(page)
    status, png, _ = server.request("GET", "/api/frame.png")
    assert status == 200
    assert np.array_equal(shown, read_png(png)[..., :3].astype(np.float64))
    assert not np.array_equal(shown, standard)

"""The editor's view selector (docs/color.md): POST /api/view {"display_view": V} re-encodes the
shown frame (same generation and spp: no re-render) into exactly the PNG
`sculpt --render --view V` writes at the same exposure; /api/state lists the views; an
unknown view is a 400 that changes nothing; the page has the selector beside the EV."""

import numpy as np
import pytest
from png_reader import read_png  # tests/support: the suites' own PNG decoder
from test_serve_api import EXPOSURE, FIELD, H, W, empty_strokes, sculpt_render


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


def test_page_has_the_view_selector_beside_the_exposure(server):
    status, page, _ = server.request("GET", "/")
    text = page if isinstance(page, str) else page.decode()
    assert status == 200
    ev = text.index('id="exposure"')
    sel = text.index('id="display-view"')
    assert 0 < sel - ev < 300

"""pytest configuration for `microsculpt serve`: the demo scene, a running server, helpers.

The server fixture starts `microsculpt serve` on a free port (--port 0), reads the URL it
prints, and stops it with SIGTERM at the end (it must exit 0: a crash fails the test)."""

import json
import pathlib
import re
import subprocess
import sys
import threading
import time
import urllib.error
import urllib.request

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "support"))
from exe_fixture import ROOT, add_microsculpt_option, exe  # noqa: E402,F401 (fixture)


def pytest_addoption(parser):
    add_microsculpt_option(parser)
    parser.addoption(
        "--artefacts",
        default=str(ROOT / "build" / "tests" / "serve_artefacts"),
        help="folder for the test artefacts (page screenshots)",
    )


@pytest.fixture(scope="session")
def artefacts(request):
    path = pathlib.Path(request.config.getoption("--artefacts"))
    path.mkdir(parents=True, exist_ok=True)
    return path


@pytest.fixture(scope="session")
def demo_scene(exe, tmp_path_factory):
    """The built-in demo scene (sphere, disc, torus, studio environment), generated once;
    "before" is the demo's own PNG of it (32x18, 1 spp, the demo's exposure)."""
    out = tmp_path_factory.mktemp("demo")
    subprocess.run(
        [exe, "demo", "-o", str(out), "--res", "32x18", "--spp", "1"],
        check=True,
        capture_output=True,
        timeout=300,
    )
    scene = out / "scene"
    return {"gltf": scene / "demo.gltf", "env": scene / "studio.exr", "before": out / "before.png"}


class Server:
    def __init__(self, proc, url, out_dir):
        self.proc = proc
        self.url = url
        m = re.match(r"http://127\.0\.0\.1:(\d+)/\?token=([0-9a-f]{32})$", url)
        assert m, f"unexpected URL line {url!r}"
        self.port = int(m.group(1))
        self.token = m.group(2)
        self.base = f"http://127.0.0.1:{self.port}"
        self.origin = self.base
        self.out_dir = out_dir
        self.stderr_lines = []

    def request(self, method, path, body=None, headers=None, token=True):
        """(status, parsed JSON or bytes, headers) of one request with the token header."""
        h = {"Origin": self.origin} if method == "POST" else {}
        if token:
            h["X-Microsculpt-Token"] = self.token
        h.update(headers or {})
        data = (
            None
            if body is None
            else (body if isinstance(body, bytes) else json.dumps(body).encode())
        )
        req = urllib.request.Request(self.base + path, data=data, method=method, headers=h)
        try:
            # Generous: the suite runs in the sanitizer lane too, several times slower.
            with urllib.request.urlopen(req, timeout=180) as r:
                status, raw, rh = r.status, r.read(), r.headers
        except urllib.error.HTTPError as e:
            status, raw, rh = e.code, e.read(), e.headers
        if (rh.get("Content-Type") or "").startswith("application/json"):
            return status, json.loads(raw), rh
        return status, raw, rh

    def state(self):
        status, st, _ = self.request("GET", "/api/state")
        assert status == 200, st
        return st

    def wait_frame(self, spp=None, timeout=120):
        """The state once the frame of the current generation has `spp` samples (default:
        the last pass)."""
        deadline = time.time() + timeout
        while time.time() < deadline:
            st = self.state()
            want = spp or st["schedule"][-1]
            f = st.get("frame")
            if f and f["generation"] == st["generation"] and f["spp"] >= want:
                return st
            time.sleep(0.05)
        raise AssertionError(f"no {spp}-spp frame of generation {st['generation']} in time")


@pytest.fixture
def start_server(exe, tmp_path):
    servers = []

    def start(scene, *args, out_dir=None):
        out_dir = pathlib.Path(out_dir or tmp_path / "out")
        cmd = [
            exe,
            "serve",
            str(scene["gltf"]),
            "--env",
            str(scene["env"]),
            "--port",
            "0",
            "-o",
            str(out_dir),
            *args,
        ]
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        line = []
        reader = threading.Thread(target=lambda: line.append(proc.stdout.readline()))
        reader.start()
        reader.join(120)
        if not line or not line[0]:
            proc.kill()
            _, err = proc.communicate()
            pytest.fail(f"serve printed no URL; stderr: {err}")
        server = Server(proc, line[0].strip(), out_dir)
        # Drain stderr so the server never blocks on a full pipe.
        server.drain = threading.Thread(
            target=lambda: server.stderr_lines.extend(proc.stderr), daemon=True
        )
        server.drain.start()
        servers.append(server)
        return server

    yield start
    for s in servers:
        s.proc.terminate()
        try:
            code = s.proc.wait(30)
        except subprocess.TimeoutExpired:
            s.proc.kill()
            code = s.proc.wait()
        s.drain.join(30)  # the whole of stderr, up to the exit, for the message below
        assert code == 0, f"serve exited with {code}; stderr: {''.join(s.stderr_lines)}"

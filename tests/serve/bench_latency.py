"""Latency of `microsculpt serve` (not a test: prints figures; issue 11's targets are a first
frame within ~1 s and the re-rendered frame within 1 s of the mouse-up at 512² on a
100k-triangle mesh, 2 cores).

    python3 tests/serve/bench_latency.py [--microsculpt build/cli/microsculpt] [--res 512x512]
                                          [--field ""|vertex|texture:N] [--strokes 5]

Scene: a UV sphere of 100 000 triangles (brushed metal, KHR_materials_anisotropy) under the
demo's studio environment. Figures (wall clock, as the page sees them over HTTP):
  start-up        process start → URL printed (load, field set-up, BVH)
  first frame     URL printed → first frame published (1 spp)
  stroke          POST /api/strokes → its response (the brush applied)
  stroke→frame    POST start → first frame of the new field (the 1-spp pass)
and the server's own figure for the same span (ms_after_edit of that frame)."""

import argparse
import json
import math
import pathlib
import statistics
import subprocess
import sys
import tempfile
import time
import urllib.request

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[0] / "cli"))
from gltf_fixtures import write_gltf  # noqa: E402


def sphere(nu, nv):
    pos, nrm, uv, idx = [], [], [], []
    for j in range(nv + 1):
        th = math.pi * j / nv
        for i in range(nu + 1):
            ph = 2 * math.pi * i / nu
            p = (math.sin(th) * math.cos(ph), math.cos(th), math.sin(th) * math.sin(ph))
            pos.append(p)
            nrm.append(p)
            uv.append((i / nu, j / nv))
    for j in range(nv):
        for i in range(nu):
            a, b = j * (nu + 1) + i, (j + 1) * (nu + 1) + i
            idx += [a, b, a + 1, a + 1, b, b + 1]
    return pos, nrm, uv, idx


def brushed_sphere(path, nu, nv):
    """sphere(nu, nv) in brushed metal (KHR_materials_anisotropy), seen by the fixture's
    camera 'cam' from z = 4; returns the glTF's path."""
    material = {
        "pbrMetallicRoughness": {
            "baseColorFactor": [0.9, 0.9, 0.9, 1],
            "metallicFactor": 1,
            "roughnessFactor": 0.35,
        },
        "extensions": {"KHR_materials_anisotropy": {"anisotropyStrength": 0.8}},
    }
    return write_gltf(
        path, *sphere(nu, nv), material=material, extensions_used=["KHR_materials_anisotropy"]
    )


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--microsculpt", default=str(HERE.parents[1] / "build/cli/microsculpt"))
    ap.add_argument("--res", default="512x512")
    ap.add_argument("--field", default="")
    ap.add_argument("--strokes", type=int, default=5)
    a = ap.parse_args()
    w, h = map(int, a.res.split("x"))
    tmp = pathlib.Path(tempfile.mkdtemp(prefix="serve_bench_"))
    subprocess.run(
        [a.microsculpt, "demo", "-o", str(tmp / "demo"), "--res", "16x9", "--spp", "1"],
        check=True,
        capture_output=True,
    )
    env = tmp / "demo/scene/studio.exr"
    gltf = brushed_sphere(tmp / "sphere.gltf", 250, 200)
    cmd = [
        a.microsculpt,
        "serve",
        str(gltf),
        "--env",
        str(env),
        "--res",
        a.res,
        "--port",
        "0",
        "-o",
        str(tmp / "out"),
    ] + (["--field", a.field] if a.field else [])
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    url = proc.stdout.readline().strip()
    t_url = time.perf_counter()
    port, token = url.split(":")[2].split("/")[0], url.split("token=")[1]
    base = f"http://127.0.0.1:{port}"

    def call(path, body=None):
        req = urllib.request.Request(
            base + path,
            method="POST" if body is not None else "GET",
            data=None if body is None else json.dumps(body).encode(),
            headers={"X-Microsculpt-Token": token, "Origin": base},
        )
        with urllib.request.urlopen(req, timeout=120) as r:
            return json.loads(r.read())

    def wait_generation(g):
        while True:
            st = call("/api/state")
            f = st.get("frame")
            if f and f["generation"] >= g:
                return time.perf_counter(), f
            time.sleep(0.005)

    t_first, f0 = wait_generation(0)
    print(f"scene: 100000-triangle sphere, {a.res}, field {a.field or 'default'}")
    print(f"start-up      {1e3 * (t_url - t0):8.1f} ms")
    print(
        f"first frame   {1e3 * (t_first - t_url):8.1f} ms after the URL "
        f"(server: {f0['ms_after_edit']:.1f} ms, {f0['spp']} spp)"
    )
    applied, to_frame, server_side = [], [], []
    for k in range(a.strokes):
        y = h * (0.35 + 0.06 * k)
        stroke = {
            "tool": "highlight",
            "radius": 0.04 * w,
            "points": [[w * 0.3, y], [w * 0.45, y + 0.05 * h], [w * 0.6, y]],
        }
        ts = time.perf_counter()
        rep = call("/api/strokes", stroke)
        tr = time.perf_counter()
        tf, f = wait_generation(rep["generation"])
        applied.append(1e3 * (tr - ts))
        to_frame.append(1e3 * (tf - ts))
        server_side.append(f["ms_after_edit"])
        time.sleep(0.3)  # let it refine a little, as a painter pauses
    print(
        "per stroke (POST→response, POST→frame, server):",
        [f"{x:.0f}/{y:.0f}/{z:.0f}" for x, y, z in zip(applied, to_frame, server_side)],
    )
    med = statistics.median
    print(f"stroke        {med(applied):8.1f} ms median of {a.strokes} (POST → response)")
    print(
        f"stroke→frame  {med(to_frame):8.1f} ms median (POST → first frame of the new field; "
        f"server: {med(server_side):.1f} ms); max {max(to_frame):.1f} ms"
    )
    proc.terminate()
    proc.wait()


if __name__ == "__main__":
    main()

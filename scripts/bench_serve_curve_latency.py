"""Curve latency in the editor: `microsculpt serve` on a scene (the demo's by default),
three curve strokes posted one after the other through /api/strokes (each joins the run
of the ones before, so serve re-solves the whole run), and for each the time from the POST
to the first /api/state frame of the new generation. Prints one line per curve.

    python3 scripts/bench_serve_curve_latency.py build/cli/microsculpt \\
        scenes/demo/demo.gltf scenes/demo/studio.exr [--rounds N]

(`microsculpt demo --scene-dir scenes/demo` writes the demo scene.) The curves are the
README's and two more, at 512x288 (the 640x360 coordinates scaled), width 3, light 0."""

import argparse
import json
import re
import subprocess
import tempfile
import threading
import time
import urllib.request

CURVES_640 = [
    [[196, 150], [206, 162], [220, 170], [236, 170], [250, 162]],
    [[200, 200], [210, 190], [222, 185], [236, 190], [246, 200]],
    [[190, 175], [200, 180], [212, 182]],
]


def one_round(exe, gltf, env, threads):
    out = tempfile.mkdtemp(prefix="serve_latency_")
    cmd = [exe, "serve", gltf, "--port", "0", "-o", out, "--res", "512x288"]
    cmd += ["--threads", str(threads)] + (["--env", env] if env else [])
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        url = proc.stdout.readline().strip()
        threading.Thread(target=lambda: [None for _ in proc.stderr], daemon=True).start()
        m = re.match(r"http://127\.0\.0\.1:(\d+)/\?token=([0-9a-f]{32})$", url)
        if not m:
            raise SystemExit(f"serve printed no URL: {url!r}")
        base, token = f"http://127.0.0.1:{m.group(1)}", m.group(2)

        def req(method, path, body=None):
            headers = {"X-Microsculpt-Token": token}
            if method == "POST":
                headers["Origin"] = base
            data = None if body is None else json.dumps(body).encode()
            r = urllib.request.Request(base + path, data=data, headers=headers, method=method)
            with urllib.request.urlopen(r, timeout=120) as resp:
                return json.loads(resp.read())

        req("GET", "/api/state")
        s = 512 / 640
        for k, pts in enumerate(CURVES_640):
            stroke = {"tool": "curve", "light": 0, "width": 3}
            stroke["points"] = [[x * s, y * s] for x, y in pts]
            t0 = time.monotonic()
            rep = req("POST", "/api/strokes", stroke)
            posted = time.monotonic() - t0
            while True:
                frame = req("GET", "/api/state").get("frame")
                if frame and frame["generation"] >= rep["generation"]:
                    break
                time.sleep(0.01)
            print(
                f"curve {k + 1} (run of {k + 1}): POST {posted:.2f} s (solve "
                f"{rep.get('solve_seconds', 0):.2f} s, {rep.get('solve_iterations')} "
                f"iterations), first frame {time.monotonic() - t0:.2f} s after posting",
                flush=True,
            )
    finally:
        proc.terminate()
        proc.wait(30)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("exe")
    ap.add_argument("gltf")
    ap.add_argument("env", nargs="?", default="")
    ap.add_argument("--rounds", type=int, default=1)
    ap.add_argument("--threads", type=int, default=2)
    a = ap.parse_args()
    for _ in range(a.rounds):
        one_round(a.exe, a.gltf, a.env, a.threads)


if __name__ == "__main__":
    main()

"""Peak memory of `microsculpt serve`'s undo history (issue 22 item 4; not a test: prints
figures — tests/serve/test_serve_history.py holds the bound).

    python3 scripts/bench_serve_memory.py [--microsculpt build/cli/microsculpt ...]
                                          [--strokes 120] [--field texture:1024]

Scene: a UV sphere (64 x 48 quads, brushed metal, KHR_materials_anisotropy) under the
demo's studio environment, its field a 1024² texture field (`--field texture:1024`: 12 MiB
of texels). The server renders a 96x54 preview at 1 spp; N small strokes (radius 3, five
points, tools in turn: highlight, comb, smooth) are posted one after the other through
POST /api/strokes on the sphere. Figures per binary: the server's peak resident set
(VmHWM of /proc/PID/status) after its first frame and after the N strokes, its resident
set at the end (VmRSS), and how many strokes changed the field hash. Several
--microsculpt give one line each (e.g. main's build and a branch's), on the same scene.
`--scene demo` takes the demo scene instead (three meshes, each with its own field)."""

import argparse
import json
import pathlib
import subprocess
import sys
import tempfile
import threading
import time
import urllib.request

ROOT = pathlib.Path(__file__).resolve().parents[1]
RES = (96, 54)


def small_strokes(n):
    """n small strokes on the sphere of sphere_scene() in the 96x54 view, tools in turn."""
    tools = ["highlight", "comb", "smooth"]
    out = []
    for i in range(n):
        x = 36 + (i * 7) % 20
        y = 17 + (i * 5) % 18
        points = [[x + 1.2 * k, y + 0.8 * ((k * (i + 1)) % 3)] for k in range(5)]
        out.append({"tool": tools[i % len(tools)], "radius": 3, "points": points})
    return out


def demo_scene(exe, folder):
    """The demo scene written into `folder`: {"gltf": ..., "env": ...}."""
    r = subprocess.run(
        [exe, "demo", "-o", str(folder), "--res", "32x18", "--spp", "1"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    if r.returncode != 0:
        raise RuntimeError(f"microsculpt demo exited {r.returncode}:\n{r.stderr}")
    return {"gltf": folder / "scene" / "demo.gltf", "env": folder / "scene" / "studio.exr"}


def sphere_scene(exe, folder):
    """A unit UV sphere of brushed metal seen by the camera 'cam' from z = 4, under the
    demo's studio environment: {"gltf": ..., "env": ...}."""
    sys.path.insert(0, str(ROOT / "tests" / "cli"))  # gltf_fixtures, for bench_latency
    sys.path.insert(0, str(ROOT / "tests" / "serve"))
    from bench_latency import brushed_sphere

    env = demo_scene(exe, folder / "demo")["env"]
    gltf = brushed_sphere(folder / "sphere.gltf", 64, 48)
    return {"gltf": gltf, "env": env}


def status_kib(pid, key):
    """A /proc/PID/status figure in KiB (VmHWM: peak resident set; VmRSS: resident now)."""
    for line in pathlib.Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith(key + ":"):
            return int(line.split()[1])
    raise RuntimeError(f"no {key} in /proc/{pid}/status")


class Serve:
    """`microsculpt serve` on a free port; post() sends one JSON POST with the token."""

    def __init__(self, exe, scene, out_dir, field, threads=0):
        cmd = [exe, "serve", str(scene["gltf"]), "--env", str(scene["env"]), "--port", "0"]
        cmd += ["-o", str(out_dir), "--res", f"{RES[0]}x{RES[1]}", "--spp", "1"]
        cmd += ["--field", field, "--threads", str(threads)]
        self.proc = subprocess.Popen(
            cmd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True
        )
        line = []
        reader = threading.Thread(target=lambda: line.append(self.proc.stdout.readline()))
        reader.start()
        reader.join(300)
        if not line or not line[0].startswith("http://"):
            self.proc.kill()
            raise RuntimeError("serve printed no URL")
        url = line[0].strip()
        self.base = url.split("/?")[0]
        self.token = url.split("token=")[1]

    def request(self, method, path, body=None):
        h = {"X-Microsculpt-Token": self.token}
        if method == "POST":
            h["Origin"] = self.base
        data = None if body is None else json.dumps(body).encode()
        req = urllib.request.Request(self.base + path, data=data, method=method, headers=h)
        try:
            with urllib.request.urlopen(req, timeout=300) as r:
                return r.status, json.loads(r.read())
        except urllib.error.HTTPError as e:
            return e.code, json.loads(e.read())

    def stop(self):
        self.proc.terminate()
        try:
            return self.proc.wait(60)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            return self.proc.wait()


def measure(exe, scene, out_dir, strokes, field="texture:1024", threads=0):
    """{start_mib, peak_mib, rss_mib, changed, seconds, hashes} of one server run: the
    strokes posted in turn; hashes[k] is the field hash after k strokes."""
    server = Serve(exe, scene, out_dir, field, threads)
    try:
        status, st = server.request("GET", "/api/state")
        assert status == 200, st
        hashes = [st["field_hash"]]
        while "frame" not in st:  # the first frame: start-up done
            time.sleep(0.05)
            st = server.request("GET", "/api/state")[1]
        start = status_kib(server.proc.pid, "VmHWM")
        t0 = time.time()
        for s in strokes:
            status, rep = server.request("POST", "/api/strokes", s)
            if status != 200:
                raise RuntimeError(f"stroke {s} refused: {rep}")
            hashes.append(rep["field_hash"])
        seconds = time.time() - t0
        peak = status_kib(server.proc.pid, "VmHWM")
        rss = status_kib(server.proc.pid, "VmRSS")
    finally:
        code = server.stop()
    if code != 0:
        raise RuntimeError(f"serve exited with {code}")
    changed = sum(a != b for a, b in zip(hashes, hashes[1:]))
    return {
        "start_mib": start / 1024,
        "peak_mib": peak / 1024,
        "rss_mib": rss / 1024,
        "changed": changed,
        "seconds": seconds,
        "hashes": hashes,
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--microsculpt", action="append", help="binaries to measure (repeatable)")
    ap.add_argument("--strokes", type=int, default=120)
    ap.add_argument("--field", default="texture:1024")
    ap.add_argument("--scene", choices=["sphere", "demo"], default="sphere")
    ap.add_argument("--threads", type=int, default=0, help="serve's --threads (0: all cores)")
    args = ap.parse_args()
    exes = args.microsculpt or [str(ROOT / "build" / "cli" / "microsculpt")]
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        make = sphere_scene if args.scene == "sphere" else demo_scene
        scene = make(exes[0], tmp / "scene")
        strokes = small_strokes(args.strokes)
        print(
            f"{args.scene} scene, --field {args.field}, {RES[0]}x{RES[1]} at 1 spp, "
            f"--threads {args.threads}, {len(strokes)} strokes (radius 3)"
        )
        for i, exe in enumerate(exes):
            r = measure(exe, scene, tmp / f"out{i}", strokes, args.field, args.threads)
            print(
                f"{exe}: peak RSS {r['peak_mib']:.0f} MiB after the strokes "
                f"({r['start_mib']:.0f} MiB after the first frame, {r['rss_mib']:.0f} MiB resident "
                f"at the end); {r['changed']} strokes changed the field; "
                f"strokes took {r['seconds']:.1f} s"
            )
            sys.stdout.flush()


if __name__ == "__main__":
    main()

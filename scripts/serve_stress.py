"""The `serve` stress measurement of issue 20 (reliability): a measurement program, not a
test. It owns the concurrent-client run and its checks; the API it talks to is
cli/serve/server.cpp's (DESIGN §10), the way tests/serve/test_serve_api.py talks to it.

Usage:
    python3 scripts/serve_stress.py EXE [--clients 8] [--strokes 15] [--workdir DIR]

What it does:
1. Writes the demo scene (`EXE demo -o WORK/demo --res 32x18 --spp 1`) and starts
   `EXE serve WORK/demo/scene/demo.gltf --env .../studio.exr -o WORK/dir --port 0
   --res 96x54 --spp 4 --field texture:256`, reading the URL (port and token) it prints.
2. Runs N concurrent loopback clients (threads, one keep-alive http.client connection
   each, started together on a barrier); each posts M strokes to POST /api/strokes. Every
   stroke is tagged by its first point [10 + 6·client, 8 + 2·k] (k = the client's stroke
   number), so that each one can be found again.
3. Checks that no stroke was lost: GET /api/strokes.json holds exactly N·M strokes, each
   tag exactly once, each stroke as posted; /api/state counts N·M; then saves once
   (POST /api/save {"dir": "stress"}) and checks that DIR/stress/strokes.json holds them all.
4. Makes a symbolic link DIR/escape -> WORK/outside (a folder outside DIR) and asks to save
   through it ({"dir": "escape"} and {"dir": "escape/sub"}): each must be refused (4xx with
   an error message) and nothing may appear in WORK/outside.
5. Stops the server with SIGTERM: it must exit 0.

Prints the figures (strokes/s over the concurrent phase, p50/p95/max latency of a stroke
request) and one PASS/FAIL line per check; exits 1 on any failure.
"""

import argparse
import http.client
import json
import os
import pathlib
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time

W, H = 96, 54


class Server:
    def __init__(self, exe, scene, env, out_dir):
        cmd = [exe, "serve", str(scene), "--env", str(env), "-o", str(out_dir), "--port", "0"]
        cmd += ["--res", f"{W}x{H}", "--spp", "4", "--field", "texture:256"]
        self.proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        line = []
        reader = threading.Thread(target=lambda: line.append(self.proc.stdout.readline()))
        reader.start()
        reader.join(180)
        m = re.match(r"http://127\.0\.0\.1:(\d+)/\?token=([0-9a-f]+)$", (line or [""])[0].strip())
        if not m:
            self.proc.kill()
            _, err = self.proc.communicate()
            sys.exit(f"serve_stress: serve printed no URL; stderr: {err}")
        self.port, self.token = int(m.group(1)), m.group(2)
        self.stderr = []
        threading.Thread(target=lambda: self.stderr.extend(self.proc.stderr), daemon=True).start()

    def connect(self):
        return http.client.HTTPConnection("127.0.0.1", self.port, timeout=300)

    def request(self, conn, method, path, body=None):
        """(status, parsed JSON or text) of one request on connection `conn`."""
        headers = {"X-Microsculpt-Token": self.token}
        data = None
        if method == "POST":
            headers["Origin"] = f"http://127.0.0.1:{self.port}"
            headers["Content-Type"] = "application/json"
            data = json.dumps(body if body is not None else {})
        conn.request(method, path, body=data, headers=headers)
        r = conn.getresponse()
        raw = r.read().decode()
        try:
            return r.status, json.loads(raw)
        except ValueError:
            return r.status, raw

    def stop(self):
        self.proc.send_signal(signal.SIGTERM)
        try:
            return self.proc.wait(60)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            return self.proc.wait()


def stroke_of(client, k):
    x, y = 10 + 6 * client, 8 + 2 * k
    tool = "highlight" if (client + k) % 2 == 0 else "comb"
    return {"tool": tool, "radius": 3, "points": [[x, y], [x + 2, y + 1], [x + 4, y]]}


def tag(stroke):
    return tuple(stroke["points"][0])


def percentile(values, q):
    s = sorted(values)
    return s[min(len(s) - 1, int(round(q * (len(s) - 1))))] if s else float("nan")


def all_strokes(doc):
    return [s for v in doc.get("views", []) for s in v.get("strokes", [])]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("exe")
    ap.add_argument("--clients", type=int, default=8)
    ap.add_argument("--strokes", type=int, default=15, help="strokes per client")
    ap.add_argument("--workdir", help="working folder (default: a temporary one, removed)")
    a = ap.parse_args()
    if not (1 <= a.clients <= 14 and 1 <= a.strokes <= 23):
        sys.exit("serve_stress: at most 14 clients and 23 strokes each (tags fit the view)")
    exe = str(pathlib.Path(a.exe).resolve())
    work = pathlib.Path(a.workdir or tempfile.mkdtemp(prefix="serve_stress_")).resolve()
    work.mkdir(parents=True, exist_ok=True)
    failures = []

    def check(ok, what, detail=""):
        print(("PASS " if ok else "FAIL ") + what + ("" if ok or not detail else f": {detail}"))
        if not ok:
            failures.append(what)
        return ok

    demo = work / "demo"
    r = subprocess.run(
        [exe, "demo", "-o", str(demo), "--res", "32x18", "--spp", "1"],
        capture_output=True,
        text=True,
        timeout=600,
    )
    if r.returncode != 0:
        sys.exit(f"serve_stress: demo failed: {r.stderr.strip()}")
    out_dir, outside = work / "dir", work / "outside"
    for d in (out_dir, outside):
        shutil.rmtree(d, ignore_errors=True)
    outside.mkdir()
    t_start = time.monotonic()
    srv = Server(exe, demo / "scene" / "demo.gltf", demo / "scene" / "studio.exr", out_dir)
    print(f"serve started in {time.monotonic() - t_start:.1f} s on port {srv.port}")

    n, m = a.clients, a.strokes
    latencies, errors = [], []
    lock = threading.Lock()
    barrier = threading.Barrier(n + 1)

    def client(c):
        conn = srv.connect()
        barrier.wait()
        for k in range(m):
            t0 = time.monotonic()
            try:
                status, data = srv.request(conn, "POST", "/api/strokes", stroke_of(c, k))
            except (OSError, http.client.HTTPException) as e:
                status, data = None, repr(e)
                conn.close()
                conn = srv.connect()
            dt = time.monotonic() - t0
            with lock:
                latencies.append(dt)
                if status != 200:
                    errors.append((c, k, status, data))
        conn.close()

    threads = [threading.Thread(target=client, args=(c,)) for c in range(n)]
    for t in threads:
        t.start()
    barrier.wait()
    t0 = time.monotonic()
    for t in threads:
        t.join()
    wall = time.monotonic() - t0
    total = n * m
    print(
        f"{n} clients x {m} strokes = {total} strokes in {wall:.2f} s: "
        f"{total / wall:.2f} strokes/s; latency p50 {1e3 * percentile(latencies, 0.5):.0f} ms, "
        f"p95 {1e3 * percentile(latencies, 0.95):.0f} ms, max {1e3 * max(latencies):.0f} ms"
    )
    check(not errors, f"all {total} stroke requests answered 200", f"{len(errors)}: {errors[:3]}")

    conn = srv.connect()
    expected = {tag(stroke_of(c, k)): stroke_of(c, k) for c in range(n) for k in range(m)}

    def holds_all(strokes, where):
        tags = [tag(s) for s in strokes]
        check(len(strokes) == total, f"{where} has {total} strokes", f"it has {len(strokes)}")
        missing = sorted(set(expected) - set(tags))
        dup = sorted({t for t in tags if tags.count(t) > 1})
        check(
            not missing and not dup,
            f"{where}: every client's strokes once",
            f"missing {missing[:5]}, duplicated {dup[:5]}",
        )
        changed = [s for s in strokes if tag(s) in expected and s != expected[tag(s)]]
        check(not changed, f"{where}: strokes as posted", f"{changed[:2]}")

    status, doc = srv.request(conn, "GET", "/api/strokes.json")
    check(status == 200 and isinstance(doc, dict), "GET /api/strokes.json", f"{status} {doc}")
    if isinstance(doc, dict):
        holds_all(all_strokes(doc), "/api/strokes.json")
    status, st = srv.request(conn, "GET", "/api/state")
    count = len(st.get("strokes", [])) if isinstance(st, dict) else None
    check(status == 200 and count == total, f"/api/state counts {total} strokes", f"{count}")

    status, saved = srv.request(conn, "POST", "/api/save", {"dir": "stress"})
    saved_file = out_dir / "stress" / "strokes.json"
    if check(status == 200 and saved_file.is_file(), "save into DIR/stress", f"{status} {saved}"):
        holds_all(all_strokes(json.loads(saved_file.read_text())), "DIR/stress/strokes.json")

    os.symlink(outside, out_dir / "escape")
    for d in ("escape", "escape/sub"):
        status, data = srv.request(conn, "POST", "/api/save", {"dir": d})
        message = data.get("error", "") if isinstance(data, dict) else ""
        check(
            400 <= (status or 0) < 500 and "outside" in message,
            f"save through the symlink {d!r} out of DIR refused",
            f"{status} {data}",
        )
        print(f"     ({status}: {message})")
    left = sorted(str(p.relative_to(outside)) for p in outside.rglob("*"))
    check(not left, "nothing written outside DIR", f"{left}")
    conn.close()

    code = srv.stop()
    check(code == 0, "serve exits 0 on SIGTERM", f"exit {code}; {''.join(srv.stderr)[-500:]}")
    if not a.workdir:
        shutil.rmtree(work, ignore_errors=True)
    print("serve_stress: " + ("PASS" if not failures else f"FAIL ({len(failures)} checks)"))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())

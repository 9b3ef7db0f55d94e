#!/usr/bin/env python3
"""Hashes of what microsculpt writes, to show that a change keeps every output bit for bit.

    python3 scripts/output_hashes.py BUILD_DIR OUT_DIR [--inputs DIR] [--quick]

Runs the CLI of BUILD_DIR (BUILD_DIR/cli/microsculpt) and its Python module
(BUILD_DIR/bindings) on a fixed set of jobs — the demo, renders of the demo scene and of
the shared assets (every AOV, crops, both samplers, the three environment strategies),
sculpts with a stroke file that uses every tool on vertex and texture fields, bakes in
every encoding (UDIM, --gltf), `info`, the Python entry points (apply_strokes, render,
bake, save, pickle) and an editor session (serve: strokes, undo, redo, save) — and writes
OUT_DIR/hashes.txt: one line "sha256  job/file" per output file (stdout of `info` and of
`sculpt` included; lines with timings are dropped). Two builds give the same hashes.txt
exactly when their outputs are byte-identical: `diff A/hashes.txt B/hashes.txt`.
The stroke files and the derived inputs are written once into --inputs (default
OUT_DIR/../inputs) and reused, so both runs read the same files. Needs ../shared/data.
--quick leaves out the slow jobs (the 640x360 demo and the serve session).
"""

import argparse
import hashlib
import json
import os
import pathlib
import re
import shutil
import subprocess
import sys
import time
import urllib.request

ROOT = pathlib.Path(__file__).resolve().parents[1]
DATA = ROOT.parent / "shared" / "data"
ENV = DATA / "env" / "studio_small_03_1k.hdr"
ASSETS = {
    "disc": DATA / "gltf/AnisotropyDiscTest/AnisotropyDiscTest.glb",
    "rotation": DATA / "gltf/AnisotropyRotationTest/AnisotropyRotationTest.glb",
    "strength": DATA / "gltf/AnisotropyStrengthTest/AnisotropyStrengthTest.glb",
    "normal": DATA / "gltf/NormalTangentTest/NormalTangentTest.glb",
    "sphere": DATA / "gltf/Sphere/sphere.gltf",
}
# Wall times in what the commands print: replaced, the rest of the line is kept.
TIMING = re.compile(r"\d+(\.\d+)?(e[-+]?\d+)?\s*(ms|s|Mrays/s|Msamples/s|tiles/s)\b")


def sha(path):
    return hashlib.sha256(pathlib.Path(path).read_bytes()).hexdigest()


class Runner:
    def __init__(self, build, out):
        self.exe = str(pathlib.Path(build, "cli", "microsculpt").resolve())
        self.build = pathlib.Path(build).resolve()
        self.out = out
        self.lines = []
        self.calls = 0

    def run(self, job, args, keep_stdout=False):
        d = self.out / job
        d.mkdir(parents=True, exist_ok=True)
        args = [a.replace("@", str(d) + "/") if isinstance(a, str) else a for a in args]
        p = subprocess.run([self.exe, *args], capture_output=True, text=True, cwd=d)
        if p.returncode != 0:
            sys.exit(f"{job}: exit {p.returncode}\n{p.stderr}")
        if keep_stdout:
            self.calls += 1
            text = TIMING.sub("<time>", p.stdout).replace(str(d) + "/", "@")
            (d / f"stdout{self.calls}.txt").write_text(text)
        return p

    def python(self, job, code):
        d = self.out / job
        d.mkdir(parents=True, exist_ok=True)
        env = dict(os.environ, PYTHONPATH=str(self.build / "bindings"))
        p = subprocess.run(
            [sys.executable, "-c", code], capture_output=True, text=True, cwd=d, env=env
        )
        if p.returncode != 0:
            sys.exit(f"{job}: exit {p.returncode}\n{p.stderr}")

    def collect(self):
        for path in sorted(self.out.rglob("*")):
            if path.is_file() and path.name != "hashes.txt":
                self.lines.append(f"{sha(path)}  {path.relative_to(self.out)}")
        (self.out / "hashes.txt").write_text("\n".join(self.lines) + "\n")


def stroke_file(width, height, views):
    return {
        "microsculpt_strokes": 1,
        "views": [
            {"name": f"v{i}", "camera": cam, "width": width, "height": height, "strokes": s}
            for i, (cam, s) in enumerate(views)
        ],
    }


def every_tool(w, h):
    """Strokes of every §5 tool across the middle of a w x h view."""
    cx, cy = w / 2, h / 2
    line = [[cx - 0.3 * w, cy - 0.05 * h], [cx, cy + 0.05 * h, 0.7], [cx + 0.3 * w, cy]]
    up = [[cx - 0.1 * w, cy - 0.3 * h], [cx + 0.05 * w, cy + 0.3 * h]]
    return [
        {"tool": "highlight", "light": "auto", "radius": 0.08 * w, "points": line},
        {"tool": "comb", "radius": 0.06 * w, "hardness": 0.6, "points": up},
        {
            "tool": "highlight",
            "light": 0,
            "radius": 0.05 * w,
            "strength": 0.8,
            "points": [[cx, cy - 0.2 * h], [cx + 0.1 * w, cy - 0.1 * h]],
        },
        {"tool": "smooth", "radius": 0.1 * w, "points": [[cx, cy]]},
        {
            "tool": "suppress",
            "light": "brightest",
            "radius": 0.05 * w,
            "points": [[cx - 0.2 * w, cy + 0.2 * h], [cx - 0.1 * w, cy + 0.25 * h]],
        },
        {
            "tool": "highlight",
            "light": "auto_each",
            "radius": 0.04 * w,
            "points": [
                [cx + 0.2 * w, cy + 0.2 * h],
                [cx + 0.25 * w, cy + 0.1 * h],
                [cx + 0.28 * w, cy - 0.1 * h],
            ],
        },
        {
            "tool": "highlight",
            "light": {"direction": [0.3, 1, 0.2]},
            "radius": 0.05 * w,
            "points": [[cx - 0.25 * w, cy - 0.25 * h], [cx - 0.2 * w, cy - 0.15 * h]],
        },
        {
            "tool": "strength",
            "value": 0.4,
            "radius": 0.05 * w,
            "points": [[cx + 0.1 * w, cy + 0.1 * h]],
        },
        {"tool": "erase", "radius": 0.04 * w, "points": [[cx - 0.05 * w, cy]]},
    ]


def make_inputs(r, inputs):
    """Stroke files framing each asset (from `info`'s bounds) and the demo scene."""
    inputs.mkdir(parents=True, exist_ok=True)
    if (inputs / "done").exists():
        return
    r.run("_inputs_demo", ["demo", "-o", str(inputs / "demo"), "--res", "32x18", "--spp", "1"])
    shutil.rmtree(r.out / "_inputs_demo")
    for name, path in ASSETS.items():
        p = subprocess.run([r.exe, "info", str(path)], capture_output=True, text=True, check=True)
        m = re.search(r"bounds \[([^\]]+)\] . \[([^\]]+)\]", p.stdout)
        if not m:
            sys.exit(f"info {path}: no bounds in\n{p.stdout}")
        lo = [float(v) for v in m.group(1).split()]
        hi = [float(v) for v in m.group(2).split()]
        c = [(a + b) / 2 for a, b in zip(lo, hi)]
        rad = max(1e-3, 0.5 * sum((b - a) ** 2 for a, b in zip(lo, hi)) ** 0.5)
        front = {
            "eye": [c[0], c[1] + 0.3 * rad, c[2] + 3.0 * rad],
            "target": c,
            "up": [0, 1, 0],
            "yfov_deg": 40,
        }
        side = {
            "eye": [c[0] + 2.2 * rad, c[1] + 0.5 * rad, c[2] + 2.0 * rad],
            "target": c,
            "up": [0, 1, 0],
            "yfov_deg": 40,
        }
        doc = stroke_file(96, 96, [(front, every_tool(96, 96)), (side, every_tool(96, 96)[:3])])
        (inputs / f"{name}.strokes.json").write_text(json.dumps(doc, indent=1))
        (inputs / f"{name}.lookat").write_text(
            f"{front['eye'][0]},{front['eye'][1]},{front['eye'][2]}:{c[0]},{c[1]},{c[2]}"
        )
    (inputs / "done").write_text("")


def jobs(r, inputs, quick):
    demo = inputs / "demo" / "scene"
    gltf, env = str(demo / "demo.gltf"), str(demo / "studio.exr")
    if not quick:
        r.run("demo", ["demo", "-o", "@out", "--threads", "2"], keep_stdout=True)
    # Renders of the demo scene: AOVs, crops, samplers, strategies, depth, seed.
    base = ["render", gltf, "--env", env, "--res", "96x54", "--spp", "8"]
    r.run("render", base + ["--aov", "all", "-o", "@all.exr"])
    r.run("render", base + ["--crop", "10,5,70,40", "--aov", "albedo,id", "-o", "@crop.exr"])
    r.run("render", base + ["--sampler", "independent", "--seed", "7", "-o", "@indep.exr"])
    for s in ("light", "bsdf"):
        r.run("render", base + ["--env-strategy", s, "-o", f"@{s}.exr"])
    r.run("render", base + ["--max-depth", "2", "--threads", "1", "-o", "@depth2.exr"])
    r.run(
        "render",
        base
        + [
            "--light",
            "point:1,3,2:20,20,20",
            "--light",
            "spot:0,3,0:0,-1,0:20,30",
            "--light",
            "dir:0.3,1,0.2:2,2,2",
            "--exposure",
            "-1",
            "-o",
            "@lights.png",
        ],
    )
    r.run(
        "render",
        [
            "render",
            gltf,
            "--res",
            "64x36",
            "--spp",
            "4",
            "--env",
            env,
            "--env-rotate",
            "90",
            "--env-intensity",
            "0.5",
            "--env-mis-compensation",
            "--aov",
            "field_lines",
            "--field-spacing",
            "8",
            "-o",
            "@fl.exr",
        ],
    )
    r.run("info", ["info", gltf], keep_stdout=True)
    # The shared assets: info, render, sculpt (vertex and texture fields), bake.
    for name, path in ASSETS.items():
        job = f"asset_{name}"
        strokes = str(inputs / f"{name}.strokes.json")
        lookat = (inputs / f"{name}.lookat").read_text()
        r.run(job, ["info", str(path)], keep_stdout=True)
        r.run(
            job,
            [
                "render",
                str(path),
                "--env",
                str(ENV),
                "--res",
                "64x64",
                "--spp",
                "8",
                "--lookat",
                lookat,
                "--aov",
                "all",
                "-o",
                "@render.exr",
            ],
        )
        for field in ("vertex", "") + (("texture:256",) if name == "sphere" else ()):
            tag = field.replace(":", "") or "default"
            args = [
                "sculpt",
                str(path),
                "--strokes",
                strokes,
                "--env",
                str(ENV),
                "--light",
                "point:1,3,2:20,20,20",
                "-o",
                f"@{tag}/edited.gltf",
                "--render",
                f"@{tag}/edited.exr",
                "--spp",
                "4",
                "-v",
            ]
            if field:
                args += ["--field", field]
            (r.out / job / tag).mkdir(parents=True, exist_ok=True)
            r.run(job, args, keep_stdout=True)
        edited = str(r.out / job / "default" / "edited.gltf")
        for enc in ("khr", "rotation", "object"):
            r.run(
                job, ["bake", edited, "--size", "128", "--encoding", enc, "-o", f"@bake_{enc}.exr"]
            )
        r.run(
            job,
            [
                "bake",
                str(path),
                "--size",
                "96",
                "--grooves",
                "--padding",
                "4",
                "--supersample",
                "3",
                "--material-rotation",
                "--png-bits",
                "8",
                "-o",
                "@bake_orig.png",
            ],
        )
        r.run(
            job,
            ["bake", edited, "--size", "64", "--udim", "-o", "@udim.png", "--gltf", "@baked.gltf"],
        )
    # Python entry points.
    r.python(
        "python",
        f"""
import pickle, hashlib, numpy as np, microsculpt as ms
scene = ms.Scene.load({str(ASSETS["sphere"])!r})
scene.environment = ms.Environment({str(ENV)!r})
scene.lights.append(ms.parse_light_spec("point:1,3,2:20,20,20"))
doc = {(inputs / "sphere.strokes.json").read_text()!r}
import json
rep = ms.apply_strokes(scene, json.loads(doc), field="texture", field_size=128)
summaries = [s["summary"].rsplit(" (", 1)[0] for s in rep["strokes"]]
open("report.txt", "w").write("\\n".join(summaries))
img = ms.render(scene, width=48, height=48, spp=4, aovs=["all"])
for k in sorted(img): np.save(k + ".npy", np.ascontiguousarray(img[k]))
np.save("bake.npy", ms.bake(scene, 0, size=64, encoding="khr"))
scene.save("saved.gltf")
s2 = pickle.loads(pickle.dumps(scene))
np.save("render_pickled.npy", ms.render(s2, width=32, height=32, spp=2))
p = ms.PreparedScene(scene)
np.save("render_prepared_crop.npy", ms.render(p, width=48, height=48, spp=4, crop=(8, 8, 40, 30)))
v = ms.Scene.load({str(ASSETS["disc"])!r})
v.environment = scene.environment
v.lights.append(ms.parse_light_spec("point:1,3,2:20,20,20"))
ms.apply_strokes(v, {str(inputs / "disc.strokes.json")!r}, field="vertex")
np.save("disc_dirs.npy", np.concatenate([m.direction for m in v.meshes]))
""",
    )
    if not quick:
        serve(r, gltf, env)


def serve(r, gltf, env):
    d = r.out / "serve"
    d.mkdir(parents=True, exist_ok=True)
    proc = subprocess.Popen(
        [
            r.exe,
            "serve",
            gltf,
            "--env",
            env,
            "--port",
            "0",
            "--res",
            "64x36",
            "--spp",
            "4",
            "-o",
            str(d / "out"),
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        text=True,
    )
    try:
        url = proc.stdout.readline().strip()
        m = re.match(r"http://127\.0\.0\.1:(\d+)/\?token=([0-9a-f]+)$", url)
        base, token = f"http://127.0.0.1:{m.group(1)}", m.group(2)

        def post(path, body):
            req = urllib.request.Request(
                base + path,
                data=json.dumps(body).encode(),
                method="POST",
                headers={
                    "Origin": base,
                    "X-Microsculpt-Token": token,
                    "Content-Type": "application/json",
                },
            )
            with urllib.request.urlopen(req, timeout=120) as f:
                return json.loads(f.read())

        hashes = []
        for s in every_tool(64, 36)[:4]:
            hashes.append(post("/api/strokes", s)["field_hash"])
        post("/api/undo", {})
        post("/api/redo", {})
        post(
            "/api/view",
            {
                "camera": {
                    "eye": [0.5, 1, 3],
                    "target": [0, 0.3, 0],
                    "up": [0, 1, 0],
                    "yfov_deg": 35,
                }
            },
        )
        hashes.append(post("/api/strokes", every_tool(64, 36)[1])["field_hash"])
        hashes.append(post("/api/save", {})["field_hash"])
        (d / "field_hashes.txt").write_text("\n".join(hashes) + "\n")
    finally:
        proc.terminate()
        proc.wait(30)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("build")
    ap.add_argument("out")
    ap.add_argument("--inputs")
    ap.add_argument("--quick", action="store_true")
    a = ap.parse_args()
    if not DATA.is_dir():
        sys.exit(f"{DATA}: missing (the shared assets are needed)")
    out = pathlib.Path(a.out).resolve()
    if out.exists():
        shutil.rmtree(out)
    out.mkdir(parents=True)
    inputs = pathlib.Path(a.inputs).resolve() if a.inputs else out.parent / "inputs"
    r = Runner(a.build, out)
    make_inputs(r, inputs)
    t0 = time.time()
    jobs(r, inputs, a.quick)
    r.collect()
    print(f"{len(r.lines)} files hashed into {out / 'hashes.txt'} in {time.time() - t0:.0f} s")


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Start-up time of the `microsculpt` executable against `python3 -S -c pass` (issue 22).

    python3 scripts/bench_startup.py [--microsculpt build/cli/microsculpt] [--scene PATH]
                                     [-n 30]

Runs, N times and alternated within each round (so that load on the machine hits all
three alike): `python3 -S -c pass`, `microsculpt --version` and `microsculpt info SCENE`.
Prints the median wall time of each (ms, from fork to exit) and the ratios of the two
microsculpt calls to Python's, with the issue's targets (1.5x and 2.5x), and the number of
shared libraries each call maps (LD_DEBUG=files). SCENE defaults to scenes/demo/demo.gltf,
written first with `microsculpt demo --scene-dir` into a temporary folder when absent.
Each round also renders SCENE at 8x8, 1 spp, once written as PNG and once as EXR; with
`--baseline EXE` (e.g. main's build) the same calls of EXE run in the same rounds,
alternated, and the PNG and EXR render times of both are printed with their ratio.
"""

import argparse
import os
import pathlib
import re
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
TARGETS = {"--version": 1.5, "info": 2.5}


def wall_ms(cmd):
    start = time.perf_counter()
    run = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    elapsed = (time.perf_counter() - start) * 1000.0
    if run.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed: {run.stderr.decode(errors='replace')[-500:]}")
    return elapsed


def library_count(cmd):
    env = dict(os.environ, LD_DEBUG="files")
    run = subprocess.run(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    text = run.stderr.decode(errors="replace")
    pattern = r"\bfile=(\S+) \[\d+\];\s+(?:needed|dynamically loaded) by"
    return len({os.path.basename(m) for m in re.findall(pattern, text)})


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--microsculpt", default=str(ROOT / "build" / "cli" / "microsculpt"))
    ap.add_argument("--scene", default=None, help="glTF for `info` (default: the demo scene)")
    ap.add_argument("-n", type=int, default=30, help="rounds (default 30)")
    ap.add_argument("--baseline", default=None, help="a second microsculpt to compare renders")
    args = ap.parse_args()
    exe = args.microsculpt
    if not os.access(exe, os.X_OK):
        sys.exit(f"{exe}: not an executable (build first: scripts/build.sh)")

    with tempfile.TemporaryDirectory(prefix="bench_startup_") as tmp:
        scene = args.scene
        if scene is None:
            scene = ROOT / "scenes" / "demo" / "demo.gltf"
            if not scene.exists():
                scene = pathlib.Path(tmp) / "demo" / "demo.gltf"
                out = pathlib.Path(tmp) / "out"
                demo = [exe, "demo", "--scene-dir", str(scene.parent), "-o", str(out)]
                demo += ["--spp", "1", "--res", "32x18"]
                subprocess.run(demo, check=True, stdout=subprocess.DEVNULL)
        commands = {
            "python3 -S -c pass": [sys.executable, "-S", "-c", "pass"],
            "--version": [exe, "--version"],
            "info": [exe, "info", str(scene)],
        }
        renders = {"": exe} if not args.baseline else {"": exe, " (baseline)": args.baseline}
        for tag, binary in renders.items():
            for ext in ("png", "exr"):
                out = str(pathlib.Path(tmp) / f"r{len(tag)}.{ext}")
                render = [binary, "render", str(scene), "-o", out, "--res", "8x8", "--spp", "1"]
                commands[f"render {ext}{tag}"] = render
        times = {name: [] for name in commands}
        for cmd in commands.values():  # one warm-up each (page cache)
            wall_ms(cmd)
        for _ in range(args.n):
            for name, cmd in commands.items():
                times[name].append(wall_ms(cmd))
        libs = {name: library_count(cmd) for name, cmd in commands.items()}

    median = {name: statistics.median(v) for name, v in times.items()}
    base = median["python3 -S -c pass"]
    print(f"start-up, {args.n} alternated rounds, median wall time (info of {scene}):")
    for name in commands:
        line = f"  {name:<20} {median[name]:8.1f} ms   {libs[name]:4d} libraries"
        if name in TARGETS:
            ratio = median[name] / base
            ok = "ok" if ratio <= TARGETS[name] else "ABOVE TARGET"
            line += f"   {ratio:5.2f}x python (target {TARGETS[name]}x: {ok})"
        print(line)
    if args.baseline:
        for ext in ("png", "exr"):
            now, before = median[f"render {ext}"], median[f"render {ext} (baseline)"]
            speed = before / now
            print(f"  render {ext}: {now:.1f} ms vs baseline {before:.1f} ms ({speed:.1f}x faster)")


if __name__ == "__main__":
    main()

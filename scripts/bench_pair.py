#!/usr/bin/env python3
"""Paired before/after timing of two microsculpt executables on one render (not CI).

    python3 scripts/bench_pair.py OLD_EXE NEW_EXE [--reps 7] [--old-env K=V] [--new-env K=V] \\
        -- SCENE.gltf --env MAP --res 256x256 --spp 32 [--threads 1]

Runs `EXE render ARGS -o <tmp>.exr --stats` with the old and the new executable
alternately, REPS times each, reads the tracing seconds from --stats, and prints every
pair's ratio and the ratio of the medians. On a shared machine two consecutive runs of one
binary can differ by tens of percent; alternating the binaries exposes both to the same
disturbances, and the median of the pairs is the figure to quote (docs/performance.md).
Also checks that both images are byte-identical or reports that they differ (a change
meant to keep the bits must show "identical").

--old-env / --new-env (repeatable) add a variable to one side's environment only: the same
executable twice with `--old-env MICROSCULPT_SIMD=sse2` times the SSE2 lanes against the
default (AVX2 where the CPU has it).
"""

import argparse
import os
import pathlib
import re
import statistics
import subprocess
import sys
import tempfile


def tracing_seconds(exe, args, out, env):
    r = subprocess.run(
        [exe, "render", *args, "-o", str(out), "--stats"], capture_output=True, text=True, env=env
    )
    if r.returncode != 0:
        sys.exit(f"bench_pair: {exe} render failed:\n{r.stderr}")
    m = re.search(r"([0-9.]+) s tracing", r.stdout + r.stderr)
    if not m:
        sys.exit(f"bench_pair: no tracing time in the --stats output of {exe}")
    return float(m.group(1))


def main():
    argv = sys.argv[1:]
    if "--" not in argv:
        sys.exit("usage: bench_pair.py OLD_EXE NEW_EXE [--reps N] -- RENDER ARGS...")
    split = argv.index("--")
    p = argparse.ArgumentParser()
    p.add_argument("old")
    p.add_argument("new")
    p.add_argument("--reps", type=int, default=7)
    p.add_argument("--old-env", action="append", default=[], metavar="K=V")
    p.add_argument("--new-env", action="append", default=[], metavar="K=V")
    a = p.parse_args(argv[:split])

    def side_env(pairs):
        env = dict(os.environ)
        for kv in pairs:
            if "=" not in kv:
                sys.exit(f"bench_pair: expected K=V, got '{kv}'")
            k, v = kv.split("=", 1)
            env[k] = v
        return env

    old_env, new_env = side_env(a.old_env), side_env(a.new_env)
    render_args = argv[split + 1 :]
    with tempfile.TemporaryDirectory() as tmp:
        old_out, new_out = pathlib.Path(tmp, "old.exr"), pathlib.Path(tmp, "new.exr")
        old_t, new_t = [], []
        for _ in range(a.reps):
            old_t.append(tracing_seconds(a.old, render_args, old_out, old_env))
            new_t.append(tracing_seconds(a.new, render_args, new_out, new_env))
        same = old_out.read_bytes() == new_out.read_bytes()
    mo, mn = statistics.median(old_t), statistics.median(new_t)
    print("render " + " ".join(render_args))
    for side, pairs in (("old", a.old_env), ("new", a.new_env)):
        if pairs:
            print(f"  {side} side env: " + " ".join(pairs))
    print("  pairs (old/new): " + " ".join(f"{o / n:.2f}" for o, n in zip(old_t, new_t)))
    print(
        f"  old median {mo:.3f} s, new median {mn:.3f} s: new is {mo / mn:.2f}x as fast "
        f"({a.reps} pairs)"
    )
    print("  images: " + ("identical" if same else "differ"))


if __name__ == "__main__":
    main()

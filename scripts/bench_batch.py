#!/usr/bin/env python3
"""Throughput of python -m microsculpt.batch: assets per minute on LocalClusters of 1 and 2
worker processes (one thread each, --threads 1 per task), measured in the same run, printed
with their ratio (no assertion: the machine is shared and noisy).

    PYTHONPATH=build/bindings python3 scripts/bench_batch.py [--assets 8] [--field texture:1024]
        [--bake 512] [--workers 1,2]

The assets are copies of the built-in demo scene (4 meshes, ~10k triangles) under different
names, sculpted with two highlight strokes over the sphere (as in the tests) and baked. Each
cluster is started before its clock starts; the time is that of the whole batch (submit to
report.json), cluster start-up excluded.
"""

import argparse
import json
import os
import shutil
import sys
import tempfile
import time


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--assets", type=int, default=8)
    p.add_argument(
        "--field",
        default="texture:1024",
        help="as batch --field (default: sculpt's default size for the demo's UV meshes)",
    )
    p.add_argument("--bake", type=int, default=512)
    p.add_argument("--workers", default="1,2")
    p.add_argument("--repeat", type=int, default=1, help="batches per cluster (best kept)")
    a = p.parse_args()

    import microsculpt as ms
    from distributed import Client, LocalCluster
    from microsculpt import batch

    root = tempfile.mkdtemp(prefix="bench-batch-")
    try:
        demo = ms.write_demo_scene(os.path.join(root, "scene"))
        assets = []
        for i in range(a.assets):
            path = os.path.join(root, "scene", f"asset{i:03d}.gltf")
            shutil.copy(demo["gltf"], path)
            assets.append(path)
        scene = ms.Scene.load(demo["gltf"])
        x, y, _ = scene.cameras["front"].project((-1.25, 0.5, 0.0), 64, 48)
        strokes = os.path.join(root, "strokes.json")
        with open(strokes, "w") as f:
            json.dump(
                {
                    "microsculpt_strokes": 1,
                    "views": [
                        {
                            "name": "front",
                            "camera": "front",
                            "width": 64,
                            "height": 48,
                            "strokes": [
                                {
                                    "tool": "highlight",
                                    "light": 0,
                                    "radius": 6,
                                    "points": [[x - 4, y], [x + 4, y + 2, 0.5]],
                                },
                                {
                                    "tool": "highlight",
                                    "light": "auto",
                                    "radius": 5,
                                    "points": [[x, y - 5]],
                                },
                            ],
                        }
                    ],
                },
                f,
            )

        print(
            f"bench_batch: {a.assets} demo assets, --field {a.field}, --bake {a.bake}, "
            f"--threads 1, {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f}"
        )
        rates = {}
        for n in (int(w) for w in a.workers.split(",")):
            with LocalCluster(
                n_workers=n,
                threads_per_worker=1,
                processes=True,
                dashboard_address=":0",
                silence_logs=40,
            ) as cluster, Client(cluster) as client:
                best = None
                cpu = []
                for r in range(a.repeat):
                    out = os.path.join(root, f"out{n}-{r}")
                    t0 = time.perf_counter()
                    status = batch.run(
                        [
                            "--scheduler",
                            "given",
                            "--strokes",
                            strokes,
                            "--env",
                            demo["environment"],
                            "--field",
                            a.field,
                            "--bake",
                            str(a.bake),
                            "-o",
                            out,
                            *assets,
                        ],
                        client=client,
                    )
                    secs = time.perf_counter() - t0
                    if status != 0:
                        sys.exit(f"bench_batch: the batch failed (see {out}/report.json)")
                    best = secs if best is None else min(best, secs)
                    with open(os.path.join(out, "report.json")) as f:
                        cpu += [e["cpu_seconds"] for e in json.load(f)["assets"]]
                rates[n] = a.assets / best * 60
                print(
                    f"  {n} worker{'s' if n > 1 else ' '}: {best:7.2f} s  "
                    f"{rates[n]:7.1f} assets/min  (CPU {sum(cpu) / len(cpu):.2f} s per "
                    f"asset; load average {os.getloadavg()[0]:.1f})"
                )
        base = min(rates)
        for n, rate in rates.items():
            if n != base:
                print(f"  speed-up {n} vs {base} worker(s): {rate / rates[base]:.2f}x")
    finally:
        shutil.rmtree(root, ignore_errors=True)


if __name__ == "__main__":
    main()

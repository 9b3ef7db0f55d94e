"""python -m microsculpt.batch (DESIGN §9, issue 12) over four assets — two the same scene
under different names, one variant, one broken file — on 2 worker processes: the good ones'
files equal what `microsculpt sculpt` + `microsculpt bake` write for them byte for byte, the
broken one is reported with its one-line error and the others complete; killing a worker in
the middle of the batch still completes every good asset (its task runs again)."""

import json
import os
import pathlib
import re
import shutil
import signal
import subprocess
import sys
import threading
import time

import pytest
from dask_cluster import local_cluster, require_distributed

require_distributed()

FIELD = "texture:384"  # small texture fields keep every task around a second
BAKE = 64
LIGHT = "point:1,2.5,3:6,5,4"
GOOD = ("a", "b", "d")


@pytest.fixture(scope="module")
def client():
    with local_cluster() as (_, c):
        yield c


@pytest.fixture(scope="module")
def assets(ms, tmp_path_factory):
    """a, b: the demo scene under two names; d: the demo with another roughness; c: broken."""
    d = tmp_path_factory.mktemp("assets")
    demo = ms.write_demo_scene(d)
    doc = json.loads(pathlib.Path(demo["gltf"]).read_text())
    shutil.copy(demo["gltf"], d / "a.gltf")
    shutil.copy(demo["gltf"], d / "b.gltf")
    (d / "c.gltf").write_text('{"asset": {"version": "2.0"}, "meshes": [')
    doc["materials"][0]["pbrMetallicRoughness"]["roughnessFactor"] = 0.123
    (d / "d.gltf").write_text(json.dumps(doc))
    scene = ms.Scene.load(demo["gltf"])
    x, y, _ = scene.cameras["front"].project((-1.25, 0.5, 0.0), 64, 48)
    strokes = {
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
                    {"tool": "highlight", "light": "auto", "radius": 5, "points": [[x, y - 5]]},
                ],
            }
        ],
    }
    (d / "strokes.json").write_text(json.dumps(strokes))
    return {
        "dir": d,
        "env": demo["environment"],
        "strokes": d / "strokes.json",
        "paths": [d / f"{n}.gltf" for n in "abcd"],
    }


def batch_args(assets, out, scheduler):
    return [
        "--scheduler",
        scheduler,
        "--strokes",
        str(assets["strokes"]),
        "--env",
        str(assets["env"]),
        "--light",
        LIGHT,
        "--field",
        FIELD,
        "--bake",
        str(BAKE),
        "-o",
        str(out),
        *map(str, assets["paths"]),
    ]


def run_batch(args):
    env = dict(os.environ)
    return subprocess.Popen(
        [sys.executable, "-m", "microsculpt.batch", *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )


@pytest.fixture(scope="module")
def cli_outputs(assets, exe, tmp_path_factory):
    """The single-machine oracle: `microsculpt sculpt` for each good asset, then
    `microsculpt bake --mesh M` of its output for the three meshes the strokes touch (the
    sphere, the plane under it and the disc: written down here, checked against the
    batch's list of baked meshes)."""
    out = tmp_path_factory.mktemp("cli")
    autos = {}
    for name in GOOD:
        proc = subprocess.run(
            [
                exe,
                "sculpt",
                str(assets["dir"] / f"{name}.gltf"),
                "--strokes",
                str(assets["strokes"]),
                "--env",
                str(assets["env"]),
                "--light",
                LIGHT,
                "--field",
                FIELD,
                "-o",
                str(out / f"{name}.gltf"),
            ],
            capture_output=True,
            text=True,
        )
        assert proc.returncode == 0, proc.stderr
        autos[name] = [int(m) for m in re.findall(r"light auto -> light (\d+)", proc.stdout)]
        for mesh in ("plane/0", "sphere/0", "disc/0"):
            label = mesh.replace("/", "_")
            proc = subprocess.run(
                [
                    exe,
                    "bake",
                    str(out / f"{name}.gltf"),
                    "--mesh",
                    mesh,
                    "--size",
                    str(BAKE),
                    "-o",
                    str(out / f"{name}.{label}.tangent.png"),
                ],
                capture_output=True,
                text=True,
            )
            assert proc.returncode == 0, proc.stderr
    return {"dir": out, "autos": autos}


def assert_equal_to_cli(report, out, cli):
    entries = {e["name"]: e for e in report["assets"]}
    for name in GOOD:
        e = entries[name]
        assert e["status"] == "ok", e
        # The strokes touched the sphere, the plane under it and the disc.
        assert sorted(b["mesh"] for b in e["baked"]) == ["disc/0", "plane/0", "sphere/0"]
        cli_files = sorted(p.name for p in cli["dir"].iterdir() if p.name.startswith(name))
        assert sorted(e["outputs"]) == cli_files
        for f in cli_files:
            assert (out / f).read_bytes() == (cli["dir"] / f).read_bytes(), f"{name}: {f}"
        # Light choices per stroke, as the CLI printed them.
        strokes = e["strokes"]
        assert [s["light_kind"] for s in strokes] == ["index", "auto"]
        assert [s["light"] for s in strokes if s["light_kind"] == "auto"] == cli["autos"][name]
        assert strokes[1]["score"] > 0 and strokes[1]["light_description"]
        assert set(e["seconds"]) == {"load", "strokes", "save", "bake", "total"}
    # Same scene under two names, same data; the variant's material differs.
    for suffix in (".bin", ".sphere_0.tangent.png", "_anisotropy_1.png"):
        assert (out / f"a{suffix}").read_bytes() == (out / f"b{suffix}").read_bytes()
    materials = [json.loads((out / f"{n}.gltf").read_text())["materials"] for n in "ad"]
    assert materials[0] != materials[1]
    assert materials[1][0]["pbrMetallicRoughness"]["roughnessFactor"] == pytest.approx(0.123)
    c = entries["c"]
    assert c["status"] == "failed" and c["failed_in"] == "load"
    assert "c.gltf" in c["error"] and "\n" not in c["error"]
    assert not any(out.glob("c.*")) and not any(out.glob("c_*"))
    assert report["ok"] == 3 and report["failed"] == 1
    assert [e["name"] for e in report["assets"]] == list("abcd")


def test_batch_equals_the_cli(assets, cli_outputs, tmp_path):
    out = tmp_path / "out"
    proc = run_batch(batch_args(assets, out, "local:2"))
    stdout, stderr = proc.communicate(timeout=300)
    assert proc.returncode == 1, stderr  # one asset failed
    assert re.search(r"\] c: FAILED: .*c\.gltf", stderr), stderr
    assert len(re.findall(r"batch: \[\d/4\] [abd]: ok", stderr)) == 3, stderr
    report = json.loads((out / "report.json").read_text())
    assert report["workers"] == 2 and report["lights"] == [LIGHT]
    assert_equal_to_cli(report, out, cli_outputs)
    assert all(e["attempts"] == 1 for e in report["assets"])


def test_killed_worker_is_retried(assets, cli_outputs, client, tmp_path):
    """A worker process is killed (SIGKILL) while it runs a good asset's task: the nanny
    starts a new one, the scheduler runs the task again, every good asset completes. The
    killer prefers the worker that holds the environment (the input every task shares)
    alone, as it does once Dask's memory manager has dropped the other copies: its death
    must not lose the environment."""
    out = tmp_path / "out"
    proc = run_batch(batch_args(assets, out, client.scheduler.address))
    killed = {}

    def kill_one():
        deadline = time.monotonic() + 120
        first_seen = None
        while time.monotonic() < deadline and proc.poll() is None:
            # The environment's key: its task's, or a scattered value's (named by type).
            holders = {
                w
                for k, ws in client.who_has().items()
                if str(k).startswith(("microsculpt-batch-env-", "Environment-"))
                for w in ws
            }
            running = {
                w: [k for k in keys if re.match(r"microsculpt-batch-[abd]-", str(k))]
                for w, keys in client.processing().items()
            }
            running = {w: good for w, good in running.items() if good}
            if running and first_seen is None:
                first_seen = time.monotonic()
            # Best: the sole holder (after the memory manager dropped the other copies,
            # every 2 s); else, after 3 s, any worker running a good asset.
            choice = [w for w in running if holders == {w}]
            if not choice and running and time.monotonic() - first_seen > 3:
                choice = list(running)
            if choice:
                worker = choice[0]
                pid = client.run(os.getpid, workers=[worker])[worker]
                os.kill(pid, signal.SIGKILL)
                killed["key"] = str(running[worker][0])
                print(
                    f"killed {worker} running {killed['key']}; it held the environment "
                    f"alone: {holders == {worker}}"
                )
                return
            time.sleep(0.02)

    killer = threading.Thread(target=kill_one)
    killer.start()
    stdout, stderr = proc.communicate(timeout=300)
    killer.join()
    assert killed, "no task was seen running: nothing was killed"
    assert proc.returncode == 1, stderr
    report = json.loads((out / "report.json").read_text())
    assert_equal_to_cli(report, out, cli_outputs)
    name = re.match(r"microsculpt-batch-([abd])-", killed["key"]).group(1)
    entry = next(e for e in report["assets"] if e["name"] == name)
    assert entry["attempts"] == 2, entry
    # The cluster is whole again for whatever runs next.
    client.wait_for_workers(2, timeout=60)


def test_bad_shared_inputs_fail_before_any_task(assets, tmp_path):
    out = tmp_path / "out"
    args = batch_args(assets, out, "local:1")
    args[args.index("--strokes") + 1] = str(tmp_path / "missing.json")
    proc = run_batch(args)
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 1 and "missing.json" in stderr and not out.exists()
    proc = run_batch(
        [
            "--scheduler",
            "local:1",
            "--strokes",
            str(assets["strokes"]),
            "-o",
            str(out),
            str(assets["paths"][0]),
            str(assets["dir"] / "x" / "a.gltf"),
        ]
    )
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 2 and "would both write a.gltf" in stderr


def test_udim_bake_equals_the_cli(ms, client, exe, tmp_path):
    """A grid over UDIM tiles 1001-1002 sculpted on tile 1002 with --udim, run in-process
    (microsculpt.batch.run on this module's cluster): the tiles equal bake --udim's."""
    from gltf_fixtures import write_gltf
    from test_sculpt import grid_arrays

    positions, normals, uvs, indices = grid_arrays(8)
    asset = write_gltf(
        tmp_path / "grid.gltf", positions, normals, [(2.0 * u, v) for u, v in uvs], indices
    )
    strokes = tmp_path / "strokes.json"
    strokes.write_text(
        json.dumps(
            {
                "microsculpt_strokes": 1,
                "views": [
                    {
                        "name": "front",
                        "camera": "cam",
                        "width": 64,
                        "height": 48,
                        "strokes": [
                            {
                                "tool": "highlight",
                                "light": 0,
                                "radius": 4,
                                "points": [[40, 18], [50, 30]],
                            }
                        ],
                    }
                ],
            }
        )
    )
    common = ["--light", "point:0,1,3", "--field", "texture:32"]
    out, cli = tmp_path / "out", tmp_path / "cli"
    cli.mkdir()
    status = ms.batch.run(
        [
            "--scheduler",
            "given",
            "--strokes",
            str(strokes),
            *common,
            "--bake",
            "16",
            "--udim",
            "-o",
            str(out),
            str(asset),
        ],
        client=client,
    )
    assert status == 0
    for args in (
        ["sculpt", asset, "--strokes", strokes, *common, "-o", cli / "grid.gltf"],
        [
            "bake",
            cli / "grid.gltf",
            "--mesh",
            "quad/0",
            "--size",
            "16",
            "--udim",
            "-o",
            cli / "grid.quad_0.tangent.png",
        ],
    ):
        proc = subprocess.run([exe, *map(str, args)], capture_output=True, text=True)
        assert proc.returncode == 0, proc.stderr
    files = sorted(p.name for p in cli.iterdir())
    assert "grid.quad_0.tangent.1002.png" in files and "grid_anisotropy_0.1002.png" in files
    report = json.loads((out / "report.json").read_text())
    assert sorted(report["assets"][0]["outputs"]) == files
    for f in files:
        assert (out / f).read_bytes() == (cli / f).read_bytes(), f

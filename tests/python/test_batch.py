"""python -m microsculpt.batch (DESIGN §9, issue 12) over four assets — two the same scene
under different names, one variant, one broken file — on 2 worker processes: the good ones'
files equal what `microsculpt sculpt` + `microsculpt bake` write for them byte for byte, the
broken one is reported with its one-line error and the others complete; a worker dying under
a task (the environment's only holder) still completes every good asset (its task runs
again), one dying under every attempt fails that asset alone (KilledWorker); an unreachable
scheduler, a glTF or a tangent map that cannot be written are one-line errors naming what
failed."""

import json
import os
import pathlib
import re
import shutil
import subprocess
import sys
import time

import pytest
from dask_cluster import Sabotage, local_cluster, require_distributed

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


def batch_args(assets, out, scheduler, paths=None):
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
        *map(str, assets["paths"] if paths is None else paths),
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


def run_in_process(ms, capsys, args, client):
    """microsculpt.batch.run(args) on `client`'s cluster: (exit status, stderr)."""
    capsys.readouterr()
    status = ms.batch.run(args, client=client)
    return status, capsys.readouterr().err


def test_killed_worker_is_retried(ms, assets, cli_outputs, tmp_path, capsys):
    """The worker process dies (os._exit, Sabotage) as d's task starts, once. The cluster
    has that one worker, so it held the environment alone (the log shows the
    environment's key in its data as it died); the nanny starts a new one, the scheduler
    computes the environment again from its task (a second call of _shared, by another
    process) and runs d again: every good asset's files equal the CLI's, d took 2
    attempts."""
    distributed = require_distributed()
    out = tmp_path / "out"
    with local_cluster(1) as (_, client):
        die = Sabotage(
            "microsculpt.batch",
            "sculpt_asset",
            tmp_path / "tasks.log",
            when="d",
            arg=1,
            deaths=1,
            # The environment's key: its task's (or a scattered value's, named by type).
            held=("microsculpt-batch-env-", "Environment-"),
        )
        env_calls = Sabotage("microsculpt.dask", "_shared", tmp_path / "env.log")
        for plugin in (die, env_calls):
            client.register_plugin(plugin, name=plugin.name)
        status, stderr = run_in_process(
            ms, capsys, batch_args(assets, out, client.scheduler.address), client
        )
        assert status == 1, stderr  # c is broken
        assert isinstance(client, distributed.Client)
    calls = die.calls()
    deaths = [c for c in calls if c["dies"]]
    assert len(deaths) == 1 and deaths[0]["arg"] == "'d'", calls
    assert len(deaths[0]["held"]) == 1, deaths  # it held the environment
    d_calls = [c for c in calls if c["arg"] == "'d'"]
    assert [c["dies"] for c in d_calls] == [True, False] and d_calls[0]["pid"] != d_calls[1]["pid"]
    env_pids = [c["pid"] for c in env_calls.calls()]
    assert len(env_pids) == 2 and env_pids[0] == deaths[0]["pid"] != env_pids[1], env_pids
    report = json.loads((out / "report.json").read_text())
    assert_equal_to_cli(report, out, cli_outputs)
    # d's death is counted against it; a task that had not finished on the worker (not
    # started, or its completion not yet told to the scheduler) is counted too.
    assert report["assets"][3]["attempts"] == 2
    assert all(e["attempts"] in (1, 2) for e in report["assets"]), report["assets"]
    assert re.search(r"\] d: ok", stderr), stderr


def test_a_task_whose_workers_keep_dying_fails_with_its_name(ms, assets, tmp_path, capsys):
    """d's task kills its worker on every attempt. With allowed-failures 1 the scheduler
    gives up after the second death (distributed.KilledWorker): d is reported failed with
    the one-line reason under its own name, and nothing but the report is written. d runs
    alone: the scheduler counts a death against every unfinished task of the dead
    worker, so a second asset would fail or not by the order the tasks ran in."""
    out = tmp_path / "out"
    with local_cluster(1, allowed_failures=1) as (_, client):
        die = Sabotage(
            "microsculpt.batch", "sculpt_asset", tmp_path / "tasks.log", when="d", arg=1, deaths=99
        )
        client.register_plugin(die, name=die.name)
        args = batch_args(assets, out, client.scheduler.address, [assets["dir"] / "d.gltf"])
        status, stderr = run_in_process(ms, capsys, args, client)
    assert status == 1
    assert [c["arg"] for c in die.calls()] == ["'d'", "'d'"]
    reason = "the workers running it died (distributed.KilledWorker)"
    assert re.search(r"^batch: \[1/1\] d: FAILED: " + re.escape(reason) + "$", stderr, re.M), stderr
    report = json.loads((out / "report.json").read_text())
    (d,) = report["assets"]
    assert d["name"] == "d" and d["status"] == "failed" and d["error"] == reason, d
    assert d["asset"] == str(assets["dir"] / "d.gltf")
    assert d["attempts"] == 2 and report["ok"] == 0 and report["failed"] == 1
    assert sorted(p.name for p in out.iterdir()) == ["report.json"]


def test_an_unreachable_scheduler_is_one_line(assets, tmp_path):
    """--scheduler at a closed port: exit 1 with one line naming the address, within the
    connect timeout (Dask's distributed.comm.timeouts.connect, set to 2 s here; 30 s by
    default), and no task ran (no report)."""
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        address = f"tcp://127.0.0.1:{s.getsockname()[1]}"
    out = tmp_path / "out"
    env = dict(os.environ, DASK_DISTRIBUTED__COMM__TIMEOUTS__CONNECT="2s")
    t0 = time.monotonic()
    proc = subprocess.run(
        [sys.executable, "-m", "microsculpt.batch", *batch_args(assets, out, address)],
        capture_output=True,
        text=True,
        env=env,
        timeout=60,
    )
    seconds = time.monotonic() - t0
    assert proc.returncode == 1, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"microsculpt.batch: --scheduler {address}: ")
    assert "Timed out trying to connect" in lines[0], lines
    assert seconds < 20, seconds
    assert list(out.iterdir()) == []


def test_save_and_bake_failures_name_the_asset(ms, assets, cli_outputs, client, tmp_path, capsys):
    """b's glTF cannot be written (a folder is in the way of OUT/b.gltf) and d's sphere map
    cannot be (a folder at OUT/d.sphere_0.tangent.png): each is reported failed in its
    stage with an error naming the file, and keeps what it wrote before (asset_job.h: the
    edited scene stays when a bake fails); a's files equal the CLI's. An OUT that is a
    regular file fails the batch before any task, naming it."""
    out = tmp_path / "out"
    (out / "b.gltf").mkdir(parents=True)
    (out / "d.sphere_0.tangent.png").mkdir()
    status, stderr = run_in_process(
        ms, capsys, batch_args(assets, out, client.scheduler.address), client
    )
    assert status == 1
    report = json.loads((out / "report.json").read_text())
    entries = {e["name"]: e for e in report["assets"]}
    b, d = entries["b"], entries["d"]
    assert b["status"] == "failed" and b["failed_in"] == "save", b
    assert "b.gltf" in b["error"] and "\n" not in b["error"], b
    assert re.search(r"\] b: FAILED: .*b\.gltf", stderr), stderr
    assert d["status"] == "failed" and d["failed_in"] == "bake", d
    assert "d.sphere_0.tangent.png" in d["error"], d
    assert re.search(r"\] d: FAILED: .*d\.sphere_0\.tangent\.png", stderr), stderr
    assert entries["a"]["status"] == "ok" and report["ok"] == 1 and report["failed"] == 3
    # b wrote nothing (its folder is untouched); d's edited scene stays.
    assert sorted(p.name for p in out.iterdir() if p.name.startswith("b")) == ["b.gltf"]
    assert list((out / "b.gltf").iterdir()) == []
    assert (out / "d.gltf").read_bytes() == (cli_outputs["dir"] / "d.gltf").read_bytes()
    assert (out / "d.bin").read_bytes() == (cli_outputs["dir"] / "d.bin").read_bytes()
    for f in (p.name for p in cli_outputs["dir"].iterdir() if p.name.startswith("a")):
        assert (out / f).read_bytes() == (cli_outputs["dir"] / f).read_bytes(), f
    # OUT itself a file: nothing runs.
    blocked = tmp_path / "file"
    blocked.write_bytes(b"a file\n")
    status, stderr = run_in_process(
        ms, capsys, batch_args(assets, blocked / "out", client.scheduler.address), client
    )
    assert status == 1 and str(blocked) in stderr and "batch: [" not in stderr, stderr
    assert blocked.read_bytes() == b"a file\n"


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

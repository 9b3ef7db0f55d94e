"""python -m microsculpt.batch: sculpt and bake many assets on Dask, one task each (DESIGN §9).

    python -m microsculpt.batch --scheduler local:4 --strokes strokes.json --env studio.exr \\
        --bake 1024 -o out/ assets/*.gltf

For every ASSET (named by its file stem, <name>) one task runs the C++ asset job
(ms.run_asset_job, gltf/asset_job.h) — the one `microsculpt sculpt` runs: load it (with
--env and the --light lights), replay the stroke file, write OUT/<name>.gltf (+ .bin and
textures) as `microsculpt sculpt ASSET --strokes FILE -o OUT/<name>.gltf` does, then, with
--bake SIZE, bake every mesh the strokes edited from that written glTF as `microsculpt bake
OUT/<name>.gltf --mesh MESH --size SIZE --encoding ENC -o OUT/<name>.<mesh>.tangent.png`
does (<mesh> is the mesh name with every character outside [A-Za-z0-9._-] replaced by '_',
e.g. sphere/0 -> sphere_0; '.exr' with --bake-format exr; with --udim, `bake --udim`'s
OUT/<name>.<mesh>.tangent.<UDIM>.png tiles). The files are byte-for-byte those of the CLI:
the same C++ functions write them. This module is the Dask side: the command line, the
cluster, submission, retries, progress and OUT/report.json.
A failing asset is reported with its one-line error and does not stop the others. Tasks are
submitted with retries=1 (an error escaping the task is retried once); a task whose worker
died is rescheduled by the scheduler: on a local:N cluster once (allowed-failures = 1), on
an existing scheduler as often as its distributed.scheduler.allowed-failures says. A line
per finished asset goes to stderr ([k/N] name: ok | FAILED: error); OUT/report.json lists
every asset: status, error, worker, attempts, timings, outputs, the light each stroke used
(and, for chosen lights, score and runner-up) and what was baked. Exit status 0 when every
asset succeeded, 1 when one failed (or the stroke file or environment is unusable), 2 for
usage errors.
Files: ASSETs, the stroke file (and its masks) and OUT are read and written by the workers
at the paths given (made absolute), so a remote cluster needs them on storage every worker
sees; the environment is loaded once here and sent to the workers as its texels, as the
result of a task of its own (not scattered data: if the worker holding it dies, the
scheduler computes it again from the task, where a scattered value would be lost — Dask's
active memory manager keeps one replica of broadcast data).
--scheduler local:N starts a LocalCluster of N worker processes with one thread each.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import sys
import time
from typing import Any, Optional

from . import _core as ms
from .dask import _shared

REPORT_FORMAT = 1


# ---- one asset (runs on a worker) -------------------------------------------------------


def _is_killed_worker(e: BaseException) -> bool:
    try:
        from distributed import KilledWorker
    except ImportError:  # no distributed: nothing can have killed a worker
        return False
    return isinstance(e, KilledWorker)


def _first_line(text: str) -> str:
    lines = text.strip().splitlines()
    return lines[0] if lines else ""


def _one_line(e: BaseException) -> str:
    """An exception as the one line the report and the progress lines show."""
    if _is_killed_worker(e):
        return "the workers running it died (distributed.KilledWorker)"
    msg = _first_line(str(e))
    return msg if isinstance(e, ms.Error) else f"{type(e).__name__}: {msg}"


def sculpt_asset(
    asset: str,
    name: str,
    out_dir: str,
    job: dict[str, Any],
    environment: Optional[ms.Environment] = None,
) -> dict[str, Any]:
    """One task: the asset through ms.run_asset_job (the C++ asset job `microsculpt sculpt`
    runs, gltf/asset_job.h) into OUT/<name>.gltf, and where it ran. Never raises: returns
    the asset's report entry."""
    import socket

    entry: dict[str, Any] = {
        "asset": asset,
        "name": name,
        "status": "failed",
        "error": None,
        "host": socket.gethostname(),
        "pid": os.getpid(),
        "seconds": {},
        "outputs": [],
        "strokes": [],
        "baked": [],
        "not_baked": [],
    }
    t0 = time.perf_counter()
    cpu0 = time.process_time()
    try:
        result = ms.run_asset_job(
            asset,
            os.path.join(out_dir, name + ".gltf"),
            job["strokes"],
            environment=environment,
            lights=job["lights"],
            threads=job["threads"],
            field=job["field"],
            field_size=job["field_size"],
            bake_size=job["bake"] or 0,
            encoding=job["encoding"],
            udim=job["udim"],
            bake_format=job["bake_format"],
        )
        entry["seconds"] = dict(result["seconds"])
        entry["outputs"] = result["outputs"]
        # Every candidate's score stays out of the report: the chosen one's is kept.
        entry["strokes"] = [
            {k: v for k, v in s.items() if k != "scores"} for s in result["strokes"]
        ]
        entry["candidates"] = result["candidates"]
        entry["baked"] = result["baked"]
        entry["not_baked"] = result["not_baked"]
        if result["error"] is None:
            entry["status"] = "ok"
        else:  # the asset fails; the batch goes on
            entry["error"] = _first_line(result["error"])
            entry["failed_in"] = result["failed_in"]
    except Exception as e:  # not a bad input: a fault outside the job's stages
        entry["error"] = _one_line(e)
        entry["failed_in"] = None
    entry["seconds"]["total"] = time.perf_counter() - t0
    entry["cpu_seconds"] = time.process_time() - cpu0  # the worker process's, all threads
    return entry


# ---- the batch (runs on the client) --------------------------------------------------------


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m microsculpt.batch",
        description="Sculpt (and bake) many assets with one stroke file on a Dask cluster, "
        "one task per asset; outputs equal microsculpt sculpt + bake.",
    )
    p.add_argument("assets", nargs="+", metavar="ASSET", help="glTF scenes (.gltf, .glb)")
    p.add_argument(
        "--scheduler",
        required=True,
        help="a Dask scheduler ADDRESS (tcp://host:8786) or local:N (a "
        "LocalCluster of N worker processes, one thread each)",
    )
    p.add_argument("--strokes", required=True, help="stroke file (microsculpt_strokes v1)")
    p.add_argument("-o", "--output", required=True, metavar="OUT", help="output folder")
    p.add_argument("--env", help="environment map, lat-long (.hdr, .exr)")
    p.add_argument("--env-rotate", type=float, default=0.0, help="degrees about +Y")
    p.add_argument("--env-intensity", type=float, default=1.0)
    p.add_argument("--env-mis-compensation", action="store_true")
    p.add_argument(
        "--light",
        action="append",
        default=[],
        metavar="SPEC",
        help="extra light as in the CLI: point:X,Y,Z[:R,G,B] | dir:... | spot:... (repeatable)",
    )
    p.add_argument(
        "--field",
        help="where the field lives: vertex, texture or texture:SIZE (default as sculpt's)",
    )
    p.add_argument(
        "--bake",
        type=int,
        metavar="SIZE",
        help="also bake every edited mesh to a SIZE x SIZE tangent map",
    )
    p.add_argument(
        "--encoding",
        default="khr",
        choices=["khr", "rotation", "object"],
        help="tangent-map encoding (default khr)",
    )
    p.add_argument(
        "--udim",
        action="store_true",
        help="bake UDIM tiles OUT/<name>.<mesh>.tangent.<1001+>.png (bake --udim)",
    )
    p.add_argument(
        "--bake-format",
        default="png",
        choices=["png", "exr"],
        help="tangent-map file type (default png: 16-bit; exr: half)",
    )
    p.add_argument(
        "--threads",
        type=int,
        default=1,
        help="threads per task (default 1: the workers give the parallelism; "
        "0 = all the worker's cores)",
    )
    return p


def _parse_field(
    text: Optional[str], parser: argparse.ArgumentParser
) -> tuple[Optional[str], Optional[int]]:
    if text is None:
        return None, None
    m = re.fullmatch(r"(vertex|texture)(?::(\d+))?", text)
    if not m or (m.group(1) == "vertex" and m.group(2)):
        parser.error(f"--field '{text}': expected vertex, texture or texture:SIZE")
    return m.group(1), int(m.group(2)) if m.group(2) else None


def _connect(scheduler: str, parser: argparse.ArgumentParser) -> tuple[Any, Any]:
    """A distributed.Client for --scheduler, and the LocalCluster it made (or None)."""
    import dask
    from distributed import Client, LocalCluster

    m = re.fullmatch(r"local:(\d+)", scheduler)
    if m:
        n = int(m.group(1))
        if n < 1:
            parser.error("--scheduler local:N needs N >= 1")
        # A task whose worker died is rescheduled once, then reported (KilledWorker).
        with dask.config.set({"distributed.scheduler.allowed-failures": 1}):
            cluster = LocalCluster(
                n_workers=n,
                threads_per_worker=1,
                processes=True,
                dashboard_address=":0",
                silence_logs=40,
            )
        return Client(cluster), cluster
    if scheduler.startswith("local"):
        parser.error(f"--scheduler '{scheduler}': expected local:N or an address")
    return Client(scheduler), None


def _write_json_atomically(path: str, data: Any) -> None:
    """data as indented JSON, written by the C++ atomic write (util/atomic_file.h)."""
    ms._write_file_atomically(path, (json.dumps(data, indent=2) + "\n").encode("utf-8"))


def _scheduler_attempts(client: Any, keys: list[str]) -> dict[str, Optional[int]]:
    """How often each task's worker died under it (TaskState.suspicious), or None."""

    def query(dask_scheduler: Any, keys: list[str] = keys) -> dict[str, Optional[int]]:
        return {
            k: (dask_scheduler.tasks[k].suspicious if k in dask_scheduler.tasks else None)
            for k in keys
        }

    try:
        return client.run_on_scheduler(query)
    except Exception:
        return {}


def run(argv: Optional[list[str]] = None, client: Any = None) -> int:
    """The command; returns its exit status. `client`: an existing dask Client (tests)."""
    parser = _parser()
    a = parser.parse_args(argv)
    field, field_size = _parse_field(a.field, parser)
    if a.bake is not None and not 1 <= a.bake <= ms.MAX_IMAGE_SIDE:
        parser.error(f"--bake {a.bake}: must be in 1..{ms.MAX_IMAGE_SIDE}")
    if not 0 <= a.threads <= ms.MAX_THREADS:
        parser.error(f"--threads {a.threads}: must be in 0..{ms.MAX_THREADS}")
    assets = [os.path.abspath(p) for p in a.assets]
    names = {}
    for p in assets:
        stem = os.path.splitext(os.path.basename(p))[0]
        if stem in names:
            parser.error(f"assets {names[stem]} and {p} would both write {stem}.gltf")
        names[stem] = p
    out_dir = os.path.abspath(a.output)
    strokes = os.path.abspath(a.strokes)

    # What every asset shares is checked once, before any task.
    try:
        with open(strokes, encoding="utf-8") as f:
            json.load(f)
    except (OSError, ValueError) as e:
        print(f"microsculpt.batch: {strokes}: {_one_line(e)}", file=sys.stderr)
        return 1
    try:
        for spec in a.light:
            ms.parse_light_spec(spec)
        env = (
            ms.Environment(
                os.path.abspath(a.env),
                rotation_deg=a.env_rotate,
                intensity=a.env_intensity,
                mis_compensation=a.env_mis_compensation,
            )
            if a.env
            else None
        )
        os.makedirs(out_dir, exist_ok=True)
    except (ms.Error, ValueError, OSError) as e:
        print(f"microsculpt.batch: {_one_line(e)}", file=sys.stderr)
        return 1

    job = {
        "strokes": strokes,
        "lights": list(a.light),
        "field": field,
        "field_size": field_size,
        "bake": a.bake,
        "encoding": a.encoding,
        "udim": a.udim,
        "bake_format": a.bake_format,
        "threads": a.threads,
    }
    own_cluster = None
    if client is None:
        try:
            client, own_cluster = _connect(a.scheduler, parser)
        except (OSError, TimeoutError, ValueError) as e:
            print(f"microsculpt.batch: --scheduler {a.scheduler}: {_one_line(e)}", file=sys.stderr)
            return 1
    started = time.time()
    t0 = time.perf_counter()
    try:
        from distributed import as_completed

        token = f"{os.getpid()}-{int(started * 1000)}"
        env_future = None
        if env is not None:
            env_future = client.submit(
                _shared, env, key=f"microsculpt-batch-env-{token}", pure=False
            )
        futures = {}
        for name, path in names.items():
            f = client.submit(
                sculpt_asset,
                path,
                name,
                out_dir,
                job,
                env_future,
                key=f"microsculpt-batch-{name}-{token}",
                retries=1,
                pure=False,
            )
            futures[f] = name
        results = {}
        killed = set()  # the assets whose every attempt died (KilledWorker)
        for k, f in enumerate(as_completed(list(futures)), 1):
            name = futures[f]
            try:
                entry = f.result()
            except (KeyboardInterrupt, SystemExit):
                raise
            except BaseException as e:  # the task failed, or was cancelled or lost
                if _is_killed_worker(e):
                    killed.add(name)
                entry = {
                    "asset": names[name],
                    "name": name,
                    "status": "failed",
                    "error": _one_line(e),
                }
            results[name] = entry
            status = "ok" if entry["status"] == "ok" else "FAILED: " + entry["error"]
            secs = entry.get("seconds", {}).get("total")
            print(
                f"batch: [{k}/{len(futures)}] {name}: {status}"
                + (f" ({secs:.2f} s)" if secs is not None else ""),
                file=sys.stderr,
                flush=True,
            )
        suspicious = _scheduler_attempts(client, [f.key for f in futures])
        for f, name in futures.items():
            s = suspicious.get(f.key)
            # Each death was an attempt; the one that returned is one more.
            results[name]["attempts"] = None if s is None else s + (name not in killed)
        workers = len(client.scheduler_info().get("workers", {}))
    finally:
        if own_cluster is not None:
            client.close()
            own_cluster.close()
    ordered = [results[n] for n in names]
    failed = sum(r["status"] != "ok" for r in ordered)
    report = {
        "microsculpt_batch": REPORT_FORMAT,
        "version": ms.__version__,
        "scheduler": a.scheduler,
        "workers": workers,
        "strokes": strokes,
        "env": os.path.abspath(a.env) if a.env else None,
        "env_rotate_deg": a.env_rotate,
        "env_intensity": a.env_intensity,
        "lights": list(a.light),
        "options": {
            k: job[k]
            for k in ("field", "field_size", "bake", "encoding", "udim", "bake_format", "threads")
        },
        "started": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime(started)),
        "seconds": time.perf_counter() - t0,
        "ok": len(ordered) - failed,
        "failed": failed,
        "assets": ordered,
    }
    _write_json_atomically(os.path.join(out_dir, "report.json"), report)
    print(
        f"batch: {len(ordered) - failed} of {len(ordered)} assets ok in "
        f"{report['seconds']:.2f} s; report {os.path.join(out_dir, 'report.json')}",
        file=sys.stderr,
    )
    return 1 if failed else 0


def main() -> None:
    sys.exit(run())


if __name__ == "__main__":
    # Run as the package's module, so that the tasks refer to microsculpt.batch (importable
    # on the workers) rather than to this __main__.
    from microsculpt.batch import main as _main

    _main()

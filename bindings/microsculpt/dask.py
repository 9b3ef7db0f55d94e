"""Distributed renders on Dask (DESIGN §9): crop tiles as tasks, merged into the full image.

    import microsculpt as ms
    import microsculpt.dask
    from dask.distributed import Client

    client = Client("tcp://scheduler:8786")          # or Client(LocalCluster(...))
    image = ms.dask.render(scene, client, tile=64, width=1920, height=1080, spp=256)

`render(scene, client, tile, **render_options)` returns exactly what
`ms.render(scene, **render_options)` returns — the beauty as float32 (H, W, 3), or with
`aovs` the dict {'beauty': ..., name: ...} — bit for bit: every sample is a pure function of
(pixel, sample index, seed), so a crop renders exactly the pixels of the full frame
(DESIGN §7). The scene travels once to every worker that renders tiles, as its pickle
(glTF bytes plus state, bindings/py_pickle.cpp), the result of a task of its own that the
scheduler computes again if its holder dies (scattered data would be lost), never through
a shared file system; each task renders one crop window (`tile` × `tile` pixels, the last
row and column smaller when `tile` does not divide the image: `tiles()`, the renderer's own
tile grid with its own checks) with `ms.render(..., crop=...)`.
Each worker prepares the scene once (`ms.PreparedScene`: its BVH and emissive triangles)
and renders all its tiles from that build; the prepared scene lives as long as the
worker holds the scene (one `render` call). `threads` (per task, 0 = all the
worker's cores) is passed on.

Needs `pip install microsculpt[dask]` (dask[distributed]); the core package does not.
"""

from __future__ import annotations

import sys
import threading
import weakref
from collections.abc import Sequence
from typing import IO, Any, Callable, Optional, Tuple, Union

import numpy as np

from . import _core

#: A crop window (x0, y0, x1, y1): the pixels [x0, x1) × [y0, y1) of the frame.
Window = Tuple[int, int, int, int]


def tiles(
    tile: int,
    width: Optional[int] = None,
    height: Optional[int] = None,
    crop: Optional[Sequence[int]] = None,
) -> list[Window]:
    """The crop windows (x0, y0, x1, y1) a render of `tile` splits into: ms.render's window
    (crop, else the whole width × height frame, ms.render's size by default) covered by
    tile × tile squares in row-major order, the last column and row cut at its edges.
    Raises ValueError (the renderer's own checks and messages) for a bad size, crop or
    tile."""
    size = {k: v for k, v in (("width", width), ("height", height)) if v is not None}
    return _core._render_tiles(tile, crop=crop, **size)


# Per worker process: the PreparedScene of each scene object it holds, keyed by id() and
# dropped when the scene object is (a weak reference's callback).
_prepared: dict[int, tuple[weakref.ref, _core.PreparedScene]] = {}
_prepared_lock = threading.Lock()


def _prepared_scene(scene: _core.Scene, threads: int) -> _core.PreparedScene:
    """The worker's PreparedScene of `scene`, built on first use. Tasks run in several
    threads of a worker: the lock makes them wait for one build instead of each building."""
    key = id(scene)
    with _prepared_lock:
        entry = _prepared.get(key)
        if entry is None or entry[0]() is not scene:
            ref = weakref.ref(scene, lambda _, key=key: _prepared.pop(key, None))
            entry = (ref, _core.PreparedScene(scene, threads=threads))
            _prepared[key] = entry
        return entry[1]


def _shared(value: Any) -> Any:
    """Returns value. Submitted as a task, it makes value a result the scheduler can compute
    again from the task when the worker holding it dies, which scattered data is not (also
    used by microsculpt.batch for its environment)."""
    return value


def _render_tile(scene: _core.Scene, crop: Window, options: dict[str, Any]) -> Any:
    """One task: the crop window of the frame (runs on a worker)."""
    prepared = _prepared_scene(scene, options.get("threads", 0))
    return _core.render(prepared, crop=crop, **options)


def show_progress(futures: Sequence[Any], label: str, stream: Optional[IO[str]] = None) -> None:
    """Waits for the futures, drawing a one-line bar on `stream` (stderr) as they finish."""
    from distributed import as_completed

    stream = stream or sys.stderr
    total = len(futures)
    done = 0
    for _ in as_completed(futures):
        done += 1
        filled = 30 * done // max(total, 1)
        stream.write(f"\r{label} [{'=' * filled}{' ' * (30 - filled)}] {done}/{total}")
        stream.flush()
    stream.write("\n")
    stream.flush()


def _interactive() -> bool:
    try:
        return sys.stderr.isatty()
    except (AttributeError, ValueError):
        return False


def render(
    scene: _core.Scene,
    client: Any,
    tile: int = 64,
    *,
    progress: Optional[bool] = None,
    **render_options: Any,
) -> Union[np.ndarray, dict[str, np.ndarray]]:
    """Renders `scene` on the Dask cluster of `client` as crop tiles and assembles them.

    tile: side of the square crop tiles in pixels. progress: draw a bar on stderr while the
    tiles finish (None: when stderr is a terminal). render_options: those of ms.render
    (camera, width, height, spp, max_depth, seed, aovs, threads, sampler, env_strategy,
    crop, tile_size, field_spacing) — its own `progress` callback cannot run on workers
    and is refused. The result equals ms.render(scene, **render_options) bit for bit:
    float32 arrays of the same shapes, read-only like ms.render's.
    """
    crop = render_options.pop("crop", None)
    windows = tiles(tile, render_options.get("width"), render_options.get("height"), crop)
    x0, y0 = windows[0][:2]
    x1, y1 = windows[-1][2:]

    # The scene as the result of a task of its own, not scattered data: if the worker
    # holding it dies, the scheduler computes it again from the task (Dask's active memory
    # manager keeps one replica even of broadcast data, which would die with its worker).
    scene_future = client.submit(_shared, scene, pure=False)
    futures = [
        client.submit(_render_tile, scene_future, w, render_options, pure=False) for w in windows
    ]
    try:
        if progress if progress is not None else _interactive():
            show_progress(futures, "render")
        parts = client.gather(futures)
    finally:
        for f in futures:
            f.release()
        scene_future.release()

    def assemble(get: Callable[[Any], np.ndarray]) -> np.ndarray:
        first = get(parts[0])
        out = np.empty((y1 - y0, x1 - x0, first.shape[2]), dtype=first.dtype)
        for (wx0, wy0, wx1, wy1), part in zip(windows, parts):
            out[wy0 - y0 : wy1 - y0, wx0 - x0 : wx1 - x0] = get(part)
        out.flags.writeable = False
        return out

    if isinstance(parts[0], dict):
        return {name: assemble(lambda p, n=name: p[n]) for name in parts[0]}
    return assemble(lambda p: p)

"""Shared by the Dask tests (test_dask_render.py, test_batch.py): importing Dask or skipping,
one LocalCluster of 2 worker processes (1 thread each) per test module, and `Sabotage`, the
worker plugin that makes a chosen task's worker process die (os._exit, as SIGKILL would
leave it) at a known call, instead of killing some worker at some moment."""

import contextlib
import json
import os

import pytest

try:
    from distributed import WorkerPlugin
except ImportError:  # require_distributed() skips (or fails) the tests that need it
    WorkerPlugin = object


def require_distributed():
    """dask.distributed, or a skip — a failure under MICROSCULPT_REQUIRE_SHARED=1 (CI),
    where the scale-out tests must run."""
    try:
        import distributed
    except ImportError as e:
        if os.environ.get("MICROSCULPT_REQUIRE_SHARED") == "1":
            pytest.fail(
                f"dask[distributed] is not importable ({e}); CI needs it "
                "(MICROSCULPT_REQUIRE_SHARED=1)"
            )
        pytest.skip(f"dask[distributed] is not importable ({e})", allow_module_level=True)
    return distributed


@contextlib.contextmanager
def local_cluster(n_workers=2, allowed_failures=None):
    """A LocalCluster of n_workers processes (1 thread each) and its Client; with
    allowed_failures, the scheduler's distributed.scheduler.allowed-failures."""
    distributed = require_distributed()
    import dask

    config = {}
    if allowed_failures is not None:
        config["distributed.scheduler.allowed-failures"] = allowed_failures
    with dask.config.set(config), distributed.LocalCluster(
        n_workers=n_workers,
        threads_per_worker=1,
        processes=True,
        dashboard_address=":0",
        silence_logs=40,
    ) as cluster, distributed.Client(cluster) as client:
        yield cluster, client


class Sabotage(WorkerPlugin):
    """A worker plugin wrapping module.function on every worker, the ones the nanny starts
    after a death included. Each call appends a JSON line to `log`: the worker's pid, the
    keys of the data it holds that start with one of `held`, args[arg] and whether the
    call dies. A call whose args[arg] == `when` dies — the process exits at once, before
    the function runs — while fewer than `deaths` such calls have died (counted in the log,
    which outlives the processes); every other call runs the function. Tasks refer to
    module-level functions by name, so a task submitted after setup runs the wrapper."""

    def __init__(self, module, function, log, when=None, arg=0, deaths=0, held=()):
        self.module, self.function, self.log = module, function, str(log)
        self.when, self.arg, self.deaths, self.held = when, arg, deaths, tuple(held)
        self.name = f"sabotage-{module}.{function}"

    def setup(self, worker):
        import importlib

        mod = importlib.import_module(self.module)
        original = getattr(mod, self.function)
        original = getattr(original, "__sabotaged__", original)
        plugin = self

        def wrapper(*args, **kwargs):
            value = args[plugin.arg]
            dies = value == plugin.when and plugin.died() < plugin.deaths
            keys = [str(k) for k in worker.data if str(k).startswith(plugin.held)]
            line = {"pid": os.getpid(), "held": keys, "arg": repr(value), "dies": dies}
            fd = os.open(plugin.log, os.O_WRONLY | os.O_APPEND | os.O_CREAT)
            os.write(fd, (json.dumps(line) + "\n").encode())
            os.close(fd)
            if dies:
                os._exit(1)
            return original(*args, **kwargs)

        wrapper.__sabotaged__ = original
        self._restore = (mod, original)
        setattr(mod, self.function, wrapper)

    def teardown(self, worker):
        mod, original = self._restore
        setattr(mod, self.function, original)

    def calls(self):
        """The log's lines, in order."""
        if not os.path.exists(self.log):
            return []
        with open(self.log) as f:
            return [json.loads(line) for line in f]

    def died(self):
        return sum(c["dies"] for c in self.calls())

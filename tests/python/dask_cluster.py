"""Shared by the Dask tests (test_dask_render.py, test_batch.py): importing Dask or skipping,
and one LocalCluster of 2 worker processes (1 thread each) per test module."""

import contextlib
import os

import pytest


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
def local_cluster(n_workers=2):
    distributed = require_distributed()
    with distributed.LocalCluster(
        n_workers=n_workers,
        threads_per_worker=1,
        processes=True,
        dashboard_address=":0",
        silence_logs=40,
    ) as cluster, distributed.Client(cluster) as client:
        yield cluster, client

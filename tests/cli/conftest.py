"""pytest configuration for the end-to-end tests of the `microsculpt` executable."""

import os
import pathlib
import sys

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "support"))
from exe_fixture import ROOT, add_microsculpt_option, exe  # noqa: E402,F401 (fixture)

SHARED = ROOT.parent / "shared" / "data"


def pytest_addoption(parser):
    add_microsculpt_option(parser)


@pytest.fixture
def shared_data():
    """Root of ../shared/data; skips (or fails under MICROSCULPT_REQUIRE_SHARED=1)."""
    if not SHARED.is_dir():
        if os.environ.get("MICROSCULPT_REQUIRE_SHARED") == "1":
            pytest.fail(f"{SHARED} is required (MICROSCULPT_REQUIRE_SHARED=1) but absent")
        pytest.skip(f"{SHARED} not present")
    return SHARED

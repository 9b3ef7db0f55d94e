"""pytest configuration for the end-to-end tests of the `microsculpt` executable."""
import os
import pathlib
import shutil

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
SHARED = ROOT.parent / "shared" / "data"


def pytest_addoption(parser):
    parser.addoption("--microsculpt", default=str(ROOT / "build" / "cli" / "microsculpt"),
                     help="path to the microsculpt executable")


@pytest.fixture(scope="session")
def exe(request):
    path = request.config.getoption("--microsculpt")
    if not os.path.exists(path):
        pytest.fail(f"microsculpt executable not found at {path}")
    return path


@pytest.fixture
def shared_data():
    """Root of ../shared/data; skips (or fails under MICROSCULPT_REQUIRE_SHARED=1)."""
    if not SHARED.is_dir():
        if os.environ.get("MICROSCULPT_REQUIRE_SHARED") == "1":
            pytest.fail(f"{SHARED} is required (MICROSCULPT_REQUIRE_SHARED=1) but absent")
        pytest.skip(f"{SHARED} not present")
    return SHARED

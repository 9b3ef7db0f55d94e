"""What tests/cli and tests/serve share in their conftest.py: the repository root, the
`--microsculpt` option (the executable under test, default build/cli/microsculpt) and the
session `exe` fixture that returns its path (failing when it does not exist).

Each conftest puts tests/support on sys.path, calls add_microsculpt_option from its own
pytest_addoption and re-exports `exe` by name so that pytest finds the fixture there.
(tests/python has its own, different --microsculpt/exe: optional, skipping when absent.)"""

import os
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def add_microsculpt_option(parser):
    parser.addoption(
        "--microsculpt",
        default=str(ROOT / "build" / "cli" / "microsculpt"),
        help="path to the microsculpt executable",
    )


@pytest.fixture(scope="session")
def exe(request):
    path = request.config.getoption("--microsculpt")
    if not os.path.exists(path):
        pytest.fail(f"microsculpt executable not found at {path}")
    return path

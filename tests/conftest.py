"""Shared fixtures.  The tests run against the installed package: `make test`
runs pytest from inside tests/, so the source tree's dynrough/ is not importable."""
import pathlib

import numpy as np
import pytest

import dynrough

SHARED = pathlib.Path(__file__).resolve().parents[1].parent / "shared"


def pytest_report_header(config):
    return f"dynrough {dynrough.__version__} from {pathlib.Path(dynrough.__file__).parent}"


@pytest.fixture
def rng():
    return np.random.default_rng(20261212)


@pytest.fixture(scope="session")
def shared_dir():
    """../shared (physics.md, the measured profile, TP46); tests that need it skip without it."""
    if not SHARED.is_dir():
        pytest.skip("../shared is not beside the checkout")
    return SHARED

"""Shared fixtures.  The tests run against the installed package: `make test`
runs pytest from inside tests/, so the source tree's dynrough/ is not importable."""
import pathlib

import numpy as np
import pytest

import dynrough


def pytest_report_header(config):
    return f"dynrough {dynrough.__version__} from {pathlib.Path(dynrough.__file__).parent}"


@pytest.fixture
def rng():
    return np.random.default_rng(20261212)

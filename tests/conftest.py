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


@pytest.fixture
def shell(capsys):
    """The command line in this process, cli.main(args): (exit status, stdout, stderr)."""
    from dynrough import cli

    def call(*args):
        status = cli.main([str(a) for a in args])
        out, err = capsys.readouterr()
        return status, out, err
    return call


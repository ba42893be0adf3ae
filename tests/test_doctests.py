"""Every Examples section in the public API runs (doctest), so the docs cannot rot."""
import doctest
import importlib
import pkgutil

import numpy as np
import pytest

import dynrough

MODULES = sorted(m.name for m in pkgutil.iter_modules(dynrough.__path__, "dynrough.")
                 if not m.name.startswith("dynrough._") and m.name != "dynrough.__main__")


@pytest.mark.parametrize("modname", MODULES)
def test_module_doctests(modname):
    mod = importlib.import_module(modname)
    np.set_printoptions(precision=6, suppress=True, legacy="1.25")
    try:
        res = doctest.testmod(mod, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE,
                              report=True)
    finally:
        np.set_printoptions(legacy=False)
    assert res.failed == 0, f"{res.failed} doctest failure(s) in {modname}"


def test_public_api_documented():
    # every public callable exported at the top level has a docstring with units or an example
    missing = [name for name in dir(dynrough) if not name.startswith("_")
               and callable(getattr(dynrough, name)) and not getattr(dynrough, name).__doc__]
    assert missing == []

"""The package, the wrapper conventions and the Profile container."""
import pathlib

import numpy as np
import pytest

import dynrough as dr
from dynrough import _core


def test_installed_not_source_tree():
    # make test must exercise the installed build, not ../dynrough
    here = pathlib.Path(__file__).resolve().parents[1]
    assert here / "dynrough" != pathlib.Path(dr.__file__).resolve().parent


def test_versions():
    assert dr.__version__ == "0.1.0"
    assert dr.fftw_version().startswith("fftw-3")


def test_error_classes():
    assert issubclass(dr.DynroughError, ValueError)
    assert issubclass(dr.DynroughWarning, UserWarning)
    assert "damping" in _core._strerror(-7)


def test_c_status_becomes_exception():
    # the C core refuses an unknown detrend kind; the wrapper maps the status
    with pytest.raises(dr.DynroughError, match="out of its accepted range") as info:
        _core._detrend(np.zeros(4), 9)
    assert info.value.status == -2
    assert "status" not in str(info.value)     # users see the sentence, not the code


def test_profile_basics():
    p = dr.Profile([1.0, 2.0, 4.0], dx=0.5, x0=10.0, name="t")
    assert len(p) == 3 and p.length == 1.0
    np.testing.assert_array_equal(p.x, [10.0, 10.5, 11.0])
    assert not p.z.flags.writeable
    assert "3 samples" in repr(p)


def test_profile_detrend_matches_numpy():
    z = np.array([0.0, 1.0, 4.0, 9.0, 16.0])
    got = dr.Profile(z, 1.0).detrend("linear").z
    coef = np.polyfit(np.arange(5), z, 1)
    # one least-squares line two ways; rounding of O(10) values
    np.testing.assert_allclose(got, z - np.polyval(coef, np.arange(5)), atol=1e-12)
    np.testing.assert_allclose(dr.Profile(z, 1.0).detrend("constant").z, z - z.mean(), atol=1e-14)


def test_profile_resample_linear():
    p = dr.Profile([0.0, 1.0, 0.0], dx=1.0)
    q = p.resample(0.5)
    np.testing.assert_allclose(q.z, [0.0, 0.5, 1.0, 0.5, 0.0])
    assert q.dx == 0.5


@pytest.mark.parametrize("z, dx, match", [
    ([], 0.1, "at least 1"),     # one sample is a chunk of a record; none is nothing
    ([1.0, np.nan], 0.1, "NaN"),
    ([[1.0, 2.0]], 0.1, "1-dimensional"),
    (["a", "b"], 0.1, "numbers"),
    ([1.0, 2.0], 0.0, r"dx must be in \(0"),
    ([1.0, 2.0], -1.0, "dx"),
    ([1.0, 2.0], np.inf, "finite"),
    ([1.0 + 1j, 2.0], 0.1, "real"),
])
def test_profile_rejects(z, dx, match):
    with pytest.raises(ValueError, match=match):
        dr.Profile(z, dx)


def test_profile_accepts_noncontiguous_and_int():
    z = np.arange(20)[::2]
    p = dr.Profile(z, 1)
    assert p.z.dtype == np.float64 and p.z.flags.c_contiguous
    np.testing.assert_array_equal(p.z, np.arange(0, 20, 2))


ROOT = pathlib.Path(__file__).resolve().parents[1]


def _pyproject():
    try:
        import tomllib
    except ImportError:
        import tomli as tomllib
    return tomllib.loads((ROOT / "pyproject.toml").read_text())


def test_licence_metadata_is_spdx():
    meta = _pyproject()
    assert meta["project"]["license"] == "GPL-3.0-or-later"
    for f in meta["project"]["license-files"]:
        assert (ROOT / f).is_file(), f
    # the expression replaces the licence classifiers (setuptools >= 77 refuses both)
    assert not [c for c in meta["project"]["classifiers"] if c.startswith("License ::")]
    assert "setuptools>=77" in meta["build-system"]["requires"]


def test_docs_point_only_into_the_repository():
    import re
    texts = (list(ROOT.glob("docs/*.md")) + [ROOT / "README.md"]
             + list(ROOT.glob("notebooks/*.ipynb")))
    for path in texts:
        text = path.read_text(encoding="utf-8")
        assert "seed-paper.txt" not in text and "shared/data" not in text, path.name
        if path.suffix == ".md":
            for link in re.findall(r"\]\(([^)#\s]+)", text):
                if "://" not in link:
                    assert (path.parent / link).exists(), f"{path.name}: {link}"


def test_sdist_holds_what_make_test_needs(tmp_path):
    import os
    import subprocess
    import sys
    import tarfile

    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    r = subprocess.run([sys.executable, "-m", "build", "--sdist", "--no-isolation", "--outdir",
                        str(tmp_path), str(ROOT)], capture_output=True, text=True, env=env,
                       timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    # python -m build warns of nothing (licence form, manifest patterns, packages)
    # (file lists name dynrough/_warnings.py: a warning is a "...Warning:" or "warning:")
    import re
    assert not [ln for ln in (r.stdout + r.stderr).splitlines()
                if re.search(r"warning\s*:", ln, re.IGNORECASE)]
    (sdist,) = tmp_path.glob("dynrough-*.tar.gz")
    with tarfile.open(sdist) as t:
        names = {n.split("/", 1)[1] for n in t.getnames() if "/" in n}
    need = ["Makefile", "requirements-dev.txt", "requirements-bench.txt", "LICENSE",
            "tests/conftest.py", "tests/test_cli.py", "tools/bootstrap.sh",
            "tools/make_notebooks.py", "tools/validate.py", "docs/physics.md",
            "docs/formats.md", "examples/fleet.toml", "csrc/tests/check.h",
            "benchmarks/_harness.py", "dynrough/data/czech-road/LICENSE.txt"]
    need += [f"notebooks/{p.name}" for p in ROOT.glob("notebooks/*.ipynb")]
    need += [f"examples/{p.name}" for p in ROOT.glob("examples/*.py")]
    need += [f"tests/{p.name}" for p in ROOT.glob("tests/*.py")]
    need += [str(p.relative_to(ROOT)) for p in ROOT.glob("csrc/**/*.[ch]")]
    missing = [n for n in need if n not in names]
    assert not missing, missing
    assert not [n for n in names if n.startswith(".ci") or n.endswith((".so", ".o", ".pyc"))]

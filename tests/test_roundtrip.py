"""write_profile -> read_profile: every file written reads back bit-identical (z, dx, x0,
length, distinct names), or the write is refused before anything is written (issue 14).

Hypothesis draws profiles over the whole double range (subnormals, -0.0, |z| near 1.8e308,
dx from 1e-9 to 1e6 m, x0 up to 1e12 m), every unit, both formats, titles with any text.
`make test` runs a bounded number of examples; `make fuzz` (DYNROUGH_FUZZ=1) many more.
"""
import math
import os
import shutil
import tempfile
import warnings

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings, strategies as st  # noqa: E402
from hypothesis.extra import numpy as hnp  # noqa: E402

import dynrough as dr  # noqa: E402

FUZZ = os.environ.get("DYNROUGH_FUZZ") == "1"
settings.register_profile("io-test", max_examples=150, deadline=None, derandomize=True,
                          suppress_health_check=[HealthCheck.too_slow,
                                                 HealthCheck.function_scoped_fixture])
settings.register_profile("io-fuzz", max_examples=10000, deadline=None,
                          suppress_health_check=[HealthCheck.too_slow,
                                                 HealthCheck.function_scoped_fixture])
PROFILE = "io-fuzz" if FUZZ else "io-test"

UNITS = ["m", "mm", "um", "cm", "km", "in", "ft", "mi"]

finite = st.floats(allow_nan=False, allow_infinity=False, width=64)
elevations = st.one_of(
    finite,                                                      # anything, subnormals too
    st.floats(-1.0, 1.0, allow_nan=False),                       # road-like
    st.sampled_from([0.0, -0.0, 5e-324, -5e-324, 1.7976931348623157e308, 1e306, 2.2e-308]))
spacing = st.one_of(st.floats(1e-9, 1e6), st.sampled_from([1 / 3, 0.0005, 0.025, 0.0762, 0.25]))
origin = st.one_of(st.floats(-1e12, 1e12), st.sampled_from([0.0, 1e5, -0.0, 478.0]))
names = st.one_of(st.none(), st.text(max_size=20))
titles = st.one_of(st.none(), st.text(max_size=40))


@st.composite
def profile_sets(draw):
    n = draw(st.integers(2, 60))
    k = draw(st.integers(1, 3))
    z = draw(hnp.arrays(np.float64, (k, n), elements=elevations))
    dx = draw(spacing)
    x0 = draw(origin)
    return [dr.Profile(z[i].copy(), dx, x0=x0, name=draw(names)) for i in range(k)]


def scratch(factory):
    """A fresh, empty directory per example (pytest's mktemp is quadratic in the count)."""
    return tempfile.mkdtemp(dir=factory.getbasetemp(), prefix="rt-")


def bits(a):
    return np.ascontiguousarray(a).view(np.int64)


@settings.get_profile(PROFILE)
@given(ps=profile_sets(), units=st.sampled_from(UNITS), fmt=st.sampled_from(["csv", "erd"]),
       title=titles)
def test_write_read_bit_identical_or_refused(tmp_path_factory, ps, units, fmt, title):
    d = scratch(tmp_path_factory)
    try:
        check_round_trip(d, ps, units, fmt, title)
    finally:
        shutil.rmtree(d, ignore_errors=True)


def check_round_trip(d, ps, units, fmt, title):
    import pathlib
    d = pathlib.Path(d)
    path = d / f"p.{fmt}"
    try:
        dr.write_profile(ps, path, units=units, title=title)
    except ValueError as exc:
        # refused at write time: nothing written, and for a reason we can name
        assert list(d.iterdir()) == []
        msg = str(exc)
        assert len(msg) < 700
        assert ("title must" in msg or "stations x0 + i dx" in msg), msg
        # the only refusals: a title with line breaks/control characters or over 1000
        # characters, or CSV stations that double precision cannot space uniformly
        return
    with warnings.catch_warnings():
        warnings.simplefilter("error")          # stated units: no plausibility warning
        back = dr.read_profiles(path)
    assert len(back) == len(ps)
    for a, b in zip(ps, back):
        assert np.array_equal(bits(a.z), bits(b.z)), (a.z, b.z)
        assert math.copysign(1, a.dx) == 1 and b.dx == a.dx
        assert b.x0 == a.x0 and len(b) == len(a)
    assert len({b.name for b in back}) == len(back)
    # streamed, the same file gives the same samples
    chunks = list(dr.read_profile(path, channel=0, chunksize=7))
    assert np.array_equal(bits(np.concatenate([c.z for c in chunks])), bits(ps[0].z))


@settings.get_profile(PROFILE)
@given(z=hnp.arrays(np.float64, st.integers(2, 40), elements=elevations),
       units=st.sampled_from(UNITS))
def test_erd_never_refuses_data(tmp_path_factory, z, units):
    # ERD stores x0 and dx, not stations: every finite profile can be written and read back
    d = scratch(tmp_path_factory)
    try:
        p = dr.Profile(z, 0.1, x0=-7.25)
        path = os.path.join(d, "a.erd")
        dr.write_profile(p, path, units=units, title="t")
        q = dr.read_profile(path)
        assert np.array_equal(bits(q.z), bits(p.z)) and q.dx == p.dx and q.x0 == p.x0
    finally:
        shutil.rmtree(d, ignore_errors=True)

"""Importer fuzz (issue 14): mutated survey files and random bytes, random options.

Every call either returns profiles that are finite, on a uniform grid, with at least two
samples, or raises ValueError (WorkLimitError included) or TypeError with a message of a
few hundred characters at most; never another exception, a hang or a large allocation
(the calls run under dr.limits of 64 MiB).  The streamed read (chunksize=) succeeds exactly
when the whole read does, with the same samples.
`make test` runs a bounded number of examples (seconds); `make fuzz` (DYNROUGH_FUZZ=1) a
long run.
"""
import contextlib
import os
import shutil
import tempfile
import warnings

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings, strategies as st  # noqa: E402

import dynrough as dr  # noqa: E402

FUZZ = os.environ.get("DYNROUGH_FUZZ") == "1"
settings.register_profile("io-fuzz-test", max_examples=250, deadline=None, derandomize=True,
                          suppress_health_check=[HealthCheck.too_slow,
                                                 HealthCheck.function_scoped_fixture])
settings.register_profile("io-fuzz-long", max_examples=60000, deadline=None,
                          suppress_health_check=[HealthCheck.too_slow,
                                                 HealthCheck.function_scoped_fixture])
PROFILE = "io-fuzz-long" if FUZZ else "io-fuzz-test"

SEEDS = [
    b"station_m,z_mm\n0,1.5\n0.25,2\n0.5,-1\n0.75,0.25\n1.0,3\n1.25,2\n",
    b"# survey\nstation_m;left_mm;right_mm\n0,00;1,5;2\n0,25;2,5;1\n0,50;3;0\n0,75;1;1\n",
    b"Route 9\nOperator: X\n\nDistance (ft), Elevation (in)\r\n0.00, 0.10\r\n0.25, 0.12\r\n"
    b"0.50, 0.09\r\n0.75, 0.11\r\n",
    b"1.5\n2\nnan\n3\n4.25\n5\n",
    b"x z_um\n0 10\n1 12\n2 -\n3 14\n4 15\n",
    b"ERDFILEV2.00\n    2,     5,    -1,     1,     5,  0.0250,   -1,\nTITLE   t\n"
    b"SHORTNAMLEFT    RIGHT\nUNITSNAMmm      mm\nXUNITS  m\nEND\n1 2\n3 4\n5 6\n7 8\n9 10\n",
    b"ERDFILEV2.00\n 1, 4, -1, 1, 5, 0.25, -1,\nUNITSNAMin\nXUNITS  ft\nXSTART  10\nEND\n"
    b"1 2 3\n4\n",
]
TOKENS = [b"nan", b"inf", b"-inf", b"1e999", b"1e-400", b"-", b"--", b"NA", b",", b";", b"\t",
          b"|", b" ", b"\n", b"\r", b"\r\n", b"\f", b"\v", b"\x00", b"\x01", b"\xff", b"\xb5",
          "\u2028".encode(), b"#", b'"', b"9" * 30, b"0." + b"1" * 820, b"ERDFILEV2.00\n",
          b"END\n", b"0x10", b"-0", b"1.5.2", b"e5", b"1e", b"+", b".", b"1,5", b"\xef\xbb\xbf",
          b"(mm)", b"_inches", b"[furlong]", b"1" * 70000 + b"\n", b"99999999999999999999"]


@st.composite
def mutated(draw):
    if draw(st.integers(0, 9)) == 0:
        return draw(st.binary(max_size=300))
    data = bytearray(draw(st.sampled_from(SEEDS)))
    for _ in range(draw(st.integers(0, 4))):
        op = draw(st.integers(0, 4))
        pos = draw(st.integers(0, len(data)))
        if op == 0:
            data[pos:pos] = draw(st.sampled_from(TOKENS))
        elif op == 1:
            data[pos:pos + draw(st.integers(1, 8))] = b""
        elif op == 2:
            data[pos:pos + 1] = draw(st.sampled_from(TOKENS))
        elif op == 3:   # repeat a line
            start = data.rfind(b"\n", 0, pos) + 1
            end = data.find(b"\n", pos)
            end = len(data) if end < 0 else end + 1
            data[end:end] = data[start:end] * draw(st.integers(1, 3))
        else:
            del data[pos:]
    return bytes(data)


options = st.fixed_dictionaries({}, optional={
    "fill_gaps": st.integers(1, 4),
    "resample": st.sampled_from([0.1, 0.25, 1e-9, 0.0762]),
    "units": st.sampled_from(["mm", "in", "m", "furlong"]),
    "decimal": st.sampled_from([".", ","]),
    "delimiter": st.sampled_from([",", ";", " ", "\t"]),
    "dx": st.sampled_from([0.25, 1e-9]),
})


@contextlib.contextmanager
def scratch(factory):
    """A fresh directory per example, removed after it (pytest's mktemp numbers its
    directories by listing the base directory: quadratic over tens of thousands)."""
    base = factory.getbasetemp()
    d = tempfile.mkdtemp(dir=base, prefix="fz-")
    try:
        yield d
    finally:
        shutil.rmtree(d, ignore_errors=True)


def check_profiles(ps):
    for p in ps:
        assert isinstance(p, dr.Profile) and len(p) >= 2
        assert np.isfinite(p.z).all() and np.isfinite(p.dx) and p.dx > 0 and np.isfinite(p.x0)


def attempt(fn):
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", dr.DynroughWarning)
            with dr.limits(max_memory=64 << 20, max_seconds=5.0):
                return fn(), None
    except (ValueError, TypeError) as exc:
        msg = str(exc)
        assert len(msg) < 700, msg[:2000]
        return None, exc


@settings.get_profile(PROFILE)
@given(data=mutated(), opts=options, ext=st.sampled_from(["csv", "erd", "txt"]),
       chunksize=st.integers(2, 5))
def test_importer_fuzz(tmp_path_factory, data, opts, ext, chunksize):
    with scratch(tmp_path_factory) as d:
        path = os.path.join(d, f"f.{ext}")
        with open(path, "wb") as f:
            f.write(data)
        run_one(path, opts, chunksize)


def run_one(path, opts, chunksize):
    whole, err = attempt(lambda: dr.read_profiles(path, **opts))
    if whole is not None:
        check_profiles(whole)
    parts, err2 = attempt(lambda: list(dr.read_profiles(path, chunksize=chunksize, **opts)))
    assert (err is None) == (err2 is None), (err, err2)
    if whole is not None:
        for c in range(len(whole)):
            chunked = np.concatenate([p[c].z for p in parts])
            assert np.array_equal(chunked, whole[c].z)
            assert all(p[c].dx == whole[c].dx for p in parts)
    # read_profile on one channel agrees with read_profiles
    one, err3 = attempt(lambda: dr.read_profile(path, channel=0, **opts))
    if one is not None and whole is not None:
        assert np.array_equal(one.z, whole[0].z)

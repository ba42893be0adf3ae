"""The bad-input catalogue (issue 14): every public signature, every parameter, a set of
hostile values.

The cases are generated, not listed: the public callables are found by walking
``dynrough`` and its public modules (``__all__``, else the names a module defines), each
class contributing its constructor and its public methods; :data:`ENTRIES` gives each one
a valid baseline call, and every parameter in turn is replaced by each value of the
hostile set of its kind (:func:`hostile`: non-finite, zero, negative, out-of-range and
huge numbers, Python ints beyond double range, wrong types, ragged/empty/2-D/complex/
string/object arrays, duck-typed and extreme cars, pavements, profiles and spectra,
sizes that ask for absurd work, bad paths). A case passes when the call

* raises ``ValueError`` or ``TypeError`` whose message names the argument (the
  parameter, or for a constructor's extreme instance one of its fields), at most a few
  hundred characters, without "dynrough status" or a temporary file's name -- or, for a
  path, an ``OSError`` naming the path the user gave; or
* returns a finite, sane result: every number reachable from it (arrays, dataclass
  fields, tuples, properties and zero-argument methods of the dynrough objects it
  returns, the items of an iterator it returns) is finite;

and never raises anything else (OverflowError, AttributeError, ZeroDivisionError,
MemoryError, IndexError, KeyError, ...), never takes more than 10 s and never grows the
process by more than 2 GiB. Every case runs under ``dr.limits(max_memory=2**31,
max_seconds=10)`` with the address space capped 2.25 GiB above its current size, so that
an entry point that does not check its work fails here with a MemoryError instead of
taking the machine; a watchdog ends the run with a traceback if a case hangs.

A new public callable without an entry fails :func:`test_every_public_callable_is_catalogued`.

Run ``python tests/test_bad_input.py`` (against the installed package) for a table of
the failures by kind.
"""
import argparse
import contextlib
import dataclasses
import decimal
import faulthandler
import fractions
import inspect
import io as _stdio
import math
import os
import pathlib
import pkgutil
import re
import resource
import sys
import tempfile
import time
import types

import numpy as np
import pytest

import dynrough as dr

# --------------------------------------------------------------------------
# limits of one case
# --------------------------------------------------------------------------
MAX_SECONDS = 10.0          # wall time of one case [s] (issue 14)
MAX_MEMORY = 2 ** 31        # bytes one case may add to the process (issue 14)
WATCHDOG = 60.0             # a case still running after this is a hang: dump and exit
_PAGE = os.sysconf("SC_PAGE_SIZE")


# --------------------------------------------------------------------------
# baseline data: small, deterministic, each call well under 50 ms
# --------------------------------------------------------------------------
def _road(length=200.0, dx=0.1, seed=7, cls="C"):
    return dr.synthesize(dr.ISO8608(cls), length=length, dx=dx, seed=seed)


ROAD = _road()                                      # 2001 samples, 200 m
ROAD2 = _road(seed=8)
FINE = _road(length=60.0, dx=0.01, seed=9)          # for the rig
CAR = dr.QuarterCar.truck()
PAV = dr.Pavement.asphalt()
SPEC = dr.psd(ROAD, nperseg=256)
FIT = dr.fit_psd(SPEC)
MODEL = dr.ISO8608("C")
OMEGA = np.linspace(0.0, 300.0, 64)
FREQ = np.logspace(-2, 1, 32)                       # spatial frequencies [cycles/m]


def _lazy(fn):
    """A value computed once, on first use (keeps collection fast)."""
    box = []

    def get():
        if not box:
            box.append(fn())
        return box[0]
    return get


RIG = _lazy(lambda: dr.simulate_rig([FINE], speed=20.0, duration=2.0, fs=1000.0, seed=1))
REC = lambda: RIG()[0]                              # noqa: E731  an InertialRecord
TRACKS = _lazy(lambda: dr.inertial_profile(REC(), dx=0.05, cutoff=20.0))
DYN = _lazy(lambda: dr.dynamic_roughness(ROAD, CAR, PAV, speed=20.0))
ENS = _lazy(lambda: dr.ensemble_statistics(MODEL, CAR, PAV, speed=20.0, n=10, length=20.0,
                                           dx=0.1))     # is_stationary needs 10 members
PIECE = _lazy(lambda: dr.piecewise_psd(ROAD, window=50.0))
RESP = _lazy(lambda: CAR.response_psd(MODEL, 20.0, num=64))


def _chunks(p=ROAD, n=4):
    k = p.z.size // n
    return [dr.Profile(p.z[i:i + k], p.dx, x0=p.x0 + i * p.dx) for i in range(0, p.z.size, k)]


class Dir:
    """The catalogue's scratch folder (made by the session fixture)."""
    path = None


def _tmp(name):
    return os.path.join(Dir.path, name)


def _csv_file():
    return _tmp("road.csv")


def _inertial_file():
    return _tmp("run.csv")


_SEQ = [0]


def _fresh_dir(what):
    """A new, empty folder path (not created) for a case's output."""
    _SEQ[0] += 1
    return _tmp(f"{what}-{_SEQ[0]}")


def _network():
    """The catalogue of a one-file synthetic survey network (made once)."""
    return _tmp("net/catalogue.csv")


def _survey_units():
    return dr.survey._units(dr.survey.catalogue(_network()))


def _survey_out():
    return _tmp("survey-out")


def _make_files(d):
    Dir.path = str(d)
    dr.survey.synthetic_network(_tmp("net"), roads=1, lanes=1, directions=("N",), sections=1,
                                length=50.0, dx=0.25, broken=())
    dr.survey.run(_network(), _survey_out(), scheduler="sync", progress=False)
    dr.write_profile(ROAD, _csv_file())
    rec = REC()
    with open(_inertial_file(), "w") as fh:
        fh.write("# names = centre\nt,distance,h1,a1\n")
        for row in zip(rec.t, rec.distance, rec.height[0], rec.accel[0]):
            fh.write(",".join(f"{v:.17g}" for v in row) + "\n")
    with open(_tmp("binary.csv"), "wb") as fh:
        fh.write(bytes(range(256)) * 8)
    open(_tmp("empty.csv"), "w").close()
    with open(_tmp("header-only.csv"), "w") as fh:
        fh.write("x,z\n")
    with open(_tmp("nan.csv"), "w") as fh:
        fh.write("x,z\n0,0\n0.1,nan\n0.2,1e400\n")
    with open(_tmp("huge.csv"), "w") as fh:
        fh.write("x,z\n0,1e308\n0.1,-1e308\n0.2,1e308\n")
    os.mkfifo(_tmp("fifo.csv"))
    os.mkdir(_tmp("folder.csv"))


# --------------------------------------------------------------------------
# hostile values: (label, factory) pairs; a factory makes a fresh value per case
# --------------------------------------------------------------------------
class Duck:
    """An object with the attributes of the real one, but not an instance of it."""

    def __init__(self, **kw):
        self.__dict__.update(kw)


def _const(v):
    return lambda: v


def _values(*pairs):
    """[(label, factory)]: a lambda is a factory; anything else (a class too) a constant."""
    return [(label, v if isinstance(v, types.LambdaType) and v.__name__ == "<lambda>"
             else _const(v)) for label, v in pairs]


UNIVERSAL = _values(
    ("nan", math.nan), ("inf", math.inf), ("-inf", -math.inf), ("zero", 0.0), ("int0", 0),
    ("neg", -1.0), ("int-1", -1), ("denormal", 5e-324), ("1e308", 1e308), ("-1e308", -1e308),
    ("10**400", 10 ** 400), ("-10**400", -10 ** 400), ("2**63", 2 ** 63),
    ("np.float32-nan", np.float32("nan")), ("np.int64-max", np.int64(2 ** 63 - 1)),
    ("longdouble-1e4000", lambda: np.longdouble("1e4000")),
    ("Decimal-NaN", decimal.Decimal("NaN")), ("Decimal-1e400", decimal.Decimal("1e400")),
    ("Fraction-10**400/3", fractions.Fraction(10 ** 400, 3)),
    ("complex", 1 + 1j), ("True", True), ("None", None), ("str", "abc"), ("numeric-str", "1.5"),
    ("bytes", b"1"), ("object", lambda: object()), ("dict", lambda: {}),
    ("empty-list", lambda: []), ("a-class", int),
    ("ragged", lambda: [[1.0, 2.0], [3.0]]), ("2-D", lambda: np.ones((3, 3))),
    ("0-d-nan", lambda: np.array(np.nan)), ("complex-array", lambda: np.ones(8, complex)),
    ("str-array", lambda: np.array(["a", "b"])),
    ("object-array", lambda: np.array([object(), object()])),
    ("stride0-1e12", lambda: np.broadcast_to(np.float64(1.0), (10 ** 12,))),
)

_ARRAY = _values(
    ("arr-empty", lambda: np.empty(0)), ("arr-nan", lambda: np.array([1.0, np.nan, 2.0])),
    ("arr-inf", lambda: np.array([1.0, np.inf, 2.0])), ("arr-1", lambda: np.array([1.0])),
    ("arr-1e308", lambda: np.array([1e308, -1e308, 1e308, 5.0])),
    ("arr-1e160", lambda: np.full(40, 1e160)), ("arr-zeros", lambda: np.zeros(40)),
    ("arr-negative", lambda: -np.linspace(1.0, 40.0, 40)),
    ("arr-int-huge", lambda: np.array([2 ** 62, -2 ** 62], dtype=np.int64)),
    ("arr-bool", lambda: np.ones(40, bool)), ("arr-float32", lambda: np.ones(40, np.float32)),
    ("arr-big-endian", lambda: np.linspace(0.0, 1.0, 40).astype(">f8")),
    ("arr-strided", lambda: np.linspace(0.0, 1.0, 80)[::2]),
    ("arr-3-D", lambda: np.ones((2, 2, 2))),
    ("list-of-str", lambda: ["1", "2", "x"]), ("list-with-None", lambda: [1.0, None, 2.0]),
    ("masked", lambda: np.ma.masked_array(np.ones(40), mask=[i % 3 == 0 for i in range(40)])),
    ("ragged-arrays", lambda: [np.ones(3), np.ones(2)]),
)

_SCALAR = _values(
    ("1e-300", 1e-300), ("1e-12", 1e-12), ("1e12", 1e12), ("1e300", 1e300), ("-1e-300", -1e-300),
    ("np.float64-nan", np.float64("nan")), ("0-d-array", lambda: np.array(2.5)),
    ("1-elem-array", lambda: np.array([2.5])), ("pair", (1.0, 2.0)),
)

_INT = _values(
    ("1.5", 1.5), ("3.0", 3.0), ("10**9", 10 ** 9), ("2**40", 2 ** 40), ("10**18", 10 ** 18),
    ("-5", -5), ("np.int64-7", np.int64(7)), ("np.uint64-max", np.uint64(2 ** 64 - 1)),
)

_CHOICE = _values(("bogus", "bogus"), ("empty-str", ""), ("upper", "LINEAR"),
                  ("padded", " hann "), ("bytes-choice", b"hann"), ("int1", 1))

_BOOL = _values(("str-no", "no"), ("int2", 2), ("np.bool_", np.bool_(True)))

_PAIR = _values(("pair-nan", (math.nan, 1.0)), ("pair-reversed", (2.0, 1.0)),
                ("pair-equal", (1.0, 1.0)), ("pair-0-inf", (0.0, math.inf)),
                ("one-elem", (1.0,)), ("three-elem", (0.1, 1.0, 2.0)), ("pair-str", ("a", "b")),
                ("pair-None", (None, None)), ("pair-10**400", (1.0, 10 ** 400)),
                ("nested", ((0.1, 1.0), (2.0, 3.0))))


_PROFILE = _values(
    ("prof-1-sample", lambda: dr.Profile([0.0], 0.1)),
    ("prof-2-samples", lambda: dr.Profile([0.0, 1e-3], 0.1)),
    ("prof-20-samples", lambda: dr.Profile(ROAD.z[:20], 0.1)),
    ("prof-zeros", lambda: dr.Profile(np.zeros(2001), 0.1)),
    ("prof-1e308", lambda: dr.Profile(np.resize([1e308, -1e308], 2001), 0.1)),
    ("prof-1e160", lambda: dr.Profile(ROAD.z * 1e160, 0.1)),
    ("prof-1e-300", lambda: dr.Profile(ROAD.z * 1e-300, 0.1)),
    ("prof-dx-1e-300", lambda: dr.Profile(ROAD.z, 1e-300)),
    ("prof-dx-1e-6", lambda: dr.Profile(ROAD.z, 1e-6)),
    ("prof-dx-1e300", lambda: dr.Profile(ROAD.z, 1e300)),
    ("prof-dx-1e6", lambda: dr.Profile(ROAD.z, 1e6)),
    ("prof-x0-1e300", lambda: dr.Profile(ROAD.z, 0.1, x0=1e300)),
    ("duck-profile", lambda: Duck(z=ROAD.z.copy(), dx=0.1, x0=0.0, name=None, x=ROAD.x,
                                   length=ROAD.length)),
    ("raw-array", lambda: ROAD.z.copy()), ("list-of-floats", lambda: list(ROAD.z[:50])),
    ("chunks", lambda: _chunks()),
    ("chunks-gap", lambda: [dr.Profile(ROAD.z[:1000], 0.1),
                            dr.Profile(ROAD.z[1000:], 0.1, x0=150.0)]),
    ("chunks-dx-change", lambda: [dr.Profile(ROAD.z[:1000], 0.1),
                                  dr.Profile(ROAD.z[1000:], 0.2, x0=100.0)]),
    ("chunks-of-arrays", lambda: [ROAD.z[:1000], ROAD.z[1000:]]),
    ("generator-of-None", lambda: (None for _ in range(3))),
    ("spectrum-instead", lambda: SPEC), ("car-instead", lambda: CAR),
)

_CAR = _values(
    ("duck-car", lambda: Duck(**dataclasses.asdict(CAR), static_load=CAR.static_load)),
    ("car-class", lambda: dr.QuarterCar), ("car-name", "truck"), ("pav-instead", lambda: PAV),
    ("car-cs-1e-6", lambda: dr.QuarterCar(4500.0, 500.0, 4e5, 1e-6, 1.75e6, 0.0)),
    ("car-undamped", lambda: dr.QuarterCar(4500.0, 500.0, 4e5, 0.0, 1.75e6, 0.0)),
    ("car-kt-max", lambda: _extreme_car("kt")), ("car-ms-min", lambda: _extreme_car("ms", lo=True)),
    ("car-tuple", lambda: tuple(dataclasses.astuple(CAR))),
)

_PAV = _values(
    ("duck-pav", lambda: Duck(**dataclasses.asdict(PAV), beta=PAV.beta,
                              critical_speed=PAV.critical_speed)),
    ("pav-class", lambda: dr.Pavement), ("pav-name", "asphalt"), ("car-instead", lambda: CAR),
    ("pav-damping-1e-7", lambda: dr.Pavement.asphalt(damping_ratio=1e-7)),
    ("pav-K-1e-9", lambda: dr.Pavement(PAV.EI, PAV.m, 1e-9, 1e5)),
    ("pav-C-1e-3", lambda: dr.Pavement(PAV.EI, PAV.m, PAV.K, 1e-3)),
    ("pav-undamped", lambda: dr.Pavement(PAV.EI, PAV.m, PAV.K, 0.0)),
)

_SPECTRUM = _values(
    ("duck-spectrum", lambda: Duck(n=SPEC.n.copy(), G=SPEC.G.copy(), dx=SPEC.dx,
                                   nperseg=SPEC.nperseg)),
    ("n-G-tuple", lambda: (SPEC.n.copy(), SPEC.G.copy())),
    ("spec-G-nan", lambda: dataclasses.replace(SPEC, G=np.full_like(SPEC.G, np.nan))),
    ("spec-G-zero", lambda: dataclasses.replace(SPEC, G=np.zeros_like(SPEC.G))),
    ("spec-G-negative", lambda: dataclasses.replace(SPEC, G=-SPEC.G)),
    ("spec-G-1e308", lambda: dataclasses.replace(SPEC, G=np.full_like(SPEC.G, 1e308))),
    ("spec-n-short", lambda: dataclasses.replace(SPEC, n=SPEC.n[:3], G=SPEC.G[:3])),
    ("spec-n-mismatch", lambda: dataclasses.replace(SPEC, G=SPEC.G[:-5])),
    ("spec-2-D", lambda: dataclasses.replace(SPEC, G=np.vstack([SPEC.G, SPEC.G]))),
    ("model-instead", lambda: MODEL), ("profile-instead", lambda: ROAD),
)

_MODEL = _values(
    ("two-slope-1e308", lambda: dr.TwoSlope(1e308, 2.0, 2.0)),
    ("two-slope-1e-300", lambda: dr.TwoSlope(1e-300, 2.0, 2.0)),
    ("two-slope-steep", lambda: dr.TwoSlope(1e-6, 300.0, 300.0)),
    ("tabulated-1e308", lambda: dr.TabulatedPSD([1e-3, 10.0], [1.7e308, 1e308])),
    ("n-G-tuple-nan", lambda: (np.array([0.01, 1.0]), np.array([np.nan, 1e-6]))),
    ("n-G-tuple", lambda: (np.array([0.01, 1.0, 5.0]), np.array([1e-4, 1e-6, 1e-8]))),
    ("duck-model", lambda: Duck(evaluate=lambda n: np.full(np.shape(n), np.nan), n0=1.0)),
    ("class-letter", "C"), ("class-bogus", "Z"), ("spectrum-model", lambda: SPEC),
    ("fit-model", lambda: FIT), ("car-instead", lambda: CAR),
)

_PATH = _values(
    ("missing-file", lambda: _tmp("no-such-file.csv")),
    ("missing-folder", lambda: _tmp("no/such/folder.csv")),
    ("folder", lambda: _tmp("folder.csv")), ("empty-file", lambda: _tmp("empty.csv")),
    ("header-only", lambda: _tmp("header-only.csv")), ("binary-file", lambda: _tmp("binary.csv")),
    ("nan-file", lambda: _tmp("nan.csv")), ("huge-values-file", lambda: _tmp("huge.csv")),
    ("fifo", lambda: _tmp("fifo.csv")), ("dev-zero", "/dev/zero"), ("dev-null", "/dev/null"),
    ("nul-in-path", lambda: _tmp("a\0b.csv")), ("empty-path", ""),
    ("bytes-path", lambda: os.fsencode(_csv_file())), ("pathlib", lambda: pathlib.Path(_csv_file())),
    ("bad-fd", 987654),
)

_OUTPATH = _values(
    ("missing-folder", lambda: _tmp("no/such/folder/out.csv")),
    ("folder", lambda: _tmp("folder.csv")), ("nul-in-path", lambda: _tmp("a\0b.csv")),
    ("empty-path", ""), ("dev-full", "/dev/full"), ("bytes-path", lambda: os.fsencode(_tmp("o.csv"))),
    ("unknown-suffix", lambda: _tmp("out.xyz")), ("bad-fd", 987654),
    ("file-as-folder", lambda: _tmp("road.csv/out.csv")),
)

_KIND = {"array": _ARRAY, "scalar": _SCALAR, "int": _INT, "choice": _CHOICE, "bool": _BOOL,
         "pair": _PAIR, "profile": _PROFILE, "car": _CAR, "pav": _PAV, "spectrum": _SPECTRUM,
         "model": _MODEL, "path": _PATH, "outpath": _OUTPATH}


def _extreme_car(name, lo=False):
    """The car with one parameter at the edge of the accepted range (the widest the
    constructor takes), found by bisection in the exponent."""
    base = dataclasses.asdict(CAR)
    good, bad = base[name], (1e-320 if lo else 1e320)
    for _ in range(60):
        trial = math.sqrt(good * bad) if bad > 0 and good > 0 else (good + bad) / 2
        try:
            dr.QuarterCar(**{**base, name: trial})
            good = trial
        except ValueError:
            bad = trial
    return dr.QuarterCar(**{**base, name: good})


def hostile(kind):
    """The hostile values for a parameter of `kind` (see :data:`_KIND`)."""
    return UNIVERSAL + _KIND.get(kind, [])


# --------------------------------------------------------------------------
# the entries: a valid baseline call of every public callable
# --------------------------------------------------------------------------
@dataclasses.dataclass
class Entry:
    """A public callable and a valid baseline call of it.

    name : its public name ("psd", "QuarterCar.frf", "plot.road_psd")
    target : the callable (for a method: a function making a fresh instance and
        returning the bound method, named by ``method``)
    base : valid values of the required (and any chosen optional) parameters; a
        callable value is called per case for a fresh object
    kinds : the kind of each parameter, where the default's type does not say it
    extra : keyword names a ``**kwargs`` parameter takes (perturbed like parameters)
    names : other words a message may use for a parameter (e.g. a constructor's field
        names for an instance built from them)
    """
    name: str
    target: object
    base: dict = dataclasses.field(default_factory=dict)
    kinds: dict = dataclasses.field(default_factory=dict)
    extra: dict = dataclasses.field(default_factory=dict)
    names: dict = dataclasses.field(default_factory=dict)
    method: str = None
    skip_params: tuple = ()


def _fed(make):
    """A fresh stream fed the baseline road (finishing an empty stream is refused)."""
    s = make()
    s.update(ROAD)
    return s


def _m(make, method):
    """A bound method of a fresh instance from `make`."""
    return lambda: getattr(make(), method)


def _with_limits_restored(kw):
    old = dr.set_limits(**kw)
    dr.set_limits(**vars(old))
    return old


def _enter_limits(**kw):
    with dr.limits(**kw) as lim:
        return lim


def _fresh_welch():
    s = dr.WelchState(0.1, nperseg=256)
    s.update(ROAD)
    return s


def _fresh_iri_stream():
    return dr.IRIStream(0.1, segment=50.0)


def _fresh_sim_stream():
    return dr.SimulationStream(CAR, 20.0, 0.1)


def _fresh_rough_stream():
    return dr.dynamic_roughness(_chunks(), CAR, PAV, speed=20.0)


def _fresh_inertial_stream():
    return dr.InertialStream(dx=0.05, cutoff=20.0)


_STREAM_KW = dict(speed=20.0, span=None, span_start=None, coupling="one-way", start="ramp",
                  modes=None, mode_tol=1e-3, ppc=32.0, threads=None)
_PSD_KW = dict(nperseg=256, overlap=0.5, window="hann", detrend="linear", method="welch",
               threads=1)
_PSD_KINDS = dict(window="choice", detrend="choice", method="choice", nperseg="int",
                  threads="int", dx="scalar")
_DR_OPTIONS = dict(coupling="one-way", modes=None, mode_tol=1e-3, ppc=32.0, start="ramp",
                   threads=None, span_start=None, compare=False)
_DR_KINDS = dict(coupling="choice", start="choice", modes="int", ppc="scalar",
                 mode_tol="scalar", span="scalar", span_start="scalar", threads="int",
                 compare="bool", speed="scalar")
_CAR_FIELDS = tuple(f.name for f in dataclasses.fields(dr.QuarterCar))
_PAV_FIELDS = tuple(f.name for f in dataclasses.fields(dr.Pavement))

ENTRIES = [
    # -- limits --------------------------------------------------------------------
    Entry("set_limits", lambda: lambda **kw: _with_limits_restored(kw),
          extra=dict(max_memory=2.0 ** 30, max_seconds=10.0, max_samples=2 ** 30)),
    Entry("limits", lambda: _enter_limits,
          extra=dict(max_memory=2.0 ** 30, max_seconds=10.0, max_samples=2 ** 30)),
    # -- profiles --------------------------------------------------------------------
    Entry("Profile", lambda: dr.Profile, base=dict(z=lambda: ROAD.z.copy(), dx=0.1),
          kinds=dict(z="array", x0="scalar", name="choice")),
    Entry("Profile.detrend", _m(lambda: ROAD, "detrend"), kinds=dict(kind="choice")),
    Entry("Profile.resample", _m(lambda: ROAD, "resample"), base=dict(dx=0.2),
          kinds=dict(dx="scalar")),
    Entry("profile.iter_chunks", lambda: dr.profile.iter_chunks, base=dict(obj=_chunks),
          kinds=dict(obj="profile", name="choice"),
          names=dict(obj=["profile"])),       # `name` (default "profile") names it
    # -- road spectrum ----------------------------------------------------------------
    Entry("psd", lambda: dr.psd, base=dict(profile=ROAD, **_PSD_KW),
          kinds=dict(profile="profile", overlap="scalar", **_PSD_KINDS)),
    Entry("fit_psd", lambda: dr.fit_psd, base=dict(spec=SPEC),
          kinds=dict(spec="spectrum", w="scalar", n0="scalar", n_range="pair", fraction="int"),
          names=dict(spec=["spectrum"])),
    Entry("iso8608_class", lambda: dr.iso8608_class, base=dict(profile=ROAD),
          kinds=dict(profile="profile", n_range="pair", fraction="int", **_PSD_KINDS),
          names=dict(profile=["spectrum"]),   # its spectrum's (e.g. an empty band)
          extra=_PSD_KW),
    Entry("synthesize", lambda: dr.synthesize,
          base=dict(model=MODEL, length=100.0, dx=0.1, seed=1),
          kinds=dict(model="model", length="scalar", dx="scalar", seed="int", n_range="pair",
                     x0="scalar")),
    Entry("Spectrum.bands", _m(lambda: SPEC, "bands"), kinds=dict(fraction="int")),
    Entry("Spectrum.to_temporal", _m(lambda: SPEC, "to_temporal"), base=dict(speed=20.0),
          kinds=dict(speed="scalar")),
    Entry("Spectrum.to_angular", _m(lambda: SPEC, "to_angular"), base=dict(speed=20.0),
          kinds=dict(speed="scalar")),
    Entry("Spectrum.variance", _m(lambda: SPEC, "variance")),
    Entry("TwoSlope", lambda: dr.TwoSlope, base=dict(Gq_n0=2e-6, w1=2.0, w2=1.5),
          kinds=dict(Gq_n0="scalar", w1="scalar", w2="scalar", n0="scalar")),
    Entry("TwoSlope.evaluate", _m(lambda: dr.TwoSlope(2e-6, 2.0, 1.5), "evaluate"),
          base=dict(n=FREQ), kinds=dict(n="array")),
    Entry("ISO8608", lambda: dr.ISO8608, base=dict(cls="C"), kinds=dict(cls="choice")),
    Entry("ISO8608.evaluate", _m(lambda: MODEL, "evaluate"), base=dict(n=FREQ),
          kinds=dict(n="array")),
    Entry("TabulatedPSD", lambda: dr.TabulatedPSD,
          base=dict(n=lambda: FREQ.copy(), G=lambda: 1e-6 * FREQ ** -2.0),
          kinds=dict(n="array", G="array", extrapolate="bool")),
    Entry("TabulatedPSD.evaluate",
          _m(lambda: dr.TabulatedPSD(FREQ, 1e-6 * FREQ ** -2.0), "evaluate"),
          base=dict(n=FREQ), kinds=dict(n="array")),
    Entry("PSDFit.evaluate", _m(lambda: FIT, "evaluate"), base=dict(n=FREQ),
          kinds=dict(n="array")),
    Entry("WelchState", lambda: dr.WelchState, base=dict(dx=0.1, nperseg=256),
          kinds=dict(dx="scalar", nperseg="int", overlap="scalar", window="choice",
                     detrend="choice", threads="int")),
    Entry("WelchState.update", _m(_fresh_welch, "update"),
          base=dict(chunk=lambda: dr.Profile(ROAD.z, 0.1, x0=200.1)), kinds=dict(chunk="profile")),
    Entry("WelchState.spectrum", _m(_fresh_welch, "spectrum")),
    # -- vehicle ----------------------------------------------------------------------
    Entry("QuarterCar", lambda: dr.QuarterCar, base=dataclasses.asdict(CAR),
          kinds={k: "scalar" for k in _CAR_FIELDS}),
    Entry("QuarterCar.golden", lambda: dr.QuarterCar.golden, kinds=dict(ms="scalar")),
    Entry("QuarterCar.passenger_car", lambda: dr.QuarterCar.passenger_car),
    Entry("QuarterCar.truck", lambda: dr.QuarterCar.truck),
    Entry("QuarterCar.natural_frequencies", _m(lambda: CAR, "natural_frequencies")),
    Entry("QuarterCar.state_space", _m(lambda: CAR, "state_space")),
    Entry("QuarterCar.discretize", _m(lambda: CAR, "discretize"), base=dict(dt=0.005),
          kinds=dict(dt="scalar")),
    Entry("QuarterCar.frf", _m(lambda: CAR, "frf"), base=dict(omega=OMEGA),
          kinds=dict(omega="array")),
    Entry("QuarterCar.tyre_force_frf", _m(lambda: CAR, "tyre_force_frf"), base=dict(omega=OMEGA),
          kinds=dict(omega="array", definition="choice")),
    Entry("QuarterCar.response_psd", _m(lambda: CAR, "response_psd"),
          base=dict(road=MODEL, speed=20.0, num=64),
          kinds=dict(road="model", speed="scalar", f="array", definition="choice", num="int")),
    Entry("QuarterCar.simulate", _m(lambda: CAR, "simulate"), base=dict(profile=ROAD, speed=20.0),
          kinds=dict(profile="profile", speed="scalar", x0="choice", g="scalar",
                     outputs="choice", threads="int")),
    Entry("QuarterCar.stream", _m(lambda: CAR, "stream"), base=dict(speed=20.0, dx=0.1),
          kinds=dict(speed="scalar", dx="scalar", x0="choice", g="scalar", outputs="choice",
                     station="scalar")),
    Entry("SimulationStream", lambda: dr.SimulationStream, base=dict(car=CAR, speed=20.0, dx=0.1),
          kinds=dict(car="car", speed="scalar", dx="scalar", x0="choice", g="scalar",
                     outputs="choice", station="scalar")),
    Entry("SimulationStream.update", _m(_fresh_sim_stream, "update"), base=dict(chunk=ROAD),
          kinds=dict(chunk="profile", threads="int")),
    Entry("SimulationStream.finish", _m(lambda: _fed(_fresh_sim_stream), "finish")),
    Entry("iri", lambda: dr.iri, base=dict(profile=ROAD),
          kinds=dict(profile="profile", segment="scalar", partial="bool", restart="bool",
                     base_length="scalar", init_length="scalar", threads="int")),
    Entry("mri", lambda: dr.mri, base=dict(left=ROAD, right=ROAD2),
          kinds=dict(left="profile", right="profile", segment="scalar", partial="bool",
                     restart="bool", base_length="scalar", init_length="scalar", threads="int")),
    Entry("iri_batch", lambda: dr.iri_batch,
          base=dict(profiles=lambda: np.vstack([ROAD.z, ROAD2.z, ROAD.z[::-1]]), dx=0.1),
          kinds=dict(profiles="array", dx="scalar", base_length="scalar", init_length="scalar",
                     threads="int")),
    Entry("iri_cumulative", lambda: dr.iri_cumulative, base=dict(profile=ROAD),
          kinds=dict(profile="profile", base_length="scalar", init_length="scalar")),
    Entry("IRIStream", lambda: dr.IRIStream, base=dict(dx=0.1, segment=50.0),
          kinds=dict(dx="scalar", segment="scalar", partial="bool", restart="bool",
                     base_length="scalar", init_length="scalar", station="scalar")),
    Entry("IRIStream.update", _m(_fresh_iri_stream, "update"), base=dict(chunk=ROAD),
          kinds=dict(chunk="profile", threads="int")),
    Entry("IRIStream.finish", _m(lambda: _fed(_fresh_iri_stream), "finish")),
    Entry("ResponsePSD.angular", _m(RESP, "angular"), base=dict(name="load"),
          kinds=dict(name="choice")),
    Entry("ResponsePSD.rms", _m(RESP, "rms")),
    # -- pavement ---------------------------------------------------------------------
    Entry("Pavement", lambda: dr.Pavement, base=dataclasses.asdict(PAV),
          kinds={k: "scalar" for k in _PAV_FIELDS}),
    Entry("Pavement.asphalt", lambda: dr.Pavement.asphalt,
          kinds=dict(damping_ratio="scalar", width="scalar")),
    Entry("Pavement.concrete", lambda: dr.Pavement.concrete,
          kinds=dict(damping_ratio="scalar", width="scalar")),
    Entry("Pavement.from_layer", lambda: dr.Pavement.from_layer, base=dict(E=5e9, h=0.2),
          kinds=dict(E="scalar", h="scalar", width="scalar", density="scalar",
                     subgrade_modulus="scalar", damping_ratio="scalar")),
    Entry("Pavement.receptance", _m(lambda: PAV, "receptance"), base=dict(omega=OMEGA),
          kinds=dict(omega="array", speed="scalar")),
    Entry("Pavement.stationary_receptance", _m(lambda: PAV, "stationary_receptance"),
          base=dict(omega=OMEGA), kinds=dict(omega="array")),
    Entry("Pavement.static_deflection", _m(lambda: PAV, "static_deflection"),
          base=dict(P=5e4), kinds=dict(P="scalar", x="array")),
    Entry("Pavement.deflection_bowl", _m(lambda: PAV, "deflection_bowl"),
          base=dict(P=5e4, speed=20.0, xi=lambda: np.linspace(-5.0, 5.0, 101)),
          kinds=dict(P="scalar", speed="scalar", xi="array")),
    Entry("Pavement.deflection_under_load", _m(lambda: PAV, "deflection_under_load"),
          base=dict(F=lambda: 5e4 + 1e3 * np.sin(np.arange(2000) * 0.05), dt=0.005, speed=20.0),
          kinds=dict(F="array", dt="scalar", speed="scalar", span="scalar", x_start="scalar",
                     modes="int", tol="scalar", memory_tol="scalar", threads="int")),
    Entry("Pavement.deflection_field", _m(lambda: PAV, "deflection_field"),
          base=dict(F=lambda: np.full(200, 5e4), dt=0.005, speed=20.0, span=20.0,
                    x=lambda: np.linspace(0.0, 20.0, 11)),
          kinds=dict(F="array", dt="scalar", speed="scalar", span="scalar", x="array",
                     x_start="scalar", modes="int", tol="scalar", threads="int")),
    Entry("Pavement.span_mode_count", _m(lambda: PAV, "span_mode_count"), base=dict(span=20.0),
          kinds=dict(span="scalar", tol="scalar")),
    Entry("Pavement.span_modes", _m(lambda: PAV, "span_modes"), base=dict(span=20.0, modes=20),
          kinds=dict(span="scalar", modes="int")),
    # -- roughness --------------------------------------------------------------------
    Entry("dynamic_roughness", lambda: dr.dynamic_roughness,
          base=dict(profile=ROAD, car=CAR, pav=PAV, speed=20.0),
          kinds=dict(profile="profile", car="car", pav="pav", **_DR_KINDS)),
    Entry("roughness.report", lambda: dr.roughness.report,
          base=dict(profile=ROAD, car=CAR, pav=PAV, speed=20.0),
          kinds=dict(profile="profile", car="car", pav="pav", **_DR_KINDS),
          extra=dict(modes=None, ppc=32.0)),
    Entry("roughness.transfer", lambda: dr.roughness.transfer,
          base=dict(car=CAR, pav=PAV, omega=OMEGA, speed=20.0),
          kinds=dict(car="car", pav="pav", omega="array", speed="scalar", coupling="choice")),
    Entry("DynamicRoughness.profile", _m(DYN, "profile"), kinds=dict(which="choice")),
    Entry("DynamicRoughness.psd", _m(DYN, "psd"), extra=dict(nperseg=256, window="hann"),
          kinds=dict(nperseg="int", window="choice")),
    Entry("DynamicRoughness.steady", _m(DYN, "steady"),
          kinds=dict(settle="scalar", end="scalar")),
    Entry("DynamicRoughness.summary", _m(DYN, "summary"),
          kinds=dict(settle="scalar", compare="bool")),
    Entry("DynamicRoughness.to_csv", _m(DYN, "to_csv"), base=dict(path=lambda: _tmp("dyn.csv")),
          kinds=dict(path="outpath")),
    Entry("DynamicRoughness.to_frame", _m(DYN, "to_frame")),
    Entry("roughness.RoughnessStream", lambda: dr.roughness.RoughnessStream,
          base=dict(chunks=_chunks, car=CAR, pav=PAV, **_STREAM_KW),
          kinds=dict(chunks="profile", car="car", pav="pav", **_DR_KINDS),
          names=dict(chunks=["profile"])),    # made by dynamic_roughness(profile=chunks)
    Entry("roughness.RoughnessStream.collect", _m(_fresh_rough_stream, "collect")),
    Entry("roughness.RoughnessStream.summary", _m(_fresh_rough_stream, "summary"),
          kinds=dict(settle="scalar")),
    Entry("roughness.RoughnessStream.to_csv", _m(_fresh_rough_stream, "to_csv"),
          base=dict(path=lambda: _tmp("stream.csv")), kinds=dict(path="outpath")),
    Entry("ensemble_statistics", lambda: dr.ensemble_statistics,
          base=dict(psd_model=MODEL, car=CAR, pav=PAV, speed=20.0, n=3, length=20.0, dx=0.1),
          kinds=dict(psd_model="model", car="car", pav="pav", speed="scalar", n="int",
                     span="scalar", length="scalar", dx="scalar", seed="int",
                     coupling="choice", approach="scalar", progress="bool", modes="int",
                     mode_tol="scalar", ppc="scalar"),
          extra=dict(modes=None, mode_tol=1e-3, ppc=32.0)),
    Entry("EnsembleStatistics.mean_zr", _m(ENS, "mean_zr"), kinds=dict(t="scalar")),
    Entry("EnsembleStatistics.std_zr", _m(ENS, "std_zr"), kinds=dict(t="scalar")),
    Entry("EnsembleStatistics.standard_error", _m(ENS, "standard_error"), kinds=dict(t="scalar")),
    Entry("EnsembleStatistics.autocorrelation", _m(ENS, "autocorrelation"),
          base=dict(t1=0.0, t2=0.05), kinds=dict(t1="scalar", t2="scalar", centered="bool")),
    Entry("EnsembleStatistics.is_stationary", _m(ENS, "is_stationary"),
          kinds=dict(alpha="scalar", points="int", lag="scalar")),
    Entry("piecewise_psd", lambda: dr.piecewise_psd, base=dict(signal=ROAD, window=50.0),
          kinds=dict(signal="profile", dx="scalar", dt="scalar", window="scalar", which="choice",
                     taper="choice", nperseg="int", overlap="scalar")),
    Entry("PiecewisePSD.band_variance", _m(PIECE, "band_variance"), base=dict(lo=0.1, hi=1.0),
          kinds=dict(lo="scalar", hi="scalar")),
    # -- files ------------------------------------------------------------------------
    Entry("read_profile", lambda: dr.read_profile, base=dict(path=_csv_file),
          kinds=dict(path="path", format="choice", channel="int", column="int", station="int",
                     units="choice", station_units="choice", dx="scalar", resample="scalar",
                     fill_gaps="choice", name="choice", decimal="choice", delimiter="choice",
                     skip="int", chunksize="int")),
    Entry("read_profiles", lambda: dr.read_profiles, base=dict(path=_csv_file),
          kinds=dict(path="path", format="choice", units="choice", station_units="choice",
                     dx="scalar", resample="scalar", fill_gaps="choice", decimal="choice",
                     delimiter="choice", skip="int", station="int", chunksize="int")),
    Entry("write_profile", lambda: dr.write_profile,
          base=dict(profiles=ROAD, path=lambda: _tmp("out.csv")),
          kinds=dict(profiles="profile", path="outpath", format="choice", units="choice",
                     title="choice")),
    # -- inertial profiler ------------------------------------------------------------
    Entry("InertialRecord", lambda: dr.InertialRecord,
          base=dict(t=lambda: np.arange(1000) / 1000.0, height=lambda: np.full(1000, 0.1),
                    accel=lambda: np.full(1000, 9.81), speed=lambda: np.full(1000, 20.0)),
          kinds=dict(t="array", height="array", accel="array", distance="array",
                     speed="array", sensor_y="array", accel_y="array", names="choice",
                     x0="scalar")),
    Entry("read_inertial", lambda: dr.read_inertial, base=dict(path=_inertial_file),
          kinds=dict(path="path", chunksize="int")),
    Entry("inertial_profile", lambda: dr.inertial_profile,
          base=dict(record=REC, cutoff=20.0),
          kinds=dict(dx="scalar", cutoff="scalar", order="int", zero_phase="bool",
                     min_speed="scalar", laser_range="pair", time_cutoff="scalar",
                     accel_offset="scalar")),
    Entry("InertialStream", lambda: dr.InertialStream, base=dict(cutoff=20.0),
          kinds=dict(dx="scalar", cutoff="scalar", order="int", min_speed="scalar",
                     laser_range="pair", time_cutoff="scalar", accel_offset="scalar")),
    Entry("InertialStream.update", _m(_fresh_inertial_stream, "update"), base=dict(rec=REC)),
    Entry("InertialProfiles.keys", _m(TRACKS, "keys")),
    Entry("InertialProfiles.segments", _m(TRACKS, "segments"), base=dict(name="centre"),
          kinds=dict(name="choice", min_length="scalar")),
    Entry("InertialProfiles.transverse", _m(TRACKS, "transverse"), base=dict(x=10.0),
          kinds=dict(x="scalar")),
    Entry("profile_agreement", lambda: dr.profile_agreement,
          base=dict(reference=ROAD, candidate=ROAD2),
          kinds=dict(reference="profile", candidate="profile", band="pair", max_shift="scalar",
                     order="int", min_overlap="scalar")),
    Entry("simulate_rig", lambda: dr.simulate_rig,
          base=dict(roads=lambda: [FINE], speed=20.0, duration=1.0, fs=1000.0),
          kinds=dict(roads="profile", car="car", road_y="array", sensor_y="array",
                     accel_y="array", wheel_y="array", speed="scalar", duration="scalar",
                     fs="scalar", mount="scalar", laser_resolution="scalar",
                     laser_noise="scalar", accel_noise="scalar", accel_bias="scalar",
                     gravity="bool", seed="int", names="choice")),
    # -- survey batches (Dask; the 'sync' scheduler keeps a case in this process) ------
    Entry("survey.catalogue", lambda: dr.survey.catalogue, base=dict(source=_network),
          kinds=dict(source="path")),
    Entry("survey.settings", lambda: dr.survey.settings,
          kinds=dict(tasks="choice", segment="scalar", window="scalar", vehicles="choice",
                     pavements="choice", speeds="array", read_options="any",
                     chunksize="int")),
    Entry("survey.compute_unit", lambda: dr.survey.compute_unit,
          base=dict(unit=lambda: _survey_units()[0], st=lambda: dr.survey.settings()),
          kinds=dict(sha256="choice", result_id="choice")),
    Entry("survey.run_group", lambda: dr.survey.run_group,
          base=dict(group=lambda: dr.survey._groups(_survey_units(), 2 ** 22)[0],
                    st=lambda: dr.survey.settings(), out=lambda: _fresh_dir("group")),
          kinds=dict(out="outpath", existing="array")),
    Entry("survey.run", lambda: dr.survey.run,
          base=dict(source=_network, out=lambda: _fresh_dir("run"), scheduler="sync",
                    progress=False),
          kinds=dict(source="path", out="outpath", tasks="choice", segment="scalar",
                     window="scalar", vehicles="choice", pavements="choice", speeds="array",
                     read_options="any", task_size="int", chunksize="int", scheduler="choice",
                     workers="int", threads="int", progress="bool", retries="int")),
    Entry("survey.read_table", lambda: dr.survey.read_table, base=dict(out=_survey_out),
          kinds=dict(out="path", table="choice", complete="bool")),
    Entry("survey.synthetic_network", lambda: dr.survey.synthetic_network,
          base=dict(folder=lambda: _fresh_dir("net"), roads=1, lanes=1, directions=("N",),
                    sections=1, length=50.0, broken=()),
          kinds=dict(folder="outpath", roads="int", lanes="int", directions="choice",
                     sections="int", length="scalar", dx="scalar", broken="choice",
                     seed="int", date="choice")),
    Entry("survey.Settings.as_dict", _m(lambda: dr.survey.settings(), "as_dict")),
    Entry("survey.Entry.meta", _m(lambda: dr.survey.catalogue(_network())[0], "meta")),
    # -- figures ----------------------------------------------------------------------
    Entry("plot.road_psd", lambda: dr.plot.road_psd, base=dict(spectrum=SPEC),
          kinds=dict(spectrum="spectrum", iso_classes="bool", bands="int", title="choice")),
    Entry("plot.profile", lambda: dr.plot.profile, base=dict(obj=ROAD),
          kinds=dict(obj="profile", highpass="scalar", title="choice", max_columns="int")),
    Entry("plot.frf", lambda: dr.plot.frf, base=dict(car=CAR),
          kinds=dict(car="car", f="array", title="choice")),
    Entry("plot.load_psd", lambda: dr.plot.load_psd, base=dict(response=RESP),
          kinds=dict(title="choice")),
    Entry("plot.deflection_bowl", lambda: dr.plot.deflection_bowl,
          base=dict(pavement=PAV, P=5e4, speed=20.0),
          kinds=dict(pavement="pav", P="scalar", speed="scalar", xi="array", title="choice",
                     label="choice")),
    Entry("plot.span_field", lambda: dr.plot.span_field,
          base=dict(W=lambda: np.zeros((20, 11)), x=lambda: np.linspace(0.0, 20.0, 11),
                    t=lambda: np.linspace(0.0, 1.0, 20)),
          kinds=dict(W="array", x="array", t="array", speed="scalar")),
    Entry("plot.ensemble", lambda: dr.plot.ensemble, base=dict(stats=ENS)),
]

#: Public callables without an entry, and why.
EXEMPT = {
    # records the library returns (frozen dataclasses, built by the library from checked
    # values): not validated on construction; their methods are catalogued above
    **{name: "result record" for name in (
        "Agreement", "Bands", "Discretisation", "DynamicRoughness", "EnsembleStatistics",
        "IRICumulative", "IRITable", "ISOGrade", "InertialProfiles", "Limits", "Modes", "PSDFit", "PiecewisePSD",
        "ResponsePSD", "ResponseRMS", "RoughnessPSD", "RoughnessSummary", "Simulation",
        "SpanModes", "Spectrum", "Stationarity")},
    "DynroughError": "exception class", "DynroughWarning": "exception class",
    "WorkLimitError": "exception class",
    **{name: "warning class" for name in ("CriticalSpeedWarning", "LiftOffWarning",
                                          "TransientWarning")}, "io.ProfileFileError": "exception class",
    "io.ProfileChunks": "the iterator read_profile(chunksize=) returns (catalogued through "
                        "read_profile's chunksize)",
    **{name: "the command line's plumbing (argparse subparsers); covered through the "
             "command line's main(argv)" for name in ("inertial.add_cli", "survey.add_cli")},
    **{name: "result record" for name in ("survey.BatchResult", "survey.Entry",
                                          "survey.Unit", "survey.Group", "survey.Settings")},
}

#: non-finite results that are documented: (entry, path in the result) -> why
NAN_OK = {
    **{("limits", f"result.{k}"): "math.inf: no limit (documented)"
       for k in ("max_memory", "max_seconds")},
    **{("Pavement", "result.damping_ratio"): "inf when K = 0 < C (documented)"},
}


# --------------------------------------------------------------------------
# discovery of the public API
# --------------------------------------------------------------------------
def _public_modules():
    mods = {"": dr}
    for info in pkgutil.iter_modules(dr.__path__):
        if not info.name.startswith("_"):
            mods[info.name] = __import__(f"dynrough.{info.name}", fromlist=["_"])
    return mods


def _own(obj, mod):
    m = getattr(obj, "__module__", None) or ""
    return m.startswith("dynrough") and (mod is dr or m == mod.__name__ or
                                         hasattr(mod, "__all__"))


def public_callables():
    """{public name: object} for every public function, class and method."""
    out, seen = {}, {}
    mods = _public_modules()
    for prefix, mod in sorted(mods.items(), key=lambda kv: kv[0] != ""):
        names = getattr(mod, "__all__", None)
        if names is None:
            names = [n for n in vars(mod) if not n.startswith("_")]
        for n in names:
            obj = getattr(mod, n)
            if isinstance(obj, types.ModuleType) or not callable(obj) or not _own(obj, mod):
                continue
            if id(obj) in seen:
                continue
            name = n if prefix == "" else f"{prefix}.{n}"
            seen[id(obj)] = name
            out[name] = obj
            if inspect.isclass(obj) and not issubclass(obj, BaseException):
                for mname, raw in vars(obj).items():
                    if mname.startswith("_") or isinstance(raw, property):
                        continue
                    if isinstance(raw, (staticmethod, classmethod)) or inspect.isfunction(raw):
                        out[f"{name}.{mname}"] = getattr(obj, mname)
    return out


# --------------------------------------------------------------------------
# case generation
# --------------------------------------------------------------------------
def _signature(entry):
    obj = _API[entry.name]
    params = list(inspect.signature(obj).parameters.values())
    if params and params[0].name in ("self", "cls") and inspect.isfunction(obj):
        params = params[1:]
    return params


_API = public_callables()


def _kind(entry, name, default):
    if name in entry.kinds:
        return entry.kinds[name]
    if isinstance(default, bool):
        return "bool"
    if isinstance(default, int):
        return "int"
    if isinstance(default, float):
        return "scalar"
    if isinstance(default, str):
        return "choice"
    if isinstance(default, tuple):
        return "pair"
    base = entry.base.get(name)   # factories are not called at collection
    for kind, cls in (("profile", dr.Profile), ("car", dr.QuarterCar), ("pav", dr.Pavement),
                      ("spectrum", dr.Spectrum), ("array", np.ndarray)):
        if isinstance(base, cls):
            return kind
    return "any"


def _params(entry):
    """[(name, kind)] of the parameters a case may perturb."""
    out = []
    for p in _signature(entry):
        if p.name.startswith("_") or p.name in entry.skip_params:
            continue
        if p.kind is p.VAR_KEYWORD:
            out += [(k, _kind(entry, k, v)) for k, v in entry.extra.items()]
            out.append(("bogus_keyword", "unknown-keyword"))
        elif p.kind is p.VAR_POSITIONAL:
            continue
        else:
            default = None if p.default is p.empty else p.default
            out.append((p.name, _kind(entry, p.name, default)))
    return out


def _cases():
    cases = []
    for entry in ENTRIES:
        if entry.name not in _API:
            continue
        for pname, kind in _params(entry):
            values = _values(("one", 1.0)) if kind == "unknown-keyword" else hostile(kind)
            for label, make in values:
                cases.append(pytest.param(entry, pname, label, make,
                                          id=f"{entry.name}:{pname}={label}"))
    return cases


CASES = _cases()


# --------------------------------------------------------------------------
# the command line: every option of every subcommand, from its parser
# --------------------------------------------------------------------------
#: the values a user may type, as text
CLI_VALUES = (("nan", "nan"), ("inf", "inf"), ("-inf", "-inf"), ("zero", "0"), ("neg", "-1"),
              ("1e308", "1e308"), ("1e400", "1e400"), ("400-digits", "9" * 400),
              ("1e-300", "1e-300"), ("word", "abc"), ("empty", ""), ("hex", "0x10"))

#: what a subcommand needs besides the option under test (files in the scratch folder);
#: None: not catalogued, with the reason
def _cli_base(cmd):
    road, run = "road.csv", "run.csv"
    return {"analyze": [road], "grade": [road], "iri": [road], "compare": ["C"],
            "synth": ["--class", "C", "--length", "100", "--dx", "0.1", "-o", "synth.csv"],
            "profile": [run], "batch": ["net/catalogue.csv", "--out", "batch-out"],
            "demo": []}.get(cmd, [])


def _cli_parser():
    from dynrough import cli

    parser = cli.build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return sub.choices


def _cli_cases():
    cases = []
    for cmd, p in _cli_parser().items():
        base = _cli_base(cmd)
        for action in p._actions:
            if not action.option_strings or action.nargs == 0 or isinstance(
                    action, (argparse._HelpAction, argparse._VersionAction)):
                continue
            flag = max(action.option_strings, key=len)
            if flag in base:                     # a required option given by the base
                continue
            for label, text in CLI_VALUES:
                cases.append(pytest.param(cmd, [*base, flag, text], flag, text,
                                          id=f"cli:{cmd}:{flag}={label}"))
        positional = [a for a in p._actions if not a.option_strings and a.dest != "help"]
        if positional and base and not base[0].startswith("-"):
            for label, text in (("missing", "no-such-file.csv"), ("folder", "folder.csv"),
                                ("fifo", "fifo.csv"), ("dev-zero", "/dev/zero"),
                                ("binary", "binary.csv"), ("empty-file", "empty.csv"),
                                ("nan-file", "nan.csv"), ("huge-values", "huge.csv"),
                                ("empty", "")):
                # argparse names a positional by its metavar ("argument FILE: ...")
                name = positional[0].metavar or positional[0].dest
                cases.append(pytest.param(cmd, [text, *base[1:]], name, text,
                                          id=f"cli:{cmd}:{positional[0].dest}={label}"))
    return cases


CLI_CASES = _cli_cases()


# --------------------------------------------------------------------------
# the reproducers of issue 14, each a case of its own: (id, call, words its refusal must
# use -- None: it must succeed with a finite result)
# --------------------------------------------------------------------------
def _road05(n=4001):
    return dr.Profile(_road(length=200.0, dx=0.05, seed=1).z[:n], 0.05)


def _two_way_car(cs):
    return lambda: dr.dynamic_roughness(_road05(), dr.QuarterCar(4500, 500, 4e5, cs, 1.75e6, 0),
                                        PAV, speed=20.0, coupling="two-way")


def _sparse_file():
    path = _tmp("sparse.csv")
    with open(path, "wb") as fh:
        fh.truncate(2 ** 31)              # 2 GB of holes: refused as binary, not read whole
    return path


def _wide_csv():
    path = _tmp("wide.csv")
    with open(path, "w") as fh:
        fh.write(",".join(f"c{i}" for i in range(10 ** 6)) + "\n")
        fh.write(",".join("0" for _ in range(10 ** 6)) + "\n")
    return path


REPRODUCERS = [
    ("two-way undamped car", _two_way_car(0.0), ["car", "cs"]),
    ("two-way car cs=1", _two_way_car(1.0), ["car", "cs"]),
    ("two-way car cs=1e-6", _two_way_car(1e-6), ["car", "cs"]),
    ("asphalt damping 1e-7 deflection_under_load",
     lambda: dr.Pavement.asphalt(damping_ratio=1e-7).deflection_under_load(
         np.full(10, 5e4), 1e-3, 20.0), ["pav", "pavement", "C"]),
    ("deflection_under_load dt=1e-9",
     lambda: PAV.deflection_under_load(np.full(10, 5e4), 1e-9, 20.0), ["dt"]),
    ("K=1e-9 one-way", lambda: dr.dynamic_roughness(
        _road05(), CAR, dr.Pavement(PAV.EI, PAV.m, 1e-9, 1e5), speed=20.0), ["K"]),
    ("K=1e-9 two-way", lambda: dr.dynamic_roughness(
        _road05(), CAR, dr.Pavement(PAV.EI, PAV.m, 1e-9, 1e5), speed=20.0,
        coupling="two-way"), ["K"]),
    ("C=1e-3, 8001 samples", lambda: dr.dynamic_roughness(
        dr.Profile(np.zeros(8001), 0.05), CAR, dr.Pavement(PAV.EI, PAV.m, PAV.K, 1e-3),
        speed=20.0), ["C"]),
    ("dx=1e-5 two-way, 4096 samples", lambda: dr.dynamic_roughness(
        dr.Profile(_road05().z[:4096], 1e-5), CAR, PAV, speed=20.0, coupling="two-way"),
     ["dx"]),
    ("dx=1e6 (a step of 5e4 s)", lambda: dr.dynamic_roughness(
        dr.Profile(ROAD.z, 1e6), CAR, PAV, speed=20.0, compare=True), ["dx", "dt"]),
    ("synthesize TwoSlope(1e308, 2, 2)",
     lambda: dr.synthesize(dr.TwoSlope(1e308, 2, 2), length=100.0, dx=0.1), ["model"]),
    ("psd(z * 1e160)", lambda: dr.psd(dr.Profile(_road05().z * 1e160, 0.05)), ["profile"]),
    ("iri_cumulative +-1e308",
     lambda: dr.iri_cumulative(dr.Profile(np.resize([1e308, -1e308], 400), 0.25)),
     ["profile"]),
    ("QuarterCar(kt=1e300)", lambda: dr.QuarterCar(400, 40, 2e4, 1.5e3, 1e300, 100), ["kt"]),
    ("frf([1e155])", lambda: CAR.frf([1e155]), ["omega"]),
    ("scalar(10**400)", lambda: dr.QuarterCar(10 ** 400, 40, 2e4, 1.5e3, 2e5, 100), ["ms"]),
    ("transfer(None, ...)", lambda: dr.roughness.transfer(None, PAV, [1.0], speed=20.0),
     ["car"]),
    ("duck-typed car", lambda: dr.dynamic_roughness(
        ROAD, Duck(**dataclasses.asdict(CAR)), PAV, speed=20.0), None),
    ("plot.road_psd(z)", lambda: dr.plot.road_psd(ROAD.z), ["spectrum"]),
    ("ragged input", lambda: CAR.frf([[1.0, 2.0], [3.0]]), ["omega"]),
    ("receptance at 1e40 rad/s", lambda: PAV.receptance([1e40], 20.0), ["omega"]),
    ("synthesize length < dx", lambda: dr.synthesize(MODEL, length=0.01, dx=0.1),
     ["length"]),
    ("profile on /dev/zero", lambda: dr.read_profile("/dev/zero"), ["/dev/zero"]),
    ("profile on a FIFO", lambda: dr.read_profile(_tmp("fifo.csv")), ["fifo.csv"]),
    ("profile on a 2 GB sparse file", lambda: dr.read_profile(_sparse_file()),
     ["sparse.csv"]),
    ("resample=1e-9", lambda: dr.read_profile(_csv_file(), resample=1e-9), ["resample"]),
    ("a 10**6-column CSV", lambda: dr.read_profile(_wide_csv()), ["wide.csv"]),
    ("read_profile(True)", lambda: dr.read_profile(True), ["path"]),
]


def run_reproducer(fn, words):
    """(kind, detail) of a reproducer: refused naming one of `words`, or (None) a finite
    result."""
    try:
        with dr.limits(max_memory=MAX_MEMORY, max_seconds=MAX_SECONDS):
            with _address_space_cap(MAX_MEMORY + 2 ** 28):
                faulthandler.dump_traceback_later(WATCHDOG, exit=True)
                t0 = time.perf_counter()
                result = _consume(fn())
                bad = _nonfinite(result)
    except (ValueError, TypeError, OSError) as exc:
        if words is None:
            return "refused", f"{type(exc).__name__}: {str(exc)[:300]}"
        return _judge_message(str(exc), words, exc)
    except Exception as exc:  # noqa: BLE001
        return type(exc).__name__, str(exc)[:300]
    finally:
        faulthandler.cancel_dump_traceback_later()
    if time.perf_counter() - t0 > MAX_SECONDS:
        return "slow", ""
    if words is not None:
        return "accepted", "expected a refusal naming " + " or ".join(words)
    return ("ok", "") if bad is None else ("non-finite result", bad)


def run_cli_case(cmd, args, flag, text):
    """Run ``main([cmd, *args])``: (kind, detail, seconds)."""
    from dynrough import cli

    out, err = _stdio.StringIO(), _stdio.StringIO()
    t0 = time.perf_counter()
    faulthandler.dump_traceback_later(WATCHDOG, exit=True)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            with dr.limits(max_memory=MAX_MEMORY, max_seconds=MAX_SECONDS):
                with _address_space_cap(MAX_MEMORY + 2 ** 28):
                    status = cli.main([cmd, *args])
    except SystemExit as exc:
        status = exc.code
    except BaseException as exc:  # noqa: BLE001 -- main must not raise
        return type(exc).__name__, str(exc)[:300], time.perf_counter() - t0
    finally:
        faulthandler.cancel_dump_traceback_later()
        import matplotlib.pyplot as plt
        plt.close("all")
    seconds = time.perf_counter() - t0
    msg = err.getvalue()
    lines = [ln for ln in msg.splitlines() if ln.strip()]
    if "Traceback" in msg:
        return "traceback", msg[-300:], seconds
    if status not in (0, 1, 2):
        return f"exit status {status!r}", msg[-300:], seconds
    if seconds > MAX_SECONDS:
        return "slow", f"{seconds:.1f} s", seconds
    if status:
        errs = [ln for ln in lines if "error" in ln]
        if not errs:
            return "no error line", msg[-300:], seconds
        last = errs[-1]
        names = [flag, flag.lstrip("-"), flag.lstrip("-").replace("-", "_")]
        if text:
            names.append(text[:40])
        if cmd == "batch" and status == 1 and "error row(s)" in last:
            return "ok", "", seconds    # documented: bad files become rows of `errors`
        if not any(n and n.lower() in last.lower() for n in names):
            return "option not named", last[:300], seconds
        if len(last) > 700:
            return "overlong message", f"{len(last)} characters", seconds
    return "ok", "", seconds


# --------------------------------------------------------------------------
# running one case
# --------------------------------------------------------------------------
def _resolve(v):
    return v() if callable(v) and not isinstance(v, type) else v


_BARE = ("setting an array element with a sequence", "could not convert", "object of type",
         "unsupported operand", "has no attribute", "not subscriptable", "must be real number",
         "invalid literal", "cannot be interpreted", "is not iterable", "division by zero",
         "math domain error", "index out of", "only length-1", "truth value of an array")


#: what a message may name for an object of a kind besides the parameter: the object's
#: own fields (a pavement's C, a profile's dx)
_KIND_WORDS = {"car": ["car", *(f.name for f in dataclasses.fields(dr.QuarterCar))],
               "pav": ["pav", "pavement", *(f.name for f in dataclasses.fields(dr.Pavement))],
               "profile": ["profile", "dx", "z", "x0"],
               "spectrum": ["spectrum", "spec"], "model": ["model", "road"]}


def _words(entry, pname):
    words = [pname]
    words += entry.names.get(pname, [])
    words += _KIND_WORDS.get(entry.kinds.get(pname), [])
    return words


def _names_argument(msg, words):
    return any(re.search(r"(?<![A-Za-z0-9_])" + re.escape(w) + r"(?![A-Za-z0-9_])", msg)
               for w in words)


def _nonfinite(obj, path="result", depth=0, seen=None):
    """The path of the first non-finite number reachable from `obj`, or None."""
    seen = set() if seen is None else seen
    if depth > 4 or id(obj) in seen:
        return None
    if obj is None or isinstance(obj, (str, bytes, bool, int, type, types.FunctionType)):
        return None
    if isinstance(obj, (float, np.floating, np.complexfloating, complex)):
        return None if np.isfinite(obj) else path
    if isinstance(obj, np.ndarray):
        if obj.dtype.kind in "fc":
            return None if np.all(np.isfinite(obj)) else path
        if obj.dtype == object:
            for i, v in enumerate(obj.flat):
                bad = _nonfinite(v, f"{path}[{i}]", depth + 1, seen)
                if bad:
                    return bad
        return None
    seen.add(id(obj))
    if isinstance(obj, (tuple, list)):
        for i, v in enumerate(obj[:10000]):
            bad = _nonfinite(v, f"{path}[{i}]", depth + 1, seen)
            if bad:
                return bad
        return None
    if isinstance(obj, dict):
        for k, v in list(obj.items())[:1000]:
            bad = _nonfinite(v, f"{path}[{k!r}]", depth + 1, seen)
            if bad:
                return bad
        return None
    if type(obj).__module__.startswith("pandas"):    # NaN is pandas' missing value
        num = obj.select_dtypes("number").to_numpy(dtype=float, na_value=0.0)
        return None if not np.any(np.isinf(num)) else path
    if dataclasses.is_dataclass(obj):
        for f in dataclasses.fields(obj):
            if not f.name.startswith("_"):
                bad = _nonfinite(getattr(obj, f.name), f"{path}.{f.name}", depth + 1, seen)
                if bad:
                    return bad
    return None


def _probe(obj, path="result"):
    """Properties and zero-argument methods of a dynrough object: [(path, value)].
    Exceptions propagate (to be judged like the call's own)."""
    out = []
    cls = type(obj)
    if not cls.__module__.startswith("dynrough") or isinstance(obj, BaseException):
        return out
    for name in sorted(dir(cls)):
        if name.startswith("_"):
            continue
        raw = inspect.getattr_static(cls, name, None)
        if isinstance(raw, property):
            out.append((f"{path}.{name}", getattr(obj, name)))
        elif inspect.isfunction(raw) and name not in _NO_PROBE:
            sig = inspect.signature(raw)
            req = [p for p in list(sig.parameters.values())[1:]
                   if p.default is p.empty and p.kind not in (p.VAR_KEYWORD, p.VAR_POSITIONAL)]
            if not req:
                out.append((f"{path}.{name}()", getattr(obj, name)()))
    return out


#: zero-argument methods not probed: they write files, or consume/duplicate what the
#: catalogue already calls as entries
_NO_PROBE = {"to_csv", "collect", "finish", "keys", "to_frame", "psd", "stream"}


def _consume(result):
    if isinstance(result, types.GeneratorType) or (hasattr(result, "__next__")
                                                   and hasattr(result, "__iter__")):
        return list(result)
    if type(result).__name__ == "RoughnessStream":
        return list(result)
    return result


@contextlib.contextmanager
def _address_space_cap(extra):
    """Cap the address space `extra` bytes above its current size (RLIMIT_AS)."""
    with open("/proc/self/statm") as fh:
        vsize = int(fh.read().split()[0]) * _PAGE
    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    cap = vsize + int(extra)
    if hard != resource.RLIM_INFINITY:
        cap = min(cap, hard)
    resource.setrlimit(resource.RLIMIT_AS, (cap, hard))
    try:
        yield
    finally:
        resource.setrlimit(resource.RLIMIT_AS, (soft, hard))


def _rss():
    with open("/proc/self/statm") as fh:
        return int(fh.read().split()[1]) * _PAGE


@dataclasses.dataclass
class Outcome:
    kind: str            # "ok" or the kind of failure
    detail: str
    seconds: float
    rss_growth: float


def run_case(entry, pname, label, make):
    """Run one case; return its :class:`Outcome`."""
    import matplotlib.pyplot as plt

    kwargs = {k: _resolve(v) for k, v in entry.base.items()}
    params = _signature(entry)
    for k, v in entry.extra.items():
        kwargs.setdefault(k, v)
    value = make()
    kwargs[pname] = value
    # parameters without a baseline keep their defaults; positional-only ones go first
    args = []
    for p in params:
        if p.kind is p.POSITIONAL_ONLY and p.name in kwargs:
            args.append(kwargs.pop(p.name))
    words = _words(entry, pname)
    if isinstance(value, (str, bytes, os.PathLike)) and value:
        words = words + [os.fsdecode(os.fspath(value))]
    if entry.kinds.get(pname) in ("path", "outpath"):
        # a file is named by its name, its descriptor, or as "the file name"
        words = words + ["file name", "profile file"] + (
            [f"file descriptor {value}"] if isinstance(value, int) else [])
    kind, detail = "ok", ""
    faulthandler.dump_traceback_later(WATCHDOG, exit=True)    # a hang ends the run, loudly
    rss0 = _rss()
    max0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    t0 = time.perf_counter()
    try:
        target = entry.target()
        with dr.limits(max_memory=MAX_MEMORY, max_seconds=MAX_SECONDS):
            with _address_space_cap(MAX_MEMORY + 2 ** 28):
                result = _consume(target(*args, **kwargs))
                bad = _nonfinite(result)
                if bad is None:
                    kind, detail, bad = _run_probes(result)
        if bad is not None and (entry.name, bad) not in NAN_OK:
            kind, detail = "non-finite result", bad
    except (ValueError, TypeError) as exc:
        kind, detail = _judge_message(str(exc), words, exc)
    except OSError as exc:       # a file or a network address: fine if it names it
        msg = str(exc)
        if _names_argument(msg, words) and not _temp_name(msg):
            kind = "ok"
        else:
            kind, detail = f"{type(exc).__name__}", msg[:300]
    except Exception as exc:  # noqa: BLE001 -- every other exception is a finding
        kind, detail = type(exc).__name__, str(exc)[:300]
    finally:
        faulthandler.cancel_dump_traceback_later()
        plt.close("all")
    seconds = time.perf_counter() - t0
    growth = max(_rss() - rss0,
                 resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024 - max0)
    if kind == "ok" and seconds > MAX_SECONDS:
        kind, detail = "slow", f"{seconds:.1f} s"
    if kind == "ok" and growth > MAX_MEMORY:
        kind, detail = "memory", f"{growth / 2 ** 30:.2f} GiB"
    return Outcome(kind, detail, seconds, growth)


def _temp_name(msg):
    return bool(re.search(r"\.dynrough-|\.tmp\b", msg))


def _run_probes(result):
    """Probe the result (and the items of a list result): (kind, detail, non-finite path).
    A probe has no argument of its own to name: a clear ValueError/TypeError from it is
    accepted (e.g. a short record's ``is_stationary()``), anything else is a finding."""
    items = [result] + (result if isinstance(result, list) else [])
    for k, item in enumerate(items):
        where = "result" if k == 0 else f"result[{k - 1}]"
        try:
            for path, v in _probe(item, where):
                bad = _nonfinite(_consume(v), path)
                if bad:
                    return "ok", "", bad
        except (ValueError, TypeError) as exc:
            msg = str(exc)
            kind, detail = _judge_message(msg, None, exc)
            if kind != "ok":
                return f"{kind} (probe of {where})", detail, None
        except Exception as exc:  # noqa: BLE001
            return f"{type(exc).__name__} (probe of {where})", str(exc)[:300], None
    return "ok", "", None


def _judge_message(msg, words, exc):
    """("ok", "") or (kind of failure, detail) for an exception's message; `words`: what
    it must name (None: nothing in particular)."""
    kind = type(exc).__name__
    if "dynrough status" in msg or re.search(r"status -\d", msg):
        return "status number in message", msg[:300]
    if len(msg) > 600:
        return "overlong message", f"{len(msg)} characters: {msg[:120]}..."
    if _temp_name(msg):
        return "temporary file name in message", msg[:300]
    if words is not None and not _names_argument(msg, words):
        bare = any(b in msg for b in _BARE)
        return ("bare message" if bare else "argument not named"), f"{kind}: {msg[:300]}"
    return "ok", ""


# --------------------------------------------------------------------------
# the tests
# --------------------------------------------------------------------------
@pytest.fixture(scope="module", autouse=True)
def _scratch(tmp_path_factory):
    import matplotlib

    matplotlib.use("Agg")
    _make_files(tmp_path_factory.mktemp("bad-input"))
    cwd = os.getcwd()
    os.chdir(Dir.path)          # a hostile relative path ("abc", "1.5") lands here
    try:
        yield
    finally:
        os.chdir(cwd)


def _has_parameters(obj):
    try:
        params = inspect.signature(obj).parameters.values()
    except (TypeError, ValueError):
        return True
    return any(p.name not in ("self", "cls") for p in params)


def _exempt(name):
    """The command line's module is catalogued through main(argv) (CLI_CASES): its
    other names (console, units, parser) are its plumbing."""
    return name in EXEMPT or name.startswith("cli.")


def test_every_public_callable_is_catalogued():
    """Every public callable with a parameter has an entry (or a reason in EXEMPT)."""
    have = {e.name for e in ENTRIES}
    missing = sorted(n for n, obj in _API.items()
                     if n not in have and not _exempt(n) and _has_parameters(obj))
    assert not missing, f"public callables without a bad-input entry: {missing}"
    stale = sorted(n for n in have if n not in _API)
    assert not stale, f"entries for callables that are no longer public: {stale}"


def test_catalogue_size():
    assert len(CASES) + len(CLI_CASES) >= 1000


@pytest.mark.filterwarnings("ignore")
@pytest.mark.parametrize("fn,words", [pytest.param(f, w, id=i) for i, f, w in REPRODUCERS])
def test_issue_14_reproducer(fn, words):
    kind, detail = run_reproducer(fn, words)
    assert kind == "ok", f"{kind}: {detail}"


@pytest.mark.slow
@pytest.mark.filterwarnings("ignore")
@pytest.mark.parametrize("cmd,args,flag,text", CLI_CASES)
def test_bad_command_line(cmd, args, flag, text):
    """Every option of every subcommand with hostile text: exit status 0, 1 or 2 with a
    line naming the option (or the value), never a traceback."""
    kind, detail, _ = run_cli_case(cmd, args, flag, text)
    assert kind == "ok", f"{kind}: {detail}"


@pytest.mark.parametrize("entry", [pytest.param(e, id=e.name) for e in ENTRIES])
def test_baseline_is_valid(entry):
    """Each baseline call succeeds with a finite result (so that a case fails only
    because of its hostile value)."""
    out = _run_baseline(entry)
    assert out.kind == "ok", out.detail


def _run_baseline(entry):
    kwargs = {k: _resolve(v) for k, v in entry.base.items()}
    for k, v in entry.extra.items():
        kwargs.setdefault(k, v)
    t0 = time.perf_counter()
    result = _consume(entry.target()(**kwargs))
    bad = _nonfinite(result)
    return Outcome("ok" if bad is None else "non-finite result", bad or "",
                   time.perf_counter() - t0, 0.0)


@pytest.mark.slow
@pytest.mark.filterwarnings("ignore")     # the catalogue judges exceptions and results
@pytest.mark.parametrize("entry,pname,label,make", CASES)
def test_bad_input(entry, pname, label, make):
    out = run_case(entry, pname, label, make)
    assert out.kind == "ok", f"{out.kind}: {out.detail}"


if __name__ == "__main__":
    # python tests/test_bad_input.py [--start N] [name-filter]: one line per failing case
    # and a table of the failures by kind ("CASE i" lines on stderr mark progress, so that
    # a driver can restart after a hang or a crash)
    import collections
    import matplotlib

    matplotlib.use("Agg")
    argv = sys.argv[1:]
    start = 0
    if argv[:1] == ["--start"]:
        start, argv = int(argv[1]), argv[2:]
    pattern = argv[0] if argv else ""
    with tempfile.TemporaryDirectory() as d:
        _make_files(d)
        os.chdir(d)
        WATCHDOG = float(os.environ.get("BAD_INPUT_WATCHDOG", WATCHDOG))
        counts = collections.Counter()
        t_all = time.perf_counter()
        slowest = []
        for i, c in enumerate(CASES + CLI_CASES):
            if i < start or (pattern and pattern not in c.id):
                continue
            print(f"CASE {i} {c.id}", file=sys.stderr, flush=True)
            if c.id.startswith("cli:"):
                kind, detail, seconds = run_cli_case(*c.values)
                out = Outcome(kind, detail, seconds, 0.0)
            else:
                out = run_case(*c.values)
            slowest.append((round(out.seconds, 3), c.id))
            counts[out.kind] += 1
            if out.kind != "ok":
                print(f"{out.kind:32s} {c.id}: {out.detail}", flush=True)
        print(f"\n{sum(counts.values())} cases in {time.perf_counter() - t_all:.1f} s")
        for k, v in counts.most_common():
            print(f"  {v:6d}  {k}")
        print("slowest:", sorted(slowest)[-8:])

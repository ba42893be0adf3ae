"""Dynamic road roughness: the road the vehicle really rides on (paper section 4).

``z_d = z0 + z_r`` with ``z_r = -w`` the pavement surface displacement under the
wheel (up positive; ``docs/physics.md`` sections 1, 5 and 9):

one-way (the paper)
    the rigid-road wheel load deflects the pavement; the vehicle does not feel it.
two-way
    the vehicle rides on ``z_d``.

Both couplings are computed by one discretisation, so that their difference is the
feedback alone: the road is linear between samples and so is the wheel load.

- Infinite beam: the car (exact first-order-hold stepping, as ``QuarterCar.simulate``)
  and the beam (the sampled moving receptance) are causal filters of the road; one-way
  the wheel load is ``T_d r`` and the deflection ``H_d T_d r``, two-way
  ``T_d r / (1 + T_d H_d)`` and ``H_d T_d r / (1 + T_d H_d)``, with ``r`` the road less the
  line the record starts on. The kernels are built once per car, pavement, speed and
  sample interval and applied by overlap-save: nothing depends on the road after a
  sample except through that sample's slope (the last sample of a record uses the
  one-sided slope), so a record cut anywhere gives the same numbers up to the cut, and a
  record streams in chunks.
- Simply supported span: the quarter car and the beam modes integrated together (the
  convective term ``w_t + v w_x`` in the contact velocity, the static weight kept in the
  contact force); one-way is the same solver with the vehicle on ``z0``.

History: before the first sample the road continues the line of its first interval and
the car rides it in steady state (``start="ramp"``: no spurious start on a grade), or the
car stands at rest on level ground (``start="rest"``). Either way the car's own response
to the road before the record is unknown, and :meth:`DynamicRoughness.summary` leaves the
first ``settle_time`` out.

In both models the total wheel load is ``(Ms + Mt) g + F_dyn``; the static weight
deflects an infinite beam by a constant, but on a span its deflection depends on the
position and excites the vehicle.
"""
import math
import warnings
from dataclasses import dataclass, field, replace

import numpy as np

from . import _core, _fir, _limits
from ._core import DynroughWarning
from ._warnings import CriticalSpeedWarning, LiftOffWarning, TransientWarning
from ._validate import choice, flag, integer, nonnegative, positive, scalar
from .profile import Profile, iter_chunks

_COUPLINGS = ("one-way", "two-way")
_STARTS = ("ramp", "rest")
#: Default steps per shortest resolved period of the span solver.
SPAN_PPC = 32.0
#: Default relative truncation of the under-load deflection by the span modes.
SPAN_MODE_TOL = 1e-3
_MAX_MODES = 100000
#: The car's start-up transient counts as settled once its slowest mode decayed by this.
SETTLE_DECAY = 1e-3
# measured on the 2-core development machine: the span solver ~2.5 ns per mode and
# sub-step, ~40 ns per sub-step for the vehicle and the contact equation
_NS_SPAN_MODE_STEP = 2.5
_NS_SPAN_STEP = 40.0


def _gravity():
    from .vehicle import G_STANDARD
    return G_STANDARD


def _car6(car):
    from .vehicle import QuarterCar, _as_car

    if not isinstance(car, QuarterCar):
        if not all(hasattr(car, k) for k in ("ms", "mt", "ks", "cs", "kt", "ct")):
            raise TypeError(f"car must be a dynrough.QuarterCar (ms, mt, ks, cs, kt, ct), "
                            f"got {type(car).__name__}")
        car = _as_car(car)          # a duck-typed car: its values checked as a QuarterCar's
    return (car.ms, car.mt, car.ks, car.cs, car.kt, car.ct)


def _as_pav(pav, name="pav"):
    """A Pavement from `pav` (a Pavement, or an object with EI, m, K, C, then validated)."""
    from .pavement import Pavement

    if isinstance(pav, Pavement):
        return pav
    try:
        p = {k: getattr(pav, k) for k in ("EI", "m", "K", "C")}
    except AttributeError:
        raise TypeError(f"{name} must be a dynrough.Pavement (EI, m, K, C), "
                        f"got {type(pav).__name__}") from None
    try:
        return Pavement(**p)
    except ValueError as exc:
        raise ValueError(f"{name}: {exc}") from None


def _beam4(pav):
    pav = _as_pav(pav)
    return (pav.EI, pav.m, pav.K, pav.C)


def _rms(a):
    """RMS about the mean."""
    if not a.size:
        return 0.0
    big = max(float(np.max(a)), -float(np.min(a)))
    if big < 1e150:            # squares cannot overflow
        return float(np.std(a))
    return _scaled_rms(a / big - np.mean(a / big)) * big


def _scaled_rms(d):
    """RMS of `d` whose squares may overflow (|d| beyond ~1e154): scaled by max |d|."""
    m = max(float(np.max(d)), -float(np.min(d)))
    if m < 1e150:
        return float(np.sqrt(np.mean(d * d)))
    return m * float(np.sqrt(np.mean((d / m) ** 2))) if m > 0 else 0.0


def _rms_detrended(z, dx):
    """RMS about the least-squares line (a road's grade is not roughness)."""
    if z.size < 2:
        return 0.0
    return _scaled_rms(_core._detrend(np.ascontiguousarray(z), 2))


def _settle_time(car6):
    """[s] for the slowest damped mode of the car to decay by SETTLE_DECAY."""
    rate = _fir.car_decay(car6)
    return math.log(1.0 / SETTLE_DECAY) / rate if rate > 0 else math.inf


def _time_step(dx, v):
    from .vehicle import _time_step as step

    return step(dx, v)


def _overflow_error(exc, z, dx, v, name="profile"):
    """A C core's overflow (DR_ERR_RANGE), or NaN/Inf born from finite input (the profile
    was checked finite), as a ValueError naming the inputs; other statuses unchanged."""
    if exc.status not in (-5, -10):
        return exc
    big = float(np.max(np.abs(z))) if z.size else 0.0
    return ValueError(f"{name} (|z| up to {big:.3g} m, dx = {dx:g} m) at speed = {v:g} m/s: "
                      f"the car and pavement response overflowed double precision (finite "
                      f"inputs, non-finite result); elevations [m], dx and speed this extreme "
                      f"are outside the model")


def _start_slope(z0, dx, start):
    """Slope of the line the road is taken to follow before the record."""
    return 0.0 if start == "rest" else float((z0[1] - z0[0]) / dx)


@dataclass(frozen=True, eq=False)
class RoughnessPSD:
    """PSDs of the initial, pavement and dynamic roughness (see
    :meth:`DynamicRoughness.psd`).

    Attributes
    ----------
    n : ndarray
        Spatial frequency [cycles/m].
    z0, zr, zd : ndarray
        One-sided spatial PSDs [m^3] of z0, z_r, z_d (``var = int G dn``,
        physics.md section 1).
    ratio : ndarray
        ``zd / z0`` [-], the change of the road the vehicle rides on.
    """

    n: np.ndarray
    z0: np.ndarray
    zr: np.ndarray
    zd: np.ndarray
    ratio: np.ndarray


@dataclass(frozen=True)
class RoughnessSummary:
    """The numbers that answer "does the pavement's deflection matter?".

    Attributes
    ----------
    coupling : str
        'one-way' or 'two-way' (the result summarised).
    speed : float
        [m/s].
    span : float or None
        Span length [m], None for the infinite beam.
    rms_z0, rms_zr, rms_zd : float
        RMS [m] of the initial roughness and of the dynamic roughness about their
        least-squares lines (a grade is not roughness), and of the pavement displacement
        about its mean.
    mean_zr : float
        Mean pavement displacement [m] (the static weight's deflection, negative).
    max_abs_zr : float
        Largest |z_r| [m].
    iri_z0, iri_zd : float or None
        IRI [m/km] of z0 and z_d over the samples summarised (None if too short).
    dlc_one_way, dlc_two_way : float or None
        Dynamic load coefficient sigma(F_dyn) / ((Ms + Mt) g) [-] with the vehicle on
        the rigid road (one-way) and on the deflecting road (two-way); None if the other
        coupling was not asked for (``summary(compare=False)``).
    rms_zr_one_way, rms_zr_two_way : float or None
        RMS of z_r [m] under each coupling.
    n_lift_off : int
        Samples where the total wheel load is negative (linear model invalid there), over
        the whole record.
    settle : float
        Time [s] left out at the start of the record (the car's start-up transient).
    end_samples : int
        Samples left out at the end of the record (their wheel-load slope is one-sided).
    samples : int
        Samples summarised.
    notes : tuple of str
        What the numbers do not cover (a transient that could not be left out, ...).
    """

    coupling: str
    speed: float
    span: object
    rms_z0: float
    rms_zr: float
    rms_zd: float
    mean_zr: float
    max_abs_zr: float
    iri_z0: object
    iri_zd: object
    dlc_one_way: object
    dlc_two_way: object
    rms_zr_one_way: object
    rms_zr_two_way: object
    n_lift_off: int
    settle: float = 0.0
    end_samples: int = 0
    samples: int = 0
    notes: tuple = ()

    @property
    def coupling_effect(self):
        """Relative change of the DLC from one-way to two-way [-] (None if not computed)."""
        if self.dlc_one_way and self.dlc_two_way is not None:
            return self.dlc_two_way / self.dlc_one_way - 1.0
        return None

    def __str__(self):
        def mm(v):
            return f"{v * 1e3:.4g} mm"

        def opt(v, fmt):
            return "n/a" if v is None else fmt(v)

        beam = "infinite beam" if self.span is None else f"simply supported span {self.span:g} m"
        trim = []
        if self.settle:
            trim.append(f"first {self.settle:.3g} s left out (start-up)")
        if self.end_samples:
            trim.append(f"last {self.end_samples} sample{'s' if self.end_samples > 1 else ''}"
                        f" left out (end of record)")
        lines = [f"dynamic roughness ({self.coupling}, {beam}, v = {self.speed:g} m/s"
                 + (f"; {', '.join(trim)}" if trim else "") + ")",
                 f"  RMS about the trend line: z0 {mm(self.rms_z0)}, z_d {mm(self.rms_zd)}; "
                 f"RMS of z_r about its mean {mm(self.rms_zr)}",
                 f"  mean z_r {mm(self.mean_zr)} (static weight), max |z_r| {mm(self.max_abs_zr)}",
                 f"  IRI z0 {opt(self.iri_z0, lambda v: f'{v:.4g} m/km')}, "
                 f"z_d {opt(self.iri_zd, lambda v: f'{v:.4g} m/km')}",
                 f"  DLC one-way {opt(self.dlc_one_way, lambda v: f'{v:.4g}')}, "
                 f"two-way {opt(self.dlc_two_way, lambda v: f'{v:.4g}')}"]
        if self.coupling_effect is not None:
            lines.append(f"  the pavement's response changes the dynamic wheel load by "
                         f"{self.coupling_effect * 100:+.3g} %")
        if self.n_lift_off:
            lines.append(f"  WARNING: the wheel lifts off at {self.n_lift_off} samples")
        lines.extend(f"  NOTE: {n}" for n in self.notes)
        return "\n".join(lines)


@dataclass(frozen=True, eq=False)
class DynamicRoughness:
    """The road under the wheel, z_d = z0 + z_r, and the wheel load that made it.

    Attributes
    ----------
    x : ndarray
        Station [m] of the wheel.
    t : ndarray
        Time [s], 0 at the first sample of the record (t = (x - x_first) / v).
    z0 : ndarray
        Initial (measured) roughness [m], up positive.
    zr : ndarray
        Pavement surface displacement under the wheel [m], up positive (= -w).
    zd : ndarray
        Dynamic roughness [m]: exactly ``z0 + zr``.
    force : ndarray
        Total wheel load [N], compressive positive: (Ms + Mt) g + F_dyn.
    coupling : str
        'one-way' or 'two-way'.
    speed : float
        [m/s].
    span : float or None
        Span length [m] (None: infinite beam).
    span_start : float
        Distance from the first sample of the record to the span's entrance [m] (0 for the
        infinite beam).
    static_load : float
        (Ms + Mt) g [N].
    dx : float
        Sample interval [m].
    name : str or None
        The profile's name.
    settle_time : float
        Time [s] for the car's slowest free mode to decay to 1e-3: its start-up transient
        (the road before the record is not known), which :meth:`summary` leaves out.
    end_samples : int
        Samples at the end of the record whose values depend on how the road is taken to
        go on (the slope of the last interval continued): 1 for the one-way coupling and
        on a span, 1 + the closed loop's lookahead (a few) two-way on the infinite beam.
        :meth:`summary` leaves them out.
    start : str
        The history before the record: 'ramp' or 'rest' (see the module docstring).
    notes : tuple of str
        Conditions the numbers carry (a short approach to a span, ...).
    zr_other, force_other : ndarray
        z_r and the wheel load under the other coupling, computed on first use.
    """

    x: np.ndarray
    t: np.ndarray
    z0: np.ndarray
    zr: np.ndarray
    zd: np.ndarray
    force: np.ndarray
    coupling: str
    speed: float
    span: object
    span_start: float
    static_load: float
    dx: float
    name: object = None
    settle_time: float = 0.0
    end_samples: int = 1
    start: str = "ramp"
    notes: tuple = ()
    _other: object = field(default=None, repr=False)
    _cache: dict = field(default_factory=dict, repr=False)

    def __repr__(self):
        beam = "infinite beam" if self.span is None else f"span {self.span:g} m"
        return (f"DynamicRoughness({self.coupling}, {beam}, {self.x.size} samples, "
                f"dx={self.dx:g} m, v={self.speed:g} m/s)")

    def _other_result(self):
        if "other" not in self._cache:
            if self._other is None:
                raise ValueError("the other coupling is not available for this result")
            self._cache["other"] = self._other()   # (zr, force, end_samples)
        return self._cache["other"]

    def other(self):
        """The same computation under the other coupling, as a :class:`DynamicRoughness`
        (computed once, on first use, and kept; its own :meth:`other` is this result).

        Examples
        --------
        >>> import numpy as np, dynrough as dr
        >>> p = dr.synthesize(dr.ISO8608("C"), length=200.0, dx=0.05, seed=7)
        >>> one = dr.dynamic_roughness(p, dr.QuarterCar.truck(), dr.Pavement.asphalt(),
        ...                            speed=20.0)
        >>> two = one.other()
        >>> two.coupling, bool(np.array_equal(two.force, one.force_other))
        ('two-way', True)
        """
        if "other_result" not in self._cache:
            zr2, f2, end2 = self._other_result()
            key = "two-way" if self.coupling == "one-way" else "one-way"
            o = replace(self, coupling=key, zr=zr2, zd=self.z0 + zr2, force=f2,
                        end_samples=end2, _other=lambda: (self.zr, self.force, self.end_samples),
                        _cache={})
            o._cache["other_result"] = self
            self._cache["other_result"] = o
        return self._cache["other_result"]

    @property
    def zr_other(self):
        """z_r [m] under the other coupling (computed on first use, then kept)."""
        return self._other_result()[0]

    @property
    def force_other(self):
        """Total wheel load [N] under the other coupling (computed on first use)."""
        return self._other_result()[1]

    @property
    def on_span(self):
        """Mask of the samples on the deflecting pavement: all for the infinite beam, those
        with span_start <= x - x_first <= span_start + span on a span."""
        if self.span is None:
            return np.ones(self.x.size, dtype=bool)
        s = self.t * self.speed - self.span_start
        return (s >= -1e-9 * self.dx) & (s <= self.span + 1e-9 * self.dx)

    @property
    def f_dyn(self):
        """Dynamic wheel load F - (Ms + Mt) g [N]."""
        return self.force - self.static_load

    @property
    def n_lift_off(self):
        """Samples where the total wheel load is negative (the linear model does not hold)."""
        return int(np.count_nonzero(self.force < 0))

    def profile(self, which="zd"):
        """The dynamic ('zd'), initial ('z0') or pavement ('zr') roughness as a Profile."""
        key = choice(which, "which", ("zd", "z0", "zr"))
        return Profile(getattr(self, key), self.dx, x0=float(self.x[0]), name=self.name)

    def psd(self, **psd_kw):
        """One-sided spatial PSDs of z0, z_r and z_d and their ratio.

        Parameters
        ----------
        **psd_kw
            Passed to :func:`dynrough.psd` (nperseg, overlap, window, detrend, method);
            the same settings for all three.

        Returns
        -------
        RoughnessPSD
            n [cycles/m] and the PSDs [m^3] (physics.md section 1); ratio = zd/z0.

        Examples
        --------
        >>> import numpy as np, dynrough as dr
        >>> p = dr.synthesize(dr.ISO8608("B"), length=400.0, dx=0.1, seed=3)
        >>> res = dr.dynamic_roughness(p, dr.QuarterCar.truck(), dr.Pavement.asphalt(),
        ...                            speed=20.0)
        >>> s = res.psd(nperseg=1024)
        >>> low = (s.n > 0) & (s.n < 0.3)    # long waves: the road is barely changed
        >>> s.ratio.shape == s.n.shape, bool(np.all(np.abs(s.ratio[low] - 1) < 0.05))
        (True, True)
        """
        from .spectrum import psd
        specs = [psd(getattr(self, k), dx=self.dx, **psd_kw) for k in ("z0", "zr", "zd")]
        n = specs[0].n
        g0 = specs[0].G
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where(g0 > 0, specs[2].G / np.where(g0 > 0, g0, 1.0), np.nan)
        return RoughnessPSD(n=n, z0=g0, zr=specs[1].G, zd=specs[2].G, ratio=ratio)

    def steady(self, settle=None, end=None):
        """The samples :meth:`summary` uses: on the pavement, less `settle` [s] at the start
        (default :attr:`settle_time`) and the last `end` samples (default
        :attr:`end_samples`).

        On a span, the span's samples (the approach before it is where the start-up
        transient decays; if it is too short, :attr:`notes` says so).

        Returns
        -------
        mask : ndarray of bool
        settle : float
            The time [s] actually left out at the start.
        """
        n = self.x.size
        idx = np.arange(n)
        end = self.end_samples if end is None else integer(end, "end", lo=0)
        keep_end = idx < n - end
        if self.span is not None and settle is None:
            return self.on_span & keep_end, 0.0
        settle = self.settle_time if settle is None else nonnegative(settle, "settle", "s")
        on = self.on_span & keep_end & (self.t >= settle - 1e-9 * self.dx / self.speed)
        if np.count_nonzero(on) < 2:
            raise ValueError(f"settle = {settle:.3g} s and end = {end} samples leave fewer "
                             f"than 2 samples of the {self.t[-1]:.3g} s record; pass a "
                             f"smaller settle (0 keeps every sample) or end")
        return on, settle

    def summary(self, *, settle=None, compare=True):
        """RMS of z0, z_r, z_d; IRI of z0 and z_d; DLC one-way and two-way; max |z_r|.

        Over the samples of :meth:`steady`: on the pavement, without the car's start-up
        transient (the first :attr:`settle_time`) and the end-of-record samples. A record
        shorter than the transient is summarised whole, with a warning and a note.

        Parameters
        ----------
        settle : float, optional
            Time [s] left out at the start, >= 0. Default :attr:`settle_time`
            (infinite beam; on a span the span's samples are used).
        compare : bool, optional
            Also the other coupling's DLC and RMS z_r (computed once, on first use:
            about doubles the work of the first summary). Default True.

        Returns
        -------
        RoughnessSummary
            Printable (``print(res.summary())``).

        Examples
        --------
        >>> import dynrough as dr
        >>> p = dr.synthesize(dr.ISO8608("C"), length=300.0, dx=0.05, seed=1)
        >>> res = dr.dynamic_roughness(p, dr.QuarterCar.truck(), dr.Pavement.asphalt(),
        ...                            speed=20.0, coupling="two-way")
        >>> s = res.summary()
        >>> s.coupling, s.mean_zr < 0, s.dlc_two_way < s.dlc_one_way
        ('two-way', True, True)
        """
        from .iri import iri

        def iri_or_none(z):
            try:
                return float(iri(Profile(z, self.dx)))
            except ValueError:
                return None

        notes = list(self.notes)
        compare = flag(compare, "compare") and self._other is not None
        # comparing: both couplings over the same samples (their end conventions differ)
        end = max(self.end_samples, self._other_result()[2]) if compare else self.end_samples
        try:
            on, settle = self.steady(settle, end)
        except ValueError:
            if settle is not None:
                raise
            on, settle = self.steady(0.0, end)
            msg = (f"the record ({self.t[-1]:.3g} s) is shorter than the car's start-up "
                   f"transient ({self.settle_time:.3g} s): its statistics include it")
            warnings.warn(msg, TransientWarning, stacklevel=2)
            notes.append(msg)
        W = self.static_load
        zr, z0, zd, force = self.zr[on], self.z0[on], self.zd[on], self.force[on]
        dlc = _rms(force - W) / W
        rms_zr = _rms(zr)
        dlc_o = rms_o = None
        if compare:
            dlc_o = _rms(self.force_other[on] - W) / W
            rms_o = _rms(self.zr_other[on])
        one = self.coupling == "one-way"
        return RoughnessSummary(
            coupling=self.coupling, speed=self.speed, span=self.span,
            rms_z0=_rms_detrended(z0, self.dx), rms_zr=rms_zr,
            rms_zd=_rms_detrended(zd, self.dx),
            mean_zr=float(np.mean(zr)), max_abs_zr=float(np.max(np.abs(zr))),
            iri_z0=iri_or_none(z0), iri_zd=iri_or_none(zd),
            dlc_one_way=dlc if one else dlc_o, dlc_two_way=dlc_o if one else dlc,
            rms_zr_one_way=rms_zr if one else rms_o, rms_zr_two_way=rms_o if one else rms_zr,
            n_lift_off=self.n_lift_off, settle=settle,
            end_samples=int(end), samples=int(np.count_nonzero(on)),
            notes=tuple(notes))

    def report(self):
        """A plain-words account of this result and the other coupling's (see
        :func:`report`), without solving either again.

        Returns
        -------
        str
        """
        return _report(self)

    def to_frame(self):
        """The series as a pandas DataFrame (x, t, z0, zr, zd, force); needs pandas.

        Examples
        --------
        >>> import numpy as np, dynrough as dr
        >>> p = dr.Profile(np.zeros(201), dx=0.1)
        >>> res = dr.dynamic_roughness(p, dr.QuarterCar.passenger_car(),
        ...                            dr.Pavement.concrete(), speed=10.0)
        >>> list(res.to_frame().columns)
        ['x', 't', 'z0', 'zr', 'zd', 'force']
        """
        try:
            import pandas as pd
        except ImportError:
            raise ImportError("to_frame needs pandas (pip install pandas); to_csv works "
                              "without it") from None
        return pd.DataFrame({k: getattr(self, k) for k in ("x", "t", "z0", "zr", "zd", "force")})

    def to_csv(self, path):
        """Write x [m], t [s], z0, zr, zd [m], force [N] as CSV, atomically: the file
        appears complete or not at all (written beside it, then renamed).

        Examples
        --------
        >>> import os, tempfile, numpy as np, dynrough as dr
        >>> p = dr.Profile(np.zeros(11), dx=0.1)
        >>> res = dr.dynamic_roughness(p, dr.QuarterCar.passenger_car(),
        ...                            dr.Pavement.concrete(), speed=10.0)
        >>> path = os.path.join(tempfile.mkdtemp(), "zd.csv")
        >>> res.to_csv(path)
        >>> open(path).readline().strip()
        'x_m,t_s,z0_m,zr_m,zd_m,force_N'
        """
        from ._atomic import atomic_write
        with atomic_write(path) as f:
            _write_csv_rows(f, self, header=True)


_CSV_HEADER = "x_m,t_s,z0_m,zr_m,zd_m,force_N"


def _write_csv_rows(f, res, header):
    data = np.column_stack([res.x, res.t, res.z0, res.zr, res.zd, res.force])
    np.savetxt(f, data, delimiter=",", fmt="%.12g", comments="",
               header=_CSV_HEADER if header else "")


def transfer(car, pav, omega, *, speed, coupling="two-way"):
    """Per-unit-road transfer functions of the dynamic road on the infinite beam.

    Two-way: ``Zd/Z0 = 1/(1 + T H)``, ``F_dyn/Z0 = T/(1 + T H)``, ``W/Z0 = T H/(1 + T H)``;
    one-way (first order in T H): ``1 - T H``, ``T``, ``T H``. T is the tyre-force FRF
    [N/m], H the moving receptance [m/N] (physics.md section 5).

    Parameters
    ----------
    car : QuarterCar
    pav : Pavement
    omega : array_like
        Angular frequency [rad/s], in the vehicle's time (Omega = 2 pi n v).
    speed : float
        [m/s], > 0.
    coupling : {'two-way', 'one-way'}

    Returns
    -------
    zd, fdyn, w : ndarray (complex)
        Zd/Z0 [-], F_dyn/Z0 [N/m], W/Z0 [-] (deflection, down positive).

    Examples
    --------
    >>> import dynrough as dr
    >>> zd, f, w = dr.roughness.transfer(dr.QuarterCar.truck(), dr.Pavement.asphalt(),
    ...                                  [0.0, 60.0], speed=20.0)
    >>> complex(zd[0]), bool(abs(zd[1] + w[1] - 1) < 1e-15)
    ((1+0j), True)
    """
    from ._validate import as_array
    from .vehicle import _as_car
    key = choice(coupling, "coupling", _COUPLINGS)
    v = positive(speed, "speed", "m/s")
    om = as_array(omega, "omega")
    car = _as_car(car)
    pav = _as_pav(pav)
    T = np.ascontiguousarray(car.tyre_force_frf(om), dtype=complex)
    H = np.ascontiguousarray(pav.receptance(om, v), dtype=complex)
    rows = _core._coupling_transfer(T, H, 0 if key == "two-way" else 1)
    return rows[0], rows[1], rows[2]




# ---- solvers ------------------------------------------------------------------------------

class _Infinite:
    """The infinite-beam solution (see the module docstring); `whole` for a record in
    memory, `start`/`feed`/`finish` for consecutive chunks.

    One-way: the car by its exact recursion (``dr_qc_simulate``: the road linear between
    samples, F_dyn with the mean of the slopes either side of a sample, the history's before
    the first), the beam by its causal kernel under the load linear between samples.
    Two-way: the closed loop's two kernels of the road residual (``dr_road_kernels``),
    the same discretisation of the same car and beam."""

    def __init__(self, car6, beam4, v, dx, order, W, threads, n_hint):
        dt = dx / v
        self.car6, self.v, self.dx, self.dt, self.W = car6, v, dx, dt, W
        self.one_way = order == 1
        if self.one_way:
            kernel, self.h0 = _fir.beam_kernel(beam4, v, dt)
            self.D = 1
            self.stream = _fir.Stream(("beam", beam4, v, dt, _fir.MEMORY_TOL), kernel, n_hint,
                                      threads)
        else:
            kernels, self.h0, lead = _fir.road_kernels(car6, beam4, v, dt, order)
            self.D = 1 + lead            # outputs lag the road by this many samples
            self.stream = _fir.Stream(("road", car6, beam4, v, dt, order), kernels, n_hint,
                                      threads, lines=True)

    def _car(self, z, zdot, x0):
        # g for the lift-off test: (Ms + Mt) g + F_dyn < 0 (the wrapper warns of it)
        out, _, _ = _core._qc_simulate(*self.car6, z, zdot, self.dt, x0,
                                       self.W / (self.car6[0] + self.car6[1]))
        return out

    @staticmethod
    def _zdot(z, v, dx, before, after):
        """v times the mean of the slopes either side of each sample [m/s]."""
        s = np.empty(z.size + 1)
        s[0] = before
        s[-1] = after
        s[1:-1] = np.diff(z) / dx
        return v * 0.5 * (s[:-1] + s[1:])

    def _out_one(self, fdyn):
        w = self.stream.run(fdyn)[0]
        return -(self.W * self.h0) - w, self.W + fdyn

    def _out_two(self, y):
        return -(self.W * self.h0) - y[1], self.W + y[0]

    def whole(self, z0, slope):
        n = z0.size
        if self.one_way:
            last = (z0[-1] - z0[-2]) / self.dx       # one-sided at the last sample
            zdot = self._zdot(z0, self.v, self.dx, slope, last)
            x0 = np.array([z0[0], z0[0], self.v * slope, self.v * slope])
            return self._out_one(np.ascontiguousarray(self._car(z0, zdot, x0)[6]))
        r = np.empty(n + self.D)
        r[:n] = z0 - (z0[0] + slope * self.dx * np.arange(n))
        # after the record: its last slope continued (the one-sided slope at the last sample)
        r[n:] = r[n - 1] + (r[n - 1] - r[n - 2]) * np.arange(1, self.D + 1)
        return self._out_two(self.stream.run(r)[:, self.D:])

    # streaming
    def start(self, z_first, slope):
        self.z_first, self.slope, self.j = z_first, slope, 0
        self.last2 = np.empty(0)
        # one-way: the car's state at the pending (last seen) sample, and that sample
        self.x = np.array([z_first, z_first, self.v * slope, self.v * slope])
        self.zp = None
        self.sp = slope                               # slope of the interval before it

    def feed(self, z0):
        """Outputs (zr, force) for the samples D behind the road seen so far."""
        n = z0.size
        if self.one_way:
            z = z0 if self.zp is None else np.concatenate([[self.zp], z0])
            if z.size < 2:
                self.zp = float(z[-1])
                return np.empty(0), np.empty(0)
            zdot = self._zdot(z, self.v, self.dx, self.sp, 0.0)[:-1]   # all but the last
            out = self._car(np.ascontiguousarray(z[:-1]), zdot, self.x)
            # the state at the last sample: one step from the state at the one before it
            nxt = self._car(np.ascontiguousarray(z[-2:]), np.zeros(2),
                            np.array([out[0][-1], out[1][-1], out[2][-1], out[3][-1]]))
            self.x = np.array([nxt[0][1], nxt[1][1], nxt[2][1], nxt[3][1]])
            self.sp = (z[-1] - z[-2]) / self.dx
            self.zp = float(z[-1])
            self.j += n
            return self._out_one(np.ascontiguousarray(out[6]))
        r = z0 - (self.z_first + self.slope * self.dx * (self.j + np.arange(n)))
        self.last2 = np.concatenate([self.last2, r])[-2:]
        y = self.stream.run(r)
        skip = max(0, self.D - self.j)       # outputs before the first sample
        self.j += n
        return self._out_two(y[:, skip:])

    def finish(self):
        if self.one_way:
            zdot = np.array([self.v * self.sp])
            out = self._car(np.array([self.zp]), zdot, self.x)
            return self._out_one(np.ascontiguousarray(out[6]))
        r1, r0 = self.last2[-1], self.last2[-2]
        return self._out_two(self.stream.run(r1 + (r1 - r0) * np.arange(1, self.D + 1)))


class _Span:
    """The coupled span solver (one-way: the vehicle on z0), whole or in chunks."""

    def __init__(self, car6, beam4, v, g, dx, L, xs, modes, ppc, order):
        self.args = (np.array(car6), np.array(beam4), L, xs, v, g)
        self.dx, self.modes, self.ppc, self.order = dx, modes, ppc, order

    def whole(self, z0, slope):
        zd, w, force, zs, zt, nsub, lifted = _core._coupled_span(
            *self.args, z0, self.dx, self.modes, self.ppc, self.order, slope)
        return 0.0 - w, force

    def start(self, z_first, slope):
        self.state = _core._coupled_span_state(self.modes, slope)

    def _run(self, z0, finish):
        zd, w, force, zs, zt, lifted = _core._coupled_span_run(
            *self.args, self.dx, self.modes, self.ppc, self.order, self.state, z0, finish)
        return 0.0 - w, force

    def feed(self, z0):
        return self._run(np.ascontiguousarray(z0, dtype=float), 0)

    def finish(self):
        return self._run(np.empty(0), 1)


def _span_work(n, car6, beam4, v, dx, L, modes, ppc):
    nsub = _core._coupled_span_substeps(np.array(car6), np.array(beam4), L, v, dx, modes, ppc)
    sec = n * nsub * (modes * _NS_SPAN_MODE_STEP + _NS_SPAN_STEP) * 1e-9
    _limits.check(f"the span solver ({modes} modes, {nsub} sub-steps per sample, {n} samples)",
                  arg="span, modes, dx", seconds=sec, memory=8.0 * (12 * modes + 8 * n),
                  hint="fewer modes (mode_tol), a shorter span or a coarser dx")


def _check_speed(v, pav, span):
    if pav.K > 0 and v >= pav.critical_speed:
        warnings.warn(f"speed {v:g} m/s is at or above the critical speed "
                      f"{pav.critical_speed:.4g} m/s of the beam: near it the response is "
                      f"governed by the damping alone", CriticalSpeedWarning, stacklevel=4)


class _Setup:
    """Validated settings of one dynamic-roughness computation."""

    def __init__(self, car, pav, *, speed, span, span_start, coupling, start, modes, mode_tol,
                 ppc, threads, dx, x_first, n):
        self.key = choice(coupling, "coupling", _COUPLINGS)
        self.start = choice(start, "start", _STARTS)
        self.v = positive(speed, "speed", "m/s")
        pav = _as_pav(pav)
        self.car6, self.beam4 = _car6(car), _beam4(pav)
        self.g = _gravity()
        self.W = (self.car6[0] + self.car6[1]) * self.g
        self.dx = dx
        _time_step(dx, self.v)              # dt = dx / speed within the double range
        self.x_first = x_first
        self.threads = None if threads is None else integer(threads, "threads", lo=1, hi=64)
        self.settle_time = _settle_time(self.car6)
        self.notes = []
        self.L = None
        self.xs = 0.0
        _check_speed(self.v, pav, span)
        if span is None:
            if span_start is not None and nonnegative(span_start, "span_start", "m") != 0.0:
                raise ValueError("span_start needs a span (the infinite beam has no entrance)")
            if not pav.K > 0:
                raise ValueError(f"K must be > 0 [N/m^2] on the infinite beam (it needs a "
                                 f"foundation), got K = {pav.K:g}; without one use a span "
                                 f"(span=...)")
            if not pav.C > 0:
                raise ValueError("C must be > 0 [N s/m^2] on the infinite beam: without "
                                 "damping the beam's memory is unbounded; use a small damping, "
                                 "e.g. Pavement.from_layer(..., damping_ratio=0.01)")
            if not math.isfinite(self.settle_time):
                raise ValueError("the car has an undamped mode (cs = 0 and ct = 0): its "
                                 "response to a record never settles; give it some damping")
            return
        self.L = positive(span, "span", "m")
        if self.L < dx:
            raise ValueError(f"span must be at least one sample interval dx = {dx:g} m, "
                             f"got {self.L:g}")
        approach = self.v * self.settle_time if math.isfinite(self.settle_time) else 0.0
        length = (n - 1) * dx if n is not None else math.inf
        if span_start is None:
            i0 = int(math.ceil(approach / dx - 1e-9))
            if n is not None and i0 * dx + self.L > length * (1 + 1e-12):
                i0 = max(0, int(math.floor((length - min(self.L, length)) / dx)))
                self._short(i0 * dx, approach)
        else:
            s0 = nonnegative(span_start, "span_start", "m")
            i0 = int(round(s0 / dx))
            if n is not None and i0 > n - 2:
                raise ValueError(f"span_start must be within the profile, in "
                                 f"[0, {(n - 2) * dx:g}] m, got {s0:g}")
            if i0 * dx < approach * (1 - 1e-9):
                self._short(i0 * dx, approach)
        self.xs = i0 * dx
        if modes is None:
            mtol = scalar(mode_tol, "mode_tol", lo=0.0, hi=1.0, lo_open=True, hi_open=True)
            self.modes = _core._coupled_span_modes(np.array(self.beam4), self.L, mtol,
                                                   _MAX_MODES)
            if self.modes >= _MAX_MODES:
                raise ValueError(f"span = {self.L:g} m needs more than {_MAX_MODES} modes for a "
                                 f"truncation of mode_tol = {mtol:g}: a span this long is the "
                                 f"infinite beam (span=None); or give modes= or a larger mode_tol")
        else:
            self.modes = integer(modes, "modes", lo=0, hi=_MAX_MODES)
        self.ppc = scalar(ppc, "ppc", lo=4.0, hi=1e4, unit="steps per period")

    def _short(self, got, need):
        msg = (f"the car rides {got:.4g} m before the span, less than the {need:.4g} m its "
               f"start-up transient needs at this speed: the span's numbers include part of "
               f"it (give a longer record before the span, or span_start)")
        warnings.warn(msg, TransientWarning, stacklevel=4)
        self.notes.append(msg)

    def solver(self, which, n_hint):
        order = 1 if which == "one-way" else 0
        if self.L is None:
            return _Infinite(self.car6, self.beam4, self.v, self.dx, order, self.W, self.threads,
                             n_hint)
        return _Span(self.car6, self.beam4, self.v, self.g, self.dx, self.L, self.xs, self.modes,
                     self.ppc, order)

    def end_samples(self, solver):
        return solver.D if isinstance(solver, _Infinite) else 1

    def result(self, x, z0, zr, force, which, end, name, other):
        return DynamicRoughness(x=x, t=(x - self.x_first) / self.v, z0=z0, zr=zr, zd=z0 + zr,
                                force=force, coupling=which, speed=self.v, span=self.L,
                                span_start=self.xs if self.L else 0.0, static_load=self.W,
                                dx=self.dx, name=name, settle_time=self.settle_time,
                                end_samples=end, start=self.start, notes=tuple(self.notes),
                                _other=other)


def _lift_warning(n_lift):
    if n_lift:
        # one fixed message, so that a batch of windows prints it once (the count is in
        # DynamicRoughness.n_lift_off and the summary)
        warnings.warn("the total wheel load becomes negative: the wheel lifts off there and the "
                      "linear contact model does not hold (n_lift_off counts the samples)",
                      LiftOffWarning, stacklevel=3)


def dynamic_roughness(profile, car, pav, *, speed, span=None, span_start=None,
                      coupling="one-way", start="ramp", modes=None, mode_tol=SPAN_MODE_TOL,
                      ppc=SPAN_PPC, threads=None, compare=False):
    """Dynamic road roughness z_d = z0 + z_r under a quarter car on a pavement.

    Parameters
    ----------
    profile : Profile or iterable of Profile
        The initial (measured or synthesised) roughness z0 [m], up positive, on a grid dx
        [m]; or consecutive chunks of one record (e.g. ``dr.read_profile(path,
        chunksize=N)``), which returns a :class:`RoughnessStream`.
    car : QuarterCar
        The vehicle (``dr.QuarterCar``).
    pav : Pavement
        The pavement strip (``dr.Pavement``): beam on a Kelvin foundation.
    speed : float
        Vehicle speed v [m/s], > 0 (a warning at or above the beam's critical speed).
    span : float, optional
        None (default): infinite beam (needs K > 0 and C > 0). Otherwise a simply
        supported span of this length [m] (the paper's model); the road is rigid before
        and after it.
    span_start : float, optional
        Distance [m] from the first sample to the span's entrance, rounded to a sample.
        Default: the distance the car needs for its start-up transient to decay
        (``speed * settle_time``), so that it arrives in steady state, or as much as the
        record allows (with a warning and a note in the summary).
    coupling : {'one-way', 'two-way'}, optional
        'one-way' (default, the paper): the rigid-road wheel load deflects the pavement.
        'two-way': the vehicle rides on z_d.
    start : {'ramp', 'rest'}, optional
        The history before the record: the road continues the line of its first interval
        and the car rides it in steady state (default), or the car stands at rest on level
        ground.
    modes : int, optional
        Span: number of beam modes (default from `mode_tol`).
    mode_tol : float, optional
        Span: relative truncation of the under-load deflection (default 1e-3; it
        converges like modes^-3).
    ppc : float, optional
        Span: time steps per shortest resolved period (default 32, >= 4; relative phase
        error ~ (2 pi/ppc)^2/12).
    threads : int, optional
        Infinite beam: threads of the filtering (default: both cores above 2^18 samples).
    compare : bool, optional
        Compute the other coupling now (default False: :meth:`DynamicRoughness.summary`
        and ``zr_other``/``force_other`` compute it on first use).

    Returns
    -------
    DynamicRoughness
        x, t, z0, zr, zd (= z0 + zr exactly), force (total wheel load) and the settings;
        its ``summary()`` computes the other coupling for comparison on first use.
        For chunks, a :class:`RoughnessStream` of such results.

    Examples
    --------
    >>> import numpy as np, dynrough as dr
    >>> p = dr.synthesize(dr.ISO8608("C"), length=200.0, dx=0.05, seed=7)
    >>> car, pav = dr.QuarterCar.truck(), dr.Pavement.asphalt()
    >>> res = dr.dynamic_roughness(p, car, pav, speed=20.0)
    >>> bool(np.array_equal(res.zd, res.z0 + res.zr)), round(float(res.zr.mean()) * 1e3, 1)
    (True, -0.9)
    >>> span = dr.dynamic_roughness(p, car, pav, speed=20.0, span=50.0, span_start=100.0,
    ...                             coupling="two-way")
    >>> float(span.zr[0]), float(span.zr[-1])    # no deflection off the span
    (0.0, 0.0)
    """
    compare = flag(compare, "compare")
    if not isinstance(profile, Profile):
        if isinstance(profile, (str, bytes, np.ndarray)) or not hasattr(profile, "__iter__"):
            raise ValueError(f"profile must be a dynrough.Profile or an iterable of "
                             f"consecutive Profile chunks, got {type(profile).__name__}")
        if compare:
            raise ValueError("compare=True needs a whole Profile; for chunks run the other "
                             "coupling as a second stream")
        return RoughnessStream(profile, car, pav, speed=speed, span=span, span_start=span_start,
                               coupling=coupling, start=start, modes=modes, mode_tol=mode_tol,
                               ppc=ppc, threads=threads)
    z0, dx, n = profile.z, profile.dx, profile.z.size
    if n < 2:
        raise ValueError(f"profile must have at least 2 samples, got {n}")
    st = _Setup(car, pav, speed=speed, span=span, span_start=span_start, coupling=coupling,
                start=start, modes=modes, mode_tol=mode_tol, ppc=ppc, threads=threads, dx=dx,
                x_first=profile.x0, n=n)
    slope = _start_slope(z0, dx, st.start)
    _limits.check(f"the dynamic roughness of {n} samples", arg="profile",
                  memory=8.0 * 12 * n, samples=n)
    if st.L is not None:
        _span_work(n, st.car6, st.beam4, st.v, dx, st.L, st.modes, st.ppc)

    def solve(which):
        sol = st.solver(which, n)
        try:
            zr, force = sol.whole(z0, slope)
        except _core.DynroughError as exc:
            raise _overflow_error(exc, z0, dx, st.v) from None
        return np.ascontiguousarray(zr), np.ascontiguousarray(force), st.end_samples(sol)

    zr, force, end = solve(st.key)
    other = "two-way" if st.key == "one-way" else "one-way"
    res = st.result(profile.x, z0, zr, force, st.key, end, profile.name,
                    lambda: solve(other))
    if compare:
        res._other_result()
    if st.L is not None or st.key == "two-way":   # one-way on the infinite beam: simulate warns
        _lift_warning(res.n_lift_off)
    return res


class _Moments:
    """Running sums of (x, v) about the first pair, for means, standard deviations and the
    RMS about the least-squares line of consecutive chunks."""

    def __init__(self):
        self.n = 0
        self.x0 = self.v0 = None
        self.sx = self.sv = self.sxx = self.sxv = self.svv = 0.0
        self.max_abs = 0.0

    def add(self, x, v):
        if v.size == 0:
            return
        if self.x0 is None:
            self.x0, self.v0 = float(x[0]), float(v[0])
        a, b = x - self.x0, v - self.v0
        self.n += v.size
        self.sx += float(a.sum())
        self.sv += float(b.sum())
        self.sxx += float(a @ a)
        self.sxv += float(a @ b)
        self.svv += float(b @ b)
        self.max_abs = max(self.max_abs, float(np.max(np.abs(v))))

    def mean(self):
        return self.v0 + self.sv / self.n if self.n else 0.0

    def std(self):
        if self.n == 0:
            return 0.0
        return math.sqrt(max(0.0, self.svv / self.n - (self.sv / self.n) ** 2))

    def rms_about_line(self):
        n = self.n
        if n < 2:
            return 0.0
        cxx = self.sxx - self.sx ** 2 / n
        cxv = self.sxv - self.sx * self.sv / n
        cvv = self.svv - self.sv ** 2 / n
        res = cvv - (cxv * cxv / cxx if cxx > 0 else 0.0)
        return math.sqrt(max(0.0, res) / n)


class RoughnessStream:
    """:func:`dynamic_roughness` of a record given in consecutive chunks.

    Iterating yields one :class:`DynamicRoughness` per chunk, in order (each lags its road
    chunk by :attr:`lag` samples, which the last one brings); memory stays that of a
    chunk. The concatenation equals the whole-record result to rounding. A stream is
    consumed once: by iterating it, or by :meth:`summary`, :meth:`to_csv`, :meth:`collect`.

    Examples
    --------
    >>> import numpy as np, dynrough as dr
    >>> p = dr.synthesize(dr.ISO8608("C"), length=300.0, dx=0.05, seed=4)
    >>> chunks = [dr.Profile(p.z[i:i + 1000], dx=0.05, x0=i * 0.05)
    ...           for i in range(0, p.z.size, 1000)]
    >>> car, pav = dr.QuarterCar.truck(), dr.Pavement.asphalt()
    >>> whole = dr.dynamic_roughness(p, car, pav, speed=20.0)
    >>> parts = dr.dynamic_roughness(chunks, car, pav, speed=20.0).collect()
    >>> bool(np.allclose(parts.force, whole.force, rtol=1e-12, atol=1e-9))
    True
    """

    def __init__(self, chunks, car, pav, *, speed, span, span_start, coupling, start, modes,
                 mode_tol, ppc, threads, compare=False):
        self._chunks = iter_chunks(chunks, "profile")
        self._kw = dict(speed=speed, span=span, span_start=span_start, coupling=coupling,
                        start=start, modes=modes, mode_tol=mode_tol, ppc=ppc, threads=threads)
        self._car, self._pav = car, pav
        self._used = False
        self.lag = None

    def __iter__(self):
        if self._used:
            raise ValueError("a RoughnessStream is consumed once; call dynamic_roughness again")
        self._used = True
        return self._generate()

    def _generate(self):
        st = sol = None
        pend_x = pend_z = np.empty(0)
        name = None
        n_lift = 0
        for chunk in self._chunks:
            z = chunk.z
            if st is None:
                if z.size < 2:
                    raise ValueError("profile: the first chunk must have at least 2 samples "
                                     "(the start line is taken from its first interval)")
                name = chunk.name
                st = _Setup(self._car, self._pav, dx=chunk.dx, x_first=chunk.x0, n=None,
                            **self._kw)
                if st.L is not None and self._kw["span_start"] is None:
                    raise ValueError("span_start must be given for a record in chunks (its "
                                     "length is not known in advance)")
                sol = st.solver(st.key, z.size)
                sol.start(z[0], _start_slope(z, chunk.dx, st.start))
                self.lag = st.end_samples(sol)
            if st.L is not None:
                _span_work(z.size, st.car6, st.beam4, st.v, st.dx, st.L, st.modes, st.ppc)
            try:
                zr, force = sol.feed(z)
            except _core.DynroughError as exc:
                raise _overflow_error(exc, z, chunk.dx, st.v) from None
            x_all = np.concatenate([pend_x, chunk.x])
            z_all = np.concatenate([pend_z, z])
            k = zr.size
            pend_x, pend_z = x_all[k:], z_all[k:]
            if k:
                res = st.result(x_all[:k], z_all[:k], np.ascontiguousarray(zr),
                                np.ascontiguousarray(force), st.key, 0, name, None)
                n_lift += res.n_lift_off
                yield res
        if st is None:
            return
        zr, force = sol.finish()
        res = st.result(pend_x, pend_z, np.ascontiguousarray(zr), np.ascontiguousarray(force),
                        st.key, self.lag, name, None)
        n_lift += res.n_lift_off
        if st.L is not None or st.key == "two-way":   # one-way infinite: simulate warned
            _lift_warning(n_lift)
        yield res

    def collect(self):
        """All chunks as one :class:`DynamicRoughness` (for records that fit in memory)."""
        parts = list(self)
        if not parts:
            raise ValueError("profile: the iterable of chunks is empty")
        f = parts[0]
        cat = {k: np.concatenate([getattr(p, k) for p in parts])
               for k in ("x", "z0", "zr", "force")}
        return DynamicRoughness(x=cat["x"], t=(cat["x"] - f.x[0]) / f.speed, z0=cat["z0"],
                                zr=cat["zr"], zd=cat["z0"] + cat["zr"], force=cat["force"],
                                coupling=f.coupling, speed=f.speed, span=f.span,
                                span_start=f.span_start, static_load=f.static_load, dx=f.dx,
                                name=f.name, settle_time=f.settle_time,
                                end_samples=parts[-1].end_samples, start=f.start, notes=f.notes)

    def summary(self, *, settle=None):
        """The record's :class:`RoughnessSummary` from the chunks, consuming the stream with
        memory of a chunk: the same samples as :meth:`DynamicRoughness.summary` (the first
        `settle` seconds, default the car's settle time, and the end samples left out) and
        the same statistics, accumulated (moments about the first sample kept; the IRI by
        ``dr.IRIStream``). The other coupling is not computed (run it as a second stream).
        """
        from .iri import IRIStream
        acc = {k: _Moments() for k in ("zr", "f", "z0", "zd")}
        every = {k: _Moments() for k in ("zr", "f", "z0", "zd")}
        iris = None
        first = None
        n_lift = 0
        pending = None
        for res in self:
            n_lift += res.n_lift_off
            if first is None:
                first = res
                settle = first.settle_time if settle is None else nonnegative(settle, "settle",
                                                                              "s")
                if first.span is not None and settle is None:
                    settle = 0.0
                iris = [IRIStream(res.dx), IRIStream(res.dx)]
            if pending is not None:      # every chunk but the last (the end samples)
                self._accumulate(pending, acc, every, iris, settle)
            pending = res
        if first is None:
            raise ValueError("profile: the iterable of chunks is empty")
        notes = list(first.notes)
        use = acc
        if acc["f"].n < 2:
            msg = (f"the record is shorter than the car's start-up transient "
                   f"({first.settle_time:.3g} s): its statistics include it")
            warnings.warn(msg, TransientWarning, stacklevel=2)
            notes.append(msg)
            use, settle = every, 0.0
            iris = None
        W = first.static_load

        def iri_or_none(i):
            if iris is None:
                return None
            try:
                return float(iris[i].finish())
            except ValueError:
                return None

        dlc = use["f"].std() / W
        one = first.coupling == "one-way"
        return RoughnessSummary(
            coupling=first.coupling, speed=first.speed, span=first.span,
            rms_z0=use["z0"].rms_about_line(), rms_zr=use["zr"].std(),
            rms_zd=use["zd"].rms_about_line(), mean_zr=use["zr"].mean(),
            max_abs_zr=use["zr"].max_abs, iri_z0=iri_or_none(0), iri_zd=iri_or_none(1),
            dlc_one_way=dlc if one else None, dlc_two_way=None if one else dlc,
            rms_zr_one_way=use["zr"].std() if one else None,
            rms_zr_two_way=None if one else use["zr"].std(), n_lift_off=n_lift,
            settle=settle, end_samples=int(pending.end_samples), samples=int(use["f"].n),
            notes=tuple(notes))

    @staticmethod
    def _accumulate(res, acc, every, iris, settle):
        on = res.on_span & (res.t >= settle - 1e-9 * res.dx / res.speed)
        for k, v in (("zr", res.zr), ("f", res.force), ("z0", res.z0), ("zd", res.zd)):
            every[k].add(res.x, v)
            acc[k].add(res.x[on], v[on])
        if np.any(on):
            i = np.nonzero(on)[0]
            if i[-1] - i[0] + 1 == i.size:   # the steady part of a chunk is contiguous
                for s, v in zip(iris, (res.z0, res.zd)):
                    s.update(Profile(np.ascontiguousarray(v[i[0]:i[-1] + 1]), res.dx,
                                     x0=float(res.x[i[0]])))

    def to_csv(self, path):
        """Write every chunk to one CSV (x_m, t_s, z0_m, zr_m, zd_m, force_N), atomically
        at the end; returns the number of rows."""
        from ._atomic import atomic_write
        rows = 0
        with atomic_write(path) as f:
            first = True
            for res in self:
                _write_csv_rows(f, res, header=first)
                first = False
                rows += res.x.size
        return rows



def _effect_words(pct):
    a = abs(pct)
    if a < 1.0:
        return "negligible"
    if a < 5.0:
        return "small"
    return "significant"


def report(profile, car, pav, *, speed, span=None, span_start=None, **options):
    """A plain-words account of the dynamic roughness of a road for one vehicle and one
    pavement: the road grade, the wheel-load statistics, the one-way and two-way summaries,
    and how large the coupling effect is (:meth:`DynamicRoughness.report` of the one-way
    result; each coupling is solved once).

    Parameters
    ----------
    profile : Profile
        The measured road [m].
    car : QuarterCar
    pav : Pavement
    speed : float
        [m/s], > 0.
    span, span_start : float, optional
        As in :func:`dynamic_roughness` (default: infinite beam).
    **options
        Passed to :func:`dynamic_roughness`.

    Returns
    -------
    str
        Several lines of text (SI units, mm for displacements).

    Examples
    --------
    >>> import dynrough as dr
    >>> p = dr.synthesize(dr.ISO8608("C"), length=500.0, dx=0.05, seed=2)
    >>> text = dr.roughness.report(p, dr.QuarterCar.truck(), dr.Pavement.asphalt(), speed=20.0)
    >>> text.splitlines()[0]
    'road: 10001 samples over 500 m, ISO 8608 class C'
    """
    if not isinstance(profile, Profile):
        raise TypeError(f"profile must be a dynrough.Profile, got {type(profile).__name__}")
    kw = dict(speed=speed, span=span, span_start=span_start, **options)
    return dynamic_roughness(profile, car, pav, coupling="one-way", **kw).report()


def _report(res):
    from .spectrum import iso8608_class

    one = res if res.coupling == "one-way" else res.other()
    two = one.other()
    profile = one.profile("z0")
    try:
        s1, s2 = one.summary(), two.summary()
    except ValueError as exc:
        raise ValueError(f"profile ({profile.z.size} samples, {profile.length:g} m) is too "
                         f"short to summarise: {exc}") from None
    try:
        grade = f"ISO 8608 class {iso8608_class(profile).cls}"
    except (ValueError, AttributeError):
        grade = "ISO 8608 class n/a (profile too short)"
    W = one.static_load
    on, _ = one.steady(settle=s1.settle)     # the samples the summary used
    lines = [f"road: {profile.z.size} samples over {profile.length:g} m, {grade}",
             f"wheel load (rigid road, {one.speed:g} m/s): static {W / 1e3:.4g} kN, "
             f"min {one.force[on].min() / 1e3:.4g} kN, max {one.force[on].max() / 1e3:.4g} kN, "
             f"DLC {s1.dlc_one_way:.4g}"
             + (f", lift-off at {s1.n_lift_off} samples" if s1.n_lift_off else ""),
             str(s1), str(s2)]
    # the road's roughness in the ISO 8608 band (wavelengths 0.35-91 m): a vertical curve
    # or grade over hundreds of metres is not roughness a wheel feels
    from .spectrum import ISO_RANGE, auto_nperseg, psd

    spec = psd(profile, nperseg=auto_nperseg(profile.z.size), detrend="linear")
    band = (spec.n >= ISO_RANGE[0]) & (spec.n <= ISO_RANGE[1])
    rms_band = float(np.sqrt(np.sum(spec.G[band]) * spec.dn))
    share = s1.rms_zr / rms_band * 100 if rms_band > 0 else 0.0
    d_iri = ((s1.iri_zd / s1.iri_z0 - 1) * 100 if s1.iri_z0 and s1.iri_zd is not None
             else None)
    d_dlc = (s2.dlc_two_way / s2.dlc_one_way - 1) * 100 if s2.dlc_one_way else 0.0
    d_zr = (s2.rms_zr_two_way / s2.rms_zr_one_way - 1) * 100 if s2.rms_zr_one_way else 0.0
    words = (f"in plain words: the pavement under this wheel moves by up to "
             f"{s1.max_abs_zr * 1e3:.3g} mm (its varying part has an RMS of "
             f"{s1.rms_zr * 1e3:.3g} mm, {share:.2g} % of the road's RMS roughness of "
             f"{rms_band * 1e3:.3g} mm in the ISO 8608 band 0.011-2.83 cycles/m)")
    if d_iri is not None:
        words += f"; the IRI of the road the wheel rides on differs by {d_iri:+.2g} %"
    words += (f". Letting the vehicle ride on the deflecting road (two-way) changes the "
              f"dynamic wheel load by {d_dlc:+.2g} % and the pavement's motion by {d_zr:+.2g} %: "
              f"{_effect_words(max(abs(d_dlc), abs(d_zr)))} for this vehicle and pavement.")
    lines.append(words)
    return "\n".join(lines)

"""The inertial profiler: raw profiler channels to road profiles, and profile agreement.

An inertial profiler (ASTM E950, AASHTO M328 / R57) carries height sensors (lasers) and
accelerometers on a beam across the front of a vehicle and samples them in time, with an
odometer. The road under a laser is the beam's vertical motion (the accelerometer
integrated twice, gravity and bias removed) minus the laser's height above the road; it is
converted from time to distance with the odometer, averaged onto a uniform grid dx (the
anti-alias filter) and high-pass filtered in distance at a long-wavelength cut-off
(91.44 m = 300 ft by default). All of it runs in the C core in one pass; the algorithm,
its filters and defaults are in ``docs/inertial.md``.

Conventions: t [s]; distance [m] along the road; laser heights [m] from the sensor down to
the road (a larger height is a lower road); accelerations [m/s^2] of the beam, up positive,
gravity included or not; lateral positions y [m] across the beam (any origin, the same for
lasers and accelerometers); road elevations up positive, on an arbitrary datum.
"""
import itertools
import math
import os
import re
import stat
from dataclasses import dataclass, field

import numpy as np

from . import _core, _limits
from ._validate import as_array, flag, integer, nonnegative, positive, scalar, show
from ._validate import path as _path
from .profile import Profile

__all__ = ["InertialRecord", "InertialProfiles", "InertialStream", "Agreement", "read_inertial",
           "inertial_profile", "profile_agreement", "simulate_rig", "DEFAULT_CUTOFF",
           "DEFAULT_MIN_SPEED", "DEFAULT_LASER_RANGE", "add_cli"]

#: Default long-wavelength cut-off of the high-pass in distance [m] (300 ft).
DEFAULT_CUTOFF = 91.44
#: Default minimum speed [m/s] (15 km/h): slower output samples are flagged, the profile splits.
DEFAULT_MIN_SPEED = 15.0 / 3.6
#: Default valid laser heights [m]: the paper's 200 mm measuring range.
DEFAULT_LASER_RANGE = (0.0, 0.2)
#: The time-domain high-pass of the double integration sits this many cut-offs beyond the
#: spatial one at the minimum speed: f_t = min_speed / (TIME_FACTOR cutoff) [Hz].
TIME_FACTOR = 50.0
#: Standard gravity [m/s^2].
G = 9.80665

_LOW, _DROP = 1, 2   # flag bits (DR_INERTIAL_LOW_SPEED, DR_INERTIAL_DROPOUT)
_MAX_LASERS, _MAX_ACCELS = 32, 8

# Measured on the 2-core development machine (benchmarks/bench_inertial.py): the update
# costs about 2.5 ns per channel sample; 4x that is the estimate (a loaded machine).
_SECONDS_PER_CHANNEL_SAMPLE = 1.0e-8
# The agreement's shift search: one multiply-add pair per overlapping sample and lag.
_SECONDS_PER_LAG_SAMPLE = 2.0e-9


def _names_for(n):
    return {1: ("centre",), 2: ("left", "right"), 3: ("left", "centre", "right")}.get(
        n, tuple(f"h{k + 1}" for k in range(n)))


def _channels(x, name, n=None):
    """A (channels, samples) float64 array; NaN allowed (finite=False)."""
    a = as_array(x, name, ndim=None, finite=False)
    if a.ndim == 1:
        a = a.reshape(1, -1)
    if a.ndim != 2:
        raise ValueError(f"{name} must be 1-D (one channel) or 2-D (channels, samples), "
                         f"got shape {a.shape}")
    if n is not None and a.shape[1] != n:
        raise ValueError(f"{name} must have {n} samples per channel (the length of t), "
                         f"got {a.shape[1]}")
    return np.ascontiguousarray(a)


def _positions(y, n, name, what):
    if y is None:
        if n == 1:
            return np.zeros(1)
        raise ValueError(f"{name} is required with {n} {what}: their lateral positions [m] "
                         f"across the beam")
    a = as_array(y, name)
    if a.size != n:
        raise ValueError(f"{name} must have one position per {what[:-1]} ({n}), got {a.size}")
    return a


@dataclass(frozen=True, eq=False)
class InertialRecord:
    """The raw channels of an inertial-profiler run (or one chunk of it).

    Parameters
    ----------
    t : array_like, shape (n,)
        Sample times [s], uniformly spaced (to 1e-6 of the interval), n >= 2.
    height : array_like, shape (k, n) or (n,)
        Laser heights [m]: sensor-to-road distance, down positive. NaN or a value outside
        the laser's range marks a drop-out.
    accel : array_like, shape (j, n) or (n,)
        Vertical accelerations of the beam [m/s^2], up positive, gravity included or not
        (the offset is removed), finite.
    distance : array_like, shape (n,), optional
        Odometer distance [m], non-decreasing. Give this or `speed`.
    speed : array_like, shape (n,), optional
        Speed [m/s] >= 0 (integrated by the trapezoid rule from `x0`).
    sensor_y : array_like, shape (k,), optional
        Lateral positions of the lasers [m]; required when k > 1.
    accel_y : array_like, shape (j,), optional
        Lateral positions of the accelerometers [m]; required when j > 1. With two or more
        at distinct positions the beam's roll is taken from them.
    names : sequence of str, optional
        Track names; default 'centre' (1), 'left', 'right' (2), 'left', 'centre', 'right'
        (3), else 'h1'.. 'hk'.
    x0 : float, optional
        Distance of the first sample [m] when `speed` is given (default 0).

    Examples
    --------
    >>> import numpy as np, dynrough as dr
    >>> t = np.arange(1000) / 1000.0
    >>> rec = dr.InertialRecord(t, np.full(1000, 0.1), np.full(1000, 9.81), speed=np.full(1000, 20.0))
    >>> rec.n, rec.dt, rec.names
    (1000, 0.001, ('centre',))
    """

    t: np.ndarray
    height: np.ndarray
    accel: np.ndarray
    distance: np.ndarray = None
    speed: np.ndarray = None
    sensor_y: np.ndarray = None
    accel_y: np.ndarray = None
    names: tuple = None
    x0: float = 0.0

    def __post_init__(self):
        t = as_array(self.t, "t", min_size=2)
        n = t.size
        d = np.diff(t)
        dt = (t[-1] - t[0]) / (n - 1)
        if not dt > 0 or np.any(np.abs(d - dt) > 1e-6 * dt):
            i = int(np.argmax(np.abs(d - dt))) if dt > 0 else 0
            raise ValueError(f"t must be uniformly spaced and increasing (the profiler samples "
                             f"in time at a fixed rate); sample {i + 1} is {d[i]:g} s after the "
                             f"previous one, the mean interval {dt:g} s")
        h = _channels(self.height, "height", n)
        a = _channels(self.accel, "accel", n)
        if not np.all(np.isfinite(a)):
            bad = int(np.count_nonzero(~np.isfinite(a)))
            raise ValueError(f"accel contains {bad} NaN or Inf value(s); accelerations must be "
                             f"finite (a drop-out of the accelerometer cannot be bridged)")
        if h.shape[0] > _MAX_LASERS:
            raise ValueError(f"height has {h.shape[0]} channels; at most {_MAX_LASERS} lasers")
        if a.shape[0] > _MAX_ACCELS:
            raise ValueError(f"accel has {a.shape[0]} channels; at most {_MAX_ACCELS} "
                             f"accelerometers")
        if (self.distance is None) == (self.speed is None):
            raise ValueError("give exactly one of distance [m] (odometer) or speed [m/s]")
        dist = spd = None
        if self.distance is not None:
            dist = as_array(self.distance, "distance")
            if dist.size != n:
                raise ValueError(f"distance must have {n} samples (the length of t), "
                                 f"got {dist.size}")
            dd = np.diff(dist)
            if np.any(dd < 0):
                i = int(np.flatnonzero(dd < 0)[0])
                raise ValueError(f"distance must not decrease: sample {i + 1} is {dist[i + 1]:g} m "
                                 f"after {dist[i]:g} m (reversing is not supported)")
        else:
            spd = as_array(self.speed, "speed")
            if spd.size != n:
                raise ValueError(f"speed must have {n} samples (the length of t), got {spd.size}")
            if spd.min() < 0:
                raise ValueError(f"speed must be >= 0 [m/s], got {spd.min():g}")
        sy = _positions(self.sensor_y, h.shape[0], "sensor_y", "lasers")
        ay = _positions(self.accel_y, a.shape[0], "accel_y", "accelerometers")
        names = self.names
        if names is None:
            names = _names_for(h.shape[0])
        else:
            if isinstance(names, str):
                names = (names,)
            if not (isinstance(names, (list, tuple)) and all(isinstance(v, str) for v in names)):
                raise TypeError(f"names must be a sequence of {h.shape[0]} str track names, "
                                f"got {show(names)}")
            names = tuple(names)
            if len(names) != h.shape[0] or len(set(names)) != len(names):
                raise ValueError(f"names must be {h.shape[0]} distinct track names, got {names!r}")
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "height", h)
        object.__setattr__(self, "accel", a)
        object.__setattr__(self, "distance", dist)
        object.__setattr__(self, "speed", spd)
        object.__setattr__(self, "sensor_y", sy)
        object.__setattr__(self, "accel_y", ay)
        object.__setattr__(self, "names", names)
        object.__setattr__(self, "x0", scalar(self.x0, "x0", unit="m"))

    @property
    def n(self):
        """Number of time samples."""
        return self.t.size

    @property
    def dt(self):
        """Sampling interval [s]."""
        return float((self.t[-1] - self.t[0]) / (self.t.size - 1))

    @property
    def channels(self):
        """Channel samples in the record: n x (lasers + accelerometers + 1)."""
        return self.n * (self.height.shape[0] + self.accel.shape[0] + 1)


@dataclass(frozen=True, eq=False)
class InertialProfiles:
    """Road profiles of the tracks of one run, on one uniform grid.

    ``profiles["left"]`` is the Profile of track 'left' (when it is one valid stretch);
    :meth:`segments` splits a track where it is flagged (low speed, laser drop-out).

    Attributes
    ----------
    names : tuple of str
        Track names, in laser order.
    y : ndarray
        Lateral positions of the tracks [m].
    z : ndarray, shape (tracks, n)
        Elevations [m] (high-passed), NaN where flagged.
    flags : ndarray of uint8, shape (tracks, n)
        Bit 1: low speed (slower than `min_speed` over the sample's interval); bit 2: laser
        drop-out (less than half the interval covered by valid heights).
    speed : ndarray, shape (n,)
        Mean speed over each sample's interval [m/s].
    dx, x0 : float
        Sample interval [m] and station of the first sample [m] (the centre of its interval).
    cutoff : float
        High-pass cut-off wavelength [m]; ``zero_phase`` says which filter ran.
    """

    names: tuple
    y: np.ndarray
    z: np.ndarray
    flags: np.ndarray
    speed: np.ndarray
    dx: float
    x0: float
    cutoff: float
    zero_phase: bool
    min_speed: float = field(default=DEFAULT_MIN_SPEED)

    def __len__(self):
        return len(self.names)

    def __iter__(self):
        return iter(self.names)

    def keys(self):
        """Track names."""
        return self.names

    @property
    def x(self):
        """Stations [m] of the samples."""
        return self.x0 + self.dx * np.arange(self.z.shape[1])

    @property
    def n(self):
        """Samples per track."""
        return self.z.shape[1]

    @property
    def valid(self):
        """True where a track's sample is not flagged, shape (tracks, n)."""
        return self.flags == 0

    @property
    def low_speed(self):
        """True where the speed was below `min_speed` (same for every track), shape (n,)."""
        return (self.flags[0] & _LOW) != 0 if self.n else np.zeros(0, bool)

    @property
    def dropout(self):
        """True where a laser dropped out, shape (tracks, n)."""
        return (self.flags & _DROP) != 0

    def _index(self, name):
        if isinstance(name, (int, np.integer)) and not isinstance(name, bool):
            if not -len(self.names) <= name < len(self.names):
                raise ValueError(f"name: track index must be in [{-len(self.names)}, "
                                 f"{len(self.names) - 1}], got {show(name)}")
            return int(name) % len(self.names)
        if not isinstance(name, str) or name not in self.names:
            raise ValueError(f"name: no track named {show(name)}; the tracks are "
                             f"{', '.join(map(repr, self.names))}")
        return self.names.index(name)

    def segments(self, name, min_length=0.0):
        """The valid stretches of a track, each a :class:`dynrough.Profile`.

        Parameters
        ----------
        name : str or int
            Track name or index.
        min_length : float, optional
            Drop stretches shorter than this [m] (default 0: any of >= 2 samples).

        Returns
        -------
        list of Profile
            In station order, named ``'<track> <i>'``.
        """
        k = self._index(name)
        min_length = nonnegative(min_length, "min_length", "m")
        ok = self.flags[k] == 0
        d = np.diff(np.concatenate(([0], ok.view(np.int8), [0])))
        starts, ends = np.flatnonzero(d == 1), np.flatnonzero(d == -1)
        out = []
        for i, (a, b) in enumerate(zip(starts, ends)):
            if b - a >= 2 and (b - a - 1) * self.dx >= min_length:
                out.append(Profile(self.z[k, a:b].copy(), self.dx, x0=self.x0 + a * self.dx,
                                   name=f"{self.names[k]} {len(out)}"))
        return out

    def __getitem__(self, name):
        k = self._index(name)
        segs = self.segments(k)
        if len(segs) == 1 and segs[0].z.size == self.n:
            return Profile(segs[0].z, self.dx, x0=self.x0, name=self.names[k])
        nbad = int(np.count_nonzero(self.flags[k]))
        raise ValueError(
            f"track {self.names[k]!r} is not one valid profile: {nbad} of its {self.n} samples "
            f"are flagged (low speed or laser drop-out), leaving {len(segs)} valid "
            f"stretch(es); use .segments({self.names[k]!r}) for them")

    def transverse(self, x):
        """The transverse profile at station `x` [m]: (y [m], z [m]) of every track at the
        sample nearest `x` (NaN for a flagged track).

        Examples
        --------
        >>> import numpy as np, dynrough as dr
        >>> p = dr.InertialProfiles(("left", "right"), np.array([-0.8, 0.8]),
        ...     np.zeros((2, 5)), np.zeros((2, 5), np.uint8), np.full(5, 20.0), 0.1, 0.05,
        ...     91.44, True)
        >>> p.transverse(0.25)[0].tolist()
        [-0.8, 0.8]
        """
        x = scalar(x, "x", unit="m")
        if self.n == 0:
            raise ValueError("the profiles are empty")
        u = (x - self.x0) / self.dx
        i = int(round(u)) if abs(u) < 2 ** 62 else -1
        if not 0 <= i < self.n:
            raise ValueError(f"x must be within the stations {self.x0:g} .. "
                             f"{self.x[-1]:g} m, got {x:g}")
        return self.y.copy(), self.z[:, i].copy()


def _accel_offset(rec, accel_offset):
    na = rec.accel.shape[0]
    if accel_offset is None:
        return rec.accel.mean(axis=1)
    off = as_array(accel_offset, "accel_offset")
    if np.max(np.abs(off)) > 1e6:
        raise ValueError(f"accel_offset must be an acceleration [m/s^2] below 1e6 in "
                         f"magnitude, got up to {np.max(np.abs(off)):g}")
    if off.size == 1:
        off = np.full(na, float(off[0]))
    if off.size != na:
        raise ValueError(f"accel_offset must have one value per accelerometer ({na}), "
                         f"got {off.size}")
    return off


def _options(dx, cutoff, order, min_speed, laser_range, time_cutoff):
    dx = positive(dx, "dx", "m")
    cutoff = positive(cutoff, "cutoff", "m")
    if cutoff <= 2.0 * dx:
        raise ValueError(f"cutoff must be longer than 2 dx = {2 * dx:g} m, got {cutoff:g}")
    if not cutoff / dx < 2 ** 31:
        raise ValueError(f"cutoff / dx = {cutoff:g} m / {dx:g} m is more than 2**31 output "
                         f"intervals: the high-pass would not fit a record")
    order = integer(order, "order", lo=1, hi=8)
    min_speed = nonnegative(min_speed, "min_speed", "m/s")
    try:
        lo, hi = laser_range
    except (TypeError, ValueError):
        raise ValueError(f"laser_range must be a pair (h_min, h_max) [m], got {laser_range!r}") \
            from None
    lo = scalar(lo, "laser_range[0]", unit="m")
    hi = scalar(hi, "laser_range[1]", unit="m")
    if hi <= lo:
        raise ValueError(f"laser_range must have h_min < h_max, got ({lo:g}, {hi:g})")
    if time_cutoff is None:
        time_cutoff = min_speed / (TIME_FACTOR * cutoff)
    time_cutoff = nonnegative(time_cutoff, "time_cutoff", "Hz")
    return dx, cutoff, order, min_speed, (lo, hi), time_cutoff


class InertialStream:
    """Chunk-by-chunk (causal) inertial-profile computation with a picklable state.

    Feed consecutive :class:`InertialRecord` chunks to :meth:`update`; each returns the
    :class:`InertialProfiles` of the output samples completed so far (the causal
    Butterworth high-pass, restarted after every flagged sample). Processing a record in
    chunks gives the same numbers as in one chunk (the state carries everything).

    Parameters
    ----------
    dx, cutoff, order, min_speed, laser_range, time_cutoff
        As for :func:`inertial_profile`.
    accel_offset : float or array_like, optional
        Gravity plus bias of each accelerometer [m/s^2]; default the mean of the first
        chunk's accelerations (so the first chunk should span some seconds of driving).

    Examples
    --------
    >>> import pickle, dynrough as dr
    >>> s = dr.InertialStream(dx=0.1)
    >>> s2 = pickle.loads(pickle.dumps(s))
    >>> s2.dx
    0.1
    """

    def __init__(self, *, dx=0.05, cutoff=DEFAULT_CUTOFF, order=2, min_speed=DEFAULT_MIN_SPEED,
                 laser_range=DEFAULT_LASER_RANGE, time_cutoff=None, accel_offset=None):
        (self.dx, self.cutoff, self.order, self.min_speed, self.laser_range,
         self.time_cutoff) = _options(dx, cutoff, order, min_speed, laser_range, time_cutoff)
        self.accel_offset = accel_offset
        self._state = None
        self._meta = None        # (dt, t_last, nh, na, names, sensor_y, accel_y, kind)
        self._zero_phase = False

    def __getstate__(self):
        d = dict(self.__dict__)
        d["_state"] = None if self._state is None else bytes(self._state)
        return d

    def __setstate__(self, d):
        self.__dict__.update(d)
        if self._state is not None:
            self._state = bytearray(self._state)

    def _start(self, rec):
        off = _accel_offset(rec, self.accel_offset)
        if not self.time_cutoff < 0.25 / rec.dt:
            raise ValueError(f"time_cutoff (default min_speed / ({TIME_FACTOR:g} cutoff)) = "
                             f"{self.time_cutoff:g} Hz must be below a quarter of the "
                             f"record's sampling rate, {0.25 / rec.dt:g} Hz")
        kind = 0 if rec.distance is not None else 1
        d0 = float(rec.distance[0]) if kind == 0 else rec.x0
        hp = 0 if self._zero_phase else self.order
        self._state = _core._inertial_init(
            rec.height.shape[0], rec.accel.shape[0], rec.dt, self.dx, kind, d0, rec.sensor_y,
            rec.accel_y, off, self.time_cutoff, self.min_speed, self.laser_range[0],
            self.laser_range[1], hp, self.cutoff)
        self._meta = dict(dt=rec.dt, t_last=None, nh=rec.height.shape[0],
                          na=rec.accel.shape[0], names=rec.names, sensor_y=rec.sensor_y,
                          accel_y=rec.accel_y, kind=kind)

    def _check_seam(self, rec, i):
        m = self._meta
        if (rec.height.shape[0], rec.accel.shape[0]) != (m["nh"], m["na"]) or \
                rec.names != m["names"] or not np.array_equal(rec.sensor_y, m["sensor_y"]) or \
                not np.array_equal(rec.accel_y, m["accel_y"]):
            raise ValueError(f"record chunk {i}: its channels (lasers, accelerometers, names, "
                             f"positions) differ from the first chunk's")
        if (0 if rec.distance is not None else 1) != m["kind"]:
            raise ValueError(f"record chunk {i}: the first chunk gave "
                             f"{'distance' if m['kind'] == 0 else 'speed'}, this one the other")
        dt = m["dt"]
        if rec.n > 1 and abs(rec.dt - dt) > 1e-6 * dt:
            raise ValueError(f"record chunk {i}: sampling interval {rec.dt:g} s differs from the "
                             f"first chunk's {dt:g} s")
        if m["t_last"] is not None and abs(rec.t[0] - (m["t_last"] + dt)) > 1e-6 * dt + \
                1e-12 * abs(rec.t[0]):
            raise ValueError(f"record chunk {i}: starts at t = {rec.t[0]:.9g} s, but the previous "
                             f"chunk ended at {m['t_last']:.9g} s; chunks must be consecutive "
                             f"samples (next expected at {m['t_last'] + dt:.9g} s)")

    def update(self, rec, _index=0):
        """Feed the next chunk; return the :class:`InertialProfiles` it completed.

        Parameters
        ----------
        rec : InertialRecord
            The next consecutive chunk of the run.

        Returns
        -------
        InertialProfiles
        """
        if not isinstance(rec, InertialRecord):
            raise ValueError(f"rec (record chunk {_index}) must be a dynrough.InertialRecord, "
                             f"got {type(rec).__name__}")
        if self._state is None:
            self._start(rec)
        else:
            self._check_seam(rec, _index)
        nch = rec.channels
        if rec.distance is not None:
            run = float(rec.distance[-1] - rec.distance[0])
        else:
            run = float(np.sum(0.5 * rec.dt * (rec.speed[1:] + rec.speed[:-1])))
        nout = run / self.dx + 2.0          # output samples of this chunk
        if not nout < 2 ** 40:
            raise ValueError(f"dx = {self.dx:g} m: the run's {run:g} m would be {nout:.3g} "
                             f"output samples")
        _limits.check(f"the inertial profile of {rec.n:.3g} time samples", arg="record, dx",
                      memory=16.0 * nch + 9.0 * rec.height.shape[0] * rec.n
                      + 17.0 * rec.height.shape[0] * nout,
                      seconds=_SECONDS_PER_CHANNEL_SAMPLE * nch, samples=max(rec.n, nout))
        q = rec.distance if rec.distance is not None else rec.speed
        try:
            z, flags, speed, first, d0 = _core._inertial_update(self._state, q, rec.height,
                                                                rec.accel)
        except _core.DynroughError as exc:
            if exc.status != -10:
                raise
            raise ValueError(f"time_cutoff (default min_speed / ({TIME_FACTOR:g} cutoff)) = "
                             f"{self.time_cutoff:g} Hz: the double integration overflowed "
                             f"double precision; give 0 (the pure double integral) or a "
                             f"larger time_cutoff") from None
        self._meta["t_last"] = float(rec.t[-1])
        return self._result(z, flags, speed, first, d0)

    def _result(self, z, flags, speed, first, d0):
        m = self._meta
        if not self._zero_phase:
            z = np.where(flags == 0, z, np.nan)
        return InertialProfiles(names=m["names"], y=m["sensor_y"].copy(), z=z, flags=flags,
                                speed=speed, dx=self.dx, x0=d0 + (first + 0.5) * self.dx,
                                cutoff=self.cutoff, zero_phase=self._zero_phase,
                                min_speed=self.min_speed)


def _concat(parts):
    p0 = parts[0]
    return InertialProfiles(
        names=p0.names, y=p0.y, z=np.concatenate([p.z for p in parts], axis=1),
        flags=np.concatenate([p.flags for p in parts], axis=1),
        speed=np.concatenate([p.speed for p in parts]), dx=p0.dx, x0=p0.x0, cutoff=p0.cutoff,
        zero_phase=p0.zero_phase, min_speed=p0.min_speed)


def inertial_profile(record, *, dx=0.05, cutoff=DEFAULT_CUTOFF, order=2, zero_phase=None,
                     min_speed=DEFAULT_MIN_SPEED, laser_range=DEFAULT_LASER_RANGE,
                     time_cutoff=None, accel_offset=None):
    """Road profiles from the raw channels of an inertial profiler.

    Parameters
    ----------
    record : InertialRecord or iterable of InertialRecord
        The run, whole or as consecutive chunks (then processed causally, chunk by chunk).
    dx : float, optional
        Output sample interval [m] (default 0.05). Each output sample is the mean road
        elevation over its interval (the anti-alias filter).
    cutoff : float, optional
        Long-wavelength cut-off of the high-pass in distance [m] (default 91.44 = 300 ft).
    order : int, optional
        Order of the Butterworth high-pass, 1..8 (default 2). Zero-phase filtering runs it
        forward and backward: magnitude |H|^2 (-6 dB at the cut-off), no phase shift.
    zero_phase : bool, optional
        Default True for a whole record, False (causal) for chunks.
    min_speed : float, optional
        Minimum speed [m/s] (default 15 km/h): output samples driven slower are flagged and
        the profile splits there (the accelerometer's double integration is unreliable at
        low speed: its errors move to short wavelengths).
    laser_range : (float, float), optional
        Valid laser heights [m] (default (0, 0.2), the paper's 200 mm range); others and NaN
        are drop-outs, flagged when they leave less than half an output interval covered.
    time_cutoff : float, optional
        The time-domain high-pass of the double integration [Hz] (keeps its states bounded;
        the heights get the same filter). Default ``min_speed / (50 cutoff)`` (0.0009 Hz).
    accel_offset : float or array_like, optional
        Gravity plus bias per accelerometer [m/s^2]; default the record's mean (whole
        record) or the first chunk's mean (chunks).

    Returns
    -------
    InertialProfiles
        One track per laser: ``tracks["left"]`` is a Profile, ``tracks.segments("left")``
        the valid stretches, ``tracks.transverse(x)`` the transverse profile.

    Examples
    --------
    >>> import numpy as np, dynrough as dr
    >>> road = dr.synthesize(dr.ISO8608("B"), length=600.0, dx=0.01, seed=1)
    >>> rec, truth = dr.simulate_rig([road], speed=20.0, duration=25.0, fs=2000.0, seed=2)
    >>> tracks = dr.inertial_profile(rec, dx=0.05)
    >>> p = tracks["centre"]
    >>> round(p.dx, 3), p.length > 490
    (0.05, True)
    """
    if isinstance(record, InertialRecord):
        zp = True if zero_phase is None else flag(zero_phase, "zero_phase")
        s = InertialStream(dx=dx, cutoff=cutoff, order=order, min_speed=min_speed,
                           laser_range=laser_range, time_cutoff=time_cutoff,
                           accel_offset=accel_offset)
        s._zero_phase = zp
        out = s.update(record)
        if zp:
            out = _zero_phase(out, s.order)
        return out
    if isinstance(record, (str, bytes, np.ndarray)) or not hasattr(record, "__iter__"):
        raise ValueError(f"record must be a dynrough.InertialRecord or an iterable of consecutive "
                         f"InertialRecord chunks, got {type(record).__name__}")
    if zero_phase is not None and flag(zero_phase, "zero_phase"):
        raise ValueError("zero_phase=True needs the whole record: pass one InertialRecord "
                         "(chunks are filtered causally)")
    s = InertialStream(dx=dx, cutoff=cutoff, order=order, min_speed=min_speed,
                       laser_range=laser_range, time_cutoff=time_cutoff,
                       accel_offset=accel_offset)
    parts = [s.update(rec, i) for i, rec in enumerate(record)]
    if not parts:
        raise ValueError("record: the iterable of chunks is empty")
    return _concat(parts)


def _zero_phase(out, order):
    sos = _core._butter_sos(order, out.dx / out.cutoff, True)
    pad = float(round(out.cutoff / out.dx))
    z = np.empty_like(out.z)
    for k in range(out.z.shape[0]):
        z[k] = _core._inertial_zero_phase(sos, out.z[k], out.flags[k], pad)
    z = np.where(out.flags == 0, z, np.nan)
    return InertialProfiles(names=out.names, y=out.y, z=z, flags=out.flags, speed=out.speed,
                            dx=out.dx, x0=out.x0, cutoff=out.cutoff, zero_phase=True,
                            min_speed=out.min_speed)


# ---------------------------------------------------------------------------
# reading the raw channels
# ---------------------------------------------------------------------------

_TIME_NAMES = ("t", "time")
_DIST_NAMES = ("distance", "dist", "odometer", "x", "station")
_SPEED_NAMES = ("speed", "v", "velocity")
_LEN = {"m": 1.0, "mm": 1e-3, "um": 1e-6, "cm": 1e-2, "in": 0.0254, "ft": 0.3048}
_ACC = {"m/s2": 1.0, "m/s^2": 1.0, "mps2": 1.0, "ms2": 1.0, "g": G}
_SPD = {"m/s": 1.0, "mps": 1.0, "km/h": 1 / 3.6, "kmh": 1 / 3.6, "kph": 1 / 3.6}
_TIM = {"s": 1.0, "ms": 1e-3}


def _split_unit(name):
    s = name.strip()
    m = re.match(r"^(.*?)\s*[\(\[]\s*([^\)\]]+?)\s*[\)\]]\s*$", s)
    if m:
        return m.group(1).strip().lower(), m.group(2).strip().lower()
    m = re.match(r"^([A-Za-z]+\d*)_(.+)$", s)
    if m:
        return m.group(1).lower(), m.group(2).strip().lower()
    return s.lower(), None


def _factor(table, unit, default, what, source):
    if unit is None:
        return default
    u = unit.replace("²", "2").replace(" ", "")
    if u not in table:
        raise ValueError(f"{source}: unknown {what} unit {unit!r}; accepted: {', '.join(table)}")
    return table[u]


def _floats(value, key, source, lineno):
    try:
        return [float(v) for v in re.split(r"[,\s;]+", value.strip()) if v]
    except ValueError:
        raise ValueError(f"{source}, line {lineno}: {key} must be numbers, got {value!r}") from None


def _header(fh, source):
    """(metadata dict, column names, line number of the header line)."""
    meta = {}
    lineno = 0
    while True:
        raw = fh.readline()
        if not raw:
            break
        lineno += 1
        line = raw.strip()
        if not line:
            continue
        if line.startswith("#"):
            m = re.match(r"^#\s*([A-Za-z_][A-Za-z0-9_]*)\s*[=:]\s*(.*)$", line)
            if m:
                meta[m.group(1).lower()] = (m.group(2).strip(), lineno)
            continue
        names = [c.strip() for c in line.split(",")]
        return meta, names, lineno
    raise ValueError(f"{source}: no header line (t, distance or speed, h1.., a1..)")


def _layout(names, source, lineno):
    cols = {"t": None, "distance": None, "speed": None, "h": [], "a": []}
    units = {}
    for i, raw in enumerate(names):
        base, unit = _split_unit(raw)
        if base in _TIME_NAMES:
            cols["t"] = i
            units["t"] = _factor(_TIM, unit, 1.0, "time", source)
        elif base in _DIST_NAMES:
            cols["distance"] = i
            units["distance"] = _factor(_LEN, unit, 1.0, "distance", source)
        elif base in _SPEED_NAMES:
            cols["speed"] = i
            units["speed"] = _factor(_SPD, unit, 1.0, "speed", source)
        elif re.fullmatch(r"h\d+", base):
            cols["h"].append((int(base[1:]), i, _factor(_LEN, unit, 1.0, "height", source)))
        elif re.fullmatch(r"a\d+", base):
            cols["a"].append((int(base[1:]), i, _factor(_ACC, unit, 1.0, "acceleration",
                                                          source)))
        else:
            raise ValueError(f"{source}, line {lineno}: unknown column {raw!r}; expected t, "
                             f"distance or speed, h1..hk (heights), a1..aj (accelerations)")
    if cols["t"] is None:
        raise ValueError(f"{source}, line {lineno}: no time column 't'")
    if (cols["distance"] is None) == (cols["speed"] is None):
        raise ValueError(f"{source}, line {lineno}: give exactly one of the columns 'distance' "
                         f"or 'speed'")
    if not cols["h"] or not cols["a"]:
        raise ValueError(f"{source}, line {lineno}: need at least one height column h1.. and "
                         f"one acceleration column a1..")
    cols["h"].sort()
    cols["a"].sort()
    return cols, units


def _bad_line(lines, ncols, source, first_line):
    """Raise the ValueError naming the first malformed line of `lines`."""
    for off, raw in enumerate(lines):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        toks = line.split(",")
        if len(toks) != ncols:
            raise ValueError(f"{source}, line {first_line + off}: {len(toks)} fields, expected "
                             f"{ncols}")
        for c, tok in enumerate(toks):
            try:
                float(tok)
            except ValueError:
                raise ValueError(f"{source}, line {first_line + off}: column {c + 1} is "
                                 f"{tok.strip()!r}, expected a number (nan for a "
                                 f"drop-out)") from None


def _load_block(lines, ncols, source, first_line):
    """The rows of `lines` (a file object or a list of lines) as a (rows, ncols) array; a
    malformed line raises the ValueError naming it."""
    try:
        data = np.loadtxt(lines, delimiter=",", comments="#", ndmin=2, dtype=np.float64)
    except ValueError:
        if not isinstance(lines, list):
            lines.seek(0)
            lines = lines.readlines()[first_line - 1:]
        _bad_line(lines, ncols, source, first_line)
        raise ValueError(f"{source}: malformed data from line {first_line}") from None
    if data.size and data.shape[1] != ncols:
        raise ValueError(f"{source}: rows have {data.shape[1]} fields, the header {ncols}")
    return data


def _record_from(data, cols, units, meta, source, x0):
    h = np.stack([data[:, i] * f for _, i, f in cols["h"]])
    a = np.stack([data[:, i] * f for _, i, f in cols["a"]])
    t = data[:, cols["t"]] * units["t"]
    kw = {}
    if cols["distance"] is not None:
        kw["distance"] = data[:, cols["distance"]] * units["distance"]
    else:
        kw["speed"] = data[:, cols["speed"]] * units["speed"]
        kw["x0"] = x0
    try:
        return InertialRecord(t, h, a, sensor_y=meta.get("sensor_y"), accel_y=meta.get("accel_y"),
                              names=meta.get("names"), **kw)
    except ValueError as exc:
        raise ValueError(f"{source}: {exc}") from None


def read_inertial(path, *, chunksize=None):
    """Read the raw channels of an inertial-profiler run from a CSV file.

    Layout (``docs/inertial.md``): ``#`` comment lines, of which ``# key = value`` lines
    carry metadata (``sensor_y``: laser lateral positions [m], ``accel_y``: accelerometer
    positions [m], ``names``: track names, comma separated); one header line; then one
    comma-separated row per time sample. Columns: ``t`` [s], ``distance`` [m] (odometer)
    or ``speed`` [m/s], ``h1`` .. ``hk`` laser heights [m, down], ``a1`` .. ``aj``
    accelerations [m/s^2, up]. A unit may follow a name: ``h1_mm``, ``h1 [mm]``, ``a1_g``,
    ``speed_kmh``, ``t_ms``. A drop-out is ``nan``.

    Parameters
    ----------
    path : str or path-like
        The file.
    chunksize : int, optional
        Rows per chunk: return an iterator of consecutive :class:`InertialRecord` chunks
        (for :func:`inertial_profile` or :class:`InertialStream`), read lazily.

    Returns
    -------
    InertialRecord or iterator of InertialRecord

    Raises
    ------
    ValueError
        Naming the file and the line for a malformed file.
    """
    source = _regular_file(path)
    if chunksize is not None:
        chunksize = integer(chunksize, "chunksize", lo=2, hi=2 ** 31)
        return _iter_inertial(source, chunksize)
    with _open_text(source) as fh:
        meta, names, lineno = _header(fh, source)
        cols, units = _layout(names, source, lineno)
        md = _meta(meta, source)
        data = _load_block(fh, len(names), source, lineno + 1)
    if data.shape[0] < 2:
        raise ValueError(f"{source}: fewer than 2 data rows")
    return _record_from(data, cols, units, md, source, 0.0)


def _meta(meta, source):
    md = {}
    for key in ("sensor_y", "accel_y"):
        if key in meta:
            md[key] = _floats(meta[key][0], key, source, meta[key][1])
    if "names" in meta:
        md["names"] = tuple(v.strip() for v in meta["names"][0].split(",") if v.strip())
    return md


def _regular_file(path):
    """The path as a str, refused unless it names a regular file (a FIFO would block, a
    device would never end)."""
    source = _path(path, "path")
    if isinstance(source, bytes):
        source = os.fsdecode(source)
    st = os.stat(source)               # FileNotFoundError etc. name the path
    if not stat.S_ISREG(st.st_mode):
        raise ValueError(f"{source}: not a regular file (a folder, device or pipe); "
                         f"read_inertial reads CSV files")
    return source


class _open_text:
    """open(source) for reading UTF-8 text; a decoding error names the file."""

    def __init__(self, source):
        self.source = source

    def __enter__(self):
        self.fh = open(self.source, encoding="utf-8")
        return self.fh

    def __exit__(self, kind, exc, tb):
        self.fh.close()
        if kind is not None and issubclass(kind, UnicodeDecodeError):
            raise ValueError(f"{self.source}: not UTF-8 text (a binary file?): "
                             f"{exc.reason} at byte {exc.start}") from None
        return False


def _iter_inertial(source, chunksize):
    with _open_text(source) as fh:
        meta, names, lineno = _header(fh, source)
        cols, units = _layout(names, source, lineno)
        md = _meta(meta, source)
        line = lineno + 1
        x0 = 0.0
        while True:
            lines = list(itertools.islice(fh, chunksize))
            if not lines:
                return
            data = _load_block(lines, len(names), source, line)
            line += len(lines)
            if data.shape[0] == 0:
                continue
            if data.shape[0] == 1:
                raise ValueError(f"{source}: the last chunk has a single row; choose a "
                                 f"chunksize that leaves at least 2")
            rec = _record_from(data, cols, units, md, source, x0)
            if rec.speed is not None:   # the next chunk continues the integrated distance
                x0 = x0 + float(np.sum(0.5 * rec.dt * (rec.speed[1:] + rec.speed[:-1])))
            yield rec


# ---------------------------------------------------------------------------
# agreement of two profiles
# ---------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class Agreement:
    """Cross-correlation agreement of two profiles (:func:`profile_agreement`).

    Attributes
    ----------
    rating : float
        The largest correlation over the shift search [-] (1: identical after filtering).
    lag : float
        The shift [m] at which it occurs: the candidate matches the reference when moved
        back by `lag` (a feature at station s of the reference is at s + lag in the candidate).
    lags : ndarray
        The shifts searched [m].
    ratings : ndarray
        The correlation at each shift.
    band : str
        The filter applied before correlating.
    """

    rating: float
    lag: float
    lags: np.ndarray
    ratings: np.ndarray
    band: str


def _band_filter(p, band, order, name="profile"):
    try:
        return _band_filter_of(p, band, order, name)
    except _core.DynroughError as exc:
        if exc.status not in (-5, -10):
            raise
        raise ValueError(f"{name}: elevations up to {np.max(np.abs(p.z)):.3g} m overflow "
                         f"double precision in the filter; give elevations in metres") from None


def _band_filter_of(p, band, order, name):
    if isinstance(band, str):
        if band.lower() != "iri":
            raise ValueError(f"band must be 'iri', None or a pair (long, short) of wavelengths "
                             f"[m], got {show(band)}")
        if p.length < 0.5:
            raise ValueError(f"{name}: {p.name or 'profile'} is too short for the IRI filter "
                             f"({p.length:g} m, needs 0.5 m)")
        return _core._iri_filter(p.z, p.dx, 0.25, 11.0), "iri"
    if band is None:
        return np.array(p.z, dtype=float), "none"
    try:
        long_wl, short_wl = band
    except (TypeError, ValueError):
        raise ValueError(f"band must be 'iri', None or a pair (long, short) of wavelengths [m], "
                         f"got {show(band)}") from None
    long_wl = positive(long_wl, "band[0]", "m")
    short_wl = positive(short_wl, "band[1]", "m")
    if not long_wl > short_wl > 2.0 * p.dx:
        raise ValueError(f"band must have long > short > 2 dx = {2 * p.dx:g} m, got "
                         f"({long_wl:g}, {short_wl:g})")
    npad = min(p.z.size - 1, int(round(long_wl / p.dx)))
    hp = _core._butter_sos(order, p.dx / long_wl, True)
    lp = _core._butter_sos(order, p.dx / short_wl, False)
    z = _core._sos_filtfilt(hp, p.z, npad)
    z = _core._sos_filtfilt(lp, z, min(p.z.size - 1, int(round(short_wl / p.dx)) * 3))
    return z, f"butterworth {long_wl:g}-{short_wl:g} m, order {order}"


def profile_agreement(reference, candidate, *, band="iri", max_shift=5.0, order=2,
                      min_overlap=0.5):
    """Cross-correlation rating of the agreement of two profiles (Karamihas 2002).

    Both profiles are filtered -- by default with the IRI filter (the golden quarter car's
    response, as ASTM E950-22 and AASHTO R56 do for roughness work), or to a named band --
    and the rating ``rho = sum x y / max(sum x^2, sum y^2)`` over their common stations is
    maximised over shifts of the candidate within +-`max_shift` (the ProVAL-style shift
    search). It is 1 only for identical filtered profiles, penalises differences of
    shape and of amplitude (a candidate of c times the reference rates min(c, 1/c)), and
    is near 0 for unrelated roads.

    Parameters
    ----------
    reference, candidate : Profile
        The two profiles, on the same dx; their stations (x0) align them at shift 0 (x0 may
        differ by a whole number of samples).
    band : 'iri', None or (float, float), optional
        'iri' (default): the IRI filter (250 mm moving average, golden car at 80 km/h; its
        output is the slope-like signal whose mean absolute value is the IRI). A pair
        (long, short) [m]: zero-phase Butterworth band-pass between those wavelengths.
        None: the elevations as they are.
    max_shift : float, optional
        Largest shift searched [m] (default 5), >= 0.
    order : int, optional
        Butterworth order for a named band (default 2).
    min_overlap : float, optional
        Shifts must leave at least this fraction of the shorter profile overlapping
        (default 0.5).

    Returns
    -------
    Agreement
        ``rating`` and ``lag`` [m], with the correlation at every shift.

    Examples
    --------
    >>> import dynrough as dr
    >>> road = dr.synthesize(dr.ISO8608("C"), length=300.0, dx=0.05, seed=3)
    >>> a = dr.profile_agreement(road, road)
    >>> round(a.rating, 6), a.lag
    (1.0, 0.0)
    """
    for p, name in ((reference, "reference"), (candidate, "candidate")):
        if not isinstance(p, Profile):
            raise ValueError(f"{name} must be a dynrough.Profile, got {type(p).__name__}")
    dx = reference.dx
    if abs(candidate.dx - dx) > 1e-9 * dx:
        raise ValueError(f"candidate.dx = {candidate.dx:g} m differs from reference.dx = {dx:g} "
                         f"m; resample one of them first (Profile.resample)")
    off = (reference.x0 - candidate.x0) / dx
    if not abs(off) < 2 ** 52:
        raise ValueError(f"reference.x0 = {reference.x0:g} m and candidate.x0 = "
                         f"{candidate.x0:g} m are {abs(off):.3g} samples apart: the profiles "
                         f"do not overlap")
    if abs(off - round(off)) > 1e-6:
        raise ValueError(f"the stations of the profiles must align on one grid: x0 differ by "
                         f"{reference.x0 - candidate.x0:g} m, not a multiple of dx = {dx:g} m")
    off = int(round(off))
    max_shift = nonnegative(max_shift, "max_shift", "m")
    order = integer(order, "order", lo=1, hi=8)
    min_overlap = scalar(min_overlap, "min_overlap", lo=0.0, hi=1.0, lo_open=True)
    max_lag = int(math.floor(min(max_shift / dx, 2.0 ** 40) + 1e-9))   # the limits refuse more
    n = min(reference.z.size, candidate.z.size)
    _limits.check(f"the shift search over {2 * max_lag + 1} shifts", arg="max_shift",
                  memory=16.0 * (reference.z.size + candidate.z.size) + 8.0 * (2 * max_lag + 1),
                  seconds=_SECONDS_PER_LAG_SAMPLE * (2 * max_lag + 1) * n,
                  samples=2 * max_lag + 1)
    x, label = _band_filter(reference, band, order, "reference")
    y, _ = _band_filter(candidate, band, order, "candidate")
    need = max(1, int(math.ceil(min_overlap * min(x.size, y.size))))
    try:
        r, best, lag = _core._profile_agreement(x, y, off, max_lag, need)
    except _core.DynroughError as exc:
        if exc.status == -3:
            raise ValueError(f"the profiles do not overlap by {min_overlap:g} of the shorter one "
                             f"at any shift within +-{max_shift:g} m (reference from "
                             f"{reference.x0:g} m, candidate from {candidate.x0:g} m)") from None
        if exc.status in (-5, -10):
            raise ValueError("reference, candidate: the correlation of the filtered profiles "
                             "overflowed double precision; give elevations in metres") from None
        raise
    lags = dx * np.arange(-max_lag, max_lag + 1)
    keep = np.isfinite(r)
    return Agreement(rating=float(best), lag=float(lag * dx), lags=lags[keep], ratings=r[keep],
                     band=label)


# ---------------------------------------------------------------------------
# a synthetic rig: known roads, a quarter car, the channels it would record
# ---------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class RigTruth:
    """What the synthetic rig knows: the road under each laser and the run.

    Attributes
    ----------
    roads : list of Profile
        The input roads (at their lateral positions ``road_y``).
    road_y, sensor_y : ndarray
        Lateral positions [m] of the roads and the lasers.
    distance : ndarray
        Distance of each time sample [m].
    """

    roads: list
    road_y: np.ndarray
    sensor_y: np.ndarray
    distance: np.ndarray

    def weights(self):
        """(lasers, roads) interpolation weights of the road under each laser."""
        w = np.zeros((self.sensor_y.size, len(self.roads)))
        for k, y in enumerate(self.sensor_y):
            w[k] = [np.interp(y, self.road_y, e) for e in np.eye(len(self.roads))]
        return w

    def profile(self, k, stations, dx):
        """The true road under laser `k` averaged over the intervals [s - dx/2, s + dx/2] of
        `stations` [m] (what an ideal profiler reports), as an array."""
        w = self.weights()[k]
        out = np.zeros(len(stations))
        for m, road in enumerate(self.roads):
            if w[m] == 0:
                continue
            x = road.x
            cum = np.concatenate(([0.0], np.cumsum(0.5 * (road.z[1:] + road.z[:-1]) * road.dx)))
            edges = np.concatenate((stations - dx / 2, [stations[-1] + dx / 2]))
            # exact integral of the piecewise-linear road up to each edge
            i = np.clip(np.searchsorted(x, edges, side="right") - 1, 0, x.size - 2)
            u = (edges - x[i]) / road.dx
            zi = road.z[i] + u * (road.z[i + 1] - road.z[i])
            c = cum[i] + 0.5 * (road.z[i] + zi) * (edges - x[i])
            out += w[m] * np.diff(c) / dx
        return out


def simulate_rig(roads, *, car=None, road_y=None, sensor_y=None, accel_y=None, wheel_y=None,
                 speed=20.0, duration=None, fs=16000.0, mount=0.1, laser_resolution=1e-5,
                 laser_noise=1e-5, accel_noise=5e-3, accel_bias=0.02, gravity=True, seed=0,
                 names=None):
    """Raw channels of an inertial profiler driven over known roads (a synthetic rig).

    The vehicle is the project's quarter car (one per wheel path); the beam rides on the
    body, its vertical motion across the beam linear between the wheels (body roll). The
    channels are produced exactly and then degraded: laser height = mount + beam motion -
    road, plus white noise, quantised to `laser_resolution`; accelerometer = beam
    acceleration + gravity + bias + white noise.

    Parameters
    ----------
    roads : sequence of Profile
        Longitudinal road profiles at the lateral positions `road_y` (the road between them
        is interpolated linearly across), sampled finely (linear between samples).
    car : QuarterCar, optional
        Default ``QuarterCar.passenger_car()``.
    road_y, sensor_y, accel_y, wheel_y : array_like, optional
        Lateral positions [m] of the roads (default evenly from -0.85 to 0.85), lasers
        (default `road_y`), accelerometers (default the outermost lasers) and wheels (default
        the outermost roads).
    speed : float or (array_like, array_like)
        Constant speed [m/s], or knots (times [s], speeds [m/s]) of a piecewise-linear speed
        history (acceleration, braking, stops).
    duration : float, optional
        Length of the run [s]; default the time to drive the roads (constant speed) or the
        last knot.
    fs : float, optional
        Sampling frequency [Hz] (default 16 kHz, the paper's rig).
    mount : float, optional
        Laser height above the static road [m] (default 0.1, mid-range of 200 mm).
    laser_resolution, laser_noise : float, optional
        Quantisation step and white-noise standard deviation of the heights [m] (default
        0.01 mm each, the paper's resolution).
    accel_noise, accel_bias : float, optional
        White-noise standard deviation [m/s^2] (default 5e-3, a profiler-grade servo
        accelerometer: about 6 ug/sqrt(Hz) over 8 kHz) and bias magnitude [m/s^2] (default
        0.02, alternating in sign between accelerometers).
    gravity : bool, optional
        Include gravity in the accelerations (default True).
    seed : int, optional
        Seed of the noise.
    names : sequence of str, optional
        Track names.

    Returns
    -------
    (InertialRecord, RigTruth)
    """
    from .vehicle import QuarterCar

    if isinstance(roads, Profile) or not isinstance(roads, (list, tuple)) or not roads \
            or not all(isinstance(r, Profile) for r in roads):
        raise ValueError(f"roads must be a non-empty list or tuple of dynrough.Profile, got "
                         f"{type(roads).__name__}")
    roads = list(roads)
    nr = len(roads)
    car = QuarterCar.passenger_car() if car is None else car
    if not isinstance(car, QuarterCar):
        raise TypeError(f"car must be a dynrough.QuarterCar, got {type(car).__name__}")
    mount = scalar(mount, "mount", unit="m")
    laser_resolution = nonnegative(laser_resolution, "laser_resolution", "m")
    laser_noise = nonnegative(laser_noise, "laser_noise", "m")
    accel_noise = nonnegative(accel_noise, "accel_noise", "m/s^2")
    accel_bias = scalar(accel_bias, "accel_bias", unit="m/s^2")
    if abs(mount) > 1e6 or max(laser_resolution, laser_noise, accel_noise, abs(accel_bias)) > 1e6:
        raise ValueError("mount, laser_resolution, laser_noise, accel_noise and accel_bias "
                         "must be below 1e6 in magnitude (a rig's heights [m] and "
                         "accelerations [m/s^2])")
    if laser_resolution and not laser_resolution >= 1e-12:
        raise ValueError(f"laser_resolution must be 0 (no quantisation) or at least 1e-12 m, "
                         f"got {laser_resolution:g}")
    gravity = flag(gravity, "gravity")
    seed = integer(seed, "seed", lo=0) if seed is not None else None
    if duration is not None:
        duration = positive(duration, "duration", "s")
    road_y = np.linspace(-0.85, 0.85, nr) if road_y is None and nr > 1 else \
        (np.zeros(1) if road_y is None else as_array(road_y, "road_y"))
    sensor_y = road_y.copy() if sensor_y is None else as_array(sensor_y, "sensor_y")
    if accel_y is None:
        accel_y = np.unique([sensor_y.min(), sensor_y.max()])
    accel_y = as_array(accel_y, "accel_y")
    wheel_y = np.unique([road_y.min(), road_y.max()]) if wheel_y is None else \
        as_array(wheel_y, "wheel_y")
    for what, y in (("road_y", road_y), ("sensor_y", sensor_y), ("accel_y", accel_y),
                    ("wheel_y", wheel_y)):
        if np.max(np.abs(y)) > 100.0:
            raise ValueError(f"{what}: lateral positions must be within 100 m of the centre "
                             f"line, got up to {np.max(np.abs(y)):g} m")
    if road_y.size != nr or (nr > 1 and np.any(np.diff(road_y) <= 0)):
        raise ValueError(f"road_y must hold {nr} increasing lateral positions (one a road), "
                         f"got {show(road_y)}")
    if wheel_y.size > 2 or (wheel_y.size == 2 and not wheel_y[1] > wheel_y[0]):
        raise ValueError(f"wheel_y must be one or two increasing lateral positions, got "
                         f"{show(wheel_y)}")
    if sensor_y.size > _MAX_LASERS or accel_y.size > _MAX_ACCELS:
        raise ValueError(f"sensor_y and accel_y: at most {_MAX_LASERS} lasers and "
                         f"{_MAX_ACCELS} accelerometers, got {sensor_y.size} and "
                         f"{accel_y.size}")
    fs = positive(fs, "fs", "Hz")
    dt = 1.0 / fs
    length = min(r.length for r in roads)
    x_start = max(r.x0 for r in roads)

    def samples(T):
        if not 1.0 <= T * fs < 2 ** 31:
            raise ValueError(f"duration x fs = {T:g} s x {fs:g} Hz = {T * fs:.3g} samples; "
                             f"it must be between 1 and 2**31")
        n = int(T * fs) + 1
        _limits.check(f"a rig run of {n} samples", arg="duration, fs", samples=n,
                      memory=8.0 * n * (12 + 2 * (road_y.size + sensor_y.size + accel_y.size)))
        return n
    if not isinstance(speed, (list, tuple)):
        v = positive(speed, "speed", "m/s")
        T = duration if duration is not None else (length - 1.0) / v
        n = samples(T)
        t = np.arange(n) * dt
        vel = np.full(n, v)
    else:
        if not (isinstance(speed, (list, tuple)) and len(speed) == 2):
            raise ValueError(f"speed must be a number [m/s] or a pair (times [s], speeds "
                             f"[m/s]), got {show(speed)}")
        tk, vk = (as_array(s, f"speed[{i}]") for i, s in enumerate(speed))
        if tk.size != vk.size or tk.size < 2 or np.any(np.diff(tk) <= 0):
            raise ValueError(f"speed: the knots (times, speeds) must be two arrays of one "
                             f"length >= 2 with increasing times, got {tk.size} and {vk.size}")
        T = duration if duration is not None else tk[-1]
        n = samples(T)
        t = np.arange(n) * dt
        vel = np.interp(t, tk, vk)
    dist = x_start + np.concatenate(([0.0], np.cumsum(0.5 * dt * (vel[1:] + vel[:-1]))))
    if dist[-1] > x_start + length:
        raise ValueError(f"the run covers {dist[-1] - x_start:g} m (speed, duration), more "
                         f"than the roads' {length:g} m")
    zr = np.stack([np.interp(dist, r.x, r.z) for r in roads])       # road (time) per road
    def w_road(y):   # weights of the roads at lateral position y (linear across)
        if nr == 1:
            return np.ones(1)
        return np.array([np.interp(y, road_y, e) for e in np.eye(nr)])
    # wheels: a quarter car on the road under each wheel (time series as a 'profile')
    zs, acc = [], []
    for y in wheel_y:
        zw = w_road(y) @ zr
        sim = car.simulate(Profile(zw, dx=1.0), speed=fs, x0="rest")
        zs.append(sim.zs)
        acc.append(sim.zs_acc)
    zs, acc = np.array(zs), np.array(acc)

    def beam(y, q):   # beam quantity at y, linear between (or beyond) the wheels
        if wheel_y.size == 1:
            return q[0]
        lam = (y - wheel_y[0]) / (wheel_y[-1] - wheel_y[0])
        return (1 - lam) * q[0] + lam * q[-1]

    rng = np.random.default_rng(seed)
    h = np.empty((sensor_y.size, n))
    for k, y in enumerate(sensor_y):
        hk = mount + beam(y, zs) - w_road(y) @ zr
        if laser_noise:
            hk = hk + laser_noise * rng.standard_normal(n)
        if laser_resolution:
            hk = np.round(hk / laser_resolution) * laser_resolution
        h[k] = hk
    a = np.empty((accel_y.size, n))
    for j, y in enumerate(accel_y):
        a[j] = beam(y, acc) + (G if gravity else 0.0) + accel_bias * (-1) ** j + \
            accel_noise * rng.standard_normal(n)
    rec = InertialRecord(t, h, a, distance=dist, sensor_y=sensor_y, accel_y=accel_y, names=names)
    return rec, RigTruth(roads=roads, road_y=road_y, sensor_y=sensor_y, distance=dist)


# ---------------------------------------------------------------------------
# command line: dynrough profile RUN.csv --out DIR
# ---------------------------------------------------------------------------

def add_cli(subparsers):
    """Add the ``profile`` subcommand to the dynrough command line."""
    from .cli import _folder, _input_file

    p = subparsers.add_parser(
        "profile", help="road profiles from raw inertial-profiler channels",
        description="Reconstruct the road profiles of an inertial-profiler run (CSV of t, "
                    "distance or speed, laser heights h1.., accelerations a1..; see "
                    "docs/inertial.md), then grade each track (ISO 8608), its IRI and the "
                    "dynamic roughness under a quarter car.")
    p.add_argument("file", metavar="RUN.csv", type=_input_file, help="raw channels, CSV")
    p.add_argument("--dx", type=float, default=0.05, help="output interval [m] (default 0.05)")
    p.add_argument("--cutoff", type=float, default=DEFAULT_CUTOFF,
                   help="high-pass cut-off wavelength [m] (default 91.44)")
    p.add_argument("--min-speed", type=float, default=DEFAULT_MIN_SPEED * 3.6,
                   help="minimum speed [km/h] (default 15)")
    p.add_argument("--speed", type=float, default=72.0,
                   help="vehicle speed for the dynamic roughness [km/h] (default 72)")
    p.add_argument("--vehicle", choices=("golden", "car", "truck"), default="truck",
                   help="quarter-car preset for the dynamic roughness (default truck)")
    p.add_argument("--pavement", choices=("concrete", "asphalt"), default="asphalt",
                   help="pavement preset (default asphalt)")
    p.add_argument("--out", default=None, metavar="DIR", type=_folder,
                   help="write each track's valid stretches (CSV) and summary.json to DIR")
    p.set_defaults(func=_cmd_profile)


def _cmd_profile(args):
    import json

    from ._atomic import atomic_write
    from .io import write_profile
    from .iri import iri
    from .pavement import Pavement
    from .roughness import dynamic_roughness
    from .spectrum import iso8608_class
    from .vehicle import QuarterCar

    rec = read_inertial(args.file)
    tracks = inertial_profile(rec, dx=args.dx, cutoff=args.cutoff,
                              min_speed=args.min_speed / 3.6)
    car = {"golden": QuarterCar.golden, "car": QuarterCar.passenger_car,
           "truck": QuarterCar.truck}[args.vehicle]()
    pav = {"concrete": Pavement.concrete, "asphalt": Pavement.asphalt}[args.pavement]()
    flagged = int(np.count_nonzero(tracks.flags.any(axis=0)))
    print(f"{args.file}: {rec.n} time samples at {1 / rec.dt:g} Hz, {len(tracks)} track(s) "
          f"({', '.join(tracks.names)}), {tracks.n} samples at dx = {tracks.dx:g} m from "
          f"{tracks.x0:g} m; {flagged} flagged (low speed or drop-out)")
    summary = {"file": args.file, "dx_m": tracks.dx, "cutoff_m": tracks.cutoff,
               "min_speed_m_per_s": args.min_speed / 3.6, "tracks": {}}
    written = []
    for name in tracks.names:
        segs = tracks.segments(name, min_length=20.0)
        rows = []
        for i, seg in enumerate(segs):
            row = {"start_m": seg.x0, "end_m": seg.x[-1], "length_m": seg.length,
                   "iri_m_per_km": iri(seg) if seg.length >= 11.25 else None}
            if seg.length >= 100.0:
                g = iso8608_class(seg)
                row["iso8608_class"] = g.cls
                row["Gd_0.1_m3"] = g.Gd_n0
                r = dynamic_roughness(seg, car, pav, speed=args.speed / 3.6)
                s = r.summary()
                row["dynamic_roughness"] = {k: (float(v) if isinstance(v, (int, float, np.floating))
                                                else str(v))
                                            for k, v in vars(s).items()
                                            if isinstance(v, (int, float, str, np.floating))}
            rows.append(row)
            iri_txt = f"IRI {row['iri_m_per_km']:.3f} m/km" if row["iri_m_per_km"] else "IRI -"
            cls = f", ISO 8608 class {row['iso8608_class']}" if "iso8608_class" in row else ""
            print(f"  {name} {i}: {seg.x0:.2f} .. {seg.x[-1]:.2f} m, {iri_txt}{cls}")
            if args.out:
                os.makedirs(args.out, exist_ok=True)
                fn = f"{name}_{i}.csv"
                write_profile(seg, os.path.join(args.out, fn))
                written.append(fn)
        summary["tracks"][name] = rows
    if args.out:
        with atomic_write(os.path.join(args.out, "summary.json"), "w") as fh:
            json.dump(summary, fh, indent=2, allow_nan=False)
        written.append("summary.json")
        print(f"wrote {', '.join(written)} to {args.out}")
    return 0

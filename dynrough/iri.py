"""International Roughness Index (ASTM E1926; Sayers, Gillespie & Paterson 1986).

The golden quarter car (:meth:`dynrough.QuarterCar.golden`) is driven at 80 km/h
over the profile slope after a 250 mm moving average (applied when dx < 0.25 m:
slope over k = max(1, round(0.25/dx)) samples), its state initialised from the
slope over the first 11 m; IRI = mean |zs' - zt'| / v in m/km (the accumulated
suspension stroke per distance). The simulation is the exact discretisation of
the quarter car (``docs/physics.md`` section 3); it is run once over the whole
profile, and segment values are the means over the steps of each segment.

Segments. A profile of N samples has N - k steps (step i runs from station x_i to
x_{i+1}); a segment of length L holds s = round(L / dx) steps (the nearest whole
number; s >= 1), so segment j covers the stations [x0 + j s dx, x0 + (j+1) s dx] and
its true length s dx is reported beside it (e.g. 1312 steps = 99.974 m for 100 m at
dx = 0.0762 m). The last, shorter segment is reported as ProVAL's fixed-interval
report does: with its true start, end and length, flagged ``partial`` (with
``partial=True``; by default it is left out of the table).

Profiles may arrive in chunks (an iterable of consecutive :class:`~dynrough.Profile`
pieces, e.g. ``dr.read_profile(path, chunksize=N)``): the state is carried across the
seams in the C core (:class:`IRIStream`, picklable), and the result equals the whole
profile's bit for bit, segments spanning seams included.
"""
import math
from dataclasses import dataclass

import numpy as np

from . import _core, _limits
from ._core import DynroughError
from ._validate import as_array, flag, integer, nonnegative, positive, scalar
from .profile import Profile, iter_chunks
from .vehicle import _duck_profile, _threads_arg

#: ASTM E1926 moving-average base length [m] and initialisation length [m].
BASE_LENGTH = 0.25
INIT_LENGTH = 11.0

# measured on a 2-core x86-64 (AVX2): the blocked scan, one thread
_SECONDS_PER_STEP = 3e-9


@dataclass(frozen=True, eq=False)
class IRITable:
    """IRI per segment.

    Attributes
    ----------
    start, end : ndarray
        Stations [m] of the segment ends (the true ones: a whole number of steps).
    iri : ndarray
        IRI [m/km] (for two tracks: their mean, the MRI).
    left, right : ndarray or None
        IRI [m/km] of each track when two were given, else None.
    length : ndarray
        True length of each segment, end - start [m].
    partial : ndarray of bool
        True for a last segment shorter than the others (the rest of the profile).
    """

    start: np.ndarray
    end: np.ndarray
    iri: np.ndarray
    left: np.ndarray = None
    right: np.ndarray = None
    length: np.ndarray = None
    partial: np.ndarray = None

    def __len__(self):
        return self.iri.size


@dataclass(frozen=True, eq=False)
class IRICumulative:
    """Cumulative IRI: ``iri[i]`` is the IRI of the profile from its start to ``x[i]``.

    Attributes
    ----------
    x : ndarray
        Station [m] reached after each step.
    iri : ndarray
        IRI [m/km] over [x0, x[i]].
    """

    x: np.ndarray
    iri: np.ndarray


def _options(base_length, init_length):
    return (nonnegative(base_length, "base_length", "m"), positive(init_length, "init_length", "m"))


def _k(dx, base):
    """Samples per slope, k = max(1, round(base / dx)), as the C core takes it."""
    if not dx < 1e300:      # the golden car's step dt = dx / 22.2 m/s would overflow A dt
        raise ValueError(f"dx = {dx:g} m is beyond the range at which the IRI's quarter car "
                         f"can be stepped (dx < 1e300 m)")
    if not base / dx < 2 ** 26:       # the C core's look-ahead bound (also an infinite ratio)
        raise ValueError(f"base_length / dx = {base:g} m / {dx:g} m = {base / dx:.3g} samples "
                         f"is beyond the 2^26 a moving average may hold")
    r = math.floor(base / dx + 0.5) if base > 0 else 1.0
    return max(1.0, float(r))


def _seg_steps(segment, dx):
    """Steps per segment: the nearest whole number, >= 1 (0 for None)."""
    if segment is None:
        return 0
    seg = positive(segment, "segment", "m")
    s = np.floor(seg / dx + 0.5)
    if s < 1:
        raise ValueError(f"segment must be at least half a sample interval, dx/2 = "
                         f"{dx / 2:g} m, got {seg:g}")
    if s > 2 ** 52:
        raise ValueError(f"segment = {seg:g} m is more than 2^52 sample intervals dx = {dx:g} m")
    return int(s)


def _check_lookahead(dx, init):
    if init / dx > 2 ** 26:
        raise ValueError(f"init_length / dx = {init / dx:.3g} samples is beyond the 2^26 "
                         f"a run may look ahead; use a larger dx or a shorter init_length")


def _check_run(n, dx, base, init, name="profile"):
    """Refuse a profile too short for the moving average, or a look-ahead beyond bounds."""
    k = _k(dx, base)
    if not n > k:
        raise ValueError(f"{name} must have more than {k:.0f} samples for the base_length = "
                         f"{base:g} m moving average at dx = {dx:g} m, got {n}")
    _check_lookahead(dx, init)
    return int(k)


def _table(vals, s, dx, station, ns, partial):
    """The IRITable of segment values `vals` (the last one possibly shorter)."""
    nseg = vals.size
    idx = np.arange(nseg)
    start = station + dx * s * idx
    end_steps = np.minimum(s * (idx + 1), ns)
    end = station + dx * end_steps
    is_part = end_steps - s * idx < s
    keep = slice(None) if partial else ~is_part
    return start[keep], end[keep], vals[keep], is_part[keep]


class IRIStream:
    """The IRI of a profile fed in chunks: the C core's ``dr_iri_state`` in a bytearray.

    Parameters
    ----------
    dx : float
        Sample interval [m] of the record, > 0.
    segment, restart, base_length, init_length
        As for :func:`iri`.
    station : float, optional
        Station of the record's first sample [m].

    ``update(chunk)`` returns the IRI [m/km] of the segments the chunk completes;
    ``finish()`` the rest and the whole :class:`IRITable` (or the single IRI without
    segments). The object pickles between calls and resumes where it stopped.

    Examples
    --------
    >>> import numpy as np, dynrough as dr
    >>> y = np.cumsum(np.random.default_rng(1).standard_normal(4001)) * 2e-4
    >>> s = dr.IRIStream(0.25, segment=100.0)
    >>> _ = s.update(dr.Profile(y[:1500], 0.25)); _ = s.update(dr.Profile(y[1500:], 0.25, x0=375.0))
    >>> t = s.finish()
    >>> bool(np.array_equal(t.iri, dr.iri(dr.Profile(y, 0.25), segment=100.0).iri))
    True
    """

    def __init__(self, dx, *, segment=None, partial=False, restart=False,
                 base_length=BASE_LENGTH, init_length=INIT_LENGTH, station=0.0):
        self.dx = positive(dx, "dx", "m")
        self.base, self.init = _options(base_length, init_length)
        self.segment = segment
        self.s = _seg_steps(segment, self.dx)
        self.partial = flag(partial, "partial")
        self.restart = flag(restart, "restart")
        self.station = scalar(station, "station", unit="m")
        _k(self.dx, self.base)
        _check_lookahead(self.dx, self.init)
        self._state = _core._iri_stream_init(self.dx, self.base, self.init, self.s,
                                             self.restart and self.s > 0)
        self._vals = []
        self._n = 0
        self._done = False

    def update(self, chunk, *, threads=None):
        """Feed the next chunk (a Profile continuing the record); return the IRI [m/km]
        of the segments completed so far by it (an array, possibly empty)."""
        if self._done:
            raise ValueError("the stream is finished; start a new one")
        if not isinstance(chunk, Profile):
            raise TypeError(f"chunk must be a dynrough.Profile, got {type(chunk).__name__}")
        if abs(chunk.dx - self.dx) > 1e-12 * self.dx:
            raise ValueError(f"chunk: dx = {chunk.dx:.17g} m differs from the stream's "
                             f"{self.dx:.17g} m")
        n = chunk.z.size
        _limits.check(f"the IRI of a chunk of {n} samples", arg="chunk",
                      memory=8.0 * (n // max(self.s, 1) + 2), seconds=n * _SECONDS_PER_STEP,
                      samples=n)
        try:
            vals = _core._iri_stream_update(self._state, chunk.z, _threads_arg(threads, n))
        except DynroughError as exc:
            self._done = True
            raise _iri_error(exc, chunk.z, "chunk") from None
        self._n += n
        self._vals.append(vals)
        return vals

    def finish(self):
        """End of the record: an IRITable of all segments, or the IRI [m/km] without."""
        if self._done:
            raise ValueError("the stream is finished; start a new one")
        self._done = True
        k = _check_run(self._n, self.dx, self.base, self.init)
        try:
            vals = _core._iri_stream_finish(self._state)
        except DynroughError as exc:
            raise _iri_error(exc, np.empty(0)) from None
        self._vals.append(vals)
        allv = np.concatenate(self._vals)
        ns = self._n - k
        if self.s == 0:
            return float(allv[0])
        start, end, v, part = _table(allv, self.s, self.dx, self.station, ns, self.partial)
        if v.size == 0:
            raise ValueError(f"segment must be at most the simulated length {ns * self.dx:g} m "
                             f"(or pass partial=True), got {self.s * self.dx:g}")
        return IRITable(start=start, end=end, iri=v, length=end - start, partial=part)


def _iri_error(exc, y, name="profile"):
    status = getattr(exc, "status", None)
    if status == -10:
        return DynroughError(f"{name}.z: the slopes overflow double precision (|z| up to "
                             f"{np.abs(y).max() if y.size else 0:.3g} m); elevations must be "
                             f"far below 1e300 m")
    if status == -5:
        return DynroughError(f"{name}.z contains NaN or Inf values; all values must be finite")
    return exc


def _as_profile(profile):
    if isinstance(profile, Profile):
        return profile
    if hasattr(profile, "z") and hasattr(profile, "dx") and not hasattr(profile, "__iter__"):
        return _duck_profile(profile)
    return None


def _run(profile, segment, partial, restart, base, init, threads, name="profile"):
    """(values or float, (start, end, partial) or None) for a profile or chunks."""
    partial, restart = flag(partial, "partial"), flag(restart, "restart")
    p = _as_profile(profile)
    if p is None:
        return _run_chunks(profile, segment, partial, restart, base, init, threads, name)
    z, dx = p.z, p.dx
    k = _check_run(z.size, dx, base, init, name)
    s = _seg_steps(segment, dx)
    ns = z.size - k
    _limits.check("the IRI", arg="profile", memory=8.0 * (ns // max(s, 1) + 2),
                  seconds=ns * _SECONDS_PER_STEP, samples=z.size)
    try:
        vals = _core._iri_segments(z, dx, base, init, s, restart and s > 0,
                                   _threads_arg(threads, z.size))
    except DynroughError as exc:
        raise _iri_error(exc, z, name) from None
    if s == 0:
        return float(vals[0]), None
    start, end, v, part = _table(vals, s, dx, p.x0, ns, partial)
    if v.size == 0:
        raise ValueError(f"segment must be at most the simulated length {ns * dx:g} m "
                         f"(or pass partial=True), got {segment:g}")
    return v, (start, end, part)


def _run_chunks(chunks, segment, partial, restart, base, init, threads, name="profile"):
    stream = None
    for chunk in iter_chunks(chunks, name):
        if stream is None:
            stream = IRIStream(chunk.dx, segment=segment, partial=partial, restart=restart,
                               base_length=base, init_length=init, station=chunk.x0)
        stream.update(chunk, threads=threads)
    res = stream.finish()
    if isinstance(res, float):
        return res, None
    return res.iri, (res.start, res.end, res.partial)


def iri(profile, *, segment=None, partial=False, restart=False, base_length=BASE_LENGTH,
        init_length=INIT_LENGTH, threads=None):
    """International Roughness Index of a profile (ASTM E1926) [m/km].

    Parameters
    ----------
    profile : Profile or iterable of Profile
        Elevations [m] on a uniform grid dx [m] (a ``dr.Profile``), or consecutive
        chunks of one record (the same result, bit for bit).
    segment : float, optional
        Segment length [m]: each segment holds the nearest whole number of steps,
        round(segment / dx) >= 1, and the table gives the true stations and lengths.
        None (default): one value for the whole profile. Otherwise an
        :class:`IRITable` of consecutive segments from the first sample; the run is
        continuous (initialised once).
    partial : bool, optional
        Include the last segment when it is shorter than the others (default False:
        dropped); it is then flagged in ``partial``, its true length in ``length``
        (as ProVAL reports a fixed-interval analysis).
    restart : bool, optional
        False (default): one continuous run over the profile, segment values are
        means over its steps (as the published reference codes do). True: each
        segment is an independent run initialised from its own first
        `init_length` metres (values differ by up to ~1.5 % on real roads).
    base_length : float, optional
        Moving-average base length [m] (ASTM: 0.25; 0 switches the filter off).
        It acts only when dx < base_length / 1.5 (k = round(base_length/dx) > 1).
    init_length : float, optional
        Length [m] over which the initial slope is taken (ASTM: 11 m; the
        elevation there is interpolated linearly). Other codes use 0.5 s at
        80 km/h, 11.11 m.
    threads : int, optional
        Threads (>= 1) for profiles of more than 262144 steps. Default: every CPU of the
        process that is not busy; the recurrence uses at most two, one from each end
        (see :meth:`QuarterCar.simulate`). The result does not depend on it
        (bit-identical).

    Returns
    -------
    float or IRITable
        IRI [m/km].

    Examples
    --------
    >>> import numpy as np, dynrough as dr
    >>> x = np.arange(121) * 0.25       # the TP46 triangular bump, 20 mm high
    >>> y = np.interp(x, [0, 1, 3, 5, 30], [0, 0, 0.02, 0, 0])
    >>> round(dr.iri(dr.Profile(y, dx=0.25)), 3)
    2.05
    >>> t = dr.iri(dr.Profile(y, dx=0.25), segment=10.0)
    >>> t.start.tolist(), np.round(t.iri, 3).tolist()
    ([0.0, 10.0, 20.0], [5.087, 0.816, 0.246])
    >>> x = np.arange(394) * 0.0762        # the same 30 m at dx = 0.25 ft
    >>> p = dr.Profile(np.interp(x, [0, 1, 3, 5, 30], [0, 0, 0.02, 0, 0]), dx=0.0762)
    >>> t = dr.iri(p, segment=10.0, partial=True)     # 131 steps = 9.9822 m a segment
    >>> np.round(t.length, 4).tolist(), t.partial.tolist()
    ([9.9822, 9.9822, 9.8298], [False, False, True])
    """
    if (segment is None and type(profile) is Profile and base_length is BASE_LENGTH
            and init_length is INIT_LENGTH):
        # the common short call (a 100 m segment): the checks of _run, inlined
        z, dx = profile.z, profile.dx
        k = math.floor(BASE_LENGTH / dx + 0.5)
        if z.size > max(k, 1) and INIT_LENGTH / dx <= 2 ** 26:
            _limits.check("the IRI", arg="profile", seconds=z.size * _SECONDS_PER_STEP,
                          samples=z.size)
            try:
                return _core._iri_value(z, dx, BASE_LENGTH, INIT_LENGTH,
                                        _threads_arg(threads, z.size))
            except DynroughError as exc:
                raise _iri_error(exc, z) from None
    base, init = _options(base_length, init_length)
    vals, ends = _run(profile, segment, partial, restart, base, init, threads)
    if ends is None:
        return vals
    return IRITable(start=ends[0], end=ends[1], iri=vals, length=ends[1] - ends[0],
                    partial=ends[2])


def mri(left, right, *, segment=None, partial=False, restart=False, base_length=BASE_LENGTH,
        init_length=INIT_LENGTH, threads=None):
    """Mean Roughness Index: the mean of the IRI of two wheel tracks [m/km].

    Parameters
    ----------
    left, right : Profile or iterable of Profile
        The two tracks, on the same grid (same x0, dx and number of samples); each may
        be given whole or in chunks.
    segment, partial, restart, base_length, init_length, threads
        As for :func:`iri`.

    Returns
    -------
    float or IRITable
        The MRI [m/km]; with `segment`, a table whose ``left`` and ``right``
        columns hold the IRI of each track.

    Examples
    --------
    >>> import numpy as np, dynrough as dr
    >>> y = np.interp(np.arange(121) * 0.25, [0, 1, 3, 5, 30], [0, 0, 0.02, 0, 0])
    >>> round(dr.mri(dr.Profile(y, dx=0.25), dr.Profile(np.zeros(121), dx=0.25)), 4)
    1.0248
    """
    base, init = _options(base_length, init_length)
    grids = []

    def tracked(obj, name):
        p = _as_profile(obj)
        if p is not None:
            grids.append((p.z.size, p.dx, p.x0))
            return p
        info = {"n": 0}

        def gen():
            for c in iter_chunks(obj, name):
                if info["n"] == 0:
                    info["dx"], info["x0"] = c.dx, c.x0
                info["n"] += c.z.size
                yield c
            grids.append((info["n"], info["dx"], info["x0"]))
        return gen()

    vl, ends = _run(tracked(left, "left"), segment, partial, restart, base, init, threads,
                    "left")
    vr, _ = _run(tracked(right, "right"), segment, partial, restart, base, init, threads,
                 "right")
    (nl, dxl, x0l), (nr, dxr, x0r) = grids
    if nl != nr or abs(dxl - dxr) > 1e-12 * dxl or x0l != x0r:
        raise ValueError("left and right must be on the same grid (same x0, dx and number of "
                         f"samples), got {nl} x {dxl:g} m from {x0l:g} m and "
                         f"{nr} x {dxr:g} m from {x0r:g} m")
    if ends is None:
        return 0.5 * (vl + vr)
    return IRITable(start=ends[0], end=ends[1], iri=0.5 * (vl + vr), left=vl, right=vr,
                    length=ends[1] - ends[0], partial=ends[2])


def iri_batch(profiles, *, dx=None, base_length=BASE_LENGTH, init_length=INIT_LENGTH,
              threads=None):
    """The IRI of many independent profiles in one call [m/km], e.g. the 100 m segments of
    a survey, each initialised on its own (as separate calls of :func:`iri`).

    Parameters
    ----------
    profiles : 2-D array_like or sequence of Profile
        Equal-length profiles as the rows of an (m, n) array of elevations [m] (then `dx`
        is needed), or a sequence of Profiles of any lengths with a common dx.
    dx : float, optional
        Sample interval [m] of a 2-D array (for Profiles: their own, which must agree).
    base_length, init_length, threads
        As for :func:`iri` (here the threads, by default every CPU that is not busy
        once there are more than 262144 samples in all, split the profiles among them).

    Returns
    -------
    ndarray
        IRI [m/km] of each profile, ``iri_batch(P)[i] == iri(P[i])`` bit for bit.

    Examples
    --------
    >>> import numpy as np, dynrough as dr
    >>> z = np.cumsum(np.random.default_rng(3).standard_normal((3, 401)), axis=1) * 2e-4
    >>> v = dr.iri_batch(z, dx=0.25)
    >>> bool(v[1] == dr.iri(dr.Profile(z[1], 0.25)))
    True
    """
    base, init = _options(base_length, init_length)
    if isinstance(profiles, np.ndarray) or (hasattr(profiles, "__array__")
                                            and not isinstance(profiles, Profile)):
        if dx is None:
            raise ValueError("dx [m] must be given with a 2-D array of profiles")
        d = positive(dx, "dx", "m")
        # NaN or Inf are found by the C core as it goes (no pass over the input first)
        a = as_array(profiles, "profiles", ndim=2, finite=False)
        if a.shape[0] == 0:
            return np.empty(0)
        _check_run(a.shape[1], d, base, init, "profiles")
        rows = a
        total = a.size
    else:
        if isinstance(profiles, (str, bytes)) or not hasattr(profiles, "__iter__"):
            raise TypeError(f"profiles must be a 2-D array or a sequence of dynrough.Profile, "
                            f"got {type(profiles).__name__}")
        plist = list(profiles)
        if not plist:
            return np.empty(0)
        if not isinstance(plist[0], Profile):
            raise TypeError(f"profiles[0] must be a dynrough.Profile, got "
                            f"{type(plist[0]).__name__}")
        d = plist[0].dx if dx is None else positive(dx, "dx", "m")
        rows, total, shortest = [], 0, None
        for i, p in enumerate(plist):
            if type(p) is not Profile and not isinstance(p, Profile):
                raise TypeError(f"profiles[{i}] must be a dynrough.Profile, got "
                                f"{type(p).__name__}")
            if p.dx != d and abs(p.dx - d) > 1e-12 * d:
                raise ValueError(f"profiles[{i}]: dx = {p.dx:g} m differs from {d:g} m; "
                                 f"iri_batch needs one dx")
            z = p.z
            rows.append(z)
            total += z.size
            if shortest is None or z.size < rows[shortest].size:
                shortest = i
        try:
            _check_run(rows[shortest].size, d, base, init)
        except ValueError as exc:
            raise ValueError(f"profiles[{shortest}]: {exc}") from None
    _limits.check(f"the IRI of {total} samples", arg="profiles", memory=8.0 * len(rows),
                  seconds=total * _SECONDS_PER_STEP, samples=len(rows))
    try:
        return _core._iri_many(rows, d, base, init, _threads_arg(threads, total))
    except DynroughError as exc:
        raise _iri_error(exc, np.empty(0), "profiles") from None


def iri_cumulative(profile, *, base_length=BASE_LENGTH, init_length=INIT_LENGTH):
    """Cumulative IRI along a profile: the IRI from the start to each step [m/km].

    This is the quantity of the published TP46 table (IRI of the first L metres).

    Parameters
    ----------
    profile : Profile
        Elevations [m] on a uniform grid dx [m].
    base_length, init_length : float, optional
        As for :func:`iri`.

    Returns
    -------
    IRICumulative
        ``x`` [m] reached after each step and ``iri`` [m/km] over [x0, x].

    Examples
    --------
    >>> import numpy as np, dynrough as dr
    >>> y = np.interp(np.arange(121) * 0.25, [0, 1, 3, 5, 30], [0, 0, 0.02, 0, 0])
    >>> c = dr.iri_cumulative(dr.Profile(y, dx=0.25))
    >>> float(c.x[4]), round(float(c.iri[4]), 5)
    (1.25, 0.44424)
    """
    base, init = _options(base_length, init_length)
    p = _as_profile(profile)
    if p is None:
        raise ValueError(f"profile must be a dynrough.Profile, got {type(profile).__name__}")
    z, dx, x0 = p.z, p.dx, p.x0
    k = _check_run(z.size, dx, base, init)
    ns = z.size - k
    _limits.check(f"the cumulative IRI of {z.size} samples", arg="profile", memory=8.0 * ns,
                  seconds=ns * 2 * _SECONDS_PER_STEP, samples=ns)
    try:
        _, cum = _core._iri(z, dx, base, init, 0, 1, False, True)
    except DynroughError as exc:
        raise _iri_error(exc, z) from None
    return IRICumulative(x=x0 + dx * np.arange(1, ns + 1), iri=cum)


__all__ = ["iri", "mri", "iri_batch", "iri_cumulative", "IRITable", "IRICumulative", "IRIStream",
           "BASE_LENGTH", "INIT_LENGTH"]

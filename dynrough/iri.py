"""International Roughness Index (ASTM E1926; Sayers, Gillespie & Paterson 1986).

The golden quarter car (:meth:`dynrough.QuarterCar.golden`) is driven at 80 km/h
over the profile slope after a 250 mm moving average (applied when dx < 0.25 m:
slope over k = max(1, round(0.25/dx)) samples), its state initialised from the
slope over the first 11 m; IRI = mean |zs' - zt'| / v in m/km (the accumulated
suspension stroke per distance). The simulation is the exact discretisation of
the quarter car (``docs/physics.md`` section 3); it is run once over the whole
profile, and segment values are the means over the steps of each segment.
"""
from dataclasses import dataclass

import numpy as np

from . import _core
from ._validate import nonnegative, positive
from .vehicle import _profile

#: ASTM E1926 moving-average base length [m] and initialisation length [m].
BASE_LENGTH = 0.25
INIT_LENGTH = 11.0


@dataclass(frozen=True, eq=False)
class IRITable:
    """IRI per segment.

    Attributes
    ----------
    start, end : ndarray
        Stations [m] of the segment ends.
    iri : ndarray
        IRI [m/km] (for two tracks: their mean, the MRI).
    left, right : ndarray or None
        IRI [m/km] of each track when two were given, else None.
    """

    start: np.ndarray
    end: np.ndarray
    iri: np.ndarray
    left: np.ndarray = None
    right: np.ndarray = None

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


def _segments(n, dx, base, segment, partial):
    ns = _core._iri_nsteps(n, dx, base)
    if ns < 1:
        k = n - ns
        raise ValueError(f"profile must have more than {k} samples for the "
                         f"{base:g} m moving average, got {n}")
    if segment is None:
        return ns, 0, 1
    seg = positive(segment, "segment", "m")
    s = int(round(seg / dx))
    if s < 1 or abs(s * dx - seg) > 1e-6 * seg:
        raise ValueError(f"segment must be a positive multiple of dx = {dx:g} m, got {seg:g}")
    nseg = ns // s + (1 if partial and ns % s else 0)
    if nseg < 1:
        raise ValueError(f"segment must be at most the simulated length {ns * dx:g} m, got {seg:g}")
    return ns, s, nseg


def _run(profile, segment, partial, restart, base, init):
    z, dx, x0 = _profile(profile)
    ns, s, nseg = _segments(z.size, dx, base, segment, partial)
    vals, _ = _core._iri(z, dx, base, init, s, nseg, bool(restart), False)
    if segment is None:
        return float(vals[0]), None
    start = x0 + dx * s * np.arange(nseg)
    end = x0 + dx * np.minimum(s * np.arange(1, nseg + 1), ns)
    return vals, (start, end)


def iri(profile, *, segment=None, partial=False, restart=False, base_length=BASE_LENGTH,
        init_length=INIT_LENGTH):
    """International Roughness Index of a profile (ASTM E1926) [m/km].

    Parameters
    ----------
    profile : Profile
        Elevations [m] on a uniform grid dx [m] (a ``dr.Profile``).
    segment : float, optional
        Segment length [m], a multiple of dx. None (default): one value for the
        whole profile. Otherwise an :class:`IRITable` of consecutive segments
        from the first sample; the run is continuous (initialised once).
    partial : bool, optional
        Include a last segment shorter than `segment` (default False: dropped).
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
    """
    base, init = _options(base_length, init_length)
    vals, ends = _run(profile, segment, partial, restart, base, init)
    if ends is None:
        return vals
    return IRITable(start=ends[0], end=ends[1], iri=vals)


def mri(left, right, *, segment=None, partial=False, restart=False, base_length=BASE_LENGTH,
        init_length=INIT_LENGTH):
    """Mean Roughness Index: the mean of the IRI of two wheel tracks [m/km].

    Parameters
    ----------
    left, right : Profile
        The two tracks, on the same grid (same dx and number of samples).
    segment, partial, restart, base_length, init_length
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
    zl, dxl, x0l = _profile(left)
    zr, dxr, x0r = _profile(right)
    if zl.size != zr.size or dxl != dxr or x0l != x0r:
        raise ValueError("left and right must be on the same grid (same x0, dx and number of "
                         f"samples), got {zl.size} x {dxl:g} m from {x0l:g} m and "
                         f"{zr.size} x {dxr:g} m from {x0r:g} m")
    vl, ends = _run(left, segment, partial, restart, base, init)
    vr, _ = _run(right, segment, partial, restart, base, init)
    if ends is None:
        return 0.5 * (vl + vr)
    return IRITable(start=ends[0], end=ends[1], iri=0.5 * (vl + vr), left=vl, right=vr)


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
    z, dx, x0 = _profile(profile)
    ns, _, _ = _segments(z.size, dx, base, None, False)
    _, cum = _core._iri(z, dx, base, init, 0, 1, False, True)
    return IRICumulative(x=x0 + dx * np.arange(1, ns + 1), iri=cum)


__all__ = ["iri", "mri", "iri_cumulative", "IRITable", "IRICumulative", "BASE_LENGTH", "INIT_LENGTH"]

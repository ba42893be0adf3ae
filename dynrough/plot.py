"""Figures of dynrough results (matplotlib, imported only when a function is called).

Every function takes an optional ``ax`` (a new figure is made without one),
labels its axes with units, and returns the axes (or an array of axes).
"""
import math

import numpy as np

__all__ = ["road_psd", "profile", "frf", "load_psd", "deflection_bowl", "span_field", "ensemble"]


#: coordinates beyond this cannot be drawn (matplotlib's transforms overflow or become
#: singular long before the double range)
_COORD_MAX = 1e15


def _of(value, name, cls, what):
    """`value` if it is an instance of `cls`, else a TypeError naming `name`."""
    if not isinstance(value, cls):
        raise TypeError(f"{name} must be {what}, got {type(value).__name__}")
    return value


def _text(value, name):
    if value is not None and not isinstance(value, str):
        raise TypeError(f"{name} must be a str or None, got {type(value).__name__}")
    return value


def _coords(x, name, unit):
    """A 1-D finite array of at least 2 coordinates that an axis can span."""
    from ._validate import as_array

    a = as_array(x, name, min_size=2)
    if np.max(np.abs(a)) > _COORD_MAX:
        raise ValueError(f"{name} must be within +-{_COORD_MAX:g} {unit} to be drawn, got up "
                         f"to {np.max(np.abs(a)):g}")
    return a


def _axes(ax, nrows=1, sharex=False, figsize=(7.0, 4.0)):
    import matplotlib

    if ax is not None:
        from matplotlib.axes import Axes

        ok = isinstance(ax, Axes) if nrows == 1 else (
            isinstance(ax, (np.ndarray, list, tuple)) and len(ax) == nrows
            and all(isinstance(a, Axes) for a in ax))
        if not ok:
            raise TypeError(f"ax must be {'a matplotlib Axes' if nrows == 1 else f'{nrows} matplotlib Axes'} "
                            f"or None, got {type(ax).__name__}")
        return ax
    import matplotlib.pyplot as plt

    matplotlib.rcParams.setdefault("figure.dpi", 100)
    fig, axes = plt.subplots(nrows, 1, sharex=sharex, figsize=figsize, squeeze=True,
                             constrained_layout=True)
    return axes


def road_psd(spectrum, *, fit=None, grade=None, iso_classes=True, bands=3, title=None,
             ax=None):
    """Road PSD on log-log axes, with the ISO 8608 class bands shaded and the fit drawn.

    Parameters
    ----------
    spectrum : Spectrum
        A spatial PSD (n [cycles/m], G [m^3]); the DC bin is not drawn.
    fit : PSDFit, optional
        A fit (two-slope or ISO) drawn over its n range.
    grade : ISOGrade, optional
        An ISO 8608 grade; its w = 2 fit is drawn and named in the legend.
    iso_classes : bool
        Shade the ISO 8608 classes A..H (between the class bounds, w = 2).
    bands : int or None
        Also draw the 1/bands-octave band averages (None: not drawn).
    title : str, optional
    ax : matplotlib Axes, optional

    Returns
    -------
    Axes
    """
    from ._validate import flag, integer
    from .spectrum import ISO8608, ISO_CLASSES, ISOGrade, PSDFit, Spectrum

    _of(spectrum, "spectrum", Spectrum, "a dynrough.Spectrum (from dr.psd)")
    if fit is not None:
        _of(fit, "fit", PSDFit, "a dynrough.PSDFit (from dr.fit_psd) or None")
    if grade is not None:
        _of(grade, "grade", ISOGrade, "a dynrough.ISOGrade (from dr.iso8608_class) or None")
    iso_classes = flag(iso_classes, "iso_classes")
    bands = None if bands is None else integer(bands, "bands", lo=1, hi=24)
    _text(title, "title")
    n, G = spectrum.n[1:], spectrum.G[1:]
    if G.ndim != 1 or G.shape != n.shape or not np.all(np.isfinite(G)) or \
            not np.any(G > 0) or np.min(G) < 0 or np.max(G) > _COORD_MAX ** 10:
        raise ValueError("spectrum must hold one record's finite G >= 0 [m^3], some of it > 0, "
                         "on its n grid (a Spectrum from dr.psd)")
    ax = _axes(ax)
    ax.loglog(n, G, color="0.6", lw=0.8, label="PSD")
    if bands:
        b = spectrum.bands(bands)
        ax.loglog(b.centre, b.G, "o", ms=3.5, color="k", label=f"1/{bands}-octave bands")
    if iso_classes:
        nn = np.array([max(n[0], 1e-3), n[-1]])
        shades = ("#e8f4e8", "#f4f4e0")
        for i, c in enumerate(ISO_CLASSES):
            cl = ISO8608(c)
            hi = cl.upper if np.isfinite(cl.upper) else cl.Gd_n0 * 2.0
            lo_v, hi_v = cl.lower * (nn / 0.1) ** -2, hi * (nn / 0.1) ** -2
            ax.fill_between(nn, lo_v, hi_v, color=shades[i % 2], zorder=0, lw=0)
            xl = nn[1] / 1.25
            ax.text(xl, cl.Gd_n0 * (xl / 0.1) ** -2, c, fontsize=8, va="center", ha="right",
                    color="0.4", clip_on=True)
    for f, style, label in ((fit, "-", None), (grade.fit if grade is not None else None, "--",
                                               f"ISO 8608 class {grade.cls}" if grade else None)):
        if f is None:
            continue
        lo, hi = f.n_range
        nn = np.geomspace(max(lo, n[0]), min(hi, n[-1]), 200)
        ax.loglog(nn, f.evaluate(nn), style, color="C3" if style == "-" else "C0", lw=1.6,
                  label=label or (f"fit w1 = {f.w1:.2f}, w2 = {f.w2:.2f}"))
    ax.set_xlabel("spatial frequency n [cycles/m]")
    ax.set_ylabel("G_d(n) [m³]")
    ax.set_ylim(max(G[G > 0].min() * 0.3, 1e-14), G.max() * 5)
    ax.legend(fontsize=8, loc="lower left")
    if title:
        ax.set_title(title, fontsize=10)
    return ax


def _thin(x, y, max_columns):
    """A long series as a min/max envelope: (x, y, k) with k samples per column.

    With more than ``2 max_columns`` samples, the samples are taken in consecutive
    columns of k; each column is drawn as a vertical stroke from its minimum to its
    maximum (in the order they occur), so that the drawn line covers exactly the pixels
    the full series would, at a few thousand points instead of millions.
    """
    n = y.size
    if max_columns is None or n <= 2 * max_columns:
        return x, y, 1
    k = -(-n // int(max_columns))
    starts = np.arange(0, n, k)
    lo = np.minimum.reduceat(y, starts)
    hi = np.maximum.reduceat(y, starts)
    # which comes first in each column: keeps the envelope's strokes in order
    first_hi = np.empty(starts.size, dtype=bool)
    full = (n // k) * k
    if full:
        block = y[:full].reshape(-1, k)
        first_hi[:full // k] = np.argmax(block, axis=1) < np.argmin(block, axis=1)
    if full < n:
        tail = y[full:]
        first_hi[-1] = np.argmax(tail) < np.argmin(tail)
    xs = x[np.minimum(starts + k // 2, n - 1)]
    yy = np.empty(2 * starts.size)
    yy[0::2] = np.where(first_hi, hi, lo)
    yy[1::2] = np.where(first_hi, lo, hi)
    return np.repeat(xs, 2), yy, k


def _long_waves(z, dx, cutoff):
    """The part of z [m] at wavelengths longer than `cutoff` [m]: z less its zero-phase
    high pass, a second-order Butterworth run forward and backward (|H|^2 =
    (n/n_c)^4 / (1 + (n/n_c)^4), -6 dB at n_c = 1/cutoff, removing constants and grades),
    with 3 cut-off lengths of odd padding at each end (the C core's filtfilt, as
    scipy.signal.sosfiltfilt)."""
    from . import _core

    z = np.ascontiguousarray(z, dtype=float)
    sos = _core._butter_sos(2, dx / cutoff, True)
    npad = min(z.size - 1, int(math.ceil(3.0 * cutoff / dx)))
    return z - _core._sos_filtfilt(sos, z, npad)


def _reference(z, dx, highpass):
    """(reference line or long waves of z [m], words saying what was removed)."""
    from . import _core

    if highpass is not None and z.size * dx >= 3.0 * highpass:
        return _long_waves(z, dx, float(highpass)), f"wavelengths > {highpass:g} m removed"
    if z.size < 2:
        return np.zeros_like(z), "as measured"
    z = np.ascontiguousarray(z)
    return z - _core._detrend(z, 2), "about the least-squares line"


def _note_thinning(ax, k, n):
    if k > 1:
        ax.text(0.995, 0.02, f"{n:,} samples: each stroke spans the min to max of {k:,}",
                transform=ax.transAxes, ha="right", va="bottom", fontsize=7, color="0.35")


def _runs(mask):
    """(start, stop) index pairs of the runs of True in a boolean array."""
    d = np.diff(np.concatenate(([0], mask.view(np.int8), [0])))
    return list(zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1)))


def profile(obj, *, highpass=None, title=None, max_columns=2000, ax=None):
    """Elevation along the road: a Profile, or a dynamic-roughness result (z0, zd and zr).

    For a result, the upper axis shows z0 and zd about the same reference (z0's
    least-squares line, or z0's long waves with `highpass`), so that the static
    deflection and the dynamic part of zd are visible against the roughness; the lower
    axis shows ``zd - z0 = zr``, the pavement's surface displacement; the samples that
    :meth:`~dynrough.DynamicRoughness.summary` leaves out (start-up and record-end
    transients, off the span) are shaded on both. All in mm.

    Parameters
    ----------
    obj : Profile or DynamicRoughness
    highpass : float, optional
        Remove wavelengths longer than this [m] from the elevation (zero-phase low pass of
        z0 subtracted from z0 and zd alike; 30 m keeps the band the IRI responds to),
        for records of at least 3 `highpass`. Default: z0's least-squares line only.
    title : str, optional
        Figure title (e.g. road, vehicle, speed, pavement, coupling).
    max_columns : int or None
        Series longer than twice this are drawn as a min/max envelope of this many
        columns (a note on the axis says so). None: every sample.
    ax : Axes or array of two Axes, optional

    Returns
    -------
    Axes or ndarray of Axes

    Examples
    --------
    >>> import matplotlib; matplotlib.use("Agg")
    >>> import dynrough as dr
    >>> p = dr.synthesize(dr.ISO8608("C"), length=300.0, dx=0.05, seed=1)
    >>> res = dr.dynamic_roughness(p, dr.QuarterCar.truck(), dr.Pavement.asphalt(), speed=20.0)
    >>> axes = dr.plot.profile(res, highpass=30.0, title="class C, truck at 72 km/h")
    >>> axes[1].get_ylabel()
    'zd − z0 = zr [mm]'
    """
    from ._validate import integer, positive
    from .profile import Profile
    from .roughness import DynamicRoughness

    _of(obj, "obj", (Profile, DynamicRoughness), "a dynrough.Profile or DynamicRoughness")
    if highpass is not None:
        highpass = positive(highpass, "highpass", "m")
        if not highpass > 2.0 * obj.dx:
            raise ValueError(f"highpass must be longer than 2 dx = {2 * obj.dx:g} m, got "
                             f"{highpass:g}")
    if max_columns is not None:
        max_columns = integer(max_columns, "max_columns", lo=1, hi=10 ** 8)
    _text(title, "title")
    if hasattr(obj, "zr"):
        axes = _axes(ax, nrows=2, sharex=True, figsize=(8.0, 5.0))
        ref, how = _reference(obj.z0, obj.dx, highpass)
        for z, label in ((obj.z0, "z0 measured"), (obj.zd, "zd dynamic (z0 + zr)")):
            xs, ys, k = _thin(obj.x, 1e3 * (z - ref), max_columns)
            axes[0].plot(xs, ys, lw=0.8, label=label)
        _note_thinning(axes[0], k, obj.x.size)
        axes[0].set_ylabel(f"elevation [mm]\n({how})")
        xs, ys, k = _thin(obj.x, 1e3 * (obj.zd - obj.z0), max_columns)
        axes[1].plot(xs, ys, lw=0.8, color="C2", label="zr = −w")
        _note_thinning(axes[1], k, obj.x.size)
        axes[1].set_ylabel("zd − z0 = zr [mm]")
        axes[1].set_xlabel("distance x [m]")
        steady, settle = obj.steady()
        label = "left out of the statistics" + (f" (the start-up transient, {settle:.3g} s)"
                                                 if settle else "")
        for a in axes:
            for i, j in _runs(~steady):
                x1 = obj.x[min(j, obj.x.size - 1)]
                a.axvspan(obj.x[i], x1, color="0.88", lw=0, zorder=0, label=label)
                label = None
        axes[0].legend(fontsize=8, loc="upper left")
        axes[1].legend(fontsize=8, loc="upper left")
        if title:
            axes[0].figure.suptitle(title, fontsize=10)
        return axes
    ax = _axes(ax, figsize=(8.0, 3.0))
    ref, how = _reference(obj.z, obj.dx, highpass) if highpass is not None else (0.0, None)
    xs, ys, k = _thin(obj.x, 1e3 * (obj.z - ref), max_columns)
    ax.plot(xs, ys, lw=0.8, label=obj.name)
    _note_thinning(ax, k, obj.x.size)
    ax.set_xlabel("distance x [m]")
    ax.set_ylabel("elevation z [mm]" + (f"\n({how})" if how else ""))
    if title:
        ax.set_title(title, fontsize=10)
    return ax


def deflection_bowl(pavement, P, speed, *, xi=None, title=None, label=None, ax=None):
    """Steady deflection bowl of a constant load P [N] moving at `speed` [m/s] on the
    infinite beam, against xi = x - v t [m] (load at 0, moving to +xi), in mm down.

    With `title`, the axes are titled (e.g. the pavement and the load); `label` names the
    moving bowl in the legend (default ``v = <speed> m/s``).

    Returns
    -------
    Axes
    """
    from .pavement import Pavement

    _of(pavement, "pavement", Pavement, "a dynrough.Pavement")
    _text(title, "title")
    _text(label, "label")
    if xi is None:
        xi = np.linspace(-6.0, 6.0, 601) / pavement.beta
    xi = _coords(xi, "xi", "m")
    u = pavement.deflection_bowl(P, speed, xi)
    ax = _axes(ax)
    ax.plot(xi, -1e3 * u, label=label or f"v = {speed:g} m/s")
    ax.plot(xi, -1e3 * pavement.static_deflection(P, x=xi), "--", color="0.5", label="static")
    ax.axvline(0.0, color="0.7", lw=0.8)
    ax.set_xlabel("ξ = x − v t [m] (load at 0, moving right)")
    ax.set_ylabel("surface displacement −w [mm]")
    ax.legend(fontsize=8, loc="lower right")
    if title:
        ax.set_title(title, fontsize=10)
    return ax


def span_field(W, x, t, *, speed=None, ax=None):
    """Deflection w(x, t) [m] on a span as an image (distance x [m] by time t [s]), in mm;
    with `speed` the load path x = v t is drawn.

    Returns
    -------
    Axes
    """
    from ._validate import as_array, positive

    W = as_array(W, "W", ndim=2)
    x = _coords(x, "x", "m")
    t = _coords(t, "t", "s")
    if W.shape not in ((x.size, t.size), (t.size, x.size)):
        raise ValueError(f"W must have shape (len(t), len(x)) = ({t.size}, {x.size}), got "
                         f"{W.shape}")
    if W.shape != (t.size, x.size):
        W = W.T
    if np.max(np.abs(W)) > _COORD_MAX:
        raise ValueError(f"W: deflections up to {np.max(np.abs(W)):g} m cannot be drawn")
    speed = None if speed is None else positive(speed, "speed", "m/s")
    ax = _axes(ax)
    im = ax.imshow(1e3 * W.T, origin="lower", aspect="auto", cmap="viridis",
                   extent=(x[0], x[-1], t[0], t[-1]))
    ax.figure.colorbar(im, ax=ax, label="deflection w [mm]")
    if speed is not None:
        tt = np.clip(np.asarray(x) / speed, t[0], t[-1])
        ax.plot(x, tt, color="w", lw=0.8, ls="--", label="load")
    ax.set_xlabel("distance x [m]")
    ax.set_ylabel("time t [s]")
    return ax


def frf(car, *, f=None, title=None, ax=None):
    """FRF magnitudes of the quarter car against frequency [Hz]: |Hs|, |Ht| (body and wheel
    over road, dimensionless) and |T| / (Kt) (tyre force over road, normalised by the tyre
    stiffness), with the body and wheel-hop modes marked; with `title`, titled.

    Returns
    -------
    Axes
    """
    from ._validate import as_array
    from .vehicle import QuarterCar

    _of(car, "car", QuarterCar, "a dynrough.QuarterCar")
    _text(title, "title")
    if f is None:
        f = np.geomspace(0.1, 100.0, 2000)
    f = as_array(f, "f")
    if np.min(f) < 0 or np.max(f) > 1e14:
        raise ValueError(f"f must be frequencies in [0, 1e14] Hz, got {np.min(f):g} to "
                         f"{np.max(f):g}")
    ax = _axes(ax)
    w = 2 * np.pi * f
    Hs, Ht = car.frf(w)
    T = car.tyre_force_frf(w)
    ax.loglog(f, np.abs(Hs), label="|Hs| body")
    ax.loglog(f, np.abs(Ht), label="|Ht| wheel")
    ax.loglog(f, np.abs(T) / car.kt, label="|T| / Kt tyre force")
    modes = car.natural_frequencies()
    for fm, name in zip(modes.damped, ("body", "wheel hop")):
        ax.axvline(fm, color="0.6", ls=":", lw=1)
        ax.annotate(f"{name} {fm:.2f} Hz", (fm, 0.02), xycoords=("data", "axes fraction"),
                    fontsize=8, rotation=90, va="bottom", ha="right", color="0.4")
    ax.set_xlabel("frequency f [Hz]")
    ax.set_ylabel("|H| [-]")
    ax.legend(fontsize=8, loc="lower left")
    if title:
        ax.set_title(title, fontsize=10)
    return ax


def _welch_nperseg(n):
    """Segments of a time-domain Welch estimate: the largest power of two <= n/4
    (at least 7 half-overlapping segments averaged), 64..16384."""
    m = 64
    while m * 2 <= min(n // 4, 16384):
        m *= 2
    return min(m, n)


def load_psd(response=None, *, result=None, title=None, ax=None):
    """One-sided PSD of the dynamic tyre load [N²/Hz] against frequency [Hz].

    Two estimates can be drawn, each with its sigma(F_dyn) and DLC = sigma / static load
    in the legend, saying which it is:

    - `response` (:meth:`QuarterCar.response_psd` of a road spectrum): the spectral
      estimate on the rigid road (paper eq. 6-9), over the band the road spectrum covers;
    - `result` (a :class:`~dynrough.DynamicRoughness`): Welch's estimate of the simulated
      load over the samples :meth:`~dynrough.DynamicRoughness.summary` uses, whose sigma and
      DLC are exactly the summary's (same samples, same formula) for the result's coupling
      (the summary compares the couplings: the other one is computed if it was not).

    Parameters
    ----------
    response : ResponsePSD, optional
    result : DynamicRoughness, optional
    title : str, optional
    ax : matplotlib Axes, optional

    Returns
    -------
    Axes

    Examples
    --------
    >>> import matplotlib; matplotlib.use("Agg")
    >>> import dynrough as dr
    >>> p = dr.synthesize(dr.ISO8608("C"), length=500.0, dx=0.05, seed=2)
    >>> car = dr.QuarterCar.truck()
    >>> res = dr.dynamic_roughness(p, car, dr.Pavement.asphalt(), speed=20.0)
    >>> ax = dr.plot.load_psd(car.response_psd(dr.psd(p), 20.0), result=res)
    >>> len(ax.lines)
    2
    """
    from .roughness import DynamicRoughness
    from .spectrum import psd
    from .vehicle import ResponsePSD

    if response is not None:
        _of(response, "response", ResponsePSD, "a dynrough.ResponsePSD or None")
    if result is not None:
        _of(result, "result", DynamicRoughness, "a dynrough.DynamicRoughness or None")
    _text(title, "title")
    if response is None and result is None:
        raise ValueError("load_psd needs a response (ResponsePSD) or a result "
                         "(DynamicRoughness), or both")
    ax = _axes(ax)
    if result is not None:
        s = result.summary()
        on, _ = result.steady(s.settle, s.end_samples)     # the summary's samples
        f_dyn = result.force[on] - result.static_load
        dt = result.dx / result.speed
        spec = psd(f_dyn, dx=dt, nperseg=_welch_nperseg(f_dyn.size))
        sigma = float(np.std(f_dyn))
        keep = spec.n > 0
        ax.loglog(spec.n[keep], spec.G[keep], color="C0",
                  label=f"simulated ({result.coupling}, time domain, statistics' samples): "
                        f"σ = {sigma:.0f} N, DLC = {sigma / result.static_load:.4g}")
    if response is not None:
        r = response.rms()
        keep = response.f > 0
        ax.loglog(response.f[keep], response.load[keep], color="C1",
                  ls="--" if result is not None else "-",
                  label=f"from the road spectrum (rigid road, eq. 6-9, "
                        f"{response.f[keep][0]:.2g}-{response.f[-1]:.3g} Hz): "
                        f"σ = {r.load:.0f} N, DLC = {r.dlc:.4g}")
    ax.set_xlabel("frequency f [Hz]")
    ax.set_ylabel("S_F(f) [N²/Hz]")
    ax.legend(fontsize=7, loc="lower left")
    if title:
        ax.set_title(title, fontsize=10)
    return ax


def ensemble(stats, *, ax=None):
    """Ensemble mean ± one standard deviation of the pavement displacement zr(t) [mm]
    over the synthesised roads of :func:`dynrough.ensemble_statistics`.

    Returns
    -------
    Axes
    """
    from .stats import EnsembleStatistics

    _of(stats, "stats", EnsembleStatistics, "a dynrough.EnsembleStatistics")
    ax = _axes(ax)
    t = stats.t
    mean, std = 1e3 * stats.mean_zr(), 1e3 * stats.std_zr()
    ax.fill_between(t, mean - std, mean + std, color="C0", alpha=0.25, lw=0,
                    label=f"± 1 std ({stats.n} roads)")
    ax.plot(t, mean, color="C0", label="mean E[zr(t)]")
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("zr [mm]")
    ax.legend(fontsize=8)
    return ax

"""Figures of dynrough results (matplotlib, imported only when a function is called).

Every function takes an optional ``ax`` (a new figure is made without one),
labels its axes with units, and returns the axes (or an array of axes).
"""
import numpy as np

__all__ = ["road_psd", "profile", "frf", "load_psd", "deflection_bowl", "span_field", "ensemble"]


def _axes(ax, nrows=1, sharex=False, figsize=(7.0, 4.0)):
    import matplotlib

    if ax is not None:
        return ax
    import matplotlib.pyplot as plt

    matplotlib.rcParams.setdefault("figure.dpi", 100)
    fig, axes = plt.subplots(nrows, 1, sharex=sharex, figsize=figsize, squeeze=True,
                             constrained_layout=True)
    return axes


def road_psd(spectrum, *, fit=None, grade=None, iso_classes=True, bands=3, ax=None):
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
    ax : matplotlib Axes, optional

    Returns
    -------
    Axes
    """
    from .spectrum import ISO8608, ISO_CLASSES

    ax = _axes(ax)
    n, G = spectrum.n[1:], spectrum.G[1:]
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
    return ax


def profile(obj, *, ax=None):
    """Elevation along the road: a Profile, or a dynamic-roughness result (z0, zd and zr).

    For a result with ``z0``, ``zd`` and ``zr`` the pavement displacement ``zr`` is drawn
    on its own axis below (it is much smaller than the roughness), both in mm.

    Parameters
    ----------
    obj : Profile or DynamicRoughness
    ax : Axes or array of two Axes, optional

    Returns
    -------
    Axes or ndarray of Axes
    """
    if hasattr(obj, "zr"):
        axes = _axes(ax, nrows=2, sharex=True, figsize=(8.0, 5.0))
        axes[0].plot(obj.x, 1e3 * obj.z0, lw=0.8, label="z0 measured")
        axes[0].plot(obj.x, 1e3 * obj.zd, lw=0.8, label="zd dynamic")
        axes[0].set_ylabel("elevation [mm]")
        axes[0].legend(fontsize=8)
        axes[1].plot(obj.x, 1e3 * obj.zr, lw=0.8, color="C2", label="zr = -w")
        axes[1].set_ylabel("zr [mm]")
        axes[1].set_xlabel("distance x [m]")
        axes[1].legend(fontsize=8)
        return axes
    ax = _axes(ax, figsize=(8.0, 3.0))
    ax.plot(obj.x, 1e3 * obj.z, lw=0.8, label=obj.name)
    ax.set_xlabel("distance x [m]")
    ax.set_ylabel("elevation z [mm]")
    return ax


def deflection_bowl(pavement, P, speed, *, xi=None, ax=None):
    """Steady deflection bowl of a constant load P [N] moving at `speed` [m/s] on the
    infinite beam, against xi = x - v t [m] (load at 0, moving to +xi), in mm down.

    Returns
    -------
    Axes
    """
    ax = _axes(ax)
    if xi is None:
        xi = np.linspace(-6.0, 6.0, 601) / pavement.beta
    u = pavement.deflection_bowl(P, speed, xi)
    ax.plot(xi, -1e3 * u, label=f"v = {speed:g} m/s")
    ax.plot(xi, -1e3 * pavement.static_deflection(P, x=xi), "--", color="0.5", label="static")
    ax.axvline(0.0, color="0.7", lw=0.8)
    ax.set_xlabel("ξ = x − v t [m] (load at 0, moving right)")
    ax.set_ylabel("surface displacement −w [mm]")
    ax.legend(fontsize=8)
    return ax


def span_field(W, x, t, *, speed=None, ax=None):
    """Deflection w(x, t) [m] on a span as an image (distance x [m] by time t [s]), in mm;
    with `speed` the load path x = v t is drawn.

    Returns
    -------
    Axes
    """
    ax = _axes(ax)
    W = np.asarray(W)
    im = ax.imshow(1e3 * W.T, origin="lower", aspect="auto", cmap="viridis",
                   extent=(x[0], x[-1], t[0], t[-1]))
    ax.figure.colorbar(im, ax=ax, label="deflection w [mm]")
    if speed is not None:
        tt = np.clip(np.asarray(x) / speed, t[0], t[-1])
        ax.plot(x, tt, color="w", lw=0.8, ls="--", label="load")
    ax.set_xlabel("distance x [m]")
    ax.set_ylabel("time t [s]")
    return ax


def frf(car, *, f=None, ax=None):
    """FRF magnitudes of the quarter car against frequency [Hz]: |Hs|, |Ht| (body and wheel
    over road, dimensionless) and |T| / (Kt) (tyre force over road, normalised by the tyre
    stiffness), with the body and wheel-hop modes marked.

    Returns
    -------
    Axes
    """
    ax = _axes(ax)
    if f is None:
        f = np.geomspace(0.1, 100.0, 2000)
    w = 2 * np.pi * np.asarray(f)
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
    return ax


def load_psd(response, *, ax=None):
    """One-sided PSD of the dynamic tyre load [N²/Hz] against frequency [Hz], with the
    DLC = sigma(F_dyn) / static load in the legend.

    Parameters
    ----------
    response : ResponsePSD
        From :meth:`QuarterCar.response_psd`.

    Returns
    -------
    Axes
    """
    ax = _axes(ax)
    r = response.rms()
    keep = response.f > 0
    ax.loglog(response.f[keep], response.load[keep],
              label=f"F_dyn: σ = {r.load:.0f} N, DLC = {r.dlc:.3f}")
    ax.set_xlabel("frequency f [Hz]")
    ax.set_ylabel("S_F(f) [N²/Hz]")
    ax.legend(fontsize=8)
    return ax


def ensemble(stats, *, ax=None):
    """Ensemble mean ± one standard deviation of the pavement displacement zr(t) [mm]
    over the synthesised roads of :func:`dynrough.ensemble_statistics`.

    Returns
    -------
    Axes
    """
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

"""Figures of dynrough results (matplotlib, imported only when a function is called).

Every function takes an optional ``ax`` (a new figure is made without one),
labels its axes with units, and returns the axes (or an array of axes).
"""
import numpy as np

__all__ = ["road_psd", "profile"]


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
            ax.text(nn[0] * 1.15, cl.Gd_n0 * (nn[0] * 1.15 / 0.1) ** -2, c, fontsize=8,
                    va="center", color="0.4")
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

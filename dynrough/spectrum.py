"""Road spectrum: PSD estimation, band averages, the two-slope fit (paper eq. 1),
the ISO 8608 grade and random-phase synthesis.

Conventions (``docs/physics.md`` §1-2): ``n`` is the spatial frequency
[cycles/m], ``G`` the one-sided spatial PSD [m^3] with ``var z = ∫ G dn``.
Bands are base-2 fractional octaves as ISO 8608 uses them: the 1/b-octave band
``k`` has the centre ``2**(k/b)`` cycles/m and the edges ``2**((k ± 1/2)/b)``, so
the octave centres are ..., 0.125, 0.25, 0.5, 1, 2 cycles/m and the ISO
classification range 0.011-2.83 cycles/m is exactly the octave bands 2^-6..2^1.
All numerical work is done by the C core (:mod:`dynrough._core`).
"""
import secrets
from dataclasses import dataclass, field

import numpy as np

from . import _core
from ._validate import as_array, choice, integer, positive, scalar
from .profile import Profile

__all__ = ["Spectrum", "Bands", "TwoSlope", "ISO8608", "TabulatedPSD", "PSDFit", "ISOGrade",
           "psd", "fit_psd", "iso8608_class", "synthesize"]

_WINDOWS = {"boxcar": 0, "hann": 1, "hamming": 2}
_DETREND = {"none": 0, "constant": 1, "linear": 2}
_FIT_TWO, _FIT_ONE, _FIT_FIXED = 0, 1, 2

#: ISO 8608 class values of G_d(0.1 cycle/m) [m^3] (w = 2): 16e-6 * 4**i, A..H.
ISO_CLASSES = "ABCDEFGH"
ISO_N0 = 0.1
ISO_RANGE = (0.011, 2.83)


def _iso_value(i):
    return 16e-6 * 4.0 ** i


# --------------------------------------------------------------------------
# spectra
# --------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class Bands:
    """Fractional-octave band averages of a PSD (base 2, as ISO 8608 reports them).

    Attributes
    ----------
    centre, lower, upper : ndarray
        Centre and edge spatial frequencies [cycles/m] of the non-empty bands.
    G : ndarray
        Arithmetic mean of the PSD bins with ``lower <= n < upper`` [m^3].
    count : ndarray of int
        Number of PSD bins averaged in each band.
    fraction : int
        Bands per octave (1 octave, 3 third-octave).
    """

    centre: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    G: np.ndarray
    count: np.ndarray
    fraction: int

    def __len__(self):
        return self.centre.size

    def __repr__(self):
        return (f"Bands(1/{self.fraction} octave, {len(self)} bands, "
                f"{self.lower[0]:.4g}..{self.upper[-1]:.4g} cycles/m)")


def _bands(n, G, fraction):
    c, lo, hi, mean, count = _core._band_average(n, G, fraction)
    keep = count > 0
    return Bands(c[keep], lo[keep], hi[keep], mean[keep], count[keep].astype(np.int64), fraction)


@dataclass(frozen=True, eq=False)
class Spectrum:
    """A one-sided spatial PSD estimate of a road profile.

    Unpacks as ``n, G = spectrum``.

    Attributes
    ----------
    n : ndarray
        Spatial frequencies k/(nperseg dx), k = 0..nperseg/2 [cycles/m].
    G : ndarray
        One-sided spatial PSD [m^3]: ``var z ≈ sum(G) * dn``.
    dx : float
        Sample interval of the profile [m].
    nperseg, noverlap : int
        Segment length and overlap actually used [samples].
    window, detrend, method : str
        The settings used.
    nsegments : int
        Number of segments averaged (1 for the periodogram).
    """

    n: np.ndarray
    G: np.ndarray
    dx: float
    nperseg: int
    noverlap: int
    window: str
    detrend: str
    method: str
    nsegments: int

    def __iter__(self):
        return iter((self.n, self.G))

    def __repr__(self):
        return (f"Spectrum({self.method}, {self.n.size} bins to {self.n[-1]:.4g} cycles/m, "
                f"dn={self.dn:.4g} cycles/m, {self.window}, {self.nsegments} segment(s))")

    @property
    def dn(self):
        """Bin spacing [cycles/m]: 1/(nperseg dx)."""
        return 1.0 / (self.nperseg * self.dx)

    def to_temporal(self, speed):
        """The temporal PSD seen at constant speed (paper eq. 2).

        Parameters
        ----------
        speed : float
            Vehicle speed v [m/s], > 0.

        Returns
        -------
        f : ndarray
            Frequencies f = n v [Hz].
        Gf : ndarray
            One-sided temporal PSD G(f) = G(n)/v [m^2/Hz].
        """
        v = positive(speed, "speed", "m/s")
        return self.n * v, self.G / v

    def to_angular(self, speed):
        """The angular-frequency PSD at constant speed.

        Parameters
        ----------
        speed : float
            Vehicle speed v [m/s], > 0.

        Returns
        -------
        omega : ndarray
            Angular frequencies 2 pi n v [rad/s].
        S : ndarray
            One-sided angular PSD S(omega) = G(n)/(2 pi v) [m^2 s/rad].
        """
        v = positive(speed, "speed", "m/s")
        return 2.0 * np.pi * self.n * v, self.G / (2.0 * np.pi * v)

    def bands(self, fraction=3):
        """Band averages in 1/`fraction` octave bands (base 2, ISO 8608 style).

        Parameters
        ----------
        fraction : int, optional
            Bands per octave, 1..24: 1 octave, 3 third-octave (default).

        Returns
        -------
        Bands
            The non-empty bands (the DC bin is not in any band).
        """
        return _bands(self.n, self.G, integer(fraction, "fraction", lo=1, hi=24))

    def variance(self):
        """Variance of the profile carried by the estimate [m^2]: sum(G) dn.

        For the boxcar periodogram of a mean-free profile this is exactly the
        mean square of the samples (Parseval)."""
        return float(np.sum(self.G) * self.dn)


def _profile_args(profile, dx, name="profile"):
    """(z, dx) from a Profile (dx must not be given) or an array plus dx."""
    if isinstance(profile, Profile):
        if dx is not None:
            raise ValueError("dx must not be given with a Profile (the Profile carries its own dx)")
        return profile.z, profile.dx
    if dx is None:
        raise ValueError(f"dx [m] is required when {name} is an array rather than a Profile")
    # NaN/Inf are found by the C core in its own pass (DR_ERR_NONFINITE): no second pass here
    z = as_array(profile, name, min_size=2, finite=False)
    return z, positive(dx, "dx", "m")


def psd(profile, *, dx=None, nperseg=4096, overlap=0.5, window=None, detrend="constant",
        method="welch"):
    """One-sided spatial PSD of a road profile: Welch's method or the periodogram.

    Equal to ``scipy.signal.welch(z, fs=1/dx, window=window, nperseg=nperseg,
    noverlap=int(overlap * nperseg), detrend=detrend, scaling='density')`` (and, for
    ``method='periodogram'``, to ``scipy.signal.periodogram``) to rounding.

    Parameters
    ----------
    profile : Profile or array_like
        The profile; an array of elevations [m] needs `dx`.
    dx : float, optional
        Sample interval [m] > 0, only for an array (a Profile has its own).
    nperseg : int, optional
        Welch segment length [samples], >= 2 (default 4096). A value larger than the
        profile is reduced to the profile length (as scipy does), giving one segment;
        ``Spectrum.nperseg`` records the length used. Ignored by the periodogram.
    overlap : float, optional
        Fraction of a segment shared with the next, in [0, 1) (default 0.5);
        noverlap = floor(overlap * nperseg) samples. Ignored by the periodogram.
    window : {'hann', 'hamming', 'boxcar'}, optional
        Periodic window (scipy's ``get_window``). Default 'hann' for Welch and
        'boxcar' for the periodogram, as in scipy.
    detrend : {'constant', 'linear', 'none'}, optional
        Removed from each segment before windowing (default 'constant').
    method : {'welch', 'periodogram'}, optional
        'periodogram' is one segment of the whole profile.

    Returns
    -------
    Spectrum
        n [cycles/m] and G [m^3] with the settings used.

    Examples
    --------
    >>> import numpy as np, dynrough as dr
    >>> z = np.cos(2 * np.pi * 0.5 * np.arange(1024) * 0.1)   # 0.5 cycles/m, dx 0.1 m
    >>> spec = dr.psd(z, dx=0.1, nperseg=200)   # bins of 0.05 cycles/m
    >>> float(spec.n[np.argmax(spec.G)]), spec.nsegments
    (0.5, 9)
    >>> round(spec.variance(), 3)
    0.5
    """
    z, dx = _profile_args(profile, dx)
    method = choice(method, "method", ("welch", "periodogram"))
    if window is None:
        window = "hann" if method == "welch" else "boxcar"
    wkey = choice(window, "window", tuple(_WINDOWS))
    dkey = choice(detrend, "detrend", tuple(_DETREND))
    if z[0] == z[-1] and np.ptp(z) == 0.0:
        raise ValueError(f"profile is constant (all {z.size} elevations equal {z[0]:g} m): "
                         "it has no roughness spectrum")
    if method == "welch":
        nperseg = integer(nperseg, "nperseg", lo=2, hi=2**31 - 1)
        overlap = scalar(overlap, "overlap", lo=0.0, hi=1.0, hi_open=True)
        nperseg = min(nperseg, z.size)
        noverlap = int(np.floor(overlap * nperseg))
    else:
        nperseg, noverlap = z.size, 0
        if nperseg > 2**31 - 1:
            raise ValueError(f"profile has {z.size} samples; the periodogram takes at most 2**31 - 1")
    try:
        n, G, nseg = _core._welch(z, dx, nperseg, noverlap, _WINDOWS[wkey], _DETREND[dkey])
    except _core.DynroughError:
        if not np.all(np.isfinite(z)):
            bad = int(np.count_nonzero(~np.isfinite(z)))
            raise ValueError(f"profile contains {bad} NaN or Inf value(s); all elevations must be "
                             "finite") from None
        raise
    n.setflags(write=False)
    G.setflags(write=False)
    return Spectrum(n, G, dx, nperseg, noverlap, wkey, dkey, method, nseg)


# --------------------------------------------------------------------------
# models
# --------------------------------------------------------------------------

def _freqs(n):
    n = as_array(n, "n", ndim=None, min_size=0)
    if n.size and np.min(n) < 0.0:
        raise ValueError("n must be >= 0 cycles/m (one-sided spatial frequencies)")
    return n


@dataclass(frozen=True)
class TwoSlope:
    """The two-slope road PSD of paper eq. 1.

    ``G(n) = Gq_n0 (n/n0)**-w1`` for n <= n0 and ``Gq_n0 (n/n0)**-w2`` for n > n0.

    Parameters
    ----------
    Gq_n0 : float
        PSD at the reference frequency [m^3], >= 0.
    w1, w2 : float
        Waviness below and above n0 (dimensionless), finite.
    n0 : float, optional
        Reference spatial frequency [cycles/m], > 0 (default 1, the paper's;
        ISO 8608 uses 0.1).

    Examples
    --------
    >>> import dynrough as dr
    >>> m = dr.TwoSlope(1e-6, 2.0, 1.5, n0=1.0)
    >>> [f"{g:.3g}" for g in m.evaluate([0.5, 1.0, 4.0])]
    ['4e-06', '1e-06', '1.25e-07']
    """

    Gq_n0: float
    w1: float
    w2: float
    n0: float = 1.0

    def __post_init__(self):
        object.__setattr__(self, "Gq_n0", scalar(self.Gq_n0, "Gq_n0", lo=0.0, unit="m^3"))
        object.__setattr__(self, "w1", scalar(self.w1, "w1"))
        object.__setattr__(self, "w2", scalar(self.w2, "w2"))
        object.__setattr__(self, "n0", positive(self.n0, "n0", "cycles/m"))

    def evaluate(self, n):
        """G_d(n) [m^3] at spatial frequencies n >= 0 [cycles/m]; 0 at n = 0."""
        n = _freqs(n)
        return _core._two_slope(n.ravel(), self.Gq_n0, self.n0, self.w1, self.w2).reshape(n.shape)


@dataclass(frozen=True)
class ISO8608:
    """An ISO 8608 road class: G_d(0.1 cycle/m) = 16e-6 * 4**i m^3, w = 2.

    Parameters
    ----------
    cls : str
        Class letter 'A' (best) .. 'H'.

    Attributes
    ----------
    Gd_n0 : float
        The class value G_d(0.1) [m^3] (16e-6 for A, 64e-6 for B, ...), not its
        upper bound, and at n0 = 0.1 cycle/m, not at Omega0 = 1 rad/m.
    lower, upper : float
        Class bounds [m^3], the geometric midpoints to the neighbours (a factor
        2 either side; 0 for A's lower and inf for H's upper bound).

    Examples
    --------
    >>> import dynrough as dr
    >>> c = dr.ISO8608("C")
    >>> c.Gd_n0, c.lower, c.upper
    (0.000256, 0.000128, 0.000512)
    >>> float(c.evaluate([1.0])[0])     # w = 2: a hundredth at n = 1 cycle/m
    2.56e-06
    """

    cls: str
    n0: float = field(default=ISO_N0, init=False)
    w: float = field(default=2.0, init=False)

    def __post_init__(self):
        key = self.cls.upper() if isinstance(self.cls, str) else self.cls
        if key not in tuple(ISO_CLASSES):
            raise ValueError(f"cls must be one of 'A'..'H', got {self.cls!r}")
        object.__setattr__(self, "cls", key)

    @property
    def index(self):
        return ISO_CLASSES.index(self.cls)

    @property
    def Gd_n0(self):
        return _iso_value(self.index)

    @property
    def lower(self):
        return 0.0 if self.index == 0 else 0.5 * self.Gd_n0

    @property
    def upper(self):
        return np.inf if self.index == 7 else 2.0 * self.Gd_n0

    @property
    def model(self):
        """The class as a TwoSlope (n0 = 0.1, w1 = w2 = 2)."""
        return TwoSlope(self.Gd_n0, 2.0, 2.0, n0=ISO_N0)

    def evaluate(self, n):
        """G_d(n) [m^3] at n >= 0 [cycles/m] (the w = 2 law at every n > 0; 0 at n = 0)."""
        return self.model.evaluate(n)


@dataclass(frozen=True, eq=False)
class TabulatedPSD:
    """A PSD given as a table, interpolated log-log (piecewise power law).

    Parameters
    ----------
    n : array_like
        Spatial frequencies [cycles/m], strictly increasing, > 0, at least 2.
    G : array_like
        PSD values [m^3], > 0, same length.
    extrapolate : bool, optional
        False (default): G = 0 outside [n[0], n[-1]]; True: the end segments'
        power laws continue.

    Examples
    --------
    >>> import dynrough as dr
    >>> t = dr.TabulatedPSD([0.1, 1.0], [1e-4, 1e-6])
    >>> [f"{g:.3g}" for g in t.evaluate([0.05, 0.3162277660168379, 1.0])]
    ['0', '1e-05', '1e-06']
    """

    n: np.ndarray
    G: np.ndarray
    extrapolate: bool = False

    def __post_init__(self):
        n = as_array(self.n, "n", min_size=2)
        G = as_array(self.G, "G", min_size=2)
        if G.size != n.size:
            raise ValueError(f"G must have the length of n ({n.size}), got {G.size}")
        if np.min(n) <= 0.0 or np.any(np.diff(n) <= 0.0):
            raise ValueError("n must be strictly increasing and > 0 cycles/m")
        if np.min(G) <= 0.0:
            raise ValueError("G must be > 0 m^3 everywhere (the interpolation is log-log)")
        for a in (n, G):
            a.setflags(write=False)
        object.__setattr__(self, "n", n)
        object.__setattr__(self, "G", G)
        object.__setattr__(self, "extrapolate", bool(self.extrapolate))

    def evaluate(self, n):
        """G_d(n) [m^3] at n >= 0 [cycles/m]."""
        q = _freqs(n)
        return _core._loglog_interp(self.n, self.G, q.ravel(), self.extrapolate).reshape(q.shape)


# --------------------------------------------------------------------------
# fits
# --------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class PSDFit:
    """A log-log least-squares fit of the two-slope law to band averages.

    Attributes
    ----------
    Gq_n0 : float
        Fitted PSD at n0 [m^3].
    w1, w2 : float
        Fitted (or fixed) waviness below / above n0.
    n0 : float
        Reference frequency [cycles/m].
    n_range : tuple of float
        Band centres used lie in this range [cycles/m].
    r2 : float
        Coefficient of determination of ln G over the bands used.
    nbands : int
        Number of bands fitted.
    fraction : int
        Bands per octave.
    fixed_w : float or None
        The imposed w when the slopes were fixed, else None.
    """

    Gq_n0: float
    w1: float
    w2: float
    n0: float
    n_range: tuple
    r2: float
    nbands: int
    fraction: int
    fixed_w: float = None

    @property
    def model(self):
        """The fitted law as a TwoSlope."""
        return TwoSlope(self.Gq_n0, self.w1, self.w2, n0=self.n0)

    def evaluate(self, n):
        """Fitted G_d(n) [m^3] at n >= 0 [cycles/m]."""
        return self.model.evaluate(n)

    def __str__(self):
        how = f"w fixed at {self.fixed_w:g}" if self.fixed_w is not None else "free slopes"
        return (f"Gq({self.n0:g}) = {self.Gq_n0:.4g} m^3, w1 = {self.w1:.3f}, w2 = {self.w2:.3f} "
                f"({how}; {self.nbands} 1/{self.fraction}-octave bands in "
                f"{self.n_range[0]:.4g}..{self.n_range[1]:.4g} cycles/m, r2 = {self.r2:.3f})")


def auto_nperseg(n):
    """Default Welch segment length for grading a profile of `n` samples: the largest
    power of two <= n/2 (so that at least three 50 %-overlapping segments are averaged),
    capped at 4096 and at least 256 (never more than `n`)."""
    m = 256
    while m * 2 <= min(n // 2, 4096):
        m *= 2
    return min(m, n)


def _as_spectrum(obj, dx=None, **psd_kw):
    if isinstance(obj, Spectrum):
        if dx is not None or psd_kw:
            raise ValueError("dx and PSD settings must not be given with a Spectrum")
        return obj
    return psd(obj, dx=dx, **psd_kw)


def _fit_bands(spec, n0, n_range, fraction):
    fraction = integer(fraction, "fraction", lo=1, hi=24)
    if n_range is None:
        # the lowest bins carry the window's main lobe and the detrend's notch at DC
        n_range = (3.0 * spec.dn, float(spec.n[-1]))
    else:
        try:
            lo, hi = n_range
        except (TypeError, ValueError):
            raise ValueError(f"n_range must be a pair (n_min, n_max) [cycles/m], got {n_range!r}") from None
        lo = positive(lo, "n_range[0]", "cycles/m")
        hi = positive(hi, "n_range[1]", "cycles/m")
        if hi <= lo:
            raise ValueError(f"n_range must have n_min < n_max, got ({lo:g}, {hi:g})")
        n_range = (lo, hi)
    b = spec.bands(fraction)
    keep = (b.centre >= n_range[0]) & (b.centre <= n_range[1]) & (b.G > 0.0)
    return b.centre[keep], b.G[keep], n_range, fraction


def fit_psd(spec, *, n0=1.0, w=None, n_range=None, fraction=3):
    """Fit the two-slope law (paper eq. 1) in log-log to band averages.

    Parameters
    ----------
    spec : Spectrum
        A PSD estimate from :func:`psd`.
    n0 : float, optional
        Reference frequency [cycles/m] > 0; default 1 (the paper's). ISO 8608 uses 0.1.
    w : float, optional
        None (default): fit Gq(n0), w1 and w2 (the law is continuous at n0). A number:
        both slopes fixed at `w`, only Gq(n0) fitted (``n0=0.1, w=2`` is ISO 8608).
    n_range : (float, float), optional
        Only bands whose centre lies in [n_min, n_max] [cycles/m] are fitted. Default:
        from 3 bin spacings (the first bins carry window leakage and the detrend's
        notch) to the highest frequency.
    fraction : int, optional
        Bands per octave for the averages (default 3, third-octave).

    Returns
    -------
    PSDFit

    Examples
    --------
    >>> import dynrough as dr
    >>> p = dr.synthesize(dr.TwoSlope(1e-6, 2.5, 1.5), length=2000.0, dx=0.05, seed=3)
    >>> fit = dr.fit_psd(dr.psd(p), n0=1.0, n_range=(0.05, 8.0))
    >>> round(fit.w1, 1), round(fit.w2, 1), round(fit.Gq_n0 * 1e6, 1)
    (2.5, 1.5, 1.0)
    """
    if not isinstance(spec, Spectrum):
        raise ValueError(f"spec must be a Spectrum from dr.psd, got {type(spec).__name__}")
    n0 = positive(n0, "n0", "cycles/m")
    nc, Gc, n_range, fraction = _fit_bands(spec, n0, n_range, fraction)
    if w is None:
        below, above = int(np.sum(nc < n0)), int(np.sum(nc > n0))
        if nc.size < 3 or below < 1 or above < 1:
            raise ValueError(
                f"n_range ({n_range[0]:.4g}, {n_range[1]:.4g}) cycles/m holds {nc.size} non-empty "
                f"band(s), {below} below and {above} above n0 = {n0:g}: a two-slope fit needs "
                "at least 3, with bands on both sides of n0 (or fix w)")
        G0, w1, w2, r2 = _core._fit_two_slope(nc, Gc, n0, _FIT_TWO, 0.0)
        fixed = None
    else:
        fixed = scalar(w, "w")
        if nc.size < 2:
            raise ValueError(f"n_range ({n_range[0]:.4g}, {n_range[1]:.4g}) cycles/m holds "
                             f"{nc.size} non-empty band(s); a fit needs at least 2")
        G0, w1, w2, r2 = _core._fit_two_slope(nc, Gc, n0, _FIT_FIXED, fixed)
    return PSDFit(G0, w1, w2, n0, n_range, r2, int(nc.size), fraction, fixed)


@dataclass(frozen=True, eq=False)
class ISOGrade:
    """The ISO 8608 class of a road.

    Attributes
    ----------
    cls : str
        Class letter 'A'..'H'.
    Gd_n0 : float
        G_d(0.1 cycle/m) [m^3] from the w = 2 fit.
    class_value, lower, upper : float
        The class value and bounds [m^3] (see :class:`ISO8608`).
    fit : PSDFit
        The w = 2 fit (n0 = 0.1).
    free_fit : PSDFit
        A fit with one free slope w (w1 = w2) over the same bands: a w far from 2
        means the road is not well described by its ISO class.
    """

    cls: str
    Gd_n0: float
    class_value: float
    lower: float
    upper: float
    fit: PSDFit
    free_fit: PSDFit

    def __str__(self):
        up = "inf" if not np.isfinite(self.upper) else _micro(self.upper)
        return (f"ISO 8608 class {self.cls}: Gd(0.1) = {_micro(self.Gd_n0)}e-6 m^3 "
                f"(class value {_micro(self.class_value)}e-6, bounds {_micro(self.lower)}..{up}e-6 m^3; "
                f"w = 2 fit over {self.fit.nbands} bands, r2 = {self.fit.r2:.3f}); "
                f"free-w fit: w = {self.free_fit.w1:.2f}, Gd(0.1) = {_micro(self.free_fit.Gq_n0)}e-6 m^3, "
                f"r2 = {self.free_fit.r2:.3f}")


def _micro(v):
    x = v * 1e6
    return f"{x:.4g}" if x < 1000 else f"{x:.0f}"


def iso8608_class(profile, *, dx=None, n_range=ISO_RANGE, fraction=3, **psd_kw):
    """ISO 8608 class A..H from G_d(0.1) fitted with w = 2 on band averages.

    Parameters
    ----------
    profile : Profile, array_like or Spectrum
        The road; an array of elevations [m] needs `dx`.
    dx : float, optional
        Sample interval [m] for an array.
    n_range : (float, float), optional
        Band centres fitted [cycles/m]; default ISO's 0.011..2.83.
    fraction : int, optional
        Bands per octave (default 3).
    **psd_kw
        Settings for :func:`psd` (nperseg, overlap, window, detrend, method) when
        `profile` is not a Spectrum. Defaults here: ``detrend='linear'`` and
        ``nperseg=auto_nperseg(N)`` (the largest power of two <= N/2, 256..4096).

    Returns
    -------
    ISOGrade

    Examples
    --------
    >>> import dynrough as dr
    >>> p = dr.synthesize(dr.ISO8608("C"), length=2000.0, dx=0.05, seed=7)
    >>> dr.iso8608_class(p).cls
    'C'
    """
    if not isinstance(profile, Spectrum):
        # grading defaults: a least-squares line removed from each segment (a road's grade
        # and vertical curves are not roughness) and a Welch average of several segments
        psd_kw.setdefault("detrend", "linear")
        if "nperseg" not in psd_kw:
            n = profile.z.size if isinstance(profile, Profile) else np.size(profile)
            psd_kw["nperseg"] = auto_nperseg(int(n))
    spec = _as_spectrum(profile, dx, **psd_kw)
    nc, Gc, n_range, fraction = _fit_bands(spec, ISO_N0, n_range, fraction)
    if nc.size < 2:
        raise ValueError(f"the spectrum has {nc.size} non-empty band(s) in n_range "
                         f"({n_range[0]:.4g}, {n_range[1]:.4g}) cycles/m; the ISO fit needs at "
                         "least 2 (a longer profile, a longer nperseg or a finer dx)")
    G0, _, _, r2 = _core._fit_two_slope(nc, Gc, ISO_N0, _FIT_FIXED, 2.0)
    fit = PSDFit(G0, 2.0, 2.0, ISO_N0, n_range, r2, int(nc.size), fraction, 2.0)
    F0, w, _, fr2 = _core._fit_two_slope(nc, Gc, ISO_N0, _FIT_ONE, 0.0)
    free = PSDFit(F0, w, w, ISO_N0, n_range, fr2, int(nc.size), fraction, None)
    # class i holds [8e-6 * 4**i, 32e-6 * 4**i): i = round(log4(G0 / 16e-6)), clamped to A..H
    i = int(np.clip(np.floor(np.log(G0 / 16e-6) / np.log(4.0) + 0.5), 0, 7))
    c = ISO8608(ISO_CLASSES[i])
    return ISOGrade(c.cls, G0, c.Gd_n0, c.lower, c.upper, fit, free)


# --------------------------------------------------------------------------
# synthesis
# --------------------------------------------------------------------------

def _model_of(model):
    if isinstance(model, (TwoSlope, ISO8608, TabulatedPSD)):
        return model
    if isinstance(model, PSDFit):
        return model.model
    if isinstance(model, tuple) and len(model) == 2:
        return TabulatedPSD(*model)
    raise ValueError("model must be an ISO8608, TwoSlope, PSDFit, TabulatedPSD or an (n, G) "
                     f"tuple, got {type(model).__name__}")


def synthesize(model, *, length, dx, seed=None, n_range=None, x0=0.0):
    """A random road profile with a given PSD: random-phase harmonic superposition.

    ``z(x_j) = sum_k A_k cos(2 pi n_k x_j + phi_k)`` with ``n_k = k/(N dx)``,
    k = 1..N/2, ``A_k = sqrt(2 G_d(n_k) dn)``, ``dn = 1/(N dx)``: the inverse real FFT
    of the random-phase spectrum (``docs/physics.md`` §2), computed in C as one real
    FFT of length N. The profile is periodic over N dx and its mean square is
    ``sum_k G_d(n_k) dn``. TwoSlope, ISO8608 and PSDFit laws are evaluated inside
    the C loop; tables are evaluated first.

    Reproducibility: the phases come from the C core's xoshiro256** generator
    seeded by splitmix64(`seed`); phi_k depends only on (seed, k), is bit-identical
    on every platform, and is drawn whether or not harmonic k is inside
    `n_range`. The same seed, length and dx give the same profile to rounding.

    Parameters
    ----------
    model : ISO8608, TwoSlope, PSDFit, TabulatedPSD or (n, G) tuple
        The target one-sided spatial PSD [m^3]; a tuple is a TabulatedPSD.
    length : float
        Profile length (N - 1) dx [m] > 0, with N = round(length/dx) + 1 >= 2.
    dx : float
        Sample interval [m] > 0.
    seed : int, optional
        0 <= seed < 2**64. None draws a fresh seed from the operating system.
    n_range : (float, float), optional
        Keep harmonics with n_min <= n_k <= n_max [cycles/m]; others are zero.
    x0 : float, optional
        Station of the first sample [m].

    Returns
    -------
    Profile

    Examples
    --------
    >>> import dynrough as dr
    >>> p = dr.synthesize(dr.ISO8608("B"), length=100.0, dx=0.1, seed=1, n_range=(0.011, 2.83))
    >>> len(p), p.dx
    (1001, 0.1)
    """
    m = _model_of(model)
    dx = positive(dx, "dx", "m")
    length = positive(length, "length", "m")
    N = int(round(length / dx)) + 1
    if N > 2**31 - 1:
        raise ValueError(f"length/dx must give at most 2**31 - 1 samples, got {N}")
    x0 = scalar(x0, "x0", unit="m")
    if seed is None:
        seed = secrets.randbits(64)
    seed = integer(seed, "seed", lo=0, hi=2**64 - 1)
    lo, hi = 0.0, np.inf
    if n_range is not None:
        try:
            lo, hi = n_range
        except (TypeError, ValueError):
            raise ValueError(f"n_range must be a pair (n_min, n_max) [cycles/m], got {n_range!r}") from None
        lo = scalar(lo, "n_range[0]", lo=0.0, unit="cycles/m")
        hi = positive(hi, "n_range[1]", "cycles/m")
        if hi <= lo:
            raise ValueError(f"n_range must have n_min < n_max, got ({lo:g}, {hi:g})")
    if isinstance(m, (TwoSlope, ISO8608)):
        # parametric law: evaluated inside the C loop, no G array
        t = m.model if isinstance(m, ISO8608) else m
        z = _core._synthesize_two_slope(t.Gq_n0, t.n0, t.w1, t.w2, lo, hi, N, dx, seed)
    else:
        n = np.arange(N // 2 + 1) * (1.0 / (N * dx))
        G = m.evaluate(n)
        G[(n < lo) | (n > hi)] = 0.0
        z = _core._synthesize(G, N, dx, seed)
    return Profile._trusted(z, dx, x0=x0, name=f"synthetic (seed {seed})")

"""Statistics of the dynamic roughness (paper eq. 19-20, ``docs/physics.md`` section 5).

F_dyn has zero mean, so ``E[z_r(t)]`` is the response to the static weight: a constant on
the infinite beam, a function of t on a span (non-stationary, as the paper concludes).
:func:`ensemble_statistics` estimates ``E[z_r(t)]`` and ``R(t1, t2) = E[z_r(t1) z_r(t2)]``
by Monte Carlo over roads synthesised from a PSD, and judges stationarity;
:func:`piecewise_psd` gives the segment-wise (piecewise-stationary) PSDs the paper
prescribes for the non-stationary case.
"""
import math
import sys
from dataclasses import dataclass

import numpy as np

from . import _limits
from ._validate import as_array, choice, flag, integer, nonnegative, positive, scalar
from .profile import Profile

#: time per road sample of one member (synthesis and the infinite-beam pipeline, one- or
#: two-way) [s]: 55-77 ns measured on the 2-core machine (20 x 200 m and 5 x 2 km at
#: dx = 0.05, truck on asphalt, load ~2); a span costs more and dynamic_roughness checks
#: that itself
_MEMBER_SECONDS_PER_SAMPLE = 6e-8


def _samples(length, dx, what):
    """length/dx [samples], refused with `what` named when beyond 2**31."""
    r = length / dx
    if not r < 2.0 ** 31:
        raise ValueError(f"{what} = {length:g} m at dx = {dx:g} m would be {r:.3g} samples, "
                         f"more than 2**31")
    return r


def _slowest_decay(car):
    from . import _fir
    from .roughness import _car6
    rate = _fir.car_decay(_car6(car))
    if not rate > 0:
        raise ValueError("the car has no damping (cs = ct = 0): its response to a rough road "
                         "never becomes stationary")
    return rate


def _bonferroni(z):
    """Two-sided p-value of max |z| over len(z) standard normal scores (valid under any
    dependence between them)."""
    zmax = float(np.max(np.abs(z)))
    return zmax, min(1.0, z.size * math.erfc(zmax / math.sqrt(2.0)))


@dataclass(frozen=True)
class Stationarity:
    """Verdict of :meth:`EnsembleStatistics.is_stationary`.

    Attributes
    ----------
    stationary : bool
        True when none of the three tests rejects at level `alpha`.
    test : str
        The tests used, in words.
    mean_z, mean_p : float
        Largest |standardised deviation| of the ensemble mean E[z_r(t_k)] from its average
        over the points, and its Bonferroni p-value.
    var_z, var_p : float
        The same for the log ensemble variance, sd sqrt(2/(n - 1)) (Gaussian ensemble).
    corr_z, corr_p : float
        The same for the Fisher-transformed lag correlation atanh rho(t_k, t_k + lag),
        sd 1/sqrt(n - 3).
    alpha : float
        Level of each test.
    points : int
        Number of time points compared.
    lag : float
        Lag [s] of the correlation test.
    """

    stationary: bool
    test: str
    mean_z: float
    mean_p: float
    var_z: float
    var_p: float
    corr_z: float
    corr_p: float
    alpha: float
    points: int
    lag: float

    def __bool__(self):
        return self.stationary

    def __str__(self):
        verdict = "stationary" if self.stationary else "NOT stationary"
        return (f"{verdict} at alpha = {self.alpha:g} over {self.points} points: mean "
                f"max|z| = {self.mean_z:.3g} (p = {self.mean_p:.3g}), log-variance "
                f"max|z| = {self.var_z:.3g} (p = {self.var_p:.3g}), lag-{self.lag:g} s "
                f"correlation max|z| = {self.corr_z:.3g} (p = {self.corr_p:.3g})")


@dataclass(frozen=True, eq=False)
class EnsembleStatistics:
    """Ensemble of dynamic-roughness results over synthesised roads.

    Attributes
    ----------
    t : ndarray
        Time [s] from the start of the analysed window (the span's entrance, or the end
        of the approach on the infinite beam).
    x : ndarray
        Distance [m] travelled in the window (x = v t).
    zr : ndarray, shape (n, len(t))
        Pavement displacement z_r [m] of every member.
    force : ndarray, shape (n, len(t))
        Total wheel load [N] of every member.
    static_zr : ndarray
        z_r [m] of the same vehicle and pavement on a perfectly smooth road (z0 = 0): the
        static weight's response, which E[z_r(t)] equals by linearity.
    coupling : str
    speed : float
        [m/s].
    span : float or None
        [m].
    approach : float
        Rigid (or infinite-beam) road before the window [m], over which the vehicle's
        start-up transient decays.
    seeds : ndarray of uint64
        The synthesis seeds of the members.
    """

    t: np.ndarray
    x: np.ndarray
    zr: np.ndarray
    force: np.ndarray
    static_zr: np.ndarray
    coupling: str
    speed: float
    span: object
    approach: float
    seeds: np.ndarray

    @property
    def n(self):
        """Number of members."""
        return self.zr.shape[0]

    def _interp_rows(self, t, name="t"):
        """z_r of every member at the times t (1-D), linear between samples: (n, len(t))."""
        t = as_array(t, name, ndim=None).ravel()
        if np.any(t < self.t[0]) or np.any(t > self.t[-1]):
            raise ValueError(f"{name} must be within [{self.t[0]:g}, {self.t[-1]:g}] s")
        dt = self.t[1] - self.t[0]
        u = (t - self.t[0]) / dt
        i = np.clip(np.floor(u).astype(int), 0, self.t.size - 2)
        f = u - i
        return self.zr[:, i] * (1 - f) + self.zr[:, i + 1] * f

    def _at(self, t, fn):
        tv = as_array(t, "t", ndim=None)      # first: it names a ragged or bad input
        out = fn(self._interp_rows(tv)).reshape(np.shape(t))
        return float(out) if out.ndim == 0 else out

    def mean_zr(self, t=None):
        """Ensemble mean E[z_r(t)] [m] (paper eq. 19), at the sample times or at `t` [s]
        (linear interpolation).

        Examples
        --------
        >>> import dynrough as dr
        >>> st = dr.ensemble_statistics(dr.ISO8608("C"), dr.QuarterCar.truck(),
        ...     dr.Pavement.asphalt(), speed=20.0, n=8, span=20.0, dx=0.1, approach=60.0)
        >>> float(st.mean_zr(0.0)), st.mean_zr().shape
        (0.0, (201,))
        """
        if t is None:
            return self.zr.mean(axis=0)
        return self._at(t, lambda r: r.mean(axis=0))

    def std_zr(self, t=None):
        """Ensemble standard deviation of z_r(t) [m]."""
        if t is None:
            return self.zr.std(axis=0, ddof=1)
        return self._at(t, lambda r: r.std(axis=0, ddof=1))

    def standard_error(self, t=None):
        """Standard error [m] of :meth:`mean_zr`: std / sqrt(n)."""
        return self.std_zr(t) / math.sqrt(self.n)

    def autocorrelation(self, t1, t2, *, centered=False):
        """Ensemble autocorrelation R(t1, t2) = E[z_r(t1) z_r(t2)] [m^2] (paper eq. 20),
        or the autocovariance with ``centered=True``; t1, t2 [s] broadcast together."""
        a1, a2 = np.broadcast_arrays(as_array(t1, "t1", ndim=None), as_array(t2, "t2", ndim=None))
        r1 = self._interp_rows(a1, "t1")
        r2 = self._interp_rows(a2, "t2")
        if flag(centered, "centered"):
            r1 = r1 - r1.mean(axis=0)
            r2 = r2 - r2.mean(axis=0)
        out = (r1 * r2).mean(axis=0).reshape(a1.shape)
        return float(out) if out.ndim == 0 else out

    def is_stationary(self, *, alpha=0.01, points=None, lag=0.1):
        """Judge (weak) stationarity of z_r over the window.

        Three tests over `points` equally spaced times t_k, each by the largest
        standardised deviation with a Bonferroni p-value (valid whatever the correlation
        between the t_k): the ensemble mean (constant under stationarity; standard error
        s_k/sqrt(n)); the log ensemble variance (sd sqrt(2/(n - 1)) for a Gaussian
        ensemble); the Fisher-transformed correlation between t_k and t_k + lag (sd
        1/sqrt(n - 3); a function of the lag alone under stationarity). Each compares
        the t_k with their average.

        Parameters
        ----------
        alpha : float
            Level of each test, in (0, 0.5).
        points : int, optional
            Number of time points (>= 3; default every sample that has a partner `lag`
            later: Bonferroni keeps the level whatever their number).
        lag : float
            Lag [s] of the correlation test, > 0 and shorter than the window.

        Returns
        -------
        Stationarity
            The verdict, the tests and their numbers (truthy when stationary).
        """
        alpha = scalar(alpha, "alpha", lo=0.0, hi=0.5, lo_open=True, hi_open=True)
        dt = self.t[1] - self.t[0]
        lag = positive(lag, "lag", "s")
        if not lag < self.t[-1]:
            raise ValueError(f"lag must be shorter than the window {self.t[-1]:g} s, got {lag:g}")
        nl = max(1, int(round(lag / dt)))
        if nl >= self.t.size - 3:
            raise ValueError(f"lag must be shorter than the window {self.t[-1]:g} s, got {lag:g}")
        k = self.t.size - nl if points is None else integer(points, "points", lo=3,
                                                                hi=self.t.size - nl)
        if self.n < 10:
            raise ValueError(f"is_stationary needs an ensemble of at least 10, got {self.n}")
        idx = np.unique(np.linspace(0, self.t.size - 1 - nl, k).round().astype(int))
        a = self.zr[:, idx]
        b = self.zr[:, idx + nl]
        n = self.n
        m = a.mean(axis=0)
        s2 = a.var(axis=0, ddof=1)
        se = np.sqrt(s2 / n)
        pooled = m.mean()
        # a point where every member agrees (se = 0, e.g. a support of the span) is
        # infinitely significant unless it equals the average
        with np.errstate(divide="ignore", invalid="ignore"):
            zm = np.where(se > 0, (m - pooled) / se, np.where(m == pooled, 0.0, np.inf))
            ls = np.log(s2)
        if np.all(np.isfinite(ls)):
            zv = (ls - ls.mean()) / math.sqrt(2.0 / (n - 1))
        else:  # zero variance at some points and not at all: not stationary
            zv = np.where(np.isfinite(ls), 0.0, np.inf) if np.any(np.isfinite(ls)) \
                else np.zeros_like(ls)
        ac = a - m
        bc = b - b.mean(axis=0)
        den = np.sqrt((ac**2).sum(axis=0) * (bc**2).sum(axis=0))
        rho = np.clip((ac * bc).sum(axis=0) / np.where(den > 0, den, np.inf), -0.999999,
                      0.999999)
        fz = np.arctanh(rho)
        zc = (fz - fz.mean()) * math.sqrt(n - 3)
        mz, mp = _bonferroni(zm)
        vz, vp = _bonferroni(zv)
        cz, cp = _bonferroni(zc)
        test = ("ensemble mean, log variance and lag correlation at equally spaced times, "
                "each max |z| against its average with a Bonferroni p-value")
        return Stationarity(stationary=bool(mp > alpha and vp > alpha and cp > alpha),
                            test=test, mean_z=mz, mean_p=mp, var_z=vz, var_p=vp, corr_z=cz,
                            corr_p=cp, alpha=alpha, points=int(idx.size), lag=nl * dt)


def ensemble_statistics(psd_model, car, pav, *, speed, n=200, span=None, length=None, dx=0.05,
                        seed=0, coupling="one-way", approach=None, progress=None, **options):
    """Monte Carlo statistics of the pavement displacement z_r over synthesised roads.

    Each member is a road synthesised from `psd_model` (``dr.synthesize``), an approach
    of `approach` metres (over which the vehicle's start-up transient decays) followed by
    the analysed window: the span (rigid road before it) or `length` metres of the
    infinite beam; :func:`dynrough.dynamic_roughness` gives z_r and the wheel load.

    Parameters
    ----------
    psd_model : ISO8608, TwoSlope, PSDFit, TabulatedPSD or (n, G)
        Spatial PSD of the road [m^3] (as ``dr.synthesize`` takes).
    car : QuarterCar
    pav : Pavement
    speed : float
        [m/s], > 0.
    n : int, optional
        Members (default 200, >= 2).
    span : float, optional
        Span length [m]; None (default) for the infinite beam.
    length : float, optional
        Infinite beam: analysed length [m] (default 200). Ignored on a span (the window
        is the span).
    dx : float, optional
        Sample interval [m] (default 0.05).
    seed : int, optional
        Seed of the ensemble (default 0); members get independent seeds from
        ``numpy.random.SeedSequence(seed)``.
    coupling : {'one-way', 'two-way'}
    approach : float, optional
        Road before the window [m]; default 10 time constants of the car's slowest mode
        times the speed (the start-up transient then below e^-10).
    progress : bool, optional
        Show a tqdm progress bar over the members (needs tqdm). Default: when standard
        error is a terminal and the ensemble has 20 members or more.
    **options
        Passed to :func:`dynrough.dynamic_roughness` (modes, mode_tol, ppc, pad).

    Returns
    -------
    EnsembleStatistics

    Examples
    --------
    >>> import dynrough as dr
    >>> st = dr.ensemble_statistics(dr.ISO8608("C"), dr.QuarterCar.truck(),
    ...     dr.Pavement.asphalt(), speed=20.0, n=20, length=40.0, dx=0.1, approach=60.0)
    >>> st.zr.shape, bool(abs(st.mean_zr().mean() / st.static_zr.mean() - 1) < 0.01)
    ((20, 401), True)
    """
    from .roughness import dynamic_roughness
    from .spectrum import synthesize

    from .spectrum import _model_of

    _model_of(psd_model, "psd_model")
    v = positive(speed, "speed", "m/s")
    n = integer(n, "n", lo=2, hi=10**7)
    dx = positive(dx, "dx", "m")
    key = choice(coupling, "coupling", ("one-way", "two-way"))
    seed = integer(seed, "seed", lo=0, hi=2**63 - 1)
    if approach is None:
        approach = 10.0 / _slowest_decay(car) * v
        what = (f"approach (default: 10 time constants of the car's slowest mode at speed "
                f"{v:g} m/s)")
    else:
        approach = nonnegative(approach, "approach", "m")
        what = "approach"
    na = int(math.ceil(_samples(approach, dx, what) - 1e-9))
    if span is not None:
        L = positive(span, "span", "m")
        nw = int(round(_samples(L, dx, "span"))) + 1
    else:
        L = None
        length = 200.0 if length is None else positive(length, "length", "m")
        nw = int(round(_samples(length, dx, "length"))) + 1
    if nw < 3:
        raise ValueError(f"the analysed window ({'span' if L is not None else 'length'}) must "
                         f"hold at least 3 samples of dx = {dx:g} m")
    if na + nw > 2 ** 31:
        raise ValueError(f"approach + {'span' if L is not None else 'length'} at dx = {dx:g} m "
                         f"would be {na + nw:.3g} samples a member, more than 2**31")
    _limits.check(f"an ensemble of {n} roads of {na + nw} samples", arg="n, length/span, dx",
                  memory=16.0 * n * nw + 40.0 * (na + nw), samples=max(n * nw, na + nw),
                  seconds=(n + 1) * (na + nw) * _MEMBER_SECONDS_PER_SAMPLE,
                  hint="fewer members, a shorter window or a larger dx")
    if progress is not None:
        progress = flag(progress, "progress")
    total = (na + nw - 1) * dx
    kw = dict(speed=v, span=L, coupling=key, compare=False, **options)
    if L is not None:
        kw["span_start"] = na * dx
    seeds = np.random.SeedSequence(seed).generate_state(n, dtype=np.uint64)
    zr = np.empty((n, nw))
    force = np.empty((n, nw))
    members = enumerate(seeds)
    if progress is None:
        progress = n >= 20 and sys.stderr.isatty()
    if progress:
        try:
            from tqdm import tqdm
        except ImportError:
            raise ValueError("progress=True needs the tqdm package (pip install tqdm)") from None
        members = tqdm(members, total=n, desc="ensemble", unit="road")
    for i, s in members:  # one C pipeline per member; the ensemble is the loop
        try:
            p = synthesize(psd_model, length=total, dx=dx, seed=int(s))
        except ValueError as exc:
            raise ValueError(f"psd_model: {exc}") from None
        r = dynamic_roughness(p, car, pav, **kw)
        zr[i] = r.zr[na:na + nw]
        force[i] = r.force[na:na + nw]
    flat = Profile(np.zeros(na + nw), dx)
    static = dynamic_roughness(flat, car, pav, **kw).zr[na:na + nw]
    t = np.arange(nw) * dx / v
    return EnsembleStatistics(t=t, x=t * v, zr=zr, force=force, static_zr=static, coupling=key,
                              speed=v, span=L, approach=na * dx, seeds=seeds)


@dataclass(frozen=True, eq=False)
class PiecewisePSD:
    """Segment-wise PSDs along a signal (see :func:`piecewise_psd`).

    Attributes
    ----------
    centers : ndarray
        Centre of each segment [m] (spatial) or [s] (temporal).
    edges : ndarray
        Segment boundaries, len(centers) + 1, same unit.
    freq : ndarray
        Frequency [cycles/m] (spatial) or [Hz] (temporal).
    G : ndarray, shape (len(centers), len(freq))
        One-sided PSD of each segment [unit^2 m] or [unit^2/Hz] (physics.md section 1).
    domain : str
        'spatial' or 'temporal'.
    """

    centers: np.ndarray
    edges: np.ndarray
    freq: np.ndarray
    G: np.ndarray
    domain: str

    def band_variance(self, lo, hi):
        """Variance of each segment in the band lo <= freq <= hi (trapezoidal rule) [unit^2]."""
        lo = nonnegative(lo, "lo")
        hi = scalar(hi, "hi")
        if not hi > lo:
            raise ValueError(f"hi must be > lo, got lo = {lo:g}, hi = {hi:g}")
        sel = (self.freq >= lo) & (self.freq <= hi)
        if np.count_nonzero(sel) < 2:
            raise ValueError(f"the band [{lo:g}, {hi:g}] holds fewer than 2 frequencies")
        from . import _core
        return _core._trapezoid(np.ascontiguousarray(self.freq[sel]),
                                np.ascontiguousarray(self.G[:, sel]))


def piecewise_psd(signal, *, dx=None, dt=None, window=None, which="zd", taper="hann",
                  nperseg=None, overlap=0.5):
    """PSDs of consecutive segments of a signal: the piecewise-stationary description the
    paper prescribes when z_r is not stationary.

    Parameters
    ----------
    signal : array_like, Profile or DynamicRoughness
        The signal; an array needs `dx` [m] (spatial PSD) or `dt` [s] (temporal PSD); a
        Profile or a DynamicRoughness (its `which` series) brings its own dx.
    dx, dt : float, optional
        Sample interval of an array [m] or [s] (exactly one of them).
    window : float, optional
        Length of each segment [m] or [s] (default: an eighth of the signal, at least
        16 samples). The last, shorter remainder is dropped.
    which : {'zd', 'zr', 'z0'}, optional
        The series of a DynamicRoughness (default 'zd').
    taper : {'hann', 'hamming', 'boxcar'}, optional
        Spectral window inside each segment (default 'hann').
    nperseg : int, optional
        Welch sub-segment length within a segment [samples] (default: the whole segment,
        a single tapered periodogram).
    overlap : float, optional
        Welch overlap within a segment (default 0.5).

    Returns
    -------
    PiecewisePSD

    Examples
    --------
    >>> import numpy as np, dynrough as dr
    >>> x = np.arange(4000) * 0.05
    >>> z = np.where(x < 100, 1.0, 3.0) * np.sin(2 * np.pi * x)  # amplitude triples at 100 m
    >>> pw = dr.piecewise_psd(z, dx=0.05, window=50.0)
    >>> pw.centers, np.round(pw.band_variance(0.8, 1.2) / pw.band_variance(0.8, 1.2)[0], 1)
    (array([ 25.,  75., 125., 175.]), array([1., 1., 9., 9.]))
    """
    from .roughness import DynamicRoughness
    from .spectrum import psd

    if isinstance(signal, DynamicRoughness):
        key = choice(which, "which", ("zd", "zr", "z0"))
        z, step, domain = getattr(signal, key), signal.dx, "spatial"
    elif isinstance(signal, Profile):
        z, step, domain = signal.z, signal.dx, "spatial"
    else:
        if (dx is None) == (dt is None):
            raise ValueError("give exactly one of dx [m] (spatial PSD) or dt [s] (temporal "
                             "PSD) for an array signal")
        z = as_array(signal, "signal", min_size=32)
        step = positive(dx if dx is not None else dt, "dx" if dx is not None else "dt",
                        "m" if dx is not None else "s")
        domain = "spatial" if dx is not None else "temporal"
    N = z.size
    if N < 32:
        raise ValueError(f"signal must have at least 32 samples (2 segments of 16), got {N}")
    taper = choice(taper, "taper", ("hann", "hamming", "boxcar"))
    unit = "m" if domain == "spatial" else "s"
    if window is None:
        ns = max(16, N // 8)
    else:
        w = positive(window, "window", unit)
        ratio = w / step
        if not 15.5 <= ratio < N + 0.5:         # also an infinite ratio
            raise ValueError(f"window must hold 16 to {N} samples of the signal's step "
                             f"{step:g} {unit} ({16 * step:.4g} to {N * step:.4g} {unit}), got "
                             f"{w:g} {unit}")
        ns = int(round(ratio))
    nseg_win = ns if nperseg is None else integer(nperseg, "nperseg", lo=8, hi=ns)
    nseg = N // ns
    specs = []
    for j in range(nseg):
        try:
            specs.append(psd(z[j * ns:(j + 1) * ns], dx=step, nperseg=nseg_win,
                             overlap=overlap, window=taper))
        except ValueError as exc:
            raise ValueError(f"signal, segment {j} ({j * ns * step:g} to "
                             f"{(j + 1) * ns * step:g} {unit}): {exc}") from None
    edges = np.arange(nseg + 1) * ns * step
    return PiecewisePSD(centers=0.5 * (edges[:-1] + edges[1:]), edges=edges, freq=specs[0].n,
                        G=np.vstack([s.G for s in specs]), domain=domain)

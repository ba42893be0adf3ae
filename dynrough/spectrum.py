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
import math
import os
import secrets
import warnings
from dataclasses import dataclass, field

import numpy as np

from . import _core, _limits
from ._core import DynroughError, DynroughWarning
from ._validate import as_array, choice, flag, integer, positive, scalar, show
from .profile import Profile, iter_chunks

__all__ = ["Spectrum", "Bands", "TwoSlope", "ISO8608", "TabulatedPSD", "PSDFit", "ISOGrade",
           "WelchState", "psd", "fit_psd", "iso8608_class", "synthesize"]

_WINDOWS = {"boxcar": 0, "hann": 1, "hamming": 2}
_DETREND = {"none": 0, "constant": 1, "linear": 2}
_FIT_TWO, _FIT_ONE, _FIT_FIXED = 0, 1, 2
_ST_SIZE, _ST_NONFINITE, _ST_RANGE = -3, -5, -10

#: ISO 8608 class values of G_d(0.1 cycle/m) [m^3] (w = 2): 16e-6 * 4**i, A..H.
ISO_CLASSES = "ABCDEFGH"
ISO_N0 = 0.1
ISO_RANGE = (0.011, 2.83)

# Costs measured on the 2-core development machine (benchmarks/bench_psd.py prints them):
#: one-thread Welch time per transformed sample [s] (nperseg 4096, linear detrend, Hann;
#: 2^23 samples at 50 % overlap in 28 ms is 1.7 ns; 2.5 ns keeps the estimate on the safe side
#: for other lengths, whose FFTs cost a little more per sample)
_PSD_SECONDS_PER_SAMPLE = 2.5e-9
#: transformed samples from which splitting the segments over the cores pays: nperseg 1024,
#: best of 25, 1 vs 2 threads: 2^17 0.19 vs 0.19 ms (1.00x), 2^18 0.38 vs 0.29 ms (1.31x),
#: measured at a load of 5 on the 2 cores (below 2^18 the threads get fewer than 8 blocks of
#: 32 segments and their start-up is what a second core saves)
_THREADS_MIN_WORK = 2 ** 18
#: synthesis time per output sample [s] (2^23 samples in ~0.2 s)
_SYNTH_SECONDS_PER_SAMPLE = 3e-8
#: transformed samples below which a single-record psd skips the limits check: at most
#: ~2 ms of work and a few hundred KiB, below any sensible limit (the check would cost a
#: tenth of a short call)
_UNCHECKED_WORK = 2 ** 20
_F64 = np.dtype(np.float64)
_welch = _core._welch
#: frequency grids k/(nperseg dx) by (nperseg, dx): read-only, so spectra of equal settings
#: share one (a survey of short segments then makes one array per call, not two)
_FREQS = {}


def _iso_value(i):
    return 16e-6 * 4.0 ** i


def _ncpu():
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


_NCPU = _ncpu()


def _threads(threads, work):
    """The thread count: the caller's 1..64, or the documented default -- one thread below
    _THREADS_MIN_WORK transformed samples, else the CPUs not busy with other work (the
    CPUs of the process less the 1-minute load average, this process counted as one; the
    rule of the vehicle kernels): on a busy machine a second thread waits for a core and
    the call ends when its slowest block does (measured: 2 threads 2.0x slower than 1 at
    a load of 5 on the 2 cores)."""
    if threads is not None:
        return integer(threads, "threads", lo=1, hi=64)
    if work < _THREADS_MIN_WORK or _NCPU == 1:
        return 1
    try:
        busy = int(os.getloadavg()[0] + 0.5) - 1
    except (AttributeError, OSError):
        busy = 0
    return max(1, min(_NCPU, 64, _NCPU - busy))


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


def _finite_at_speed(f, G, v):
    """(f, G) of a spectrum converted at speed v, refused if a value left the double range."""
    if not (np.all(np.isfinite(f)) and np.all(np.isfinite(G))):
        raise ValueError(f"speed = {v:g} m/s takes the spectrum's frequencies or densities "
                         f"beyond the range of double precision")
    return f, G


def _bands(n, G, fraction):
    c, lo, hi, mean, count = _core._band_average(n, G, fraction)
    keep = count > 0
    return Bands(c[keep], lo[keep], hi[keep], mean[keep], count[keep].astype(np.int64), fraction)


@dataclass(frozen=True, eq=False, slots=True)   # slots: small, for surveys of many segments
class Spectrum:
    """A one-sided spatial PSD estimate of a road profile.

    Unpacks as ``n, G = spectrum``.

    Attributes
    ----------
    n : ndarray
        Spatial frequencies k/(nperseg dx), k = 0..nperseg/2 [cycles/m].
    G : ndarray
        One-sided spatial PSD [m^3]: ``var z ≈ sum(G) * dn``. For a 2-D input (one
        record per row) ``G`` has one row per record.
    dx : float
        Sample interval of the profile [m].
    nperseg, noverlap : int
        Segment length and overlap actually used [samples].
    window, detrend, method : str
        The settings used.
    nsegments : int
        Number of segments averaged (1 for the periodogram; per row for a 2-D input).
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
        rows = f"{self.G.shape[0]} records, " if self.G.ndim == 2 else ""
        return (f"Spectrum({self.method}, {rows}{self.n.size} bins to {self.n[-1]:.4g} cycles/m, "
                f"dn={self.dn:.4g} cycles/m, {self.window}, {self.detrend} detrend, "
                f"{self.nsegments} segment(s))")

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
        return _finite_at_speed(self.n * v, self.G / v, v)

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
        return _finite_at_speed(2.0 * np.pi * self.n * v, self.G / (2.0 * np.pi * v), v)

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
        if self.G.ndim != 1:
            raise ValueError("bands() takes a spectrum of one record; index the rows of a 2-D "
                             "spectrum's G and band each one")
        return _bands(self.n, self.G, integer(fraction, "fraction", lo=1, hi=24))

    def variance(self):
        """Variance of the profile carried by the estimate [m^2]: sum(G) dn (one value per
        record for a 2-D spectrum).

        For the boxcar periodogram of a mean-free profile this is exactly the
        mean square of the samples (Parseval)."""
        v = np.sum(self.G, axis=-1) * self.dn
        return float(v) if np.ndim(v) == 0 else v


# A Spectrum without the dataclass machinery, for short calls: the slots' own setters
# (a frozen dataclass's object.__setattr__ path costs ~0.1 us a field).
_new = object.__new__
(_s_n, _s_G, _s_dx, _s_nperseg, _s_noverlap, _s_window, _s_detrend, _s_method,
 _s_nsegments) = (Spectrum.__dict__[k].__set__ for k in (
     "n", "G", "dx", "nperseg", "noverlap", "window", "detrend", "method", "nsegments"))


def _new_spectrum(n, G, dx, nperseg, noverlap, window, detrend, method, nsegments):
    self = _new(Spectrum)
    _s_n(self, n)
    _s_G(self, G)
    _s_dx(self, dx)
    _s_nperseg(self, nperseg)
    _s_noverlap(self, noverlap)
    _s_window(self, window)
    _s_detrend(self, detrend)
    _s_method(self, method)
    _s_nsegments(self, nsegments)
    return self


def _is_chunked(obj):
    """An iterable of Profile chunks (a list/tuple of Profiles, or an iterator/generator),
    as opposed to an array-like of numbers."""
    if isinstance(obj, (list, tuple)):
        return len(obj) > 0 and isinstance(obj[0], Profile)
    if isinstance(obj, (str, bytes, np.ndarray)) or hasattr(obj, "__array__"):
        return False
    return hasattr(obj, "__next__") or (hasattr(obj, "__iter__") and not hasattr(obj, "__len__"))


def _key(value, name, table):
    if isinstance(value, str) and value in table:
        return value
    return choice(value, name, tuple(table))


def _welch_settings(n, nperseg, overlap, wkey, method, name="nperseg"):
    """(nperseg, noverlap) for a record of n samples."""
    if method == "periodogram":
        if n > 2 ** 31 - 1:
            raise ValueError(f"profile has {n} samples; the periodogram takes at most 2**31 - 1")
        return n, 0
    if nperseg is None:
        L = auto_nperseg(n)
    else:
        if type(nperseg) is int and 2 <= nperseg < 2 ** 31:
            L = nperseg
        else:
            L = integer(nperseg, name, lo=2, hi=2 ** 31 - 1)
        if L > n:
            warnings.warn(f"nperseg = {L} is larger than the profile's {n} samples; using "
                          f"nperseg = {n} (one segment)", DynroughWarning, stacklevel=3)
            L = n
    if type(overlap) is float and 0.0 <= overlap < 1.0:
        ov = overlap
    else:
        ov = scalar(overlap, "overlap", lo=0.0, hi=1.0, hi_open=True)
    return L, int(math.floor(ov * L))


def _welch_check(rows, n, L, nov, nthreads, what="the Welch PSD"):
    """Bounded work: refuse before allocating (memory: the output, the block sums and the
    per-thread buffers; time: transformed samples times the measured cost)."""
    nseg = (n - nov) // (L - nov) if n >= L else 0
    work = float(rows) * nseg * L
    nb = L // 2 + 1
    memory = 8.0 * (rows + 3) * nb + nthreads * (8.0 * L + 16.0 * nb) + 8.0 * nb * nseg / 32
    seconds = work * _PSD_SECONDS_PER_SAMPLE
    lim = _limits.get_limits()
    if memory > lim.max_memory or seconds > lim.max_seconds or rows * nb > lim.max_samples:
        _limits.check(f"{what} of {rows * n:.3g} samples ({rows * nseg:.3g} segments of {L})",
                      arg="nperseg/overlap" if nseg * L > 4 * rows * n else "profile",
                      memory=memory, seconds=seconds, samples=rows * nb,
                      hint="a larger overlap step (lower overlap) or a shorter record")
    return work


def _psd_error(exc, z, name):
    """A friendly ValueError for a C status of the Welch kernels."""
    st = getattr(exc, "status", None)
    if st == _ST_NONFINITE:
        a = np.asarray(z)
        bad = int(np.count_nonzero(~np.isfinite(a)))
        return ValueError(f"{name} contains {bad} NaN or Inf value(s); all elevations must be "
                          "finite")
    if st == _ST_RANGE:
        a = np.asarray(z)
        return ValueError(f"{name}: elevations as large as {float(np.max(np.abs(a))):.3g} m make "
                          "the PSD overflow double precision (finite input, infinite spectrum); "
                          "give elevations in metres, well below 1e150 m in magnitude")
    return exc


def psd(profile, *, dx=None, nperseg=None, overlap=0.5, window=None, detrend="linear",
        method="welch", threads=None):
    """One-sided spatial PSD of a road profile: Welch's method or the periodogram.

    Equal to ``scipy.signal.welch(z, fs=1/dx, window=window, nperseg=nperseg,
    noverlap=int(overlap * nperseg), detrend=detrend, scaling='density')`` (and, for
    ``method='periodogram'``, to ``scipy.signal.periodogram``) to rounding.

    Parameters
    ----------
    profile : Profile, array_like or iterable of Profile
        The profile; an array of elevations [m] needs `dx`. A 2-D array is many records
        of equal length, one per row: one spectrum per row in one call. An iterable of
        consecutive Profile chunks (see :func:`dynrough.profile.iter_chunks`) is
        streamed: Welch segments span the seams and the result equals the whole-array
        call exactly, with memory bounded by one chunk plus `nperseg`.
    dx : float, optional
        Sample interval [m] > 0, only for an array (a Profile has its own).
    nperseg : int, optional
        Welch segment length [samples], >= 2. Default: :func:`auto_nperseg` of the record
        length (the largest power of two <= N/2, 256..4096, at most N), or 4096 for chunks
        (whose total length is not known in advance). A value larger than the record
        warns and uses the record length (one segment); ``Spectrum.nperseg`` records the
        length used. Ignored by the periodogram.
    overlap : float, optional
        Fraction of a segment shared with the next, in [0, 1) (default 0.5);
        noverlap = floor(overlap * nperseg) samples. Ignored by the periodogram.
    window : {'hann', 'hamming', 'boxcar'}, optional
        Periodic window (scipy's ``get_window``). Default 'hann' for Welch and
        'boxcar' for the periodogram, as in scipy.
    detrend : {'linear', 'constant', 'none'}, optional
        Removed from each segment before windowing. Default 'linear': a road's grade and,
        to first order, its vertical curves are not roughness, and a constant detrend
        leaks their power into the low bins (a 2 % grade biases a fit by 10 %).
    method : {'welch', 'periodogram'}, optional
        'periodogram' is one segment of the whole profile.
    threads : int, optional
        Threads for the segments (one record) or the rows (2-D), 1..64; the result is
        bit-identical for every count. Default: one below 2**18 transformed samples (the
        thread start-up would cost more than a core saves), else the CPUs not busy with
        other work -- the process's CPUs less the 1-minute load average, this process
        counted as one, at least one (a busy machine, e.g. a Dask worker already running
        a task per core, gets one thread).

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
    >>> many = dr.psd(np.vstack([z[:400], z[400:800]]), dx=0.1, nperseg=200)  # one per row
    >>> many.G.shape
    (2, 101)
    """
    # The common cases take a short path (a 400-sample call is a few microseconds, so every
    # attribute lookup shows): a Profile, or a float64 NumPy array (the C side copies it only
    # if it is not contiguous).
    if type(profile) is not np.ndarray and isinstance(profile, Profile):
        if dx is not None:
            raise ValueError("dx must not be given with a Profile (the Profile carries its own dx)")
        z, dx = profile.z, profile.dx
    else:
        if type(profile) is np.ndarray and profile.dtype is _F64 and 1 <= profile.ndim <= 2:
            z = profile   # no copy, no pass: NaN/Inf are found by the C core's segment sums
        elif _is_chunked(profile):
            return _psd_chunks(profile, dx, nperseg, overlap, window, detrend, method, threads)
        else:
            z = as_array(profile, "profile", ndim=None, min_size=2, finite=False)
            if z.ndim not in (1, 2):
                raise ValueError("profile must be 1-dimensional (one record) or 2-dimensional "
                                 f"(one record per row), got shape {z.shape}")
        if dx is None:
            raise ValueError("dx [m] is required when profile is an array rather than a Profile")
        if not (type(dx) is float and 0.0 < dx < math.inf):
            dx = positive(dx, "dx", "m")
    if type(method) is str and method == "welch":
        mkey = "welch"
        wkey = "hann" if window is None else _key(window, "window", _WINDOWS)
    else:
        mkey = choice(method, "method", ("welch", "periodogram"))
        wkey = ("hann" if mkey == "welch" else "boxcar") if window is None else _key(
            window, "window", _WINDOWS)
    dkey = "linear" if type(detrend) is str and detrend == "linear" else _key(
        detrend, "detrend", _DETREND)
    if z.ndim == 1:
        n, rows = z.size, 1
    else:
        rows, n = z.shape
    if n < 2 or rows < 1:
        raise ValueError(f"profile must have at least 2 samples per record, got shape {z.shape}")
    if (mkey == "welch" and type(nperseg) is int and 2 <= nperseg <= n
            and type(overlap) is float and overlap == 0.5):
        L, nov = nperseg, nperseg // 2          # the common explicit call, checked
    else:
        L, nov = _welch_settings(n, nperseg, overlap, wkey, mkey)
    step = L - nov
    work = rows * ((n - nov) // step) * L
    if work > _UNCHECKED_WORK or rows > 1:
        _welch_check(rows, n, L, nov, 1 if threads == 1 else min(_NCPU, 64))
    nthreads = 1 if (threads is None and work < _THREADS_MIN_WORK) else _threads(threads, work)
    key = (L, dx)
    f = _FREQS.get(key)
    try:
        f2, G, nseg, const = _welch(z, dx, L, nov, _WINDOWS[wkey], _DETREND[dkey], nthreads,
                                    f is None)
    except DynroughError as exc:
        raise _psd_error(exc, z, "profile") from None
    if f is None:
        if len(_FREQS) >= 64:
            _FREQS.clear()
        f = _FREQS[key] = f2
    if const >= 0:
        row = z if z.ndim == 1 else z[const]
        where = f"row {const} of profile" if z.ndim == 2 else "profile"
        raise ValueError(f"{where} is constant (all {n} elevations equal {row[0]:g} m): it has "
                         "no roughness spectrum")
    return _new_spectrum(f, G, dx, L, nov, wkey, dkey, mkey, nseg)


class WelchState:
    """A Welch PSD of one record fed in consecutive chunks (the streaming form of :func:`psd`).

    The state holds at most `nperseg` samples plus the running sums, whatever the
    record's length; it is ordinary data (three NumPy arrays and the settings), so it can
    be pickled, handed to another process (a Dask task) and resumed. The spectrum equals
    ``psd`` of the whole record bit for bit, seams included.

    Parameters
    ----------
    dx : float
        Sample interval [m] > 0.
    nperseg : int, optional
        Segment length [samples], >= 2 (default 4096).
    overlap, window, detrend : optional
        As for :func:`psd` (defaults 0.5, 'hann', 'linear').
    threads : int, optional
        As for :func:`psd`, per chunk.

    Examples
    --------
    >>> import numpy as np, dynrough as dr
    >>> z = np.cumsum(np.random.default_rng(0).standard_normal(10000)) * 1e-3
    >>> st = dr.WelchState(dx=0.1, nperseg=1024)
    >>> for part in np.array_split(z, 7):
    ...     st.update(part)
    >>> bool(np.array_equal(st.spectrum().G, dr.psd(z, dx=0.1, nperseg=1024).G))
    True
    """

    def __init__(self, dx, *, nperseg=4096, overlap=0.5, window="hann", detrend="linear",
                 threads=None):
        self.dx = positive(dx, "dx", "m")
        self.nperseg = integer(nperseg, "nperseg", lo=2, hi=2 ** 31 - 1)
        ov = scalar(overlap, "overlap", lo=0.0, hi=1.0, hi_open=True)
        self.noverlap = int(math.floor(ov * self.nperseg))
        self.window = _key(window, "window", _WINDOWS)
        self.detrend = _key(detrend, "detrend", _DETREND)
        self.threads = None if threads is None else integer(threads, "threads", lo=1, hi=64)
        _limits.check(f"a Welch state of nperseg {self.nperseg}", arg="nperseg",
                      memory=8.0 * (self.nperseg + 2 * (self.nperseg // 2 + 1)),
                      samples=self.nperseg)
        self.carry = np.zeros(self.nperseg)
        self.acc = np.zeros(2 * (self.nperseg // 2 + 1))   # complete blocks, open block
        self.meta = np.zeros(5)    # segments, held samples, samples seen, varied, first sample
        self.x_next = None         # station expected of the next Profile chunk [m]

    def __repr__(self):
        return (f"WelchState(dx={self.dx:g} m, nperseg={self.nperseg}, {self.samples} samples, "
                f"{self.nsegments} segment(s))")

    @property
    def nsegments(self):
        """Complete segments accumulated so far."""
        return int(self.meta[0])

    @property
    def samples(self):
        """Samples fed so far."""
        return int(self.meta[2])

    def _args(self):
        return (self.carry, self.acc, self.meta, self.nperseg, self.noverlap,
                _WINDOWS[self.window], _DETREND[self.detrend], self.dx)

    def update(self, chunk):
        """Feed the next chunk: a Profile (its dx must match and its x0 continue the
        previous chunk's stations) or a 1-D array of elevations [m]."""
        if isinstance(chunk, Profile):
            if abs(chunk.dx - self.dx) > 1e-12 * self.dx:
                raise ValueError(f"chunk has dx = {chunk.dx:.17g} m, the state {self.dx:.17g} m; "
                                 "chunks of one record share dx")
            if self.x_next is not None and abs(chunk.x0 - self.x_next) > (
                    1e-6 * self.dx + 1e-15 * abs(self.x_next)):
                raise ValueError(f"chunk starts at x0 = {chunk.x0:.12g} m, but the previous chunk "
                                 f"ends so that the next sample is at {self.x_next:.12g} m; "
                                 "chunks must be consecutive, without gap or overlap")
            z = chunk.z
            self.x_next = chunk.x0 + z.size * chunk.dx
        else:
            z = as_array(chunk, "chunk", min_size=0, finite=False)
            self.x_next = None
        step = self.nperseg - self.noverlap
        work = float(z.size + self.nperseg) / step * self.nperseg
        nthreads = _threads(self.threads, work)
        _limits.check(f"a Welch update of {z.size:.3g} samples", arg="chunk",
                      memory=nthreads * (8.0 * self.nperseg + 16.0 * (self.nperseg // 2 + 1))
                      + 16.0 * self.nperseg, seconds=work * _PSD_SECONDS_PER_SAMPLE)
        try:
            _core._welch_update(*self._args(), z, nthreads)
        except DynroughError as exc:
            raise _psd_error(exc, z, "chunk") from None

    def spectrum(self):
        """The Spectrum of everything fed so far (more chunks may follow)."""
        if self.nsegments == 0:
            raise ValueError(f"the record so far has {self.samples} samples, fewer than "
                             f"nperseg = {self.nperseg}: no complete segment to average "
                             "(feed more, or use a smaller nperseg)")
        if self.meta[3] == 0.0:
            raise ValueError(f"profile is constant (all {self.samples} elevations equal "
                             f"{self.meta[4]:g} m): it has no roughness spectrum")
        try:
            f, G, nseg = _core._welch_finish(*self._args())
        except DynroughError as exc:
            raise _psd_error(exc, self.carry[:int(self.meta[1])], "profile") from None
        f.setflags(write=False)
        G.setflags(write=False)
        return _new_spectrum(f, G, self.dx, self.nperseg, self.noverlap, self.window,
                             self.detrend, "welch", nseg)


def _psd_chunks(chunks, dx, nperseg, overlap, window, detrend, method, threads):
    if dx is not None:
        raise ValueError("dx must not be given with Profile chunks (each carries its own dx)")
    if choice(method, "method", ("welch", "periodogram")) != "welch":
        raise ValueError("method='periodogram' needs the whole record at once; streamed chunks "
                         "take method='welch'")
    st = None
    for chunk in iter_chunks(chunks, "profile"):
        if st is None:
            st = WelchState(chunk.dx, nperseg=4096 if nperseg is None else nperseg,
                            overlap=overlap, window="hann" if window is None else window,
                            detrend=detrend, threads=threads)
        st.update(chunk)
    return st.spectrum()


# --------------------------------------------------------------------------
# models
# --------------------------------------------------------------------------

def _evaluate_error(exc, n):
    """A model's DR_ERR_RANGE as a ValueError naming n (other statuses unchanged)."""
    if exc.status != _ST_RANGE:
        return exc
    pos = n[n > 0]
    return ValueError(f"n: the PSD overflows double precision at some of the frequencies "
                      f"given ({np.min(pos):.3g} to {np.max(pos):.3g} cycles/m; a power law "
                      f"grows without bound towards n = 0, where G is defined as 0)")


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
        try:
            G = _core._two_slope(n.ravel(), self.Gq_n0, self.n0, self.w1, self.w2)
        except DynroughError as exc:
            raise _evaluate_error(exc, n) from None
        return G.reshape(n.shape)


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
        key = self.cls.upper() if isinstance(self.cls, str) else None
        if key not in tuple(ISO_CLASSES):
            raise ValueError(f"cls must be one of 'A'..'H', got {show(self.cls)}")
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
        object.__setattr__(self, "extrapolate", flag(self.extrapolate, "extrapolate"))

    def evaluate(self, n):
        """G_d(n) [m^3] at n >= 0 [cycles/m]."""
        q = _freqs(n)
        try:
            G = _core._loglog_interp(self.n, self.G, q.ravel(), self.extrapolate)
        except DynroughError as exc:
            raise _evaluate_error(exc, q) from None
        return G.reshape(q.shape)


# --------------------------------------------------------------------------
# fits
# --------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class PSDFit:
    """A fit of the two-slope law (paper eq. 1) to a Welch estimate.

    Attributes
    ----------
    Gq_n0 : float
        Fitted PSD at n0 [m^3].
    w1, w2 : float
        Fitted (or fixed) waviness below / above n0.
    n0 : float
        Reference frequency [cycles/m].
    n_range : tuple of float
        The band fitted: the lowest and highest bin frequency used [cycles/m].
    r2 : float
        Coefficient of determination of ln(band mean of G) against ln(band mean of the
        fitted law's expected estimate), over the non-empty bands.
    nbands : int
        Number of 1/fraction-octave bands holding the bins fitted.
    fraction : int
        Bands per octave (each band weighs the same in the fit).
    fixed_w : float or None
        The imposed w when the slopes were fixed, else None.
    nbins : int
        Number of PSD bins fitted.
    band_rule : str
        How the band was chosen (the default rule, or "n_range given").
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
    nbins: int = None
    band_rule: str = ""

    @property
    def model(self):
        """The fitted law as a TwoSlope."""
        return TwoSlope(self.Gq_n0, self.w1, self.w2, n0=self.n0)

    def evaluate(self, n):
        """Fitted G_d(n) [m^3] at n >= 0 [cycles/m]."""
        return self.model.evaluate(n)

    def __str__(self):
        how = f"w fixed at {self.fixed_w:g}" if self.fixed_w is not None else "free slopes"
        rule = f" [{self.band_rule}]" if self.band_rule else ""
        bins = f"{self.nbins} bins in " if self.nbins is not None else ""
        return (f"Gq({self.n0:g}) = {self.Gq_n0:.4g} m^3, w1 = {self.w1:.3f}, w2 = {self.w2:.3f} "
                f"({how}; {bins}{self.nbands} 1/{self.fraction}-octave bands, band "
                f"{self.n_range[0]:.4g}..{self.n_range[1]:.4g} cycles/m{rule}, r2 = {self.r2:.3f})")


def auto_nperseg(n):
    """Default Welch segment length for a profile of `n` samples: the largest power of two
    <= n/2 (so that at least three 50 %-overlapping segments are averaged), capped at 4096
    and at least 256 (never more than `n`)."""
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


#: Bins below this index are not fitted by default: the window's main lobe and the
#: detrend's notch at DC.  With Hann and a linear detrend the fit's smoothing model
#: matches the exact expectation of the estimate to 0.1 % from k = 6 for slopes w <= 3
#: (0.3 % for 3.5); a constant or no detrend leaves the leakage of the record's
#: low-frequency content (2 % at k = 6 for w = 3), other windows leak more: from k = 16.
_KMIN_LINEAR_HANN, _KMIN_OTHER = 6, 16
#: An end band of the default fit band is dropped when its mean departs from the
#: fitted law by more than this fraction (or 3 of its standard errors, if more).
_CONTENT_TOL = 0.15


def _fit_bins(spec, n0, n_range, fraction, iso=False):
    """Bin index range [i0, i1] to fit, and the rule that chose it."""
    if not isinstance(spec, Spectrum):
        raise ValueError(f"spec must be a Spectrum from dr.psd, got {type(spec).__name__}")
    if spec.G.ndim != 1:
        raise ValueError("the fit takes a spectrum of one record; fit the rows of a 2-D "
                         "spectrum one by one")
    if spec.n.shape != spec.G.shape or not (np.all(np.isfinite(spec.G)) and
                                             np.min(spec.G) >= 0.0):
        raise ValueError(f"spec must hold finite G >= 0 [m^3] on its n grid (a Spectrum from "
                         f"dr.psd), got {spec.G.size} G values on {spec.n.size} frequencies, "
                         f"{int(np.count_nonzero(~(spec.G >= 0)))} negative or NaN, "
                         f"{int(np.count_nonzero(np.isinf(spec.G)))} infinite")
    nb = spec.n.size
    dn = spec.dn
    kmin = _KMIN_LINEAR_HANN if (spec.window == "hann" and spec.detrend == "linear") else _KMIN_OTHER
    i0, i1 = kmin, nb - 2          # not the Nyquist bin (or, odd nperseg, the last)
    resolved = f"bins k >= {kmin} of dn, below the last"
    if n_range is not None:
        try:
            lo, hi = n_range
        except (TypeError, ValueError):
            raise ValueError(f"n_range must be a pair (n_min, n_max) [cycles/m], "
                             f"got {show(n_range)}") from None
        lo = positive(lo, "n_range[0]", "cycles/m")
        hi = positive(hi, "n_range[1]", "cycles/m")
        if hi <= lo:
            raise ValueError(f"n_range must have n_min < n_max, got ({lo:g}, {hi:g})")
        rule = f"n_range {lo:.4g}..{hi:.4g} cycles/m given, {resolved}"
    elif iso:
        lo, hi = ISO_RANGE
        rule = f"ISO 8608 0.011..2.83 cycles/m, {resolved}"
    else:
        lo, hi = None, None
        rule = resolved
    if lo is not None:
        i0 = max(i0, int(math.ceil(lo / dn * (1 - 1e-12))))
        i1 = min(i1, int(math.floor(hi / dn * (1 + 1e-12))))
    if i1 - i0 + 1 < 3:
        raise ValueError(
            f"the spectrum resolves too little of the fit band: {max(0, i1 - i0 + 1)} bin(s) "
            f"from bin {i0} ({i0 * dn:.4g} cycles/m; the first {kmin} bins carry the window's "
            f"leakage) to {min(i1, nb - 2) * dn:.4g} cycles/m (bins every {dn:.4g} cycles/m); "
            "use a longer nperseg or profile, or a wider n_range")
    if n_range is not None:
        return i0, i1, rule
    keff, bc = _core._welch_dof(spec.nperseg, spec.noverlap, _WINDOWS[spec.window],
                                max(1, spec.nsegments))
    try:
        first, last = _core._psd_content(spec.n[i0:i1 + 1], spec.G[i0:i1 + 1], dn,
                                         _WINDOWS[spec.window], integer(fraction, "fraction",
                                                                        lo=1, hi=24),
                                         n0, keff, bc, _CONTENT_TOL)
    except DynroughError as exc:
        if getattr(exc, "status", None) == _ST_SIZE:
            raise ValueError("the spectrum has no band with content in the fit range "
                             f"{i0 * dn:.4g}..{i1 * dn:.4g} cycles/m") from None
        raise
    return i0 + first, i0 + last, rule + ", content detected"


def _fit(spec, i0, i1, n0, mode, wfix, fraction, rule):
    n, G = spec.n[i0:i1 + 1], spec.G[i0:i1 + 1]
    if mode == _FIT_TWO:
        below, above = int(np.sum(n < n0)), int(np.sum(n > n0))
        if n.size < 3 or below < 1 or above < 1:
            raise ValueError(
                f"the band {n[0]:.4g}..{n[-1]:.4g} cycles/m ({rule}) holds {n.size} bin(s), "
                f"{below} below and {above} above n0 = {n0:g}: a two-slope fit needs bins on "
                "both sides of n0 (choose n0 inside the band, give n_range, or fix w)")
    elif n.size < 2:
        raise ValueError(f"the band {n[0]:.4g}..{n[-1]:.4g} cycles/m ({rule}) holds {n.size} "
                         "bin; a fit needs at least 2")
    if not np.any(G > 0):
        raise ValueError(f"the spectrum is zero in the band {n[0]:.4g}..{n[-1]:.4g} cycles/m: "
                         "nothing to fit")
    try:
        G0, w1, w2, r2, nbands, _ = _core._psd_fit(n, G, spec.dn, _WINDOWS[spec.window],
                                                   fraction, n0, mode, wfix)
    except DynroughError as exc:
        if mode != _FIT_FIXED:
            raise
        raise ValueError(f"w = {wfix:g}: the fit of Gq(n0) with the slopes fixed there failed "
                         f"({exc}); road PSD slopes lie near 2") from None
    return PSDFit(G0, w1, w2, n0, (float(n[0]), float(n[-1])), r2, int(nbands), fraction,
                  wfix if mode == _FIT_FIXED else None, int(n.size), rule)


def fit_psd(spec, *, n0=1.0, w=None, n_range=None, fraction=3):
    """Fit the two-slope law (paper eq. 1) to a Welch estimate.

    The law is compared with the estimate bin by bin, through the estimate's expectation
    (the Hann window's smoothing of the law, modelled), by the gamma quasi-likelihood
    (no bias from the log of an average of few segments); each 1/`fraction`-octave band
    weighs the same, so the many high-frequency bins do not dominate (as ISO 8608's band
    fits intend, without their bias: a power law averaged over a band is not the law at
    the band centre). See ``dr_psd_fit`` in ``csrc/include/dynrough.h``.

    Parameters
    ----------
    spec : Spectrum
        A PSD estimate of one record from :func:`psd`.
    n0 : float, optional
        Reference frequency [cycles/m] > 0; default 1 (the paper's). ISO 8608 uses 0.1.
    w : float, optional
        None (default): fit Gq(n0), w1 and w2 (the law is continuous at n0). A number:
        both slopes fixed at `w`, only Gq(n0) fitted (``n0=0.1, w=2`` is ISO 8608).
    n_range : (float, float), optional
        Fit the bins with n_min <= n <= n_max [cycles/m] that the estimate resolves (the
        rule below, without the content detection). Default: where the spectrum is
        resolved and has content -- from bin 6 (Hann, linear detrend; bin 16 otherwise:
        the first bins carry the window's leakage and the detrend's notch) to the bin
        below the last, then narrowed to the road's content: bands that are empty
        or behind a cliff (an empty band seen through the window's leakage, a synthesis
        band edge) are dropped, and end bands departing from the fitted law by more than
        15 % or 3 standard errors (an anti-alias roll-off, a noise floor, the leakage of a
        vertical curve) are trimmed. ``PSDFit.n_range`` and ``band_rule`` state the band.
    fraction : int, optional
        Bands per octave for the weights (default 3, third-octave).

    Returns
    -------
    PSDFit

    Examples
    --------
    >>> import dynrough as dr
    >>> p = dr.synthesize(dr.TwoSlope(1e-6, 2.5, 1.5), length=2000.0, dx=0.05, seed=3)
    >>> fit = dr.fit_psd(dr.psd(p), n0=1.0)
    >>> round(fit.w1, 2), round(fit.w2, 2), round(fit.Gq_n0 * 1e6, 2)
    (2.5, 1.5, 1.0)
    """
    n0 = positive(n0, "n0", "cycles/m")
    fraction = integer(fraction, "fraction", lo=1, hi=24)
    i0, i1, rule = _fit_bins(spec, n0, n_range, fraction)
    if w is None:
        return _fit(spec, i0, i1, n0, _FIT_TWO, 0.0, fraction, rule)
    return _fit(spec, i0, i1, n0, _FIT_FIXED, scalar(w, "w"), fraction, rule)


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
        A fit with one free slope w (w1 = w2) over the same bins: a w far from 2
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
        lo, hi = self.fit.n_range
        return (f"ISO 8608 class {self.cls}: Gd(0.1) = {_micro(self.Gd_n0)}e-6 m^3 "
                f"(class value {_micro(self.class_value)}e-6, bounds {_micro(self.lower)}..{up}e-6 m^3; "
                f"w = 2 fit over {lo:.3g}..{hi:.3g} cycles/m, {self.fit.nbands} bands, "
                f"r2 = {self.fit.r2:.3f}); "
                f"free-w fit: w = {self.free_fit.w1:.2f}, Gd(0.1) = {_micro(self.free_fit.Gq_n0)}e-6 m^3, "
                f"r2 = {self.free_fit.r2:.3f}")


def _micro(v):
    x = v * 1e6
    return f"{x:.4g}" if x < 1000 else f"{x:.0f}"


def iso8608_class(profile, *, dx=None, n_range=None, fraction=3, **psd_kw):
    """ISO 8608 class A..H from G_d(0.1) fitted with w = 2.

    Parameters
    ----------
    profile : Profile, array_like, iterable of Profile chunks, or Spectrum
        The road; an array of elevations [m] needs `dx`.
    dx : float, optional
        Sample interval [m] for an array.
    n_range : (float, float), optional
        Bins fitted [cycles/m], as for :func:`fit_psd`. Default: ISO's classification band
        0.011..2.83 cycles/m where the spectrum resolves it and has content (the rule of
        :func:`fit_psd`: from bin 6, not the last bin, empty and departing end bands
        dropped).
    fraction : int, optional
        Bands per octave for the weights (default 3).
    **psd_kw
        Settings for :func:`psd` (nperseg, overlap, window, detrend, method, threads)
        when `profile` is not a Spectrum; psd's defaults (linear detrend, ``auto_nperseg``).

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
    spec = _as_spectrum(profile, dx, **psd_kw)
    fraction = integer(fraction, "fraction", lo=1, hi=24)
    i0, i1, rule = _fit_bins(spec, ISO_N0, n_range, fraction, iso=True)
    fit = _fit(spec, i0, i1, ISO_N0, _FIT_FIXED, 2.0, fraction, rule)
    free = _fit(spec, i0, i1, ISO_N0, _FIT_ONE, 0.0, fraction, rule)
    G0 = fit.Gq_n0
    # class i holds [8e-6 * 4**i, 32e-6 * 4**i): i = round(log4(G0 / 16e-6)), clamped to A..H
    i = int(np.clip(np.floor(np.log(G0 / 16e-6) / np.log(4.0) + 0.5), 0, 7))
    c = ISO8608(ISO_CLASSES[i])
    return ISOGrade(c.cls, G0, c.Gd_n0, c.lower, c.upper, fit, free)


# --------------------------------------------------------------------------
# synthesis
# --------------------------------------------------------------------------

def _model_of(model, name="model"):
    if isinstance(model, (TwoSlope, ISO8608, TabulatedPSD)):
        return model
    if isinstance(model, PSDFit):
        return model.model
    if isinstance(model, tuple) and len(model) == 2:
        try:
            return TabulatedPSD(*model)
        except ValueError as exc:
            raise ValueError(f"{name}: {exc}") from None
    raise ValueError(f"{name} must be an ISO8608, TwoSlope, PSDFit, TabulatedPSD or an (n, G) "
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
    ratio = length / dx
    if not ratio < 2.0 ** 31:        # also an infinite ratio (round() of it would overflow)
        raise ValueError(f"length/dx must give at most 2**31 - 1 samples, got {ratio:.3g} "
                         f"(length = {length:g} m, dx = {dx:g} m)")
    steps = round(ratio)
    if steps < 1:
        raise ValueError(f"length = {length:g} m is shorter than dx = {dx:g} m: a profile needs at "
                         "least 2 samples, i.e. length >= dx (N = round(length/dx) + 1)")
    N = int(steps) + 1
    if N > 2**31 - 1:
        raise ValueError(f"length/dx must give at most 2**31 - 1 samples, got {N} "
                         f"(length = {length:g} m, dx = {dx:g} m)")
    tabulated = not isinstance(m, (TwoSlope, ISO8608))
    # the profile, the FFT's real input and its N/2 + 1 complex outputs (+ n and G for a table)
    _limits.check(f"a synthesised profile of {N:.3g} samples", arg="length/dx", samples=N,
                  memory=24.0 * N + (8.0 * N if tabulated else 0.0),
                  seconds=N * _SYNTH_SECONDS_PER_SAMPLE, hint="a larger dx or a shorter length")
    x0 = scalar(x0, "x0", unit="m")
    if seed is None:
        seed = secrets.randbits(64)
    seed = integer(seed, "seed", lo=0, hi=2**64 - 1)
    lo, hi = 0.0, np.inf
    if n_range is not None:
        try:
            lo, hi = n_range
        except (TypeError, ValueError):
            raise ValueError(f"n_range must be a pair (n_min, n_max) [cycles/m], "
                             f"got {show(n_range)}") from None
        lo = scalar(lo, "n_range[0]", lo=0.0, unit="cycles/m")
        hi = positive(hi, "n_range[1]", "cycles/m")
        if hi <= lo:
            raise ValueError(f"n_range must have n_min < n_max, got ({lo:g}, {hi:g})")
    try:
        if not tabulated:
            # parametric law: evaluated inside the C loop, no G array
            t = m.model if isinstance(m, ISO8608) else m
            z = _core._synthesize_two_slope(t.Gq_n0, t.n0, t.w1, t.w2, lo, hi, N, dx, seed)
        else:
            n = np.arange(N // 2 + 1) * (1.0 / (N * dx))
            G = m.evaluate(n)
            G[(n < lo) | (n > hi)] = 0.0
            z = _core._synthesize(G, N, dx, seed)
    except DynroughError as exc:
        if getattr(exc, "status", None) == _ST_RANGE:
            level = (f"Gq_n0 = {t.Gq_n0:g} m^3 at n0 = {t.n0:g} cycles/m" if not tabulated
                     else f"G up to {float(np.max(G)):.3g} m^3")
            raise ValueError(f"model: the synthesised profile overflows double precision ({level}; "
                             f"dn = {1.0 / (N * dx):.3g} cycles/m): the PSD is far too large for a "
                             "road, whose PSDs are below ~1e-2 m^3") from None
        raise
    return Profile._trusted(z, dx, x0=x0, name=f"synthetic (seed {seed})")

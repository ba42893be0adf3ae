"""The measured or synthesised road profile: elevations on a uniform grid."""
import math
from dataclasses import dataclass, field

import numpy as np

from . import _core
from ._validate import as_array, choice, positive, scalar, show

_DETREND = {"none": 0, "constant": 1, "linear": 2}
_ST_RANGE = -10          # DR_ERR_RANGE: finite input, non-finite result


@dataclass(frozen=True, eq=False)
class Profile:
    """A longitudinal road profile sampled on a uniform grid.

    Parameters
    ----------
    z : array_like, shape (N,)
        Elevations [m], up positive, all finite; N >= 1 (a chunk of a longer record may
        hold a single sample; functions of a whole record need N >= 2 and say so).
    dx : float
        Sample interval [m], > 0.
    x0 : float, optional
        Station of the first sample [m]. Default 0.
    name : str, optional
        A label (file name, wheel path) carried into results and plots.

    Notes
    -----
    A C-contiguous float64 `z` is not copied: the profile holds a read-only view of
    it (as ``np.asarray`` would), so later changes to that array show through. Any
    other input is converted to a new float64 array. A profile can be one chunk of a
    longer record: `x0` is then the station of its first sample, and functions that
    stream (see :func:`iter_chunks`) take an iterable of consecutive chunks.

    Examples
    --------
    >>> import numpy as np, dynrough as dr
    >>> p = dr.Profile(np.zeros(5), dx=0.25, x0=100.0)
    >>> p.length, p.x[-1]
    (1.0, 101.0)
    """

    z: np.ndarray
    dx: float
    x0: float = 0.0
    name: str = field(default=None)

    def __post_init__(self):
        # the common case in one C call: a finite, contiguous float64 1-D array (of >= 2
        # samples) becomes a read-only view; dx and x0 already floats in range
        zv = _core._profile_z(self.z)
        if (zv is not None and type(self.dx) is float and 0.0 < self.dx < math.inf
                and type(self.x0) is float and -math.inf < self.x0 < math.inf
                and abs(self.x0) + self.dx * zv.size < math.inf
                and (self.name is None or type(self.name) is str)):
            object.__setattr__(self, "z", zv)
            return
        z = self.z
        if not (isinstance(z, np.ndarray) and z.dtype == np.float64 and z.ndim == 1
                and z.flags.c_contiguous and z.flags.aligned):
            z = as_array(z, "z", min_size=1)
        elif z.size < 1 or not _core._all_finite(z):   # one pass in C, no temporary
            z = as_array(z, "z", min_size=1)   # raises with the message
        # a read-only view: no copy of an array that is already float64 and contiguous
        # (as np.asarray, the profile then shares the caller's memory)
        z = z.view()
        z.setflags(write=False)
        object.__setattr__(self, "z", z)
        object.__setattr__(self, "dx", positive(self.dx, "dx", "m"))
        object.__setattr__(self, "x0", scalar(self.x0, "x0", unit="m"))
        if not abs(self.x0) + self.dx * z.size < math.inf:
            raise ValueError(f"dx = {self.dx:g} m and x0 = {self.x0:g} m put the last of the "
                             f"{z.size} stations beyond the range of double precision")
        if self.name is not None and not isinstance(self.name, str):
            raise TypeError(f"name must be a str or None, got {show(self.name)}")

    @classmethod
    def _trusted(cls, z, dx, x0=0.0, name=None):
        """Internal: wrap a fresh float64 array from the C core without copying or re-checking
        (the kernels guarantee finite values; dx and x0 are already validated)."""
        self = object.__new__(cls)
        z.setflags(write=False)
        object.__setattr__(self, "z", z)
        object.__setattr__(self, "dx", float(dx))
        object.__setattr__(self, "x0", float(x0))
        object.__setattr__(self, "name", name)
        return self

    def __len__(self):
        return self.z.size

    def __repr__(self):
        label = f"{self.name!r}, " if self.name else ""
        return (f"Profile({label}{self.z.size} samples, dx={self.dx:g} m, "
                f"x0={self.x0:g} m, length={self.length:g} m)")

    @property
    def x(self):
        """Stations [m] of the samples: x0 + i dx."""
        return self.x0 + self.dx * np.arange(self.z.size)

    @property
    def length(self):
        """Length covered by the samples [m]: (N - 1) dx."""
        return (self.z.size - 1) * self.dx

    def detrend(self, kind="linear"):
        """Return a new Profile with the mean ('constant') or the least-squares
        line ('linear') removed; 'none' returns a copy."""
        k = _DETREND[choice(kind, "kind", tuple(_DETREND))]
        if k == _DETREND["linear"] and self.z.size < 2:
            raise ValueError("kind='linear' needs a profile of at least 2 samples, this one "
                             "has 1 (use 'constant')")
        try:
            z = _core._detrend(self.z, k)
        except _core.DynroughError as exc:
            if exc.status != _ST_RANGE:
                raise
            raise ValueError(f"the profile's elevations (up to {np.max(np.abs(self.z)):.3g} m) "
                             f"overflow double precision when detrended; give elevations in "
                             f"metres") from None
        return Profile._trusted(z, self.dx, x0=self.x0, name=self.name)

    def resample(self, dx):
        """Return a new Profile linearly interpolated onto the grid x0 + i dx [m],
        within the original stations."""
        dx = positive(dx, "dx", "m")
        r = self.length / dx * (1 + 1e-12)
        if not r < 2 ** 62:
            raise ValueError(f"dx = {dx:g} m would resample the {self.length:g} m profile to "
                             f"{r:.3g} samples")
        n = int(np.floor(r)) + 1
        from . import _limits

        _limits.check(f"a resampled profile of {n:.3g} samples", arg="dx", samples=n,
                      memory=24.0 * n, hint="a larger dx")
        if n < 2:
            raise ValueError(f"dx must be at most the profile length {self.length:g} m, got {dx:g}")
        xi = np.arange(n) * dx
        z = np.interp(xi, np.arange(self.z.size) * self.dx, self.z)
        return Profile(z, dx, x0=self.x0, name=self.name)


def iter_chunks(obj, name="profile"):
    """Iterate over a profile given whole or as consecutive chunks.

    Parameters
    ----------
    obj : Profile or iterable of Profile
        One profile, or chunks of one record in order: each chunk starts one sample
        interval after the previous one ends (``x0 = previous.x0 + len(previous) dx``,
        to 1e-6 dx) and has the same `dx` (to 1e-12 relative).
    name : str
        The argument's name, for error messages.

    Yields
    ------
    Profile
        The chunks, checked as they arrive (a generator is consumed once, lazily).

    Raises
    ------
    ValueError
        For anything that is not a Profile, a change of dx, or a gap or overlap between
        chunks, naming the chunk.

    Examples
    --------
    >>> import numpy as np, dynrough as dr
    >>> parts = [dr.Profile(np.zeros(4), dx=0.5), dr.Profile(np.ones(4), dx=0.5, x0=2.0)]
    >>> [len(c) for c in dr.profile.iter_chunks(parts)]
    [4, 4]
    """
    if isinstance(obj, Profile):
        yield obj
        return
    if isinstance(obj, (str, bytes, np.ndarray)) or not hasattr(obj, "__iter__"):
        raise ValueError(f"{name} must be a dynrough.Profile or an iterable of consecutive "
                         f"Profile chunks, got {type(obj).__name__}")
    prev = None
    for i, chunk in enumerate(obj):
        if not isinstance(chunk, Profile):
            raise ValueError(f"{name}: chunk {i} must be a dynrough.Profile, got "
                             f"{type(chunk).__name__}")
        if prev is not None:
            if abs(chunk.dx - prev.dx) > 1e-12 * prev.dx:
                raise ValueError(f"{name}: chunk {i} has dx = {chunk.dx:.17g} m, the previous "
                                 f"chunks {prev.dx:.17g} m; chunks of one record share dx")
            expect = prev.x0 + prev.z.size * prev.dx
            if abs(chunk.x0 - expect) > 1e-6 * prev.dx + 1e-15 * abs(expect):
                raise ValueError(f"{name}: chunk {i} starts at x0 = {chunk.x0:.12g} m, but the "
                                 f"previous chunk ends so that the next sample is at "
                                 f"{expect:.12g} m; chunks must be consecutive, without gap "
                                 f"or overlap")
        prev = chunk
        yield chunk
    if prev is None:
        raise ValueError(f"{name}: the iterable of chunks is empty")

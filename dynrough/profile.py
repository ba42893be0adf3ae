"""The measured or synthesised road profile: elevations on a uniform grid."""
from dataclasses import dataclass, field

import numpy as np

from . import _core
from ._validate import as_array, choice, positive, scalar

_DETREND = {"none": 0, "constant": 1, "linear": 2}


@dataclass(frozen=True, eq=False)
class Profile:
    """A longitudinal road profile sampled on a uniform grid.

    Parameters
    ----------
    z : array_like, shape (N,)
        Elevations [m], up positive, N >= 2, all finite.
    dx : float
        Sample interval [m], > 0.
    x0 : float, optional
        Station of the first sample [m]. Default 0.
    name : str, optional
        A label (file name, wheel path) carried into results and plots.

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
        z = as_array(self.z, "z", min_size=2).copy()
        z.setflags(write=False)
        object.__setattr__(self, "z", z)
        object.__setattr__(self, "dx", positive(self.dx, "dx", "m"))
        object.__setattr__(self, "x0", scalar(self.x0, "x0", unit="m"))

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
        return Profile._trusted(_core._detrend(self.z, k), self.dx, x0=self.x0, name=self.name)

    def resample(self, dx):
        """Return a new Profile linearly interpolated onto the grid x0 + i dx [m],
        within the original stations."""
        dx = positive(dx, "dx", "m")
        n = int(np.floor(self.length / dx * (1 + 1e-12))) + 1
        if n < 2:
            raise ValueError(f"dx must be at most the profile length {self.length:g} m, got {dx:g}")
        xi = np.arange(n) * dx
        z = np.interp(xi, np.arange(self.z.size) * self.dx, self.z)
        return Profile(z, dx, x0=self.x0, name=self.name)

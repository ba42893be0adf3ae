"""Import of measured road profiles (CSV/TXT columns)."""
import numpy as np

from .profile import Profile


def read_profile(path, *, name=None):
    """Read a two-column text profile: station [m], elevation [m]."""
    data = np.loadtxt(path, comments="#", ndmin=2)
    x, z = data[:, 0], data[:, 1]
    dx = float(np.mean(np.diff(x)))
    return Profile(z, dx, x0=float(x[0]), name=name)

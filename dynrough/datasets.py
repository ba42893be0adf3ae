"""Data bundled with dynrough.

``czech_road()`` is a measured longitudinal profile (2177 points, stations
478.00-1022.00 m, dx = 0.25 m) from the "Precise IRI" study (Šroubek, Šorel,
Zak, Int. J. Pavement Res. Technol. 2021), MIT licence: see
``dynrough/data/czech-road/LICENSE.txt``.

``tp46()`` is the published cumulative IRI of the World Bank Technical Paper 46
triangular-bump test profile (Sayers, Gillespie & Paterson 1986, pp. 41-42), the
reference an IRI implementation must reproduce to 5 significant digits.
"""
from importlib import resources


def czech_road_path():
    """Path of the bundled measured profile (station [m], elevation [m] text file)."""
    return resources.files("dynrough") / "data" / "czech-road" / "profile_1.txt"


def czech_road():
    """The bundled measured profile as a :class:`dynrough.Profile` (z in m, dx = 0.25 m).

    Examples
    --------
    >>> import dynrough as dr
    >>> p = dr.datasets.czech_road()
    >>> len(p), p.dx, p.x0
    (2177, 0.25, 478.0)
    """
    from .io import read_profile

    return read_profile(str(czech_road_path()), name="czech-road profile_1")


def tp46_path():
    """Path of the TP46 table (CSV: section length L [m], cumulative IRI [m/km])."""
    return resources.files("dynrough") / "data" / "tp46" / "tp46_bump_cumulative_iri.csv"


def tp46():
    """The TP46 table and its test profile.

    Returns
    -------
    length : ndarray
        Section lengths L [m], 0.25..30 m.
    iri : ndarray
        Published cumulative IRI [m/km] over 0..L.
    profile : Profile
        The test profile (dx = 0.25 m, 0..30 m): a triangular bump, 0 before 1 m, rising
        10 mm/m to 20 mm at 3 m, back to 0 at 5 m.

    Examples
    --------
    >>> import dynrough as dr
    >>> L, ref, bump = dr.datasets.tp46()
    >>> float(L[-1]), float(ref[-1]), round(1e3 * float(bump.z.max()), 6)
    (30.0, 2.04955, 20.0)
    """
    import numpy as np

    from .profile import Profile

    with open(tp46_path()) as fh:
        tab = np.loadtxt(fh, delimiter=",", comments="#", skiprows=5)
    x = 0.25 * np.arange(121)
    # the file header's definition, in mm
    y = np.where(x < 1, 0.0, np.where(x <= 3, 10 * (x - 1), np.where(x <= 5, 10 * (5 - x), 0.0)))
    return tab[:, 0], tab[:, 1], Profile(y * 1e-3, 0.25, name="TP46 triangular bump")

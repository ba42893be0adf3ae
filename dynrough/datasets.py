"""Data bundled with dynrough.

``czech_road()`` is a measured longitudinal profile (2177 points, stations
478.00-1022.00 m, dx = 0.25 m) from the "Precise IRI" study (Šroubek, Šorel,
Zak, Int. J. Pavement Res. Technol. 2021), MIT licence: see
``dynrough/data/czech-road/LICENSE.txt``.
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

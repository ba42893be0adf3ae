"""The quarter car: frequency responses, response and load spectra, time-domain response.

Model and conventions: ``docs/physics.md`` section 3 (paper section 3.1-3.2 with
its eq. 8-9 corrected). The state is ``[zs, zt, zs', zt']`` measured from static
equilibrium; the road z under the tyre is up positive; the dynamic tyre load
``F_dyn = Kt (z - zt) + Ct (z' - zt')`` is compressive positive, the total load is
``(Ms + Mt) g + F_dyn``. PSDs are one-sided per Hz, ``var = int_0^inf G(f) df``;
the angular form is ``S(w) = G(f) / (2 pi)``.
"""
from dataclasses import dataclass

import numpy as np

from . import _core
from ._validate import as_array, choice, nonnegative, positive, scalar
from .profile import Profile

#: Standard gravity [m/s^2] used for the static wheel load.
G_STANDARD = 9.80665

_DEFINITIONS = {"corrected": 0, "paper": 1}

# the default frequency grid of response_psd for road models: the ISO 8608
# classification band of spatial frequencies [cycles/m], mapped to f = n v
_ISO_BAND = (0.011, 2.83)
_DEFAULT_NUM = 4096

_RESPONSES = ("body_disp", "body_vel", "body_acc", "wheel_disp", "wheel_vel", "wheel_acc",
              "suspension_travel", "tyre_deflection", "load")


@dataclass(frozen=True)
class Modes:
    """Natural frequencies of a quarter car (body mode first, wheel hop second).

    Attributes
    ----------
    undamped : tuple of float
        Undamped natural frequencies [Hz] (Cs = Ct = 0).
    damped : tuple of float
        Damped natural frequencies [Hz] (0 for an overdamped mode).
    damping_ratio : tuple of float
        Damping ratios of the two modes [-] (> 1 when overdamped).
    """

    undamped: tuple
    damped: tuple
    damping_ratio: tuple


@dataclass(frozen=True)
class Discretisation:
    """Exact first-order-hold discretisation of the quarter car for a step dt.

    ``x[k+1] = phi x[k] + gam0 u[k] + gam1 u[k+1]`` with the state
    ``x = [zs, zt, zs', zt']`` [m, m, m/s, m/s] and the input ``u = [z, z']``
    [m, m/s], each input component linear between samples. For a road z linear
    between samples (z' the constant slope of the step) the exact update is
    ``x[k+1] = phi x[k] + g1[:, 0] z[k] + (g2[:, 0] + g1[:, 1] / dt)(z[k+1] - z[k])``.

    Attributes
    ----------
    dt : float
        Time step [s].
    phi : ndarray, shape (4, 4)
        State-transition matrix e^{A dt}.
    gam0, gam1 : ndarray, shape (4, 2)
        First-order-hold input matrices for u[k] and u[k+1].
    g1, g2 : ndarray, shape (4, 2)
        ``int_0^dt e^{A s} ds B`` and ``(1/dt) int_0^dt e^{A(dt - s)} s ds B``.
    """

    dt: float
    phi: np.ndarray
    gam0: np.ndarray
    gam1: np.ndarray
    g1: np.ndarray
    g2: np.ndarray


@dataclass(frozen=True)
class QuarterCar:
    """A quarter car (one wheel station) with linear suspension and tyre.

    Equations of motion (``docs/physics.md`` section 3), z the road under the tyre::

        Ms zs'' = -Ks (zs - zt) - Cs (zs' - zt')
        Mt zt'' =  Kt (z - zt) + Ct (z' - zt') - Ks (zt - zs) - Cs (zt' - zs')

    Parameters
    ----------
    ms : float
        Sprung (body) mass [kg], > 0.
    mt : float
        Unsprung (wheel) mass [kg], > 0.
    ks : float
        Suspension stiffness [N/m], > 0.
    cs : float
        Suspension damping [N s/m], >= 0.
    kt : float
        Tyre stiffness [N/m], > 0.
    ct : float, optional
        Tyre damping [N s/m], >= 0. Default 0.

    Examples
    --------
    >>> import dynrough as dr
    >>> car = dr.QuarterCar(ms=400, mt=40, ks=2.0e4, cs=1.5e3, kt=2.0e5, ct=100)
    >>> [round(f, 3) for f in car.natural_frequencies().undamped]
    [1.073, 11.808]
    """

    ms: float
    mt: float
    ks: float
    cs: float
    kt: float
    ct: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "ms", positive(self.ms, "ms", "kg"))
        object.__setattr__(self, "mt", positive(self.mt, "mt", "kg"))
        object.__setattr__(self, "ks", positive(self.ks, "ks", "N/m"))
        object.__setattr__(self, "cs", nonnegative(self.cs, "cs", "N s/m"))
        object.__setattr__(self, "kt", positive(self.kt, "kt", "N/m"))
        object.__setattr__(self, "ct", nonnegative(self.ct, "ct", "N s/m"))

    # -- presets ------------------------------------------------------------
    @classmethod
    def golden(cls, ms=250.0):
        """The ASTM E1926 reference ("golden") car scaled to a sprung mass `ms` [kg].

        Per unit sprung mass (Sayers, Gillespie & Queiroz 1986, World Bank
        Technical Paper 45/46; ASTM E1926): Kt/Ms = 653 s^-2, Ks/Ms = 63.3 s^-2,
        Cs/Ms = 6.0 s^-1, Mt/Ms = 0.15, Ct = 0. With Ms = 250 kg (physics.md
        section 7): Mt = 37.5 kg, Ks = 15825 N/m, Cs = 1500 N s/m, Kt = 163250 N/m.

        Examples
        --------
        >>> import dynrough as dr
        >>> dr.QuarterCar.golden().ks
        15825.0
        """
        ms = positive(ms, "ms", "kg")
        return cls(ms=ms, mt=0.15 * ms, ks=63.3 * ms, cs=6.0 * ms, kt=653.0 * ms, ct=0.0)

    @classmethod
    def passenger_car(cls):
        """A passenger-car quarter (physics.md section 7, the paper's class of
        vehicle): Ms 400 kg, Mt 40 kg, Ks 2.0e4 N/m, Cs 1.5e3 N s/m, Kt 2.0e5 N/m,
        Ct 100 N s/m -- typical values of the vehicle-dynamics literature
        (body mode about 1.1 Hz, wheel hop about 12 Hz)."""
        return cls(ms=400.0, mt=40.0, ks=2.0e4, cs=1.5e3, kt=2.0e5, ct=100.0)

    @classmethod
    def truck(cls):
        """A heavy-truck steer axle, one wheel (physics.md section 7): Ms 4500 kg,
        Mt 500 kg, Ks 4.0e5 N/m, Cs 1.0e4 N s/m, Kt 1.75e6 N/m, Ct 2.0e3 N s/m
        (body mode about 1.4 Hz, axle hop about 10 Hz)."""
        return cls(ms=4500.0, mt=500.0, ks=4.0e5, cs=1.0e4, kt=1.75e6, ct=2.0e3)

    # -- helpers ------------------------------------------------------------
    @property
    def _p(self):
        return (self.ms, self.mt, self.ks, self.cs, self.kt, self.ct)

    @property
    def static_load(self):
        """Static wheel load (Ms + Mt) g [N] with standard gravity."""
        return (self.ms + self.mt) * G_STANDARD

    # -- modes and FRFs -----------------------------------------------------
    def natural_frequencies(self):
        """Undamped and damped body and wheel-hop frequencies [Hz] and damping ratios.

        Returns
        -------
        Modes
            ``undamped``, ``damped`` (tuples [Hz], body first), ``damping_ratio``.

        Examples
        --------
        >>> import dynrough as dr
        >>> m = dr.QuarterCar.golden().natural_frequencies()
        >>> [round(f, 4) for f in m.undamped]
        [1.2083, 11.0047]
        """
        fu, fd, ze = _core._qc_modes(*self._p)
        return Modes(undamped=fu, damped=fd, damping_ratio=ze)

    def frf(self, omega):
        """Receptances Hs = zs/z and Ht = zt/z (paper eq. 4-5), dimensionless.

        Parameters
        ----------
        omega : array_like
            Angular frequencies [rad/s], finite, any shape.

        Returns
        -------
        Hs, Ht : ndarray of complex
            Same shape as `omega`; both tend to 1 as omega -> 0.

        Examples
        --------
        >>> import dynrough as dr
        >>> Hs, Ht = dr.QuarterCar.passenger_car().frf([0.0])
        >>> complex(Hs[0]), complex(Ht[0])
        ((1+0j), (1+0j))
        """
        w, shape = _omega(omega)
        hs, ht = _core._qc_frf(*self._p, w)
        return hs.reshape(shape), ht.reshape(shape)

    def tyre_force_frf(self, omega, definition="corrected"):
        """Dynamic tyre load per unit road amplitude, T = F_dyn / Z [N/m].

        Parameters
        ----------
        omega : array_like
            Angular frequencies [rad/s], finite, any shape.
        definition : {'corrected', 'paper'}, optional
            'corrected' (default): ``T = (Kt + i w Ct)(1 - Ht) = -w^2 (Ms Hs + Mt Ht)``
            (physics.md section 3), |T| -> 0 as w -> 0. 'paper': the paper's
            printed eq. 8, ``F = Kt zt + Ct zt'``, i.e. ``T = (Kt + i w Ct) Ht``,
            whose ``|T|^2 = (Kt^2 + Ct^2 w^2)|Ht|^2`` is eq. 9 as printed; it tends
            to Kt as w -> 0 (a "dynamic" load from an arbitrarily slow undulation)
            and is kept only to reproduce the paper.

        Returns
        -------
        ndarray of complex
            T [N/m], same shape as `omega`.

        Examples
        --------
        >>> import dynrough as dr
        >>> car = dr.QuarterCar.passenger_car()
        >>> float(abs(car.tyre_force_frf([0.0])[0])), float(abs(car.tyre_force_frf([0.0], "paper")[0]))
        (0.0, 200000.0)
        """
        d = _DEFINITIONS[choice(definition, "definition", tuple(_DEFINITIONS))]
        w, shape = _omega(omega)
        return _core._qc_tyre_force_frf(*self._p, w, d).reshape(shape)

    # -- spectra ------------------------------------------------------------
    def response_psd(self, road, speed, *, f=None, definition="corrected", num=_DEFAULT_NUM):
        """One-sided response and load PSDs per Hz from a road spectrum (paper eq. 6-9).

        Parameters
        ----------
        road : Spectrum, model, fit, (n, G) tuple or ISO 8608 class letter
            The road, in one of these forms (duck-typed; a letter 'A'..'H' is
            ``dr.ISO8608(letter)``):

            * an object with arrays ``.n`` [cycles/m] and ``.G`` [m^3] (a measured
              one-sided spatial PSD, e.g. ``dr.Spectrum``) or a tuple ``(n, G)``:
              used on its own grid, ``f = n v`` and ``G(f) = G(n) / v`` (eq. 2);
            * an object with ``.evaluate(n) -> G_d [m^3]`` (a model or fit such as
              ``dr.ISO8608('C')``): evaluated at ``n = f / v`` on `f`, by default
              `num` log-spaced frequencies spanning the ISO 8608 band
              0.011-2.83 cycles/m, i.e. ``f`` from 0.011 v to 2.83 v [Hz].

            An object with both is used as measured unless `f` is given.
        speed : float
            Vehicle speed v [m/s], > 0.
        f : array_like, optional
            Frequencies [Hz], >= 0, increasing, for a model road only.
        definition : {'corrected', 'paper'}, optional
            Load transfer function, see :meth:`tyre_force_frf`.
        num : int, optional
            Number of points of the default grid (>= 2).

        Returns
        -------
        ResponsePSD
            ``f`` [Hz] and the one-sided PSDs per Hz of the road input, body and
            wheel displacement, velocity and acceleration, suspension travel,
            tyre deflection and dynamic load; ``.rms()`` integrates them.

        Notes
        -----
        Displacement variances of a road with G_d ~ n^-2 are dominated by the
        lowest frequencies of the grid; accelerations and loads are not.

        Examples
        --------
        >>> import numpy as np, dynrough as dr
        >>> class Flat:                     # a white road model, 1e-6 m^3
        ...     def evaluate(self, n):
        ...         return np.full_like(n, 1e-6)
        >>> r = dr.QuarterCar.passenger_car().response_psd(Flat(), speed=20.0)
        >>> round(float(r.f[0]), 6), bool(r.load[0] > 0)
        (0.22, True)
        """
        v = positive(speed, "speed", "m/s")
        d = _DEFINITIONS[choice(definition, "definition", tuple(_DEFINITIONS))]
        ff, g = _road_to_temporal(road, v, f, num)
        try:
            out = _core._qc_response_psd(*self._p, ff, g, d)
        except _core.DynroughError:
            _check_measured(ff / v, g * v)   # names road.n or road.G (models are checked before)
            raise
        return ResponsePSD(f=ff, road=g, **{k: out[i] for i, k in enumerate(_RESPONSES)},
                           speed=v, definition=choice(definition, "definition", tuple(_DEFINITIONS)),
                           static_load=self.static_load)

    # -- time domain --------------------------------------------------------
    def state_space(self):
        """Continuous state space ``x' = A x + B u``, x = [zs, zt, zs', zt'], u = [z, z'].

        Returns
        -------
        A : ndarray, shape (4, 4)
        B : ndarray, shape (4, 2)
        """
        return _core._qc_state_space(*self._p)

    def discretize(self, dt):
        """Exact first-order-hold discretisation for the time step `dt` [s] > 0.

        Returns
        -------
        Discretisation
            ``phi = e^{A dt}`` and the input matrices (see :class:`Discretisation`).
        """
        dt = positive(dt, "dt", "s")
        phi, g0, g1_, gg1, gg2 = _core._qc_discretize(*self._p, dt)
        return Discretisation(dt=dt, phi=phi, gam0=g0, gam1=g1_, g1=gg1, g2=gg2)

    def simulate(self, profile, speed, *, x0=None, g=G_STANDARD):
        """Time-domain response to a road profile driven at constant speed.

        The road is linear between samples and the discretisation is exact for
        it (state-transition matrix with first-order hold): unconditionally
        stable at any speed and sampling. Accelerations come from the equations
        of motion, so ``f_dyn = Ms zs'' + Mt zt''`` to rounding.

        Parameters
        ----------
        profile : Profile
            Road elevations z [m] on a uniform grid dx [m] (a ``dr.Profile``).
        speed : float
            Vehicle speed v [m/s], > 0; time step dt = dx / v.
        x0 : array_like of 4 floats, optional
            Initial state [zs, zt, zs', zt'] [m, m, m/s, m/s]. Default: static
            equilibrium on the first sample (zs = zt = z[0], at rest).
        g : float, optional
            Gravity [m/s^2], >= 0, for the total load and the lift-off test.

        Returns
        -------
        Simulation
            Time series of the response; ``lift_off`` marks samples where the
            total tyre force is negative (the linear model does not hold there;
            a ``DynroughWarning`` is issued as well).

        Examples
        --------
        >>> import numpy as np, dynrough as dr
        >>> p = dr.Profile(np.zeros(100), dx=0.1)
        >>> sim = dr.QuarterCar.passenger_car().simulate(p, speed=10.0)
        >>> float(sim.t[-1]), float(np.abs(sim.f_dyn).max()), sim.n_lift_off
        (0.99, 0.0, 0)
        """
        z, dx, xs0 = _profile(profile)
        v = positive(speed, "speed", "m/s")
        gg = nonnegative(g, "g", "m/s^2")
        if x0 is not None:
            x0 = as_array(x0, "x0")
            if x0.size != 4:
                raise ValueError(f"x0 must have 4 elements [zs, zt, zs', zt'], got {x0.size}")
        dt = dx / v
        out, lift, nl = _core._qc_simulate(*self._p, z, None, dt, x0, gg)
        return Simulation(z=z, zs=out[0], zt=out[1], zs_vel=out[2], zt_vel=out[3],
                          zs_acc=out[4], zt_acc=out[5], f_dyn=out[6], lift_off=lift,
                          n_lift_off=int(nl), speed=v, dt=dt, x0=xs0,
                          static_load=(self.ms + self.mt) * gg)


@dataclass(frozen=True, eq=False)
class ResponseRMS:
    """RMS values of a :class:`ResponsePSD` (trapezoidal integral over its grid).

    Attributes: ``road`` [m], ``body_disp`` [m], ``body_vel`` [m/s], ``body_acc``
    [m/s^2], ``wheel_disp``, ``wheel_vel``, ``wheel_acc``, ``suspension_travel``
    [m], ``tyre_deflection`` [m], ``load`` [N] (sigma of F_dyn), and
    ``dlc = sigma(F_dyn) / ((Ms + Mt) g)`` [-], the dynamic load coefficient.
    """

    road: float
    body_disp: float
    body_vel: float
    body_acc: float
    wheel_disp: float
    wheel_vel: float
    wheel_acc: float
    suspension_travel: float
    tyre_deflection: float
    load: float
    dlc: float


@dataclass(frozen=True, eq=False)
class ResponsePSD:
    """One-sided PSDs per Hz (``var = int G df``) of the quarter-car response.

    Attributes
    ----------
    f : ndarray
        Frequencies [Hz].
    road : ndarray
        Road input G(f) [m^2/Hz].
    body_disp, wheel_disp, suspension_travel, tyre_deflection : ndarray
        [m^2/Hz]; suspension travel is zs - zt, tyre deflection zt - z.
    body_vel, wheel_vel : ndarray
        [(m/s)^2/Hz].
    body_acc, wheel_acc : ndarray
        [(m/s^2)^2/Hz].
    load : ndarray
        Dynamic tyre load F_dyn [N^2/Hz] (definition as named).
    speed : float
        Vehicle speed [m/s].
    definition : str
        'corrected' or 'paper' (load transfer function).
    static_load : float
        (Ms + Mt) g [N].
    """

    f: np.ndarray
    road: np.ndarray
    body_disp: np.ndarray
    body_vel: np.ndarray
    body_acc: np.ndarray
    wheel_disp: np.ndarray
    wheel_vel: np.ndarray
    wheel_acc: np.ndarray
    suspension_travel: np.ndarray
    tyre_deflection: np.ndarray
    load: np.ndarray
    speed: float
    definition: str
    static_load: float

    @property
    def omega(self):
        """Angular frequencies w = 2 pi f [rad/s]."""
        return 2.0 * np.pi * self.f

    def angular(self, name):
        """The PSD `name` in the angular convention S(w) = G(f) / (2 pi), per rad/s
        (``var = int_0^inf S dw`` over :attr:`omega`)."""
        names = ("road",) + _RESPONSES
        choice(name, "name", names)
        return getattr(self, name) / (2.0 * np.pi)

    def rms(self):
        """RMS of every quantity (trapezoid over f) and the dynamic load coefficient.

        Returns
        -------
        ResponseRMS
        """
        names = ("road",) + _RESPONSES
        var = _core._trapezoid(self.f, np.stack([getattr(self, k) for k in names]))
        sd = dict(zip(names, np.sqrt(var).tolist()))
        return ResponseRMS(**sd, dlc=sd["load"] / self.static_load)


@dataclass(frozen=True, eq=False)
class Simulation:
    """Time-domain response of a quarter car (see :meth:`QuarterCar.simulate`).

    Attributes
    ----------
    z : ndarray
        Road under the tyre [m].
    zs, zt : ndarray
        Body and wheel displacement from static equilibrium [m].
    zs_vel, zt_vel : ndarray
        Velocities [m/s].
    zs_acc, zt_acc : ndarray
        Accelerations [m/s^2] from the equations of motion.
    f_dyn : ndarray
        Dynamic tyre load Kt (z - zt) + Ct (z' - zt') [N], compressive positive
        (z' at a sample: mean slope of the two adjacent steps).
    lift_off : ndarray of bool
        True where the total load is negative: the wheel would leave the road;
        the linear model (tyre always in contact) does not hold there.
    n_lift_off : int
        Number of such samples.
    speed, dt : float
        Speed [m/s] and time step [s].
    x0 : float
        Station of the first sample [m].
    static_load : float
        (Ms + Mt) g [N].
    t, x, f_total : ndarray (properties)
        Time [s] from 0, station [m] of the tyre, total load static_load + f_dyn [N].
    """

    z: np.ndarray
    zs: np.ndarray
    zt: np.ndarray
    zs_vel: np.ndarray
    zt_vel: np.ndarray
    zs_acc: np.ndarray
    zt_acc: np.ndarray
    f_dyn: np.ndarray
    lift_off: np.ndarray
    n_lift_off: int
    speed: float
    dt: float
    x0: float
    static_load: float

    @property
    def t(self):
        """Time [s] of each sample, 0 at the first."""
        return self.dt * np.arange(self.z.size)

    @property
    def x(self):
        """Station [m] of the tyre at each sample."""
        return self.x0 + self.speed * self.dt * np.arange(self.z.size)

    @property
    def f_total(self):
        """Total tyre load (Ms + Mt) g + f_dyn [N], compressive positive."""
        return self.f_dyn + self.static_load

    @property
    def lift_off_fraction(self):
        """Fraction of the samples with lift-off [-]."""
        return self.n_lift_off / self.z.size

    @property
    def suspension_travel(self):
        """zs - zt [m]."""
        return self.zs - self.zt

    @property
    def tyre_deflection(self):
        """zt - z [m] (negative when the tyre is compressed beyond static)."""
        return self.zt - self.z


# -- helpers -----------------------------------------------------------------

def _omega(omega):
    w = as_array(omega, "omega", ndim=None)
    return w.ravel(), w.shape


def _profile(profile):
    if isinstance(profile, Profile):   # validated at construction (finite, float64, contiguous)
        return profile.z, profile.dx, profile.x0
    if not (hasattr(profile, "z") and hasattr(profile, "dx")):
        raise ValueError(f"profile must be a dynrough.Profile (with .z [m] and .dx [m]), "
                         f"got {type(profile).__name__}")
    z = as_array(profile.z, "profile.z", min_size=2)
    dx = positive(profile.dx, "profile.dx", "m")
    x0 = scalar(getattr(profile, "x0", 0.0), "profile.x0", unit="m")
    return z, dx, x0


def _check_measured(n, G):
    """Raise the ValueError naming what is wrong with a measured (n, G)."""
    as_array(n, "road.n")
    as_array(G, "road.G")
    if n.min() < 0:
        raise ValueError("road.n must be >= 0 [cycles/m]")
    if G.min() < 0:
        raise ValueError("road.G must be >= 0 [m^3]")


def _road_to_temporal(road, v, f, num):
    """(f [Hz], G(f) [m^2/Hz]) from a measured spectrum, a (n, G) tuple, a model or an
    ISO 8608 class letter."""
    if isinstance(road, str):
        from .spectrum import ISO8608

        road = ISO8608(road)
    measured = isinstance(road, tuple) or (hasattr(road, "n") and hasattr(road, "G"))
    if measured and not (f is not None and hasattr(road, "evaluate")):
        if f is not None:
            raise ValueError("f can only be given for a road model (an object with .evaluate(n)); "
                             "a measured spectrum is used on its own grid n")
        if isinstance(road, tuple):
            if len(road) != 2:
                raise ValueError(f"road as a tuple must be (n, G), got {len(road)} items")
            n, G = road
        else:
            n, G = road.n, road.G
        # fast path: the C kernel checks finiteness and signs in one pass; on its
        # refusal, _check_measured names the culprit
        n = as_array(n, "road.n", finite=False)
        G = as_array(G, "road.G", finite=False)
        if n.size != G.size:
            raise ValueError(f"road.n and road.G must have the same length, got {n.size} and {G.size}")
        if n.size > 1 and np.any(n[1:] <= n[:-1]):
            _check_measured(n, G)
            raise ValueError("road.n must be strictly increasing")
        return n * v, G / v
    if not hasattr(road, "evaluate"):
        raise ValueError("road must be a Spectrum (with .n and .G), a model with .evaluate(n), "
                         f"or a tuple (n, G); got {type(road).__name__}")
    if f is None:
        if isinstance(num, bool) or not isinstance(num, (int, np.integer)) or num < 2:
            raise ValueError(f"num must be an integer >= 2, got {num!r}")
        ff = np.geomspace(_ISO_BAND[0] * v, _ISO_BAND[1] * v, int(num))
    else:
        ff = as_array(f, "f")
        if ff.min() < 0:
            raise ValueError("f must be >= 0 [Hz]")
        if ff.size > 1 and np.any(ff[1:] <= ff[:-1]):
            raise ValueError("f must be strictly increasing")
    G = as_array(road.evaluate(ff / v), "road.evaluate(f / speed)")
    if G.size != ff.size:
        raise ValueError(f"road.evaluate returned {G.size} values for {ff.size} frequencies")
    if G.min() < 0:
        raise ValueError("road.evaluate(n) must be >= 0 [m^3]")
    return ff, G / v


__all__ = ["QuarterCar", "Modes", "Discretisation", "ResponsePSD", "ResponseRMS", "Simulation",
           "G_STANDARD"]

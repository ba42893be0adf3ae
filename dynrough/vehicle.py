"""The quarter car: frequency responses, response and load spectra, time-domain response.

Model and conventions: ``docs/physics.md`` section 3 (paper section 3.1-3.2 with
its eq. 8-9 corrected). The state is ``[zs, zt, zs', zt']`` measured from static
equilibrium; the road z under the tyre is up positive; the dynamic tyre load
``F_dyn = Kt (z - zt) + Ct (z' - zt')`` is compressive positive, the total load is
``(Ms + Mt) g + F_dyn``. PSDs are one-sided per Hz, ``var = int_0^inf G(f) df``;
the angular form is ``S(w) = G(f) / (2 pi)``.
"""
import math
import os
import warnings
from dataclasses import dataclass

import numpy as np

from . import _core, _limits
from ._core import DynroughError, DynroughWarning
from ._validate import as_array, choice, integer, nonnegative, positive, scalar, show
from .profile import Profile, iter_chunks

#: Standard gravity [m/s^2] used for the static wheel load.
G_STANDARD = 9.80665

_DEFINITIONS = {"corrected": 0, "paper": 1}

# the default frequency grid of response_psd for road models: the ISO 8608
# classification band of spatial frequencies [cycles/m], mapped to f = n v, and at low
# speeds extended up to _COVER times the wheel-hop frequency, so that the vehicle's
# resonances and their roll-off are always inside the grid
_ISO_BAND = (0.011, 2.83)
_DEFAULT_NUM = 4096
_COVER = 4.0
# a model road's share of a response variance beyond the grid above which response_psd
# warns (10 % of the variance is about 5 % of the RMS)
_TAIL_WARN = 0.10

# physical ranges of the parameters: far beyond any vehicle, and such that no state-space
# coefficient, frequency or discretisation overflows double precision
_MASS_RANGE = (1e-6, 1e8)        # kg
_STIFFNESS_MAX = 1e12            # N/m
_DAMPING_MAX = 1e10              # N s/m
# |omega| accepted by the FRFs [rad/s]: 1.6e14 Hz, far beyond any vehicle response, and
# below the overflow of omega^4 (ms mt) in the characteristic polynomial
_OMEGA_MAX = 1e15

# outputs of simulate, in the order of the C core's blocks (DR_SIM_*)
_OUTPUTS = ("zs", "zt", "zs_vel", "zt_vel", "zs_acc", "zt_acc", "f_dyn")
_X0_MODES = {"rest": 0, "ramp": 1}
_ALL_OUTPUTS = ((1 << len(_OUTPUTS)) - 1, True, list(_OUTPUTS))
# measured on a 2-core x86-64 (AVX2): the blocked scan with all 7 outputs, one thread,
# including the first touch of fresh output pages
_SIM_SECONDS_PER_SAMPLE = 8e-9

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
        Sprung (body) mass [kg], in [1e-6, 1e8].
    mt : float
        Unsprung (wheel) mass [kg], in [1e-6, 1e8].
    ks : float
        Suspension stiffness [N/m], in (0, 1e12].
    cs : float
        Suspension damping [N s/m], in [0, 1e10].
    kt : float
        Tyre stiffness [N/m], in (0, 1e12].
    ct : float, optional
        Tyre damping [N s/m], in [0, 1e10]. Default 0.

    Notes
    -----
    The ranges reach far beyond any road vehicle; they keep every coefficient of the
    model, its frequencies and its discretisation within double precision.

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
        lo, hi = _MASS_RANGE
        for name in ("ms", "mt"):
            object.__setattr__(self, name, scalar(getattr(self, name), name, lo=lo, hi=hi,
                                                  unit="kg"))
        for name in ("ks", "kt"):
            object.__setattr__(self, name, scalar(getattr(self, name), name, lo=0.0,
                                                  lo_open=True, hi=_STIFFNESS_MAX, unit="N/m"))
        for name in ("cs", "ct"):
            object.__setattr__(self, name, scalar(getattr(self, name), name, lo=0.0,
                                                  hi=_DAMPING_MAX, unit="N s/m"))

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
        _limits.check("the FRFs", arg="omega", memory=40.0 * w.size, samples=w.size)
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
        _limits.check("the tyre-force FRF", arg="omega", memory=24.0 * w.size, samples=w.size)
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
              `num` log-spaced frequencies from 0.011 v [Hz] (the ISO 8608 band's lower
              edge, 0.011 cycles/m) to ``max(2.83 v, 4 f_hop)`` [Hz]: the ISO band's
              upper edge, 2.83 cycles/m, or four times the undamped wheel-hop frequency
              f_hop where that is higher (at low speeds), so that the vehicle's
              resonances and their roll-off are always inside the grid.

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
            tyre deflection and dynamic load; ``.rms()`` integrates them. For a model
            road, ``share_above`` holds the estimated share of each variance that lies
            above the grid's top frequency.

        Warns
        -----
        DynroughWarning
            For a model road, when more than 10 % of a response's variance (about 5 % of
            its RMS) lies above the grid, or the variance grows without bound with the
            upper frequency; the message names the responses and their shares.

        Notes
        -----
        The share above the grid is the integral of the power law fitted in log-log to
        the top octave of the grid, extrapolated to infinity, over the total: an estimate
        (26 % below the integral to 400 f_hop for the golden car at 5 m/s on ISO C). It is
        not small for the tyre load on an ISO road: there ``G_d ~ n^-2`` holds to any
        wavenumber, and above the wheel hop the tyre compresses by the road itself,
        ``|T| -> Kt``, so the load variance above a frequency f falls only like 1/f
        (with tyre damping Ct > 0 it eventually grows with the band, Ct z' being white).
        The model has no tyre envelope; real tyres filter wavelengths shorter than
        their contact patch. At 5 m/s the default grid holds the wheel hop that the ISO
        band alone cuts (the DLC of the presets 9-23 % higher than on the ISO band),
        and leaves 4-9 % of the load variance above it.

        Displacement variances of a road with G_d ~ n^-2 are dominated by the
        lowest frequencies of the grid; accelerations and loads are not.

        Examples
        --------
        >>> import numpy as np, dynrough as dr
        >>> r = dr.QuarterCar.passenger_car().response_psd("C", speed=5.0)   # ISO 8608 class C
        >>> round(float(r.f[0]), 6), round(float(r.f[-1]), 2)   # 0.011 v .. 4 f_hop [Hz]
        (0.055, 47.23)
        >>> round(r.rms().dlc, 3), round(r.share_above["load"], 2)
        (0.089, 0.05)
        """
        v = positive(speed, "speed", "m/s")
        d = _DEFINITIONS[choice(definition, "definition", tuple(_DEFINITIONS))]
        ff, g, model = _road_to_temporal(road, v, f, num, self)
        _limits.check("the response spectra", arg="f" if f is not None else "num",
                      memory=11 * 8.0 * ff.size, samples=ff.size)
        try:
            out = _core._qc_response_psd(*self._p, ff, g, d)
        except _core.DynroughError as exc:
            _check_measured(ff / v, g * v)   # names road.n or road.G (models are checked before)
            if getattr(exc, "status", None) == -10:
                raise DynroughError(f"road: the response spectra overflow double precision "
                                    f"(G up to {g.max():.3g} m^2/Hz at up to {ff.max():.3g} "
                                    f"Hz: from the road, f or speed = {v:g} m/s)") from None
            raise
        res = ResponsePSD(f=ff, road=g, **{k: out[i] for i, k in enumerate(_RESPONSES)},
                          speed=v, definition=choice(definition, "definition", tuple(_DEFINITIONS)),
                          static_load=self.static_load,
                          share_above=_share_above(self, _model_of(road), v, d, ff, out)
                          if model else None)
        if model:
            _warn_share(res.share_above, ff[-1], stacklevel=2)
        return res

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
        try:
            phi, g0, g1_, gg1, gg2 = _core._qc_discretize(*self._p, dt)
        except DynroughError as exc:
            if exc.status != -10:
                raise
            raise ValueError(f"dt = {dt:g} s: the car's state transition over one step (A dt) "
                             f"leaves the range of double precision") from None
        return Discretisation(dt=dt, phi=phi, gam0=g0, gam1=g1_, g1=gg1, g2=gg2)

    def simulate(self, profile, speed, *, x0="ramp", g=G_STANDARD, outputs=None, threads=None,
                 out=None):
        """Time-domain response to a road profile driven at constant speed.

        The road is linear between samples and the discretisation is exact for
        it (state-transition matrix with first-order hold): unconditionally
        stable at any speed and sampling. Accelerations come from the equations
        of motion, so ``f_dyn = Ms zs'' + Mt zt''`` to rounding.

        Parameters
        ----------
        profile : Profile or iterable of Profile
            Road elevations z [m] on a uniform grid dx [m] (a ``dr.Profile``), or
            consecutive chunks of one record (see :func:`dynrough.profile.iter_chunks`,
            e.g. ``dr.read_profile(path, chunksize=N)``): then a generator of
            :class:`Simulation` chunks is returned, whose concatenation equals the
            whole-record result bit for bit (the last sample of a chunk, whose z' needs
            the next one, comes with the next chunk).
        speed : float
            Vehicle speed v [m/s], > 0; time step dt = dx / v.
        x0 : {'ramp', 'rest'} or array_like of 4 floats, optional
            Initial state. 'ramp' (default): the steady state moving with the line
            through the first two samples, zs = zt = z[0], zs' = zt' = v (z[1] - z[0]) / dx;
            'rest': static equilibrium on the first sample, zs = zt = z[0], at rest; or
            the state [zs, zt, zs', zt'] [m, m, m/s, m/s].
        g : float, optional
            Gravity [m/s^2], >= 0, for the total load and the lift-off test.
        outputs : sequence of str, optional
            The time series to compute and return, among 'zs', 'zt', 'zs_vel', 'zt_vel',
            'zs_acc', 'zt_acc', 'f_dyn' and 'lift_off' (default: all); the others are
            None in the result. The lift-off count is always kept.
        threads : int, optional
            Threads (>= 1) for records of more than 131072 samples (below that one
            thread is faster than two). Default: every CPU of the process that is not
            busy (the CPUs less the 1-minute load average, this process counted as one:
            on a machine with no idle CPU a second thread only competes with the first).
            The recurrence uses at most two: one from each end of the record (the second
            after a fast pass of the state alone), each claiming the next part as it
            gets to it. The result does not depend on it (bit-identical).
        out : Simulation, optional
            A result of an earlier call on a record of the same number of samples, holding
            (at least) the outputs asked for: its arrays are overwritten with this result and
            returned in a new Simulation, so a loop over many records of one length allocates
            nothing. With all seven outputs of 10^6 samples, fresh arrays are 56 MB whose
            first touch (page faults) costs more than the simulation itself. Only for a
            whole record (a Profile); the arrays must not overlap each other or profile.z.

        Returns
        -------
        Simulation or generator of Simulation
            Time series of the response; ``lift_off`` marks samples where the
            total tyre force is negative (the linear model does not hold there;
            a ``DynroughWarning`` is issued as well).

        Notes
        -----
        Causality and the record's ends (physics.md s. 9). The state at a sample depends
        on the road up to that sample and, through the road linear between samples, on
        the next one; a record cut anywhere reproduces the longer record up to the cut,
        except at its last sample. z' at a sample (the tyre damping term of F_dyn and
        zt'') is the mean of the two adjacent slopes. Before the first sample the road is
        the history the initial state implies: for 'ramp' (and a given state) the first
        slope continued backwards, for 'rest' level at z[0]. The last sample has only the
        slope before it (one-sided), so its F_dyn carries the Ct term of half a slope
        change; leave it out of statistics.

        Why 'ramp' is the default: it is the state the vehicle has had if the road
        before the record continued the record's first step, the least assumption about
        what came before that uses no more of the road than the first step the wheel is
        already on (causal: no look-ahead beyond it). On a pure grade it is the exact
        steady state, F_dyn = 0 from the first sample (physics.md s. 9); 'rest' starts a
        graded road with the vertical velocity v s missing, and the start transient that
        follows is pure artefact (15.7 kN peak for the truck on a 2 % grade at 20 m/s,
        decaying over ~10 s). On a level road the two differ by the first slope only.

        Examples
        --------
        >>> import numpy as np, dynrough as dr
        >>> p = dr.Profile(0.02 * 0.1 * np.arange(100), dx=0.1)   # a 2 % grade
        >>> sim = dr.QuarterCar.passenger_car().simulate(p, speed=10.0)
        >>> float(sim.t[-1]), bool(np.abs(sim.f_dyn).max() < 1e-8), sim.n_lift_off
        (0.99, True, 0)
        >>> again = dr.QuarterCar.truck().simulate(p, speed=10.0, out=sim)  # sim's arrays reused
        >>> again.zs is sim.zs
        True
        """
        v = positive(speed, "speed", "m/s")
        gg = _gravity(g, self)
        mode, xs = (1, None) if type(x0) is str and x0 == "ramp" else _x0_arg(x0)
        mask, want_lift, names = _ALL_OUTPUTS if outputs is None else _outputs_arg(outputs)
        nth = threads if threads is None else _threads_arg(threads)   # checked here, once
        if not isinstance(profile, Profile) and hasattr(profile, "z") and hasattr(profile, "dx"):
            profile = _duck_profile(profile)
        if not isinstance(profile, Profile):
            if isinstance(profile, (str, bytes, np.ndarray)) or not hasattr(profile, "__iter__"):
                raise ValueError(f"profile must be a dynrough.Profile (with .z [m] and .dx [m]) "
                                 f"or an iterable of consecutive Profile chunks, got "
                                 f"{type(profile).__name__}")
            if out is not None:
                raise ValueError("out is for a whole record (a Profile), not for chunks")
            return self._simulate_chunks(profile, v, gg, x0, mask, want_lift, nth)
        z, dx = profile.z, profile.dx
        given = None if out is None else _out_arrays(out, mask, z)
        nth = _threads_arg(threads, z.size)
        if mode == 1 and z.size < 2:
            raise ValueError("profile must have at least 2 samples for x0='ramp'")
        dt = _time_step(dx, v)
        _limits.check("the simulation", arg="profile",
                      memory=z.size * (8.0 * len(names) + want_lift),
                      seconds=z.size * _SIM_SECONDS_PER_SAMPLE, samples=z.size)
        try:
            outs, lift, nl, n = _core._qc_run(*self._p, z, dt, gg, mode, xs, mask, want_lift, nth,
                                              given)
        except DynroughError as exc:
            raise _sim_error(exc, z, v) from None
        return _simulation(outs, lift, nl, z, v, dt, profile.x0, 0.0, (self.ms + self.mt) * gg)

    def _simulate_chunks(self, chunks, v, g, x0, mask, want_lift, nth):
        it = iter_chunks(chunks, "profile")

        def gen():
            stream = None
            for chunk in it:
                if stream is None:
                    stream = SimulationStream(self, v, chunk.dx, x0=x0, g=g, station=chunk.x0)
                    stream._mask, stream._want_lift = mask, want_lift
                    stream._reset_state()
                out = stream.update(chunk, threads=nth)
                if len(out):
                    yield out
            last = stream.finish()
            if len(last):
                yield last

        return gen()

    def stream(self, speed, dx, *, x0="ramp", g=G_STANDARD, outputs=None, station=0.0):
        """A simulation fed chunk by chunk (the state of :meth:`simulate` on chunks).

        Parameters
        ----------
        speed, dx : float
            Speed [m/s] and the sample interval of the record [m], > 0.
        x0, g, outputs
            As for :meth:`simulate`.
        station : float, optional
            Station of the record's first sample [m] (the results' ``x0``).

        Returns
        -------
        SimulationStream
            ``update(chunk)`` and ``finish()`` return :class:`Simulation` chunks; the
            stream can be pickled between calls (e.g. handed to another Dask task).

        Examples
        --------
        >>> import numpy as np, dynrough as dr
        >>> car = dr.QuarterCar.truck()
        >>> z = 0.01 * np.sin(np.arange(1000) * 0.01)
        >>> s = car.stream(20.0, dx=0.05)
        >>> parts = [s.update(dr.Profile(z[:600], 0.05)),
        ...          s.update(dr.Profile(z[600:], 0.05, x0=30.0)), s.finish()]
        >>> whole = car.simulate(dr.Profile(z, 0.05), 20.0)
        >>> bool(np.array_equal(np.concatenate([q.f_dyn for q in parts]), whole.f_dyn))
        True
        """
        return SimulationStream(self, speed, dx, x0=x0, g=g, outputs=outputs, station=station)


class SimulationStream:
    """The state of a quarter-car simulation fed in chunks (see :meth:`QuarterCar.stream`).

    The state lives in the C core as a plain byte block (``dr_qc_state``), held here in a
    ``bytearray``: the object pickles, and resumes where it stopped. Chunks must be
    consecutive samples of one record with the stream's dx.
    """

    def __init__(self, car, speed, dx, *, x0="ramp", g=G_STANDARD, outputs=None, station=0.0):
        if not isinstance(car, QuarterCar):
            raise TypeError(f"car must be a dynrough.QuarterCar, got {type(car).__name__}")
        self.car = car
        self.speed = positive(speed, "speed", "m/s")
        self.dx = positive(dx, "dx", "m")
        _time_step(self.dx, self.speed)
        self.g = _gravity(g, car)
        self._mode, self._xs = _x0_arg(x0)
        self._mask, self._want_lift, _ = _outputs_arg(outputs)
        self.station = scalar(station, "station", unit="m")
        self._reset_state()

    def _reset_state(self):
        dt = self.dx / self.speed
        try:
            self._state = _core._qc_stream_init(*self.car._p, dt, self.g, self._mode,
                                                self._xs, self._mask)
        except DynroughError as exc:
            if exc.status != -10:
                raise
            raise ValueError(f"dx = {self.dx:g} m at speed = {self.speed:g} m/s: the car's "
                             f"state transition over one step dt = {dt:g} s leaves the range "
                             f"of double precision") from None
        self._next = 0            # index of the next sample to come out
        self._zpend = np.empty(0)  # the samples held back
        self._n_in = 0
        self._done = False

    def update(self, chunk, *, threads=None):
        """Feed the next chunk (a Profile continuing the record); return the Simulation of
        the samples now complete (all but the held-back last one(s))."""
        if self._done:
            raise ValueError("the stream is finished; start a new one")
        if not isinstance(chunk, Profile):
            raise TypeError(f"chunk must be a dynrough.Profile, got {type(chunk).__name__}")
        if abs(chunk.dx - self.dx) > 1e-12 * self.dx:
            raise ValueError(f"chunk: dx = {chunk.dx:.17g} m differs from the stream's "
                             f"{self.dx:.17g} m")
        n = chunk.z.size
        names = [k for i, k in enumerate(_OUTPUTS) if self._mask >> i & 1]
        _limits.check(f"simulate on a chunk of {n} samples", arg="chunk",
                      memory=(n + self._zpend.size) * (8.0 * len(names) + self._want_lift),
                      seconds=n * _SIM_SECONDS_PER_SAMPLE, samples=n)
        try:
            outs, lift, nl, k = _core._qc_stream_update(self._state, chunk.z, self._want_lift,
                                                        _threads_arg(threads, n))
        except DynroughError as exc:
            self._done = True
            raise _sim_error(exc, chunk.z, self.speed, "chunk") from None
        zall = np.concatenate((self._zpend, chunk.z)) if self._zpend.size else chunk.z
        self._n_in += n
        return self._emit(outs, lift, nl, k, zall)

    def finish(self):
        """End of the record: the Simulation of the held-back samples (the last one with
        the slope before it alone)."""
        if self._done:
            raise ValueError("the stream is finished; start a new one")
        self._done = True
        try:
            outs, lift, nl, k = _core._qc_stream_finish(self._state, self._want_lift)
        except DynroughError as exc:
            if getattr(exc, "status", None) == -3:
                raise ValueError("the stream was never fed a sample") from None
            raise _sim_error(exc, self._zpend) from None
        return self._emit(outs, lift, nl, k, self._zpend)

    def _emit(self, outs, lift, nl, k, zall):
        z = np.array(zall[:k])
        self._zpend = np.array(zall[k:])
        dt = self.dx / self.speed
        i0 = self._next
        self._next += k
        outs = tuple(None if o is None else o[:k] for o in outs)
        lift = None if lift is None else lift[:k]
        return _simulation(outs, lift, nl, z, self.speed, dt, self.station + i0 * self.dx,
                           i0 * dt, (self.car.ms + self.car.mt) * self.g)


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
    share_above : dict or None
        For a road model: the estimated share [-] of each response's variance that lies
        above ``f[-1]`` (power-law extrapolation of the grid's top octave; 1.0 when the
        variance grows without bound with the band). None for a measured spectrum.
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
    share_above: dict = None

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
        (z' at a sample: mean slope of the two adjacent steps; see
        :meth:`QuarterCar.simulate` for the first and last samples).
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
    t0 : float
        Time of the first sample [s] from the start of the record (0 unless this is a
        later chunk of a streamed record).
    t, x, f_total : ndarray (properties)
        Time [s] from the record's start, station [m] of the tyre, total load
        static_load + f_dyn [N].

    Outputs left out by ``simulate(outputs=...)`` are None.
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
    t0: float = 0.0

    def __len__(self):
        return self.z.size

    def _need(self, name):
        value = getattr(self, name)
        if value is None:
            raise ValueError(f"{name} was not computed: simulate(outputs=...) left it out")
        return value

    @property
    def t(self):
        """Time [s] of each sample, from the start of the record."""
        return self.t0 + self.dt * np.arange(self.z.size)

    @property
    def x(self):
        """Station [m] of the tyre at each sample."""
        return self.x0 + self.speed * self.dt * np.arange(self.z.size)

    @property
    def f_total(self):
        """Total tyre load (Ms + Mt) g + f_dyn [N], compressive positive."""
        return self._need("f_dyn") + self.static_load

    @property
    def lift_off_fraction(self):
        """Fraction of the samples with lift-off [-]."""
        return self.n_lift_off / self.z.size if self.z.size else 0.0

    @property
    def suspension_travel(self):
        """zs - zt [m]."""
        return self._need("zs") - self._need("zt")

    @property
    def tyre_deflection(self):
        """zt - z [m] (negative when the tyre is compressed beyond static)."""
        return self._need("zt") - self.z


# -- helpers -----------------------------------------------------------------

def _omega(omega):
    w = as_array(omega, "omega", ndim=None)
    if w.size and not np.all(np.abs(w) <= _OMEGA_MAX):
        raise ValueError(f"omega must be within +-{_OMEGA_MAX:g} rad/s, got up to "
                         f"{np.abs(w).max():.3g}")
    return w.ravel(), w.shape


def _x0_arg(x0):
    """(mode, state or None) of simulate's x0."""
    if isinstance(x0, str):
        return _X0_MODES[choice(x0, "x0", tuple(_X0_MODES))], None
    if x0 is None:
        raise ValueError("x0 must be 'ramp', 'rest' or an array of 4 floats [zs, zt, zs', zt'] "
                         "[m, m, m/s, m/s], got None")
    xs = as_array(x0, "x0")
    if xs.size != 4:
        raise ValueError(f"x0 must have 4 elements [zs, zt, zs', zt'], got {xs.size}")
    return 2, xs


def _out_arrays(out, mask, z):
    """simulate(out=): the 7-tuple of `out`'s arrays for the outputs in `mask` (None for the
    others), each checked writeable, C-contiguous float64 of z's size, and disjoint from z
    and from each other."""
    if not isinstance(out, Simulation):
        raise TypeError(f"out must be a dynrough.Simulation (an earlier result) or None, got "
                        f"{type(out).__name__}")
    arrays = []
    for q, name in enumerate(_OUTPUTS):
        if not mask >> q & 1:
            arrays.append(None)
            continue
        a = getattr(out, name)
        if a is None:
            raise ValueError(f"out.{name} is None: out must hold every output asked for "
                             f"(an earlier result with these outputs)")
        if not (isinstance(a, np.ndarray) and a.dtype == np.float64 and a.ndim == 1
                and a.flags.c_contiguous and a.flags.writeable):
            raise ValueError(f"out.{name} must be a writeable C-contiguous float64 array")
        if a.size != z.size:
            raise ValueError(f"out.{name} has {a.size} samples, the profile {z.size}: out must "
                             f"come from a record of the same number of samples")
        if np.may_share_memory(a, z) or any(np.may_share_memory(a, b)
                                            for b in arrays if b is not None):
            raise ValueError(f"out.{name} overlaps profile.z or another output of out")
        arrays.append(a)
    return tuple(arrays)


def _outputs_arg(outputs):
    """(bit mask, want lift_off, names) of simulate's outputs."""
    if outputs is None:
        return (1 << len(_OUTPUTS)) - 1, True, list(_OUTPUTS)
    if isinstance(outputs, str) or not hasattr(outputs, "__iter__") or (
            isinstance(outputs, np.ndarray) and outputs.ndim != 1) or (
            hasattr(outputs, "__len__") and len(outputs) > 4 * (len(_OUTPUTS) + 1)):
        raise ValueError(f"outputs must be a sequence of names among "
                         f"{', '.join(_OUTPUTS + ('lift_off',))}, got {show(outputs)}")
    names = list(outputs)
    mask, lift = 0, False
    for name in names:
        key = choice(name, "outputs", _OUTPUTS + ("lift_off",))
        if key == "lift_off":
            lift = True
        else:
            mask |= 1 << _OUTPUTS.index(key)
    return mask, lift, [k for i, k in enumerate(_OUTPUTS) if mask >> i & 1]


_CPUS = []
# records at least this long may use a second thread (the C core's thresholds: below them
# one thread is faster than two; the load average is only read for these)
_THREADS_MIN_WORK = 131072


def _threads_arg(threads, work=None):
    """threads=None: every CPU of the process that is not busy, for long records: the CPUs
    (affinity) less the others' runnable tasks (the 1-minute load average, this process
    counted as one); on a machine with no idle CPU a second thread only competes with the
    first (measured: 1.4x slower on the loaded 2-core test machine)."""
    if threads is None:
        if not _CPUS:   # the CPUs this process may use, read once
            _CPUS.append(_core._cpu_count())
        cpus = _CPUS[0]
        if cpus < 2 or work is None or work < _THREADS_MIN_WORK:
            return cpus if work is None else 1
        try:
            busy = int(os.getloadavg()[0] + 0.5) - 1
        except OSError:
            busy = 0
        return max(1, min(cpus, cpus - busy))
    return integer(threads, "threads", lo=1, hi=64)


def _simulation(outs, lift, nl, z, v, dt, station, t0, static_load):
    # the fields set directly (a frozen dataclass's __init__ costs ~1 us for 15 fields,
    # as much as simulating 400 samples); the same object as Simulation(...) would make
    # (item assignment into the instance dict: 0.6 us against 1.0 us for dict.update(**kw))
    sim = object.__new__(Simulation)
    d = sim.__dict__
    d["z"] = z
    d["zs"], d["zt"], d["zs_vel"], d["zt_vel"], d["zs_acc"], d["zt_acc"], d["f_dyn"] = outs
    d["lift_off"] = lift
    d["n_lift_off"] = int(nl)
    d["speed"] = v
    d["dt"] = dt
    d["x0"] = station
    d["static_load"] = static_load
    d["t0"] = t0
    return sim


def _sim_error(exc, z, v=None, name="profile"):
    """A ValueError naming the input for a C core refusal of simulate."""
    status = getattr(exc, "status", None)
    at = "" if v is None else f" at speed = {v:g} m/s"
    if status == -10:
        return DynroughError(f"{name}.z: the simulation overflowed double precision "
                             f"(|z| up to {np.abs(z).max() if z.size else 0:.3g} m{at}); the "
                             f"elevations, the speed or the car's parameters are too extreme")
    if status == -5:
        return DynroughError(f"{name}.z contains NaN or Inf values; all values must be finite")
    return exc


def _time_step(dx, v):
    """dt = dx / v [s], refused (naming speed and dx) when it leaves the double range."""
    dt = dx / v
    if not 0.0 < dt < math.inf:
        raise ValueError(f"speed = {v:g} m/s and dx = {dx:g} m give a time step dx/speed = "
                         f"{dt:g} s, outside the range of double precision")
    return dt


def _gravity(g, car):
    """g [m/s^2] >= 0, refused when the static load (ms + mt) g overflows."""
    gg = nonnegative(g, "g", "m/s^2")
    if not (car.ms + car.mt) * gg < math.inf:
        raise ValueError(f"g = {gg:g} m/s^2 makes the static load (ms + mt) g overflow")
    return gg


def _as_car(obj, name="car"):
    """A QuarterCar from `obj` (a QuarterCar, or an object with the six parameters, which
    are then validated); a ValueError naming `name` otherwise (as the callers' other
    argument checks)."""
    if isinstance(obj, QuarterCar):
        return obj
    try:
        p = {k: getattr(obj, k) for k in ("ms", "mt", "ks", "cs", "kt", "ct")}
    except AttributeError:
        raise ValueError(f"{name} must be a dynrough.QuarterCar (ms, mt, ks, cs, kt, ct), got "
                        f"{type(obj).__name__}") from None
    try:
        return QuarterCar(**p)
    except ValueError as exc:
        raise ValueError(f"{name}: {exc}") from None


def _duck_profile(obj):
    z = as_array(obj.z, "profile.z", min_size=2)
    dx = positive(obj.dx, "profile.dx", "m")
    x0 = scalar(getattr(obj, "x0", 0.0), "profile.x0", unit="m")
    return Profile(z, dx, x0=x0)


def _check_measured(n, G):
    """Raise the ValueError naming what is wrong with a measured (n, G)."""
    as_array(n, "road.n")
    as_array(G, "road.G")
    if n.min() < 0:
        raise ValueError("road.n must be >= 0 [cycles/m]")
    if G.min() < 0:
        raise ValueError("road.G must be >= 0 [m^3]")


def _road_to_temporal(road, v, f, num, car):
    """(f [Hz], G(f) [m^2/Hz], is_model) from a measured spectrum, a (n, G) tuple, a model
    or an ISO 8608 class letter."""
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
        return n * v, G / v, False
    if not hasattr(road, "evaluate"):
        raise ValueError("road must be a Spectrum (with .n and .G), a model with .evaluate(n), "
                         f"or a tuple (n, G); got {type(road).__name__}")
    if f is None:
        if isinstance(num, bool) or not isinstance(num, (int, np.integer)) or not 2 <= num < 2 ** 53:
            raise ValueError(f"num must be an integer >= 2, got {show(num)}")
        _limits.check("the default frequency grid", arg="num", memory=11 * 8.0 * num,
                      samples=num)
        f_hop = car.natural_frequencies().undamped[1]
        lo, hi = _ISO_BAND[0] * v, max(_ISO_BAND[1] * v, _COVER * f_hop)
        if not (lo > 0.0 and hi < math.inf):
            raise ValueError(f"speed = {v:g} m/s puts the default frequency grid "
                             f"({lo:g} to {hi:g} Hz) outside the range of double precision")
        ff = np.geomspace(lo, hi, int(num))
    else:
        ff = as_array(f, "f")
        if ff.min() < 0:
            raise ValueError("f must be >= 0 [Hz]")
        if ff.size > 1 and np.any(ff[1:] <= ff[:-1]):
            raise ValueError("f must be strictly increasing")
    try:
        G = as_array(road.evaluate(ff / v), "road.evaluate(f / speed)")
    except ValueError as exc:
        raise ValueError(f"road (evaluated at n = f / speed): {exc}") from None
    if G.size != ff.size:
        raise ValueError(f"road.evaluate returned {G.size} values for {ff.size} frequencies")
    if G.min() < 0:
        raise ValueError("road.evaluate(n) must be >= 0 [m^3]")
    return ff, G / v, True


def _tail_shares(f, psds, base_var):
    """Power-law tail above f[-1] of each PSD over the total: (tail, law slope) per name."""
    out = {}
    top = f >= 0.5 * f[-1]
    if np.count_nonzero(top) < 2:
        top = np.zeros(f.size, bool)
        top[-2:] = True
    lf = np.log(f[top]) if np.all(f[top] > 0) else None
    for name, S in zip(_RESPONSES, psds):
        St = S[top]
        if lf is None or not np.all(St > 0):
            out[name] = 0.0
            continue
        a = float(np.polyfit(lf, np.log(St), 1)[0])
        out[name] = math.inf if a >= -1.0 else float(S[-1] * f[-1] / (-a - 1.0))
    return out


def _share_above(car, road, v, d, f, psds):
    """Share of each response variance above f[-1] for a road model: the response computed
    on an extension of the grid up to 4 times the wheel-hop frequency (when the grid stops
    below it), then the power law fitted in log-log to the top octave, integrated to
    infinity; over the total. 1.0 when the variance grows without bound with the band."""
    var = {k: float(np.trapezoid(S, f)) for k, S in zip(_RESPONSES, psds)}
    f_hop = car.natural_frequencies().undamped[1]
    extra = dict.fromkeys(_RESPONSES, 0.0)
    fe, pe = f, psds
    if f[-1] > 0 and f[-1] < _COVER * f_hop:
        fe = np.geomspace(f[-1], _COVER * f_hop, 512)
        try:
            ge = as_array(road.evaluate(fe / v), "road.evaluate(f / speed)") / v
        except ValueError as exc:
            raise ValueError(f"road (evaluated at n = f / speed above the grid): {exc}") from None
        if ge.size == fe.size and np.all(ge >= 0):
            pe = _core._qc_response_psd(*car._p, fe, ge, d)
            extra = {k: float(np.trapezoid(S, fe)) for k, S in zip(_RESPONSES, pe)}
        else:
            fe, pe = f, psds
    tail = _tail_shares(fe, pe, var)
    out = {}
    for k in _RESPONSES:
        above = extra[k] + tail[k]
        total = var[k] + above
        out[k] = 1.0 if math.isinf(above) else (above / total if total > 0 else 0.0)
    return out


def _model_of(road):
    if isinstance(road, str):
        from .spectrum import ISO8608

        return ISO8608(road)
    return road


def _warn_share(share, f_top, stacklevel):
    big = {k: v for k, v in share.items() if v > _TAIL_WARN}
    if not big:
        return
    words = ", ".join(f"{k} {'unbounded' if v >= 1.0 else f'{100 * v:.0f} %'}"
                      for k, v in sorted(big.items(), key=lambda kv: -kv[1]))
    warnings.warn(f"the frequency grid (to {f_top:.3g} Hz) leaves out part of the road "
                  f"model's response variance (share above the grid: {words}); extend f, "
                  f"or band-limit the road model", DynroughWarning, stacklevel=stacklevel + 1)


__all__ = ["QuarterCar", "Modes", "Discretisation", "ResponsePSD", "ResponseRMS", "Simulation",
           "SimulationStream", "G_STANDARD"]

"""Pavement: an Euler-Bernoulli beam on a Kelvin (spring + dashpot) foundation
under a moving wheel load (paper section 3.3, ``docs/physics.md`` section 4).

Two models share one parameter set, :class:`Pavement` (per unit-width strip, SI):

* the infinite beam in the moving frame: moving receptance ``H(Omega; v)`` by
  residues of the dispersion quartic, the steady bowl of a constant load, and the
  deflection under a load of any history by FFT filtering;
* the simply supported span of length ``L`` (the paper's model): modal
  superposition with exact per-mode time stepping.

Signs: the load ``F`` is down positive [N], the deflection ``w`` is down positive
[m] (the surface displacement is ``z_r = -w``); harmonics are ``e^{+i Omega t}``;
the load moves in +x, ``xi = x - v t`` is the distance ahead of the load.
"""
import math
import os
import warnings
from dataclasses import dataclass

import numpy as np

from . import _core, _fir, _limits
from ._core import DynroughError, DynroughWarning
from ._warnings import CriticalSpeedWarning
from ._validate import as_array, integer, nonnegative, positive, scalar

_MAX_MODES = 20000
#: Largest |Omega| [rad/s] the receptance is evaluated at: the dispersion quartic's terms
#: reach the range of double precision near 1e40 (Omega^8), and H ~ Omega^-3/2 is 1e-45 m/N
#: at 1e30 for any pavement.
_OMEGA_MAX = 1e30


@dataclass(frozen=True)
class SpanModes:
    """Modal parameters of a simply supported span (mode n = 1..N is ``sin(k_n x)``).

    Each modal coordinate obeys
    ``q_n'' + 2 zeta_n omega_n q_n' + omega_n^2 q_n = gain F(t) sin(k_n x_F(t))``
    while the load is on the span.

    Attributes
    ----------
    k : ndarray
        Wavenumbers ``n pi / L`` [rad/m].
    omega : ndarray
        Undamped modal frequencies ``sqrt((EI k^4 + K)/m)`` [rad/s].
    zeta : ndarray
        Modal damping ratios ``C / (2 m omega)`` [-] (> 1: overdamped mode).
    gain : float
        Modal force factor ``2 / (m L)`` [1/kg].
    """

    k: np.ndarray
    omega: np.ndarray
    zeta: np.ndarray
    gain: float


def _exp(x):
    """math.exp, inf beyond the double range (a derived quantity the constructor refuses)."""
    return math.exp(x) if x < 709.0 else math.inf


@dataclass(frozen=True)
class Pavement:
    """A pavement strip as a beam on a Kelvin foundation (per unit width, SI).

    ``EI w'''' + K w + C w_t + m w_tt = F(t) delta(x - v t)``.

    Parameters
    ----------
    EI : float
        Bending stiffness [N m^2], > 0.
    m : float
        Mass per unit length [kg/m], > 0.
    K : float
        Foundation (subgrade) stiffness per unit length [N/m^2], > 0 for the
        infinite beam; K = 0 (no foundation) is accepted for a span only.
    C : float, optional
        Foundation viscous damping per unit length [N s/m^2], >= 0. Default 0.

    Examples
    --------
    >>> import dynrough as dr
    >>> pav = dr.Pavement.concrete()
    >>> round(pav.beta, 4), round(pav.critical_speed, 1), round(pav.damping_ratio, 3)
    (0.7521, 383.8, 0.1)
    >>> round(pav.static_deflection(50e3) * 1e3, 4)   # mm under a 50 kN wheel
    0.3761
    """

    EI: float
    m: float
    K: float
    C: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "EI", positive(self.EI, "EI", "N m^2"))
        object.__setattr__(self, "m", positive(self.m, "m", "kg/m"))
        object.__setattr__(self, "K", nonnegative(self.K, "K", "N/m^2"))
        object.__setattr__(self, "C", nonnegative(self.C, "C", "N s/m^2"))
        for what, v in (("beta", self.beta), ("critical_speed", self.critical_speed),
                        ("cutoff_frequency", self.cutoff_frequency)):
            if not (math.isfinite(v) and (v > 0.0 or self.K == 0.0)):
                raise ValueError(f"EI = {self.EI:g} N m^2, m = {self.m:g} kg/m and K = "
                                 f"{self.K:g} N/m^2 are so extreme that the pavement's {what} "
                                 f"leaves the range of double precision")

    # ---- constructors -------------------------------------------------
    @classmethod
    def from_layer(cls, E, h, width=1.0, density=2400.0, subgrade_modulus=5.0e7,
                   damping_ratio=0.1):
        """A strip of a slab of thickness `h` on a subgrade.

        Parameters
        ----------
        E : float
            Young's modulus of the layer [Pa], > 0.
        h : float
            Layer thickness [m], > 0.
        width : float, optional
            Strip width b [m], > 0. Default 1.
        density : float, optional
            Layer density [kg/m^3], > 0. Default 2400.
        subgrade_modulus : float, optional
            Modulus of subgrade reaction k_s [N/m^3], > 0. Default 5e7.
        damping_ratio : float, optional
            Foundation damping ratio ``zeta0 = C / (2 sqrt(K m))`` [-], >= 0. Default 0.1.

        Returns
        -------
        Pavement
            ``EI = E b h^3/12``, ``m = density b h``, ``K = k_s b``,
            ``C = 2 zeta0 sqrt(K m)``.

        Examples
        --------
        >>> import dynrough as dr
        >>> pav = dr.Pavement.from_layer(E=5e9, h=0.18, width=1.0, density=2400,
        ...                              subgrade_modulus=4e7, damping_ratio=0.2)
        >>> round(pav.EI), round(pav.m, 6), pav.K
        (2430000, 432.0, 40000000.0)
        """
        E = positive(E, "E", "Pa")
        h = positive(h, "h", "m")
        b = positive(width, "width", "m")
        rho = positive(density, "density", "kg/m^3")
        ks = positive(subgrade_modulus, "subgrade_modulus", "N/m^3")
        z = nonnegative(damping_ratio, "damping_ratio")
        try:
            m = rho * b * h
            K = ks * b
            return cls(EI=E * b * h ** 3 / 12.0, m=m, K=K, C=2.0 * z * math.sqrt(K * m))
        except (ValueError, OverflowError) as exc:   # h ** 3 raises OverflowError
            raise ValueError(f"E = {E:g} Pa, h = {h:g} m, width = {b:g} m, density = {rho:g} "
                             f"kg/m^3, subgrade_modulus = {ks:g} N/m^3 and damping_ratio = "
                             f"{z:g} give no representable pavement: {exc}") from None

    @classmethod
    def concrete(cls, damping_ratio=0.1, width=1.0):
        """Concrete slab of physics.md section 7: E 30 GPa, h 0.25 m, 2400 kg/m^3,
        k_s 50 MN/m^3 (EI 3.90625e7 N m^2, m 600 kg/m, K 5e7 N/m^2 per metre width).

        Parameters
        ----------
        damping_ratio : float, optional
            Foundation damping ratio zeta0 [-], >= 0. Default 0.1.
        width : float, optional
            Strip width [m], > 0. Default 1.

        Examples
        --------
        >>> import dynrough as dr
        >>> dr.Pavement.concrete().EI
        39062500.0
        """
        return cls.from_layer(E=30e9, h=0.25, width=width, density=2400.0,
                              subgrade_modulus=5.0e7, damping_ratio=damping_ratio)

    @classmethod
    def asphalt(cls, damping_ratio=0.2, width=1.0):
        """Asphalt-equivalent layer of physics.md section 7: E 5 GPa, h 0.18 m,
        2400 kg/m^3, k_s 40 MN/m^3 (EI 2.43e6 N m^2, m 432 kg/m, K 4e7 N/m^2).

        Parameters
        ----------
        damping_ratio : float, optional
            Foundation damping ratio zeta0 [-], >= 0. Default 0.2.
        width : float, optional
            Strip width [m], > 0. Default 1.

        Examples
        --------
        >>> import dynrough as dr
        >>> round(dr.Pavement.asphalt().critical_speed)
        214
        """
        return cls.from_layer(E=5e9, h=0.18, width=width, density=2400.0,
                              subgrade_modulus=4.0e7, damping_ratio=damping_ratio)

    # ---- derived quantities --------------------------------------------
    @property
    def beta(self):
        """Winkler wavenumber ``(K / 4 EI)^(1/4)`` [1/m] (0 without foundation)."""
        b = (self.K / (4.0 * self.EI)) ** 0.25
        if (math.isfinite(b) and b > 0.0) or self.K == 0.0:
            return b
        return math.exp(0.25 * (math.log(self.K) - math.log(4.0) - math.log(self.EI)))

    @property
    def critical_speed(self):
        """Critical speed ``(4 K EI / m^2)^(1/4)`` [m/s] of the infinite beam (0 if K = 0)."""
        try:
            v = (4.0 * self.K * self.EI / self.m ** 2) ** 0.25
            if (math.isfinite(v) and v > 0.0) or self.K == 0.0:
                return v
        except (OverflowError, ZeroDivisionError):   # m ** 2 beyond the double range
            pass
        return _exp(0.25 * (math.log(4.0) + math.log(self.K) + math.log(self.EI))
                    - 0.5 * math.log(self.m))

    @property
    def cutoff_frequency(self):
        """Cut-off angular frequency ``sqrt(K/m)`` [rad/s]."""
        w = math.sqrt(self.K / self.m)
        return w if (math.isfinite(w) and w > 0.0) or self.K == 0.0 else \
            _exp(0.5 * (math.log(self.K) - math.log(self.m)))

    @property
    def damping_ratio(self):
        """Foundation damping ratio ``C / (2 sqrt(K m))`` [-] (inf if K = 0 < C, 0 if C = 0)."""
        if self.C == 0.0:
            return 0.0
        if self.K == 0.0:
            return math.inf
        return self.C / (2.0 * math.sqrt(self.K * self.m))

    # ---- helpers ---------------------------------------------------------
    def _params(self):
        return self.EI, self.m, self.K, self.C

    def _need_foundation(self, what):
        if self.K <= 0.0:
            raise ValueError(f"K must be > 0 [N/m^2] for {what} (the infinite beam needs a "
                             f"foundation); got K = {self.K:g}. Without a foundation use a "
                             f"finite span (span=...)")

    def _speed(self, speed, *, span, stacklevel=3):
        v = positive(speed, "speed", "m/s") if span else nonnegative(speed, "speed", "m/s")
        if self.K > 0.0 and v >= self.critical_speed:
            warnings.warn(f"speed {v:g} m/s is at or above the critical speed "
                          f"{self.critical_speed:.4g} m/s of the beam: near it the steady "
                          f"response is governed by the damping alone", CriticalSpeedWarning,
                          stacklevel=stacklevel)
        return v

    def _call(self, fn, *args, context=""):
        """Call a C kernel. Its warning conditions are decided here, from the arguments (the
        wrappers return them silently): no global warning filter is touched, so threads do
        not disturb each other's warnings."""
        try:
            return fn(*args)
        except DynroughError as exc:
            if getattr(exc, "status", None) == -7:
                zeta = 0.01
                c_hint = 2 * zeta * math.sqrt(self.K * self.m) if self.K > 0 else 0.0
                raise ValueError(
                    f"C = {self.C:g} N s/m^2: {context}the dispersion relation has a "
                    f"real root (undamped, a wave radiates energy there, or the speed is "
                    f"critical), so the response is not defined without damping. Use a "
                    f"small damping, e.g. damping_ratio {zeta} (C = {c_hint:.4g} N s/m^2)"
                ) from None
            raise

    @staticmethod
    def _flat(x, name):
        """(flat float64 array, output shape) of an array-like or scalar input."""
        a = as_array(x, name, ndim=None)       # first: it names a ragged or bad input
        return a.ravel(), np.shape(x)

    @classmethod
    def _omega(cls, omega):
        om, shape = cls._flat(omega, "omega")
        if om.size and np.max(np.abs(om)) > _OMEGA_MAX:
            raise ValueError(f"omega must be within +-{_OMEGA_MAX:g} rad/s (the receptance "
                             f"is below 1e-45 m/N beyond), got {np.max(np.abs(om)):g}")
        return om, shape

    @staticmethod
    def _threads(threads):
        if threads is None:
            return max(1, min(2, os.cpu_count() or 1))
        return integer(threads, "threads", lo=1, hi=64)

    # ---- static ----------------------------------------------------------
    def static_deflection(self, P, x=None):
        """Static deflection of the infinite beam under a point load.

        Parameters
        ----------
        P : float
            Load [N], down positive.
        x : array_like, optional
            Distances from the load [m]. Without it, the deflection under the load.

        Returns
        -------
        float or ndarray
            ``P beta / 2K`` [m] under the load, or the shape
            ``(P beta/2K) e^{-beta|x|} (cos beta x + sin beta|x|)`` [m] at `x`.

        Examples
        --------
        >>> import dynrough as dr
        >>> w = dr.Pavement.concrete().static_deflection(50e3, x=[0.0, 3.0])
        >>> [round(float(v) * 1e6, 2) for v in w]   # micrometres
        [376.06, 5.55]
        """
        self._need_foundation("static_deflection")
        P = scalar(P, "P", unit="N")
        if x is None:
            return P * self.beta / (2.0 * self.K)
        xa, shape = self._flat(x, "x")
        w = self._call(_core._beam_static_shape, self.EI, self.K, P, xa)
        return w.reshape(shape) if shape else float(w[0])

    # ---- infinite beam ---------------------------------------------------
    def receptance(self, omega, speed=0.0):
        """Moving receptance ``H(Omega; v)`` of the infinite beam [m/N].

        The deflection under a load ``F e^{i Omega t}`` moving at `speed` is
        ``H F e^{i Omega t}``; ``H = (1/2 pi) int dk / D(k)`` is evaluated exactly by
        residues at the roots of the dispersion quartic with ``Im k > 0``.

        Parameters
        ----------
        omega : array_like
            Angular frequency of the load in the moving frame [rad/s], any sign.
        speed : float, optional
            Load speed v [m/s], >= 0. Default 0.

        Returns
        -------
        ndarray of complex
            H, same shape as `omega` [m/N]; ``H(-Omega) = conj H(Omega)``.

        Raises
        ------
        ValueError
            With C = 0 where the quartic has a real root (above the cut-off, or at
            and above the critical speed): the undamped response is not defined.

        Examples
        --------
        >>> import dynrough as dr
        >>> pav = dr.Pavement(EI=4e7, m=600.0, K=5e7, C=2 * 0.05 * (5e7 * 600) ** 0.5)
        >>> H = pav.receptance(0.5 * pav.cutoff_frequency, 0.5 * pav.critical_speed)
        >>> print(f"{H.real:.6e} {H.imag:.6e}")
        1.386831e-08 -2.429589e-09
        """
        self._need_foundation("receptance")
        om, shape = self._omega(omega)
        v = self._speed(speed, span=False)
        H = self._call(_core._beam_receptance, *self._params(), v, om,
                       context=f"at speed {v:g} m/s ")
        return H.reshape(shape) if shape else complex(H[0])

    def stationary_receptance(self, omega):
        """Receptance of the infinite beam under a fixed harmonic load [m/N], in closed
        form ``1 / (2 sqrt(2) EI^(1/4) a^(3/4))``, ``a = K - m Omega^2 + i C Omega``.

        Parameters
        ----------
        omega : array_like
            Angular frequency [rad/s].

        Returns
        -------
        ndarray of complex
            Same shape as `omega` [m/N].

        Examples
        --------
        >>> import dynrough as dr
        >>> pav = dr.Pavement.concrete()
        >>> bool(abs(pav.stationary_receptance(0.0) - pav.beta / (2 * pav.K)) < 1e-20)
        True
        """
        self._need_foundation("stationary_receptance")
        om, shape = self._omega(omega)
        H = self._call(_core._beam_receptance, *self._params(), -1.0, om)
        return H.reshape(shape) if shape else complex(H[0])

    def deflection_bowl(self, P, speed, xi):
        """Steady deflection bowl of a constant load moving on the infinite beam.

        Parameters
        ----------
        P : float
            Load [N], down positive.
        speed : float
            Load speed v [m/s], >= 0.
        xi : array_like
            Position relative to the load ``x - v t`` [m] (> 0 ahead, < 0 behind).

        Returns
        -------
        ndarray
            Deflection u(xi) [m], down positive, same shape as `xi`.

        Examples
        --------
        >>> import dynrough as dr
        >>> pav = dr.Pavement.concrete(damping_ratio=0.0)
        >>> u = pav.deflection_bowl(50e3, 0.5 * pav.critical_speed, 0.0)
        >>> round(u / pav.static_deflection(50e3), 6)   # 1/sqrt(1 - 0.5^2)
        1.154701
        """
        self._need_foundation("deflection_bowl")
        P = scalar(P, "P", unit="N")
        v = self._speed(speed, span=False)
        xa, shape = self._flat(xi, "xi")
        u = self._call(_core._beam_bowl, *self._params(), v, P, xa, context=f"at speed {v:g} m/s ")
        return u.reshape(shape) if shape else float(u[0])

    def deflection_under_load(self, F, dt, speed, *, span=None, x_start=0.0, modes=None,
                              tol=1e-3, memory_tol=1e-10, threads=None):
        """Deflection under a moving load of any history, ``w(x_F(t), t)``.

        Infinite beam (``span=None``): the load is linear between samples (first-order
        hold) and the deflection under it is the causal convolution
        ``w_j = F_0 H(0; v) + sum_{i >= 0} c_i (F_{j-i} - F_0)``: the first sample's load
        has stood since ``t = -inf`` (its steady bowl), the rest switches on at ``t = 0``.
        The kernel ``c_i = int h(s) Lambda(s/dt - i) ds`` (h the impulse response of the
        moving receptance, zero before the load arrives; Lambda the unit hat) comes from
        its discrete-time transfer function, the alias sum of ``H(Omega; v)
        sinc^2(Omega dt/2)`` over the sampling frequency (exact H on a table of sigma/32
        steps, sigma the slowest decay rate of the beam's free waves: relative error
        ~1e-7), and is truncated where it has decayed below `memory_tol` of its largest
        tap, ``~ln(1/memory_tol) / (sigma dt)`` samples.  Nothing depends on the load after
        a sample, so a record cut anywhere gives the same deflection up to the cut, and the
        record's end does not ring.  Kernels are cached per beam, speed and dt.  Needs
        C > 0.

        Span (``span=L``): simply supported beam of length L, the load entering at
        ``x_start`` at ``t = 0`` (the beam at rest; ``x_start < 0``: the load enters
        later), acting while ``0 <= x_F <= L``, free vibration after.  Modal
        superposition ``w = sum q_n(t) sin(k_n x)``; each mode is stepped exactly for
        `F` piecewise linear between samples, with the ``sin(k_n x_F(t))`` factor of
        its force integrated exactly (no stability limit, any damping including
        overdamped modes); modes run in parallel on `threads`.  Returns 0 while the
        load is off the span.

        Parameters
        ----------
        F : array_like, shape (nt,)
            Load history [N], down positive, sampled at ``t_j = j dt``.
        dt : float
            Sample interval [s], > 0.
        speed : float
            Load speed v [m/s], >= 0 (> 0 on a span).
        span : float, optional
            Span length L [m], >= speed * dt; None (default) for the infinite beam.
        x_start : float, optional
            Span only: load position at t = 0 [m], < L. Default 0.
        modes : int, optional
            Span only: number of modes; default from `tol`.
        tol : float, optional
            Span only: relative modal truncation of the under-load deflection; the
            series converges like N^-3 and N is the smallest with the static tail
            bound ``2 L^3 / (3 pi^4 EI N^3) <= tol * min(beta/2K, L^3/48EI)``
            (at most 20000 modes). Default 1e-3.
        memory_tol : float, optional
            Infinite beam only: the kernel's truncation (see above), in [1e-14, 1e-3].
            Default 1e-10.
        threads : int, optional
            Worker threads, default min(2, cpu count) (infinite beam: above 2^18 samples).

        Returns
        -------
        ndarray, shape (nt,)
            Deflection under the load [m], down positive.

        Examples
        --------
        >>> import numpy as np, dynrough as dr
        >>> pav = dr.Pavement.concrete()
        >>> w = pav.deflection_under_load(np.full(2000, 50e3), 1e-3, 30.0)
        >>> round(float(w[0]) * 1e3, 4)     # mm, steady state of a constant load
        0.3772
        >>> ws = pav.deflection_under_load(np.full(2001, 50e3), 1e-3, 30.0, span=60.0)
        >>> round(float(ws[1000]) * 1e3, 3) # mm, load at midspan
        0.377
        """
        Fa = as_array(F, "F")
        dt = positive(dt, "dt", "s")
        if span is None:
            self._need_foundation("deflection_under_load without span")
            v = self._speed(speed, span=False)
            if self.C <= 0.0:
                raise ValueError("C must be > 0 [N s/m^2] for the infinite-beam "
                                 "deflection_under_load: without damping the beam's memory is "
                                 "unbounded and the receptance has real roots above the "
                                 "cut-off; use a small damping, e.g. damping_ratio 0.01")
            mt = scalar(memory_tol, "memory_tol", lo=1e-14, hi=1e-3)
            thr = None if threads is None else self._threads(threads)
            kern, h0 = self._call(_fir.beam_kernel, self._params(), v, dt, mt,
                                  context=f"at speed {v:g} m/s ")
            stream = _fir.Stream(("beam", self._params(), v, dt, mt), kern, Fa.size, thr)
            dF = Fa - Fa[0]
            if not np.all(np.isfinite(dF)):
                raise ValueError(f"F: loads up to {np.max(np.abs(Fa)):.3g} N overflow double "
                                 f"precision (F - F[0]); give the load history in newtons")
            return Fa[0] * h0 + stream.run(dF)[0]
        w, _ = self._span(Fa, dt, speed, span, x_start, modes, tol, threads, None, True)
        return w

    def deflection_field(self, F, dt, speed, *, span, x, x_start=0.0, modes=None, tol=1e-3,
                         threads=None):
        """Deflection w(x, t) of a simply supported span under a moving load.

        Same model and arguments as :meth:`deflection_under_load` with `span`.

        Parameters
        ----------
        F : array_like, shape (nt,)
            Load history [N], down positive, at ``t_j = j dt``.
        dt : float
            Sample interval [s], > 0.
        speed : float
            Load speed [m/s], > 0.
        span : float
            Span length L [m], >= speed * dt.
        x : array_like, shape (nx,)
            Stations on the span [m], 0 <= x <= L.
        x_start, modes, tol, threads
            As in :meth:`deflection_under_load`.

        Returns
        -------
        ndarray, shape (nx, nt)
            ``W[i, j] = w(x_i, t_j)`` [m], down positive.

        Examples
        --------
        >>> import numpy as np, dynrough as dr
        >>> pav = dr.Pavement(EI=3.90625e7, m=600.0, K=0.0)     # no foundation
        >>> W = pav.deflection_field(np.full(1001, 1e4), 1000.0, 1e-5, span=10.0, x=[5.0])
        >>> round(float(W[0, 500]) / (1e4 * 10.0 ** 3 / (48 * 3.90625e7)), 4)   # PL^3/48EI, 7 modes
        0.9997
        """
        Fa = as_array(F, "F")
        xa = as_array(x, "x")
        L = positive(span, "span", "m")
        if np.any(xa < 0.0) or np.any(xa > L):
            raise ValueError(f"x must lie on the span, in [0, {L:g}] m; got values in "
                             f"[{xa.min():g}, {xa.max():g}]")
        _, W = self._span(Fa, dt, speed, L, x_start, modes, tol, threads, xa, False)
        return W

    def _span(self, Fa, dt, speed, span, x_start, modes, tol, threads, x, want_w):
        dt = positive(dt, "dt", "s")
        L = positive(span, "span", "m")
        v = self._speed(speed, span=True, stacklevel=4)
        if L < v * dt:
            raise ValueError(f"span must be at least one sample of travel, speed*dt = "
                             f"{v * dt:g} m; got {L:g} m")
        if Fa.size < 2:
            raise ValueError(f"F must have at least 2 samples on a span, got {Fa.size}")
        x0 = scalar(x_start, "x_start", hi=L, hi_open=True, unit="m")
        N = self.span_mode_count(L, tol) if modes is None else integer(
            modes, "modes", lo=1, hi=10 ** 6)
        return self._call(_core._span_response, *self._params(), L, v, x0, Fa, dt, N,
                          self._threads(threads), x, int(want_w))

    # ---- span modes (for coupling) ----------------------------------------
    def span_mode_count(self, span, tol=1e-3):
        """Number of modes for a relative truncation `tol` of the under-load deflection
        of a span (static tail bound, convergence like N^-3; at most 20000).

        Parameters
        ----------
        span : float
            Span length [m], > 0.
        tol : float, optional
            Relative tolerance, > 0. Default 1e-3.

        Returns
        -------
        int

        Examples
        --------
        >>> import dynrough as dr
        >>> dr.Pavement.concrete().span_mode_count(100.0, 1e-3)
        286
        """
        L = positive(span, "span", "m")
        t = positive(tol, "tol")
        n = self._call(_core._span_modes_for_tol, self.EI, self.K, L, t, _MAX_MODES)
        if n >= _MAX_MODES:
            warnings.warn(f"the modal series is truncated: a relative tolerance of {t:g} on a "
                          f"{L:g} m span needs more than {_MAX_MODES} modes; using "
                          f"{_MAX_MODES}", DynroughWarning, stacklevel=3)
        return n

    def span_modes(self, span, modes):
        """Modal parameters of the simply supported span (see :class:`SpanModes`).

        Parameters
        ----------
        span : float
            Span length [m], > 0.
        modes : int
            Number of modes, >= 1.

        Returns
        -------
        SpanModes

        Examples
        --------
        >>> import dynrough as dr
        >>> sm = dr.Pavement.concrete().span_modes(100.0, 3)
        >>> round(float(sm.omega[0]), 3), round(sm.gain, 8)
        (288.675, 3.333e-05)
        """
        L = positive(span, "span", "m")
        N = integer(modes, "modes", lo=1, hi=10 ** 6)
        try:
            k, om, ze, g = self._call(_core._span_modes, *self._params(), L, N)
        except DynroughError as exc:
            if exc.status != -10:
                raise
            raise ValueError(f"span = {L:g} m: the modes' wavenumbers n pi / span or "
                             f"frequencies leave the range of double precision") from None
        return SpanModes(k=k, omega=om, zeta=ze, gain=g)

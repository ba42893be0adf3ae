"""Simply supported span under a moving load: modal solution with exact per-mode
stepping (physics.md sections 4 and 6) against closed forms, published tables,
the infinite beam and an independent ODE integration."""
import math
import warnings

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import dynrough as dr
from dynrough import _core

EI, M = 3.90625e7, 600.0


def test_slow_crossing_no_foundation():
    # K = 0: with the load at midspan, w(L/2) = P L^3 / (48 EI).  Undamped, the onset of
    # the modal force leaves a free vibration of relative size kappa_1/omega_1 = 1.2e-7
    # at v = 1e-5 m/s; 400 modes leave a tail of 3e-9.
    pav = dr.Pavement(EI, M, 0.0)
    L, P, v = 10.0, 1e4, 1e-5
    nt = 1001
    dt = L / v / (nt - 1)
    w = pav.deflection_under_load(np.full(nt, P), dt, v, span=L, modes=400)
    assert math.isclose(w[500], P * L ** 3 / (48 * EI), rel_tol=1e-6)
    W = pav.deflection_field(np.full(nt, P), dt, v, span=L, x=[L / 2], modes=400)
    assert math.isclose(W[0, 500], w[500], rel_tol=1e-12)


def test_slow_crossing_with_foundation_series():
    # K > 0: the finite-beam static series sum_n (2P/L) sin(k_n a) sin(k_n x)/(EI k_n^4 + K)
    # (numpy, independent of the solver) at the load a = x and beside it; damping kills the
    # onset transient (zeta ~ 0.1 at omega_1 = 289 rad/s: e^{-29 t}).  The quasi-static
    # response lags by the damping, q = f/w^2 - 2 a f'/w^4, f' ~ k_n v f: the modes that
    # carry the bowl have k_n ~ beta and omega_n ~ omega0, so the lag is ~ 2 zeta0 beta v /
    # omega0 = 5e-7 of the deflection at v = 1e-3 m/s
    pav = dr.Pavement.concrete()
    L, P, v, N = 30.0, 5e4, 1e-3, 300
    nt = 3001
    dt = L / v / (nt - 1)
    F = np.full(nt, P)
    w = pav.deflection_under_load(F, dt, v, span=L, modes=N)
    xs = np.array([7.5, 10.0, 15.0])
    W = pav.deflection_field(F, dt, v, span=L, x=xs, modes=N)
    k = np.arange(1, N + 1) * np.pi / L
    for j in (1000, 1500):
        a = v * j * dt
        ser = (2 * P / L) * np.sin(k * a) / (EI * k ** 4 + pav.K)
        # the same N-term sum, up to the damping lag above
        tol = 1e-6 * abs(w[j])
        assert abs(w[j] - np.sum(ser * np.sin(k * a))) <= tol
        np.testing.assert_allclose(W[:, j], np.sin(np.outer(xs, k)) @ ser, rtol=0, atol=tol)
    # and the long span, load far from the supports, is the infinite Winkler beam
    assert math.isclose(w[1500], pav.static_deflection(P), rel_tol=2e-3)


FRYBA = [(0.1, 1.1125), (0.25, 1.2761), (0.5, 1.7305), (0.617, 1.7571), (0.75, 1.7266),
         (1.0, 1.5708)]


@pytest.mark.parametrize("alpha, ref", FRYBA)
def test_fryba_table(alpha, ref):
    # K = C = 0, constant P: max midspan deflection during the crossing / v0,
    # v0 = 2 P L^3/(pi^4 EI), alpha = v L/(pi sqrt(EI/m)).  Table to 4 decimals: half a
    # unit.  60 modes (midspan series tail ~ n^-4: 1e-7); 20000 steps a crossing (the
    # sampled maximum is low by ~ (pi/20000)^2 at most)
    pav = dr.Pavement(EI, M, 0.0)
    L, P = 20.0, 5e4
    v = alpha * np.pi * math.sqrt(EI / M) / L
    nt = 20001
    dt = L / v / (nt - 1)
    W = pav.deflection_field(np.full(nt, P), dt, v, span=L, x=[L / 2], modes=60)
    v0 = 2 * P * L ** 3 / (np.pi ** 4 * EI)
    assert abs(W[0].max() / v0 - ref) <= 5e-5


def test_fryba_exit_exact():
    # alpha = 1: the midspan deflection at the exit time is exactly (pi/2) v0.
    # Stepping is exact for a constant load; 400 modes: the tail is < 1e-9 v0
    pav = dr.Pavement(EI, M, 0.0)
    L, P = 20.0, 5e4
    v = np.pi * math.sqrt(EI / M) / L
    nt = 801
    dt = L / v / (nt - 1)
    W = pav.deflection_field(np.full(nt, P), dt, v, span=L, x=[L / 2], modes=400)
    v0 = 2 * P * L ** 3 / (np.pi ** 4 * EI)
    assert math.isclose(W[0, -1], np.pi / 2 * v0, rel_tol=1e-8)


@pytest.mark.parametrize("N, ref_mm", [(100, 0.372827), (200, 0.376638), (400, 0.377117),
                                       (800, 0.377177)])
def test_finite_converges_to_infinite(N, ref_mm):
    # physics.md section 6: concrete, L = 100 m, v = 30 m/s, P = 50 kN, under-load
    # midspan deflection by number of modes (6 digits: half a unit in the last)
    pav = dr.Pavement.concrete()
    L, v, P = 100.0, 30.0, 5e4
    nh = 500
    dt = L / (2 * v) / nh
    w = pav.deflection_under_load(np.full(2 * nh + 1, P), dt, v, span=L, modes=N)
    assert abs(w[nh] * 1e3 - ref_mm) <= 5e-7
    # the infinite beam's steady state, two ways, 0.377185 mm
    w_inf = pav.deflection_under_load(np.full(100, P), dt, v)
    assert abs(w_inf[50] * 1e3 - 0.377185) <= 5e-7
    assert abs(pav.deflection_bowl(P, v, 0.0) * 1e3 - 0.377185) <= 5e-7
    # convergence like N^-3: the distance to the infinite value shrinks ~8x per doubling
    err = abs(w[nh] - w_inf[50])
    assert err <= 2 * 0.0043e-3 * (100 / N) ** 3


def test_time_varying_load_finite_vs_infinite():
    # time domain (modal stepping on a long span) against frequency domain (FFT filter
    # by the moving receptance) for a load with a dynamic part, while the load is far
    # (>= 75 m) from both supports and the entry transient has decayed (e^{-29 t}).
    # Budget: modal tail <= tol = 1e-4 of the static deflection; piecewise-linear vs
    # band-limited reading of the samples, (w dt)^2/8 of the 9.1 Hz part, < 1e-5; the
    # supports' influence ~ e^{-beta 75 m}: 2e-4 of max |w| covers all
    pav = dr.Pavement.concrete()
    L, v, dt = 200.0, 30.0, 1e-3
    nt = int(L / v / dt)
    t = np.arange(nt) * dt
    F = 5e4 + 3e3 * np.sin(2 * np.pi * 2.0 * t) + 2e3 * np.sin(2 * np.pi * 5.3 * t + 1) \
        + 1e3 * np.sin(2 * np.pi * 9.1 * t + 2)
    ws = pav.deflection_under_load(F, dt, v, span=L, tol=1e-4)
    wi = pav.deflection_under_load(F, dt, v)
    sel = (v * t > 75) & (v * t < 125)
    scale = np.abs(wi[sel]).max()
    assert np.abs(wi[sel] - wi[sel].mean()).max() > 0.05 * scale  # the dynamic part matters
    np.testing.assert_allclose(ws[sel], wi[sel], rtol=0, atol=2e-4 * scale)


def test_auto_modes_meet_tolerance():
    # the automatic mode count meets its stated tolerance (relative to the reference
    # compliance) against a 4000-mode solution
    pav = dr.Pavement.concrete()
    L, v, P = 100.0, 30.0, 5e4
    nh = 200
    dt = L / (2 * v) / nh
    F = np.full(2 * nh + 1, P)
    ref = pav.deflection_under_load(F, dt, v, span=L, modes=4000)[nh]
    for tol in (1e-2, 1e-3, 1e-4):
        N = pav.span_mode_count(L, tol)
        w = pav.deflection_under_load(F, dt, v, span=L, tol=tol)[nh]
        assert abs(w - ref) <= tol * pav.static_deflection(P)
        assert abs(pav.deflection_under_load(F, dt, v, span=L, modes=N)[nh] - w) == 0.0


def _modal_ode(pav, L, v, x0, F, dt, N, t_end):
    """Independent reference: the modal ODEs by solve_ivp (DOP853, tight tolerances),
    F linear between samples (np.interp), force on while 0 <= x0 + v t <= L."""
    sm = pav.span_modes(L, N)
    k, om, a, g = sm.k, sm.omega, pav.C / (2 * pav.m), sm.gain
    t = np.arange(F.size) * dt

    def rhs(tt, y):
        q, p = y[:N], y[N:]
        xf = x0 + v * tt
        f = g * np.interp(tt, t, F) * np.sin(k * xf) if 0.0 <= xf <= L else 0.0
        return np.concatenate([p, f - 2 * a * p - om ** 2 * q])
    # integrate sample by sample (the forcing has kinks at the samples and at entry/exit)
    breaks = sorted(set(t[t <= t_end]) | {max(0.0, -x0 / v), (L - x0) / v})
    breaks = [b for b in breaks if b <= t_end]
    y = np.zeros(2 * N)
    out = {0.0: y.copy()}
    for ta, tb in zip(breaks[:-1], breaks[1:]):
        sol = solve_ivp(rhs, (ta, tb), y, method="DOP853", rtol=1e-12, atol=1e-20)
        y = sol.y[:, -1]
        out[tb] = y.copy()
    Q = np.array([out[tt][:N] for tt in t[t <= t_end]])
    return t[t <= t_end], Q, k


@pytest.mark.parametrize("kind, x0", [("sines", -0.37), ("random", -0.37), ("sines", 1.3)])
def test_time_varying_load_vs_solve_ivp(kind, x0, rng):
    # a soft subgrade: mode 1 overdamped (zeta_1 = 1.49), the others under-damped; the
    # load enters and leaves between samples (x0 < 0; x0 > 0: it appears on the span at
    # t = 0), free vibration afterwards
    pav = dr.Pavement(EI=2.43e6, m=432.0, K=4e5, C=2 * 1.5 * math.sqrt(4e5 * 432.0))
    L, v, dt, N = 12.0, 22.0, 2.5e-3, 10
    nt = 320  # 0.8 s: the load leaves at 0.562 s (x0 = -0.37) or 0.486 s (x0 = 1.3)
    t = np.arange(nt) * dt
    if kind == "sines":
        F = 3e4 + 4e3 * np.sin(2 * np.pi * 3.1 * t) + 2e3 * np.sin(2 * np.pi * 17.3 * t + 1.0) \
            + 1e3 * np.sin(2 * np.pi * 41.0 * t + 2.0)
    else:
        F = 3e4 + 5e3 * rng.standard_normal(nt)
    assert pav.span_modes(L, N).zeta[0] > 1
    xs = np.array([2.0, 6.0, 11.0])
    w = pav.deflection_under_load(F, dt, v, span=L, x_start=x0, modes=N)
    W = pav.deflection_field(F, dt, v, span=L, x=xs, x_start=x0, modes=N)
    tt, Q, k = _modal_ode(pav, L, v, x0, F, dt, N, t[-1])
    xf = x0 + v * tt
    on = (xf >= 0) & (xf <= L)
    w_ref = np.where(on, np.sum(Q * np.sin(np.outer(xf, k)), axis=1), 0.0)
    W_ref = np.sin(np.outer(xs, k)) @ Q.T
    scale = np.abs(w_ref).max()
    # both exact for piecewise-linear F; the ODE solver at rtol 1e-12 with restarts at
    # every sample agrees to ~1e-11 of the response: 1e-9 leaves room for its error
    np.testing.assert_allclose(w, w_ref, rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(W, W_ref, rtol=0, atol=1e-9 * scale)
    assert np.any(~on[1:] & on[:-1])  # the exit lies inside the record
    assert np.abs(W[:, -1]).max() > 1e-3 * scale  # free vibration carried on after exit


def test_threads_agree():
    pav = dr.Pavement.asphalt()
    F = 4e4 + 1e3 * np.sin(np.arange(4000) * 0.01)
    a = pav.deflection_under_load(F, 1e-3, 20.0, span=50.0, modes=157, threads=1)
    b = pav.deflection_under_load(F, 1e-3, 20.0, span=50.0, modes=157, threads=2)
    # the same partial sums added in another order: rounding
    np.testing.assert_allclose(a, b, rtol=0, atol=1e-13 * np.abs(a).max())


def test_step_coeffs_match_numpy_recurrence():
    # the exposed coefficients, used in a NumPy recurrence, reproduce the solver
    pav = dr.Pavement.concrete()
    L, v, dt, N = 40.0, 25.0, 2e-3, 24
    nt = int(L / v / dt) + 1  # load on the span throughout
    F = 5e4 + 2e3 * np.cos(np.arange(nt) * 0.05)
    Phi, G0, G1 = _core._span_step_coeffs(*pav._params(), L, v, N, dt)
    k = pav.span_modes(L, N).k
    x = np.zeros((N, 2))
    w = np.zeros(nt)
    for j in range(nt - 1):
        z = np.exp(1j * k * v * j * dt)[:, None]
        x = np.einsum("nij,nj->ni", Phi, x) + (z * (G0 * F[j] + G1 * F[j + 1])).imag
        w[j + 1] = np.sum(x[:, 0] * np.sin(k * v * (j + 1) * dt))
    got = pav.deflection_under_load(F, dt, v, span=L, modes=N)
    np.testing.assert_allclose(got, w, rtol=0, atol=1e-12 * np.abs(w).max())


def test_span_bad_input():
    pav = dr.Pavement.concrete()
    F = np.full(10, 1e4)
    with pytest.raises(ValueError, match="span must be at least one sample of travel"):
        pav.deflection_under_load(F, 0.1, 30.0, span=2.0)
    with pytest.raises(ValueError, match="x_start"):
        pav.deflection_under_load(F, 1e-3, 30.0, span=20.0, x_start=20.0)
    with pytest.raises(ValueError, match="speed"):
        pav.deflection_under_load(F, 1e-3, 0.0, span=20.0)
    with pytest.raises(ValueError, match="F contains"):
        pav.deflection_under_load(np.r_[F, np.nan], 1e-3, 30.0, span=20.0)
    with pytest.raises(ValueError, match="modes"):
        pav.deflection_under_load(F, 1e-3, 30.0, span=20.0, modes=0)
    with pytest.raises(ValueError, match="x must lie on the span"):
        pav.deflection_field(F, 1e-3, 30.0, span=20.0, x=[-1.0])
    with pytest.raises(ValueError, match="span"):
        pav.deflection_under_load(F, 1e-3, 30.0, span=-5.0)
    with pytest.warns(dr.DynroughWarning, match="critical speed"):
        pav.deflection_under_load(F, 1e-3, 400.0, span=20.0, modes=5)
    with pytest.warns(dr.DynroughWarning, match="truncated"):
        assert pav.span_mode_count(100.0, 1e-14) == 20000


def test_span_modes_helper():
    pav = dr.Pavement(EI=2.43e6, m=432.0, K=4e5, C=3e4)
    sm = pav.span_modes(12.0, 5)
    k = np.arange(1, 6) * np.pi / 12.0
    np.testing.assert_allclose(sm.k, k, rtol=1e-15)
    np.testing.assert_allclose(sm.omega, np.sqrt((pav.EI * k ** 4 + pav.K) / pav.m), rtol=1e-15)
    np.testing.assert_allclose(sm.zeta, pav.C / (2 * pav.m * sm.omega), rtol=1e-15)
    assert sm.gain == 2 / (pav.m * 12.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert pav.span_mode_count(12.0) >= 1

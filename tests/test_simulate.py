"""Quarter car in the time domain: exact discretisation against independent solutions."""
import numpy as np
import pytest
import scipy.linalg

import dynrough as dr

CAR = dr.QuarterCar.passenger_car()


def _modal_response(car, t, u_terms):
    """Independent solution by modal decomposition of A (numpy eig, no matrix exponential).

    x(t) = V y(t), y_j(t) = sum over input terms of closed-form convolution integrals.
    `u_terms(lam, q, r, t)` returns the modal responses given the eigenvalues lam and the
    modal input vectors q (z input) and r (z' input)."""
    a, b = car.state_space()
    lam, v = np.linalg.eig(a)
    vi = np.linalg.inv(v)
    q, r = vi @ b[:, 0], vi @ b[:, 1]
    y = u_terms(lam[:, None], q[:, None], r[:, None], t[None, :])
    return (v @ y).real


def test_state_space_and_discretisation_are_consistent():
    a, b = CAR.state_space()
    dt = 2.5e-3
    d = CAR.discretize(dt)
    # phi = expm(A dt) by scipy (another Pade implementation): agreement to rounding
    np.testing.assert_allclose(d.phi, scipy.linalg.expm(a * dt), rtol=1e-12, atol=1e-14)
    # the hold matrices from scipy's expm of the augmented matrix [[A, B, 0], [0, 0, I/dt], [0, 0, 0]] dt
    m = np.zeros((8, 8))
    m[:4, :4], m[:4, 4:6], m[4:6, 6:8] = a * dt, b * dt, np.eye(2)
    e = scipy.linalg.expm(m)
    np.testing.assert_allclose(d.g1, e[:4, 4:6], rtol=1e-12, atol=1e-20)
    np.testing.assert_allclose(d.g2, e[:4, 6:8], rtol=1e-12, atol=1e-20)
    # and G1 against a quadrature of int_0^dt e^{A s} ds B (Gauss-Legendre, 20 points: exact
    # to rounding for this smooth integrand over dt << 1/|lambda|)
    xg, wg = np.polynomial.legendre.leggauss(20)
    quad = sum(wi * scipy.linalg.expm(a * dt * (xi + 1) / 2) for xi, wi in zip(xg, wg)) * dt / 2 @ b
    np.testing.assert_allclose(d.g1, quad, rtol=1e-11, atol=1e-20)
    np.testing.assert_allclose(d.gam0 + d.gam1, d.g1, rtol=1e-14, atol=1e-18)


def test_step_response_against_modal_solution():
    # a 5 cm step: z = 0 at t = 0, h from the next sample on (the piecewise-linear input
    # ramps over the first step); exact solution of that input by modal decomposition
    dt, h, n = 1e-3, 0.05, 20000
    z = np.full(n, h)
    z[0] = 0.0
    sim = CAR.simulate(dr.Profile(z, dx=dt * 10.0), speed=10.0, x0="rest")
    t = sim.t[1:]
    s = h / dt

    def terms(lam, q, r, t):
        # ramp on [0, dt]: z = s tau, z' = s; then z = h, z' = 0
        e_t, e_td = np.exp(lam * t), np.exp(lam * (t - dt))
        i1 = (e_t - e_td) / lam                        # int_0^dt e^{lam (t - tau)} dtau
        i2 = -dt * e_td / lam + i1 / lam               # int_0^dt tau e^{lam (t - tau)} dtau
        after = (e_td - 1.0) / lam                     # int_dt^t e^{lam (t - tau)} dtau
        return q * s * i2 + r * s * i1 + q * h * after

    x = _modal_response(CAR, t, terms)
    # both exact for the same input: rounding and the conditioning of the eigenvectors, ~1e-12
    np.testing.assert_allclose(sim.zs[1:], x[0], rtol=0, atol=1e-11 * h)
    np.testing.assert_allclose(sim.zt[1:], x[1], rtol=0, atol=1e-11 * h)
    np.testing.assert_allclose(sim.zs_vel[1:], x[2], rtol=0, atol=1e-9 * h)
    assert sim.zs[-1] == pytest.approx(h, rel=1e-9)   # settles on the new level (e^-31 after 20 s)


def test_sinusoid_from_rest_against_analytic_solution():
    # z = a sin(w t) from rest: transient + steady state in closed form (modal)
    dt, amp, f0, n = 1e-4, 0.01, 3.0, 30000
    w0 = 2 * np.pi * f0
    t_all = dt * np.arange(n)
    v = 20.0
    sim = CAR.simulate(dr.Profile(amp * np.sin(w0 * t_all), dx=v * dt), speed=v, x0="rest")

    def terms(lam, q, r, t):
        # int_0^t e^{lam (t - tau)} e^{+-i w tau} dtau = (e^{+-i w t} - e^{lam t}) / (+-i w - lam)
        def ex(sg):
            return (np.exp(sg * 1j * w0 * t) - np.exp(lam * t)) / (sg * 1j * w0 - lam)
        sin_part = (ex(1) - ex(-1)) / 2j
        cos_part = (ex(1) + ex(-1)) / 2
        return q * amp * sin_part + r * amp * w0 * cos_part

    x = _modal_response(CAR, t_all, terms)
    # the simulation sees the piecewise-linear interpolant of the samples: relative error
    # ~ (w dt)^2 / 12 = 3e-8 on the forcing; 1e-6 of the amplitude leaves margin for the
    # sharp start of z' at t = 0
    scale = np.abs(x[0]).max()
    np.testing.assert_allclose(sim.zs, x[0], rtol=0, atol=1e-6 * scale)
    np.testing.assert_allclose(sim.zt, x[1], rtol=0, atol=1e-6 * np.abs(x[1]).max())


def test_against_fft_steady_state_on_periodic_input():
    # smooth periodic road: harmonics 0.5-15 Hz of a 2 s period; after 19 periods the
    # transient (slowest decay zeta w_n = 1.55 1/s) is e^-59: steady state. The frequency-
    # domain solution multiplies each harmonic by its FRF.
    v, dt = 20.0, 1e-4
    period, reps = 2.0, 20
    m = int(round(period / dt))
    t = dt * np.arange(m * reps)
    rng = np.random.default_rng(7)
    ks = np.arange(1, 31)                       # 0.5 ... 15 Hz
    amp = 0.004 / ks
    ph = rng.uniform(0, 2 * np.pi, ks.size)
    wk = 2 * np.pi * ks / period
    z = (amp[:, None] * np.cos(wk[:, None] * t[None, :] + ph[:, None])).sum(axis=0)
    sim = CAR.simulate(dr.Profile(z, dx=v * dt), speed=v)
    last = slice(m * (reps - 1), m * reps)
    zp = z[last]
    spec = np.fft.rfft(zp)
    omega = 2 * np.pi * np.fft.rfftfreq(m, dt)
    hs, ht = CAR.frf(omega)
    tf = CAR.tyre_force_frf(omega)
    ref = {"zs": hs, "zt": ht, "zs_acc": -omega**2 * hs, "f_dyn": tf}
    # the simulation sees the linear interpolant of the samples: each harmonic is off by
    # <= (w dt)^2 / 12 = 7e-6 (15 Hz); F_dyn uses a central-difference z' at the samples,
    # error <= (w dt)^2 / 6. Asked: 1e-4 relative (to the peak of each signal).
    for name, h in ref.items():
        want = np.fft.irfft(spec * h, m)
        got = getattr(sim, name)[last]
        err = np.abs(got - want).max() / np.abs(want).max()
        assert err < 1e-4, (name, err)


def test_dynamic_load_identity():
    rng = np.random.default_rng(3)
    z = np.cumsum(rng.standard_normal(20000)) * 1e-4
    for car in (CAR, dr.QuarterCar.truck()):
        sim = car.simulate(dr.Profile(z, dx=0.05), speed=15.0)
        lhs = sim.f_dyn
        rhs = car.ms * sim.zs_acc + car.mt * sim.zt_acc
        # accelerations come from the equations of motion: the identity holds to rounding
        # of forces of size kt |z - zt| + ks |zs - zt| (a few ulps of the largest term)
        scale = np.abs(car.kt * (sim.z - sim.zt)).max() + np.abs(car.ks * (sim.zs - sim.zt)).max()
        assert np.abs(lhs - rhs).max() <= 1e-13 * scale
        np.testing.assert_allclose(sim.f_total, sim.f_dyn + (car.ms + car.mt) * 9.80665, rtol=1e-15)


def test_initial_state_is_static_equilibrium():
    z = np.full(500, 0.3)
    sim = CAR.simulate(dr.Profile(z, dx=0.1), speed=10.0)
    # a constant road from equilibrium: nothing moves (rounding of phi x + Gamma u only)
    np.testing.assert_allclose(sim.zs, 0.3, rtol=1e-13)
    assert np.abs(sim.f_dyn).max() < 1e-8 and sim.n_lift_off == 0
    np.testing.assert_allclose(sim.t[1], 0.01)
    np.testing.assert_allclose(sim.x[-1], 49.9)
    sim2 = CAR.simulate(dr.Profile(z, dx=0.1), speed=10.0, x0=[0.31, 0.3, 0.0, 0.0])
    assert sim2.zs[0] == 0.31 and abs(sim2.zs[-1] - 0.3) < 1e-4


def test_lift_off_detected_on_violent_input():
    # a 10 cm kerb-like step at 20 m/s: the wheel is thrown off the road
    z = np.zeros(4000)
    z[2000:] = 0.10
    with pytest.warns(dr.DynroughWarning, match="lifts off"):
        sim = CAR.simulate(dr.Profile(z, dx=0.01), speed=20.0)
    assert sim.n_lift_off > 0
    np.testing.assert_array_equal(sim.lift_off, sim.f_total < 0)
    assert sim.lift_off_fraction == sim.n_lift_off / z.size
    assert not sim.lift_off[:2000].any()   # nothing before the step


def test_simulated_variance_matches_response_psd():
    # long synthesised profile (physics.md s. 2, random-phase superposition) of an ISO
    # class C road restricted to the ISO band, driven at 20 m/s. With deterministic
    # amplitudes A_k = sqrt(2 G_d(n_k) dn) the steady-state variance over one period of the
    # profile is exactly sum_k |H(w_k)|^2 G_d(n_k) dn: there is no statistical error. What
    # remains: the linear interpolation of the samples (<= (w dt)^2/12 = 0.3 % at the top
    # of the band, dx = 1 cm) and, for the trapezoid of .rms(), its half-weight end bins.
    dx, nfft, v = 0.01, 2**14, 20.0
    dn = 1.0 / (nfft * dx)
    n = np.fft.rfftfreq(nfft, dx)
    band = (n >= 0.011) & (n <= 2.83)
    Gd = np.where(band, 256e-6 * (np.where(n > 0, n, 1.0) / 0.1) ** -2.0, 0.0)
    rng = np.random.default_rng(11)
    coef = np.sqrt(2 * Gd * dn) * np.exp(1j * rng.uniform(0, 2 * np.pi, n.size)) * nfft / 2
    z = np.fft.irfft(coef, nfft)
    assert z.var() == pytest.approx(np.sum(Gd) * dn, rel=1e-12)   # physics.md s. 2
    sim = CAR.simulate(dr.Profile(np.concatenate([z, z, z[:1]]), dx=dx), speed=v)
    last = slice(nfft, 2 * nfft)   # second period: transient e^(-1.55 * 8.2 s) = 3e-6
    r = CAR.response_psd((n[band], Gd[band]), speed=v)
    rms = r.rms()
    sims = {"body_disp": sim.zs, "wheel_disp": sim.zt, "body_acc": sim.zs_acc,
            "wheel_acc": sim.zt_acc, "suspension_travel": sim.zs - sim.zt,
            "tyre_deflection": sim.zt - sim.z, "load": sim.f_dyn}
    for name, series in sims.items():
        var_sim = series[last].var()
        var_sum = np.sum(getattr(r, name)) * dn * v   # sum over harmonics; df = v dn
        # interpolation error <= 0.3 % at the top of the band, where little variance is:
        # 1e-3 (measured <= 2.6e-4)
        assert var_sim == pytest.approx(var_sum, rel=1e-3), name
        if name not in ("body_disp", "wheel_disp"):
            # dominated by the middle of the band, where the trapezoid equals the sum: the
            # asked +-5 % (measured <= 4e-4). The displacements are dominated by the lowest
            # bin, which the trapezoid weighs by one half (8-11 % low): not a fair test.
            assert np.sqrt(var_sim) == pytest.approx(getattr(rms, name), rel=0.05), name


def test_bad_input():
    p = dr.Profile(np.zeros(10), dx=0.1)
    with pytest.raises(ValueError, match="speed"):
        CAR.simulate(p, speed=0.0)
    with pytest.raises(ValueError, match="speed"):
        CAR.simulate(p, speed=-3.0)
    with pytest.raises(ValueError, match="profile"):
        CAR.simulate(np.zeros(10), speed=1.0)
    with pytest.raises(ValueError, match="z"):
        dr.Profile([0.0, np.nan, 1.0], dx=0.1)
    with pytest.raises(ValueError, match="z"):
        dr.Profile([], dx=0.1)
    with pytest.raises(ValueError, match="x0"):
        CAR.simulate(p, speed=1.0, x0=[0.0, 0.0])
    with pytest.raises(ValueError, match="g"):
        CAR.simulate(p, speed=1.0, g=-9.81)


def test_expm_kernel_against_scipy():
    # the C core's Pade-13 scaling-and-squaring against scipy's (same algorithm family,
    # independent code): relative to the largest entry, rounding grows with the number of
    # squarings, ~1e-16 * ||M|| -> 1e-12 covers ||M|| up to ~60 here
    from dynrough import _core
    rng = np.random.default_rng(12)
    for scale in (1e-3, 0.5, 3.0, 20.0, 60.0):
        m = rng.standard_normal((8, 8)) * scale / np.sqrt(8)
        ref = scipy.linalg.expm(m)
        assert np.abs(_core._expm(m) - ref).max() <= 1e-12 * np.abs(ref).max()
    # exp of a skew-symmetric matrix is orthogonal
    a = rng.standard_normal((4, 4))
    q = _core._expm(a - a.T)
    np.testing.assert_allclose(q @ q.T, np.eye(4), atol=1e-14)
    with pytest.raises(ValueError):
        _core._expm(np.zeros((17, 17)))   # beyond DR_EXPM_NMAX


# -- streams, threads, builds, record ends (issues 9, 11, 13, 14) ---------------------------

OUT_NAMES = ("zs", "zt", "zs_vel", "zt_vel", "zs_acc", "zt_acc", "f_dyn", "lift_off", "z")


def _road(n, dx=0.05, seed=3, grade=0.0, z0=0.0):
    p = dr.synthesize(dr.ISO8608("C"), length=(n - 1) * dx, dx=dx, seed=seed)
    z = p.z[:n] + grade * dx * np.arange(n) + z0
    return dr.Profile(z, dx=dx, x0=12.5)


def _chunks(p, sizes):
    out, i = [], 0
    for s in sizes:
        if i >= p.z.size:
            break
        out.append(dr.Profile(p.z[i:i + s], dx=p.dx, x0=p.x0 + i * p.dx))
        i += s
    if i < p.z.size:
        out.append(dr.Profile(p.z[i:], dx=p.dx, x0=p.x0 + i * p.dx))
    return out


def _cat(parts, name):
    return np.concatenate([getattr(q, name) for q in parts])


@pytest.mark.parametrize("x0", ["ramp", "rest", [0.01, 0.02, 0.1, -0.2]])
def test_stream_equals_whole_bit_for_bit(x0):
    # chunks of every awkward size (1, 2, a span +-1, ...) and long ones on two threads: the
    # concatenation is the whole-record result bit for bit, every output, seams included
    # (the scan's arithmetic depends only on absolute sample positions)
    p = _road(400_003, grade=0.01, z0=250.0)
    car = dr.QuarterCar.truck()
    if not isinstance(x0, str):   # a state near the road's start (zs, zt relative to z[0])
        x0 = [p.z[0] + x0[0], p.z[0] + x0[1], x0[2], x0[3]]
    whole = car.simulate(p, 20.0, x0=x0, threads=1)
    rng = np.random.default_rng(4)
    # (a Profile has >= 2 samples; the C tests feed single samples too)
    sizes = [2, 2, 3, 63, 64, 65, 2, 129, 7] + list(rng.integers(2, 300, 40)) + [150_000, 3]
    parts = list(car.simulate(_chunks(p, sizes), 20.0, x0=x0, threads=2))
    assert sum(len(q) for q in parts) == p.z.size
    for name in OUT_NAMES:
        np.testing.assert_array_equal(_cat(parts, name), getattr(whole, name), err_msg=name)
    # stations and times: x0 + i dx per chunk against x0 + i v dt: rounding only
    np.testing.assert_allclose(_cat(parts, "x"), whole.x, rtol=1e-14, atol=1e-9)
    np.testing.assert_allclose(_cat(parts, "t"), whole.t, rtol=1e-14, atol=1e-12)
    assert sum(q.n_lift_off for q in parts) == whole.n_lift_off


def test_threads_and_builds():
    from dynrough import _core
    p = _road(700_001)
    car = dr.QuarterCar.passenger_car()
    one = car.simulate(p, 25.0, threads=1)
    two = car.simulate(p, 25.0, threads=2)
    for name in OUT_NAMES:   # bit-identical for any thread count
        np.testing.assert_array_equal(getattr(two, name), getattr(one, name), err_msg=name)
    # the baseline build (no AVX2/FMA) against the dispatching one: the same arithmetic but
    # for FMA contraction, ~1e-16 per operation over a stable recurrence: 1e-12 of each
    # output's range
    old = _core._simd_limit(0)
    try:
        base = car.simulate(p, 25.0, threads=2)
    finally:
        _core._simd_limit(old)
    for name in OUT_NAMES[:7]:
        a, b = getattr(base, name), getattr(one, name)
        assert np.abs(a - b).max() <= 1e-12 * np.ptp(b), name


@pytest.fixture(params=[None, 0], ids=["dispatch", "baseline"])
def simd(request):
    from dynrough import _core
    old = _core._simd_limit(-1 if request.param is None else request.param)
    yield request.param
    _core._simd_limit(old)


def _reference_loop(car, z, dt, x0):
    """The plain one-step recurrence with scipy's expm (independent of the C core's
    discretisation and scan), z' as documented for the given history slope."""
    a, b = car.state_space()
    m = np.zeros((8, 8))
    m[:4, :4], m[:4, 4:6], m[4:6, 6:8] = a * dt, b * dt, np.eye(2)
    e = scipy.linalg.expm(m)
    phi, g1, g2 = e[:4, :4], e[:4, 4:6], e[:4, 6:8]
    x = np.array(x0, float)
    n = z.size
    out = np.empty((7, n))
    for k in range(n):
        zd = (z[1] - z[0]) / dt if k == 0 else (
            (z[k] - z[k - 1]) / dt if k == n - 1 else 0.5 * (z[k + 1] - z[k - 1]) / dt)
        fs = car.ks * (x[0] - x[1]) + car.cs * (x[2] - x[3])
        fd = car.kt * (z[k] - x[1]) + car.ct * (zd - x[3])
        out[:, k] = [x[0], x[1], x[2], x[3], -fs / car.ms, (fd + fs) / car.mt, fd]
        if k + 1 < n:
            dz = z[k + 1] - z[k]
            x = phi @ x + g1[:, 0] * z[k] + (g2[:, 0] + g1[:, 1] / dt) * dz
    return out


def test_against_plain_recurrence(simd):
    # both builds against the textbook one-step loop on a graded, rough road, ramp start
    # (whose history slope is the first slope: the loop's one-sided first z' is the same):
    # two exact discretisations, ~1e-13 of each output's range over 3000 steps
    car = dr.QuarterCar.truck()
    p = _road(3001, grade=0.02, z0=120.0)
    dt = p.dx / 20.0
    z = p.z
    r0 = (z[1] - z[0]) / dt
    sim = car.simulate(p, 20.0)
    ref = _reference_loop(car, z, dt, [z[0], z[0], r0, r0])
    for i, name in enumerate(OUT_NAMES[:7]):
        got = getattr(sim, name)
        scale = np.ptp(ref[i]) if i >= 2 else np.ptp(ref[i] - z)
        assert np.abs(got - ref[i]).max() <= 1e-10 * scale, name


def test_ramp_start_on_a_grade_and_the_rest_transient():
    # physics.md s. 9: a pure grade is removed exactly by a start moving with the ramp;
    # the reproducer: the truck on a 2 % grade at 20 m/s started at rest
    car = dr.QuarterCar.truck()
    g = dr.Profile(0.02 * 0.05 * np.arange(4000) + 310.0, dx=0.05)
    ramp = car.simulate(g, 20.0)
    rest = car.simulate(g, 20.0, x0="rest")
    # the state moves with the line: F_dyn is the rounding of kt (z - zt) with z ~ 310 m,
    # the state relative to the road is exact: < 1e-6 N (kt = 1.75e6 N/m x 1e-13 m)
    assert np.abs(ramp.f_dyn).max() < 1e-6
    # moving with the first slope of the samples as stored (310.001 - 310 is 1e-11 off)
    np.testing.assert_allclose(ramp.zs_vel, (g.z[1] - g.z[0]) / 0.05 * 20.0, rtol=1e-9)
    peak = np.abs(rest.f_dyn).max()
    assert peak > 1e4                   # the spurious start transient: ~15.7 kN
    # ... that decays as e^(-1.1 t): 1.3e-3 of the peak after 9 s
    assert np.abs(rest.f_dyn[-500:]).max() < 1e-2 * peak


def test_record_end_conventions():
    car = dr.QuarterCar.passenger_car()
    p = _road(5001)
    z, dt = p.z, p.dx / 15.0
    s1 = (z[1] - z[0]) / dt
    # ramp: zs = zt = z0, zs' = zt' = v s1, and z'(0) = s1 (the line continued): F_dyn(0) = 0
    r = car.simulate(p, 15.0)
    assert (r.zs[0], r.zt[0], r.zs_vel[0], r.zt_vel[0]) == (z[0], z[0], s1, s1) or \
        np.allclose([r.zs[0], r.zt[0], r.zs_vel[0], r.zt_vel[0]], [z[0], z[0], s1, s1],
                    rtol=1e-15, atol=1e-15)
    assert abs(r.f_dyn[0]) <= 1e-9 * car.ct * abs(s1)
    # rest: at rest on z0, the road before level: z'(0) = s1 / 2
    q = car.simulate(p, 15.0, x0="rest")
    assert q.zs_vel[0] == 0 and q.zt_vel[0] == 0
    assert q.f_dyn[0] == pytest.approx(car.ct * 0.5 * s1, rel=1e-12)
    # a given state: its history is the first slope continued
    x0 = [z[0] + 0.01, z[0] - 0.002, 0.03, -0.05]
    gv = car.simulate(p, 15.0, x0=x0)
    assert gv.f_dyn[0] == pytest.approx(car.kt * 0.002 + car.ct * (s1 + 0.05), rel=1e-12)
    # the last sample: one-sided (the slope before it), from the equations of motion
    for sim in (r, q, gv):
        zd = (z[-1] - z[-2]) / dt
        want = car.kt * (z[-1] - sim.zt[-1]) + car.ct * (zd - sim.zt_vel[-1])
        assert sim.f_dyn[-1] == pytest.approx(want, rel=1e-9, abs=1e-9 * car.kt * 1e-3)


def test_record_cut_reproduces_the_longer_record():
    # causality: every sample but the cut record's last is the longer record's to rounding
    # (the last held-back samples of the shorter record run on the single-step path)
    car = dr.QuarterCar.truck()
    p = _road(12001, grade=0.02)
    whole = car.simulate(p, 20.0)
    for m in (2, 3, 64, 65, 66, 4097, 8193, 9000):
        cut = car.simulate(dr.Profile(p.z[:m], p.dx), 20.0)
        for name in OUT_NAMES[:7]:
            a, b = getattr(cut, name)[:m - 1], getattr(whole, name)[:m - 1]
            scale = np.abs(getattr(whole, name)).max()
            assert np.abs(a - b).max() <= 1e-12 * scale, (m, name)


def test_outputs_on_request():
    car = dr.QuarterCar.truck()
    p = _road(3000)
    full = car.simulate(p, 20.0)
    part = car.simulate(p, 20.0, outputs=("zs", "zt", "f_dyn"))
    assert part.zs_vel is None and part.zs_acc is None and part.lift_off is None
    for name in ("zs", "zt", "f_dyn"):
        np.testing.assert_array_equal(getattr(part, name), getattr(full, name))
    assert part.n_lift_off == full.n_lift_off
    np.testing.assert_array_equal(part.f_total, full.f_total)
    with pytest.raises(ValueError, match="zs_vel was not computed"):
        part._need("zs_vel")
    none = car.simulate(p, 20.0, outputs=())
    assert none.f_dyn is None and none.n_lift_off == full.n_lift_off
    with pytest.raises(ValueError, match="f_dyn was not computed"):
        none.f_total


def test_chained_initial_state_reproducer_and_stream():
    # issue 11: chaining x0 between two calls is exact in the states but off in f_dyn at
    # the seam (the one-sided slope at the first call's end); the stream is exact
    car = dr.QuarterCar.truck()
    p = _road(4001)
    whole = car.simulate(p, 20.0)
    m = 2000
    a = car.simulate(dr.Profile(p.z[:m], p.dx), 20.0)
    b = car.simulate(dr.Profile(p.z[m - 1:], p.dx), 20.0,
                     x0=[a.zs[-1], a.zt[-1], a.zs_vel[-1], a.zt_vel[-1]])
    chained = np.concatenate([a.f_dyn, b.f_dyn[1:]])
    assert np.abs(chained - whole.f_dyn).max() > 10.0   # tens of N off at the seam
    parts = list(car.simulate(_chunks(p, [m, 2001]), 20.0))
    np.testing.assert_array_equal(_cat(parts, "f_dyn"), whole.f_dyn)


def test_stream_pickles_and_resumes():
    import pickle
    car = dr.QuarterCar.passenger_car()
    p = _road(50_001)
    whole = car.simulate(p, 20.0, x0="rest")
    ch = _chunks(p, [12_345, 20_000])
    s = car.stream(20.0, p.dx, x0="rest", station=p.x0)
    first = s.update(ch[0])
    s2 = pickle.loads(pickle.dumps(s))          # e.g. handed to another Dask task
    rest = [s2.update(ch[1]), s2.update(ch[2]), s2.finish()]
    parts = [first] + rest
    for name in OUT_NAMES:
        np.testing.assert_array_equal(_cat(parts, name), getattr(whole, name), err_msg=name)
    np.testing.assert_allclose(_cat(parts, "x"), whole.x, rtol=1e-14, atol=1e-9)
    with pytest.raises(ValueError, match="finished"):
        s2.finish()
    with pytest.raises(ValueError, match="dx"):
        car.stream(20.0, p.dx).update(dr.Profile(np.zeros(10), 0.1))


def test_corrupt_state_is_refused():
    from dynrough import _core
    car = dr.QuarterCar.truck()
    s = car.stream(20.0, 0.05)
    s.update(dr.Profile(np.zeros(100), 0.05))
    s._state[0:4] = b"\0\0\0\0"                   # the magic number
    with pytest.raises(ValueError, match="accepted range"):
        s.update(dr.Profile(np.zeros(100), 0.05, x0=5.0))
    with pytest.raises(ValueError, match="wrong size"):
        _core._qc_stream_update(bytearray(10), np.zeros(3), True, 1)
    with pytest.raises(TypeError, match="bytearray"):
        _core._qc_stream_update(b"abc", np.zeros(3), True, 1)


def test_bad_input_new_options():
    p = dr.Profile(np.zeros(10), dx=0.1)
    with pytest.raises(ValueError, match="x0 must be one of"):
        CAR.simulate(p, speed=1.0, x0="moving")
    with pytest.raises(ValueError, match="x0"):
        CAR.simulate(p, speed=1.0, x0=None)
    with pytest.raises(ValueError, match="outputs must be one of"):
        CAR.simulate(p, speed=1.0, outputs=("zs", "accel"))
    with pytest.raises(ValueError, match="outputs"):
        CAR.simulate(p, speed=1.0, outputs="zs")
    with pytest.raises(ValueError, match="threads"):
        CAR.simulate(p, speed=1.0, threads=0)
    with pytest.raises(ValueError, match="profile"):
        CAR.simulate(None, speed=1.0)
    with pytest.raises(ValueError, match="chunk 1 must be a dynrough.Profile"):
        list(CAR.simulate([p, np.zeros(3)], speed=1.0))
    with pytest.raises(ValueError, match="consecutive"):
        list(CAR.simulate([p, p], speed=1.0))
    # elevations whose forces overflow: a ValueError naming the input, no NaN
    with pytest.raises(ValueError, match="profile.z: the simulation overflowed"):
        CAR.simulate(dr.Profile(np.r_[np.full(50, 1e308), np.full(50, -1e308)], 0.25), 10.0)


def test_default_threads_are_the_idle_cpus(monkeypatch):
    from dynrough import vehicle
    cpus = vehicle._threads_arg(None)
    assert cpus >= 1
    assert vehicle._threads_arg(None, 1000) == 1            # short: one thread
    monkeypatch.setattr(vehicle.os, "getloadavg", lambda: (0.3, 0.0, 0.0))
    assert vehicle._threads_arg(None, 10**6) == cpus        # idle machine: all
    monkeypatch.setattr(vehicle.os, "getloadavg", lambda: (cpus + 3.0, 0.0, 0.0))
    assert vehicle._threads_arg(None, 10**6) == 1           # every CPU busy: one
    assert vehicle._threads_arg(2, 10**6) == 2              # asked for: as asked


def test_out_reuses_the_arrays_and_equals_a_fresh_result():
    # simulate(out=): the same numbers bit for bit as a fresh call, written into the
    # earlier result's arrays (a loop over records of one length allocates nothing)
    car = dr.QuarterCar.truck()
    rng = np.random.default_rng(11)
    a, b = (dr.Profile(np.cumsum(rng.standard_normal(5000)) * 1e-4, 0.05) for _ in range(2))
    first = car.simulate(a, 20.0)
    fresh = car.simulate(b, 20.0)
    ids = [id(first.zs), id(first.f_dyn)]
    again = car.simulate(b, 20.0, out=first)
    assert [id(again.zs), id(again.f_dyn)] == ids
    for name in ("zs", "zt", "zs_vel", "zt_vel", "zs_acc", "zt_acc", "f_dyn", "lift_off"):
        assert np.array_equal(getattr(again, name), getattr(fresh, name)), name
    assert again.n_lift_off == fresh.n_lift_off and again.t0 == fresh.t0
    # a subset of outputs into an earlier result that holds them
    few = car.simulate(a, 20.0, outputs=("zt", "f_dyn"), out=fresh, threads=2)
    assert few.zt is fresh.zt and few.zs is None
    assert np.array_equal(few.f_dyn, car.simulate(a, 20.0).f_dyn)


def test_out_is_refused_when_it_cannot_hold_the_result():
    car = dr.QuarterCar.truck()
    p = dr.Profile(np.zeros(1000), 0.05)
    sim = car.simulate(p, 20.0)
    with pytest.raises(TypeError, match="out must be a dynrough.Simulation"):
        car.simulate(p, 20.0, out=np.empty(1000))
    with pytest.raises(ValueError, match="out.zs has 1000 samples, the profile 999"):
        car.simulate(dr.Profile(np.zeros(999), 0.05), 20.0, out=sim)
    with pytest.raises(ValueError, match="out.zs is None"):
        car.simulate(p, 20.0, out=car.simulate(p, 20.0, outputs=("f_dyn",)))
    with pytest.raises(ValueError, match="overlaps profile.z"):
        car.simulate(dr.Profile(sim.zs, 0.05), 20.0, out=sim)
    ro = car.simulate(p, 20.0)
    ro.zt.flags.writeable = False
    with pytest.raises(ValueError, match="out.zt must be a writeable"):
        car.simulate(p, 20.0, out=ro)
    with pytest.raises(ValueError, match="not for chunks"):
        car.simulate([p], 20.0, out=sim)

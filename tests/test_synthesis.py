"""dr.synthesize: the cosine sum it defines, the NumPy irfft way, the variance identity,
reproducibility, the PSD of a synthesised road, and the ISO class round trip."""
import numpy as np
import pytest

import dynrough as dr
from dynrough import _core


def _target(model, N, dx):
    n = np.arange(N // 2 + 1) / (N * dx)
    return n, model.evaluate(n)


@pytest.mark.parametrize("N", [63, 64])
def test_equals_direct_cosine_sum(N):
    # z_j = sum_k sqrt(2 G_k dn) cos(2 pi n_k x_j + phi_k), phases from the documented generator
    dx = 0.1
    m = dr.TwoSlope(1e-5, 2.0, 1.5)
    p = dr.synthesize(m, length=(N - 1) * dx, dx=dx, seed=11)
    n, G = _target(m, N, dx)
    phi = _core._random_phases(11, N // 2)
    x = np.arange(N) * dx
    A = np.sqrt(2 * G[1:] / (N * dx))
    ref = (A[:, None] * np.cos(2 * np.pi * n[1:, None] * x[None, :] + phi[:, None])).sum(axis=0)
    # O(N) terms of size <= max A: rounding ~1e-15 of max A
    np.testing.assert_allclose(p.z, ref, rtol=0, atol=1e-12 * A.max())
    assert len(p) == N and p.dx == dx


def test_equals_numpy_irfft_way():
    # the independent way: X_k = (N/2) A_k e^{i phi_k}, z = irfft(X)
    N, dx = 4096, 0.05
    m = dr.ISO8608("C")
    p = dr.synthesize(m, length=(N - 1) * dx, dx=dx, seed=3)
    n, G = _target(m, N, dx)
    X = np.zeros(N // 2 + 1, complex)
    X[1:] = np.sqrt(2 * G[1:] / (N * dx)) * np.exp(1j * _core._random_phases(3, N // 2)) * N / 2
    X[-1] = X[-1].real * 2  # even N: the real Nyquist term carries A cos(phi)
    ref = np.fft.irfft(X, n=N)
    np.testing.assert_allclose(p.z, ref, rtol=0, atol=1e-12 * np.abs(ref).max())


@pytest.mark.parametrize("w1, w2", [(2.0, 2.0), (2.7, 1.3)])
def test_parametric_path_equals_table_path(w1, w2):
    # TwoSlope/ISO are evaluated inside the C loop; the same law as a table of G_k gives
    # the same profile (evaluation by multiplication vs pow: a few ulp)
    N, dx = 3001, 0.1
    m = dr.TwoSlope(3e-6, w1, w2)
    p = dr.synthesize(m, length=(N - 1) * dx, dx=dx, seed=4, n_range=(0.2, 4.0))
    n, G = _target(m, N, dx)
    G[(n < 0.2) | (n > 4.0)] = 0.0
    ref = _core._synthesize(G, N, dx, 4)
    np.testing.assert_allclose(p.z, ref, rtol=0, atol=1e-12 * np.abs(ref).max())


def test_variance_identity():
    # odd N (no Nyquist term): the mean square is exactly sum G dn (Parseval, rounding only)
    N, dx = 20001, 0.05
    m = dr.ISO8608("B")
    p = dr.synthesize(m, length=(N - 1) * dx, dx=dx, seed=1)
    _, G = _target(m, N, dx)
    assert np.mean(p.z ** 2) == pytest.approx(G.sum() / (N * dx), rel=1e-11)
    assert abs(p.z.mean()) < 1e-12 * np.sqrt(np.mean(p.z ** 2))  # no DC term


def test_reproducible_and_seeded():
    kw = dict(length=200.0, dx=0.1)
    a = dr.synthesize(dr.ISO8608("A"), seed=5, **kw)
    b = dr.synthesize(dr.ISO8608("A"), seed=5, **kw)
    c = dr.synthesize(dr.ISO8608("A"), seed=6, **kw)
    np.testing.assert_array_equal(a.z, b.z)
    assert not np.allclose(a.z, c.z)
    d, e = dr.synthesize(dr.ISO8608("A"), **kw), dr.synthesize(dr.ISO8608("A"), **kw)
    assert not np.array_equal(d.z, e.z)  # seed=None: fresh entropy
    # the phase stream is fixed: the first phases of seed 0 (xoshiro256** / splitmix64)
    phi = _core._random_phases(0, 3)
    assert np.all((phi >= 0) & (phi < 2 * np.pi))
    np.testing.assert_array_equal(phi, _core._random_phases(0, 5)[:3])


def test_n_range_keeps_the_other_phases():
    # harmonics are drawn for every k, so the band-limited profiles add up to the full one
    kw = dict(length=300.0, dx=0.1, seed=8)
    m = dr.ISO8608("C")
    full = dr.synthesize(m, **kw).z
    lo = dr.synthesize(m, n_range=(0.0, 0.5), **kw).z
    hi = dr.synthesize(m, n_range=(0.5 + 1e-9, 10.0), **kw).z
    np.testing.assert_allclose(lo + hi, full, rtol=0, atol=1e-12 * np.abs(full).max())
    # the whole-profile boxcar periodogram's bins are the harmonics n_k: no leakage, so the
    # bins above the range hold rounding only (~eps^2 of the peak)
    spec = dr.psd(lo, dx=0.1, method="periodogram", detrend="none")
    assert spec.n.size == full.size // 2 + 1
    assert spec.G[spec.n > 0.5].max() < 1e-20 * spec.G.max()


def test_accepts_every_model_kind():
    fit = dr.fit_psd(dr.psd(dr.synthesize(dr.ISO8608("C"), length=1000.0, dx=0.1, seed=1)))
    t = dr.TabulatedPSD([0.01, 5.0], [1e-2, 1e-8])
    kw = dict(length=100.0, dx=0.1, seed=2)
    for model in (dr.ISO8608("C"), dr.TwoSlope(1e-6, 2, 2), fit, t, (t.n, t.G)):
        p = dr.synthesize(model, **kw)
        assert len(p) == 1001 and np.all(np.isfinite(p.z))
    np.testing.assert_array_equal(dr.synthesize(t, **kw).z, dr.synthesize((t.n, t.G), **kw).z)
    np.testing.assert_array_equal(dr.synthesize(fit, **kw).z, dr.synthesize(fit.model, **kw).z)
    assert dr.synthesize(t, x0=50.0, **kw).x[0] == 50.0


@pytest.mark.parametrize("kwargs, match", [
    (dict(length=0.0, dx=0.1), "length"),
    (dict(length=10.0, dx=-0.1), "dx"),
    (dict(length=10.0, dx=0.1, seed=-1), "seed"),
    (dict(length=10.0, dx=0.1, seed=2**64), "seed"),
    (dict(length=10.0, dx=0.1, seed=1.5), "seed"),
    (dict(length=10.0, dx=0.1, n_range=(1.0, 0.5)), "n_range"),
    (dict(length=10.0, dx=0.1, n_range=5), "n_range"),
    (dict(length=np.nan, dx=0.1), "length"),
    (dict(length=0.04, dx=0.1), r"length = 0.04 m is shorter than dx = 0.1 m"),
])
def test_bad_arguments(kwargs, match):
    with pytest.raises(ValueError, match=match):
        dr.synthesize(dr.ISO8608("A"), **kwargs)


def test_bad_model():
    with pytest.raises(ValueError, match="model"):
        dr.synthesize("C", length=10.0, dx=0.1)
    with pytest.raises(ValueError, match="G must be > 0"):
        dr.synthesize(([0.1, 1.0], [1.0, -1.0]), length=10.0, dx=0.1)


def test_synthesised_road_psd_matches_target():
    # A 2 km class C road, dx 0.05 m (N = 40001), Welch nperseg 4096 (K = 18 segments).
    m = dr.ISO8608("C")
    p = dr.synthesize(m, length=2000.0, dx=0.05, seed=2026)
    spec = dr.psd(p)
    K = spec.nsegments
    assert K == 18
    iso = (spec.n >= 0.011) & (spec.n <= 2.83)
    # overall level: the estimate's power in the ISO range against the target's, within the
    # issue's 10 % (the expected scatter, summed over ~570 bins x 18 segments, is ~1 %)
    assert spec.G[iso].sum() / m.evaluate(spec.n[iso]).sum() == pytest.approx(1.0, rel=0.10)
    # every third-octave band against the band mean of the target over the same bins.
    # Scatter: one Welch bin averages K segments; with Hann at 50 % overlap neighbouring
    # segments correlate by c = 0.167 (Welch 1967), var/mean^2 = (1 + 2 c^2 (K-1)/K) / K for a
    # Gaussian input (the random-phase sum of ~10 harmonics per bin is close to one).  A band
    # of M bins holds ~M/1.5 independent bins (Hann's equivalent noise bandwidth is 1.5 bins).
    # Bias: the Hann kernel has a second moment of 1/3 bin^2, so on G ~ n^-2 the estimate at
    # bin k is high by ~ (1/2)(6/k^2)(1/3) = 1/k^2; bands start at k >= 4 (below, the window's
    # main lobe and the detrend's DC notch dominate).  Bound: 4 sigma + 1/k_low^2.
    b = spec.bands(3)
    target = dr.Spectrum(spec.n, m.evaluate(spec.n), spec.dx, spec.nperseg, spec.noverlap,
                         "hann", "constant", "welch", K).bands(3)
    k_low = b.lower / spec.dn
    use = k_low >= 4
    assert use.sum() >= 25
    c = 0.167
    sigma = np.sqrt((1 + 2 * c * c * (K - 1) / K) / K / np.maximum(b.count / 1.5, 1.0))
    dev = np.abs(b.G / target.G - 1.0)
    bound = 4 * sigma + 1.0 / k_low ** 2
    assert np.all(dev[use] <= bound[use]), (b.centre[use], dev[use], bound[use])


@pytest.mark.parametrize("cls", list("ABCDEFGH"))
def test_iso_round_trip(cls):
    # 2 km at dx 0.05 m: the w = 2 fit over 0.011..2.83 cycles/m lands within a few % of the
    # class value (see test_fit), far inside the factor-2 class bounds.
    for seed in (1, 2):
        p = dr.synthesize(dr.ISO8608(cls), length=2000.0, dx=0.05, seed=seed)
        g = dr.iso8608_class(p)
        assert g.cls == cls
        assert g.lower <= g.Gd_n0 < g.upper
        assert g.Gd_n0 == pytest.approx(g.class_value, rel=0.1)


# ------------------------------------------------------------------ hardening (issue 14)

@pytest.mark.parametrize("model", [dr.TwoSlope(1e308, 2, 2), dr.TwoSlope(9e307, 3.0, 2.0),
                                   dr.TabulatedPSD([1e-3, 10.0], [1.7e308, 1e308])])
def test_overflow_is_a_clear_error(model):
    # finite parameters whose profile overflows (here sqrt(2 G dn) already): a ValueError
    # naming the model, not all NaN (a huge but representable profile is returned as it is)
    with pytest.raises(ValueError, match="model: the synthesised profile overflows double"):
        dr.synthesize(model, length=100.0, dx=0.1, seed=1)
    with pytest.raises(dr.DynroughError) as e:       # the C status behind it
        _core._synthesize_two_slope(1e308, 1.0, 2.0, 2.0, 0.0, np.inf, 1001, 0.1, 1)
    assert e.value.status == -10


def test_bounded_work():
    # `dynrough synth --dx 1e-6` over 1 km asked for 1e9 samples (on this machine the kernel's
    # OOM killer ended it): refused before allocating, naming the arguments and the estimate
    with pytest.raises(dr.WorkLimitError, match=r"length/dx: .* 1e\+09 samples needs about .* GiB"):
        dr.synthesize(dr.ISO8608("C"), length=1000.0, dx=1e-6, seed=1)
    with dr.limits(max_memory=1e6):
        with pytest.raises(dr.WorkLimitError, match="max_memory"):
            dr.synthesize(dr.ISO8608("C"), length=10000.0, dx=0.1, seed=1)
    with dr.limits(max_samples=1000):
        with pytest.raises(dr.WorkLimitError, match="max_samples"):
            dr.synthesize(dr.ISO8608("C"), length=1000.0, dx=0.1, seed=1)


def test_cli_synth_refuses_cleanly(tmp_path, capsys):
    from dynrough import cli
    out = tmp_path / "never.csv"
    assert cli.main(["synth", "--class", "C", "--length", "1000", "--dx", "1e-6", "-o",
                     str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("dynrough synth: error: argument --dx:")
    assert not out.exists()

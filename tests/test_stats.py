"""Ensemble statistics of z_r (paper eq. 19-20) and piecewise PSDs: the ensemble mean is the
static weight's response, the infinite beam is stationary and the span is not, and the
ensemble variance is the spectral prediction."""
import math

import numpy as np
import pytest

import dynrough as dr
from dynrough.vehicle import G_STANDARD as G

TRUCK = dr.QuarterCar.truck()
ASPHALT = dr.Pavement.asphalt()
ROAD = dr.ISO8608("C")
N = 200


@pytest.fixture(scope="module")
def span_two_way():
    return dr.ensemble_statistics(ROAD, TRUCK, ASPHALT, speed=20.0, n=N, span=40.0, dx=0.1,
                                  seed=3, coupling="two-way")


@pytest.fixture(scope="module")
def infinite_two_way():
    return dr.ensemble_statistics(ROAD, TRUCK, ASPHALT, speed=20.0, n=N, length=200.0, dx=0.1,
                                  seed=4, coupling="two-way")


def _mean_matches_static(st):
    se = st.standard_error()
    m = st.mean_zr()
    # where all members agree (the span's supports) the mean is the static value to rounding
    det = se < 1e-9 * np.max(se)
    np.testing.assert_allclose(m[det], st.static_zr[det], rtol=0,
                               atol=1e-12 * np.max(np.abs(st.static_zr)))
    z = (m[~det] - st.static_zr[~det]) / se[~det]
    # E[z_r(t)] = static response by linearity (F_dyn has zero mean over the random phases).
    # Each point's deviation is ~N(0, 1) in standard errors; over <= 2001 points (strongly
    # correlated) a Bonferroni bound at 4.5 sigma has false-alarm probability
    # 2001 * 6.8e-6 = 1.4 % at worst: the test is a real check, not a tuned one.
    assert np.max(np.abs(z)) < 4.5
    return z


def test_ensemble_mean_is_static_response_span(span_two_way):
    st = span_two_way
    _mean_matches_static(st)
    # the static response is a function of t on the span: zero at the supports, the deepest
    # near mid-span, and far outside the error bars (non-stationary mean)
    # (sin(n pi) is 1e-16, not 0, at the far support)
    assert np.all(np.abs(st.static_zr[[0, -1]]) < 1e-12 * np.max(np.abs(st.static_zr)))
    W = (TRUCK.ms + TRUCK.mt) * G
    assert np.min(st.static_zr) < -0.9 * ASPHALT.static_deflection(W)
    assert st.mean_zr(st.t[-1] / 2) < -10 * st.standard_error(st.t[-1] / 2)


def test_ensemble_mean_is_static_response_infinite(infinite_two_way):
    st = infinite_two_way
    _mean_matches_static(st)
    W = (TRUCK.ms + TRUCK.mt) * G
    H0 = float(np.real(ASPHALT.receptance(0.0, 20.0)))
    np.testing.assert_allclose(st.static_zr, -W * H0, rtol=1e-12)   # a constant


def test_one_way_span_mean(span_two_way):
    st = dr.ensemble_statistics(ROAD, TRUCK, ASPHALT, speed=20.0, n=60, span=40.0, dx=0.1,
                                seed=5, coupling="one-way")
    _mean_matches_static(st)
    # the static responses of the two couplings differ by the vehicle's response to the
    # bowl (second order): close, to a few per cent of the deflection
    np.testing.assert_allclose(st.static_zr, span_two_way.static_zr,
                               atol=0.03 * np.max(np.abs(st.static_zr)))


def test_stationarity_verdicts(span_two_way, infinite_two_way):
    inf = infinite_two_way.is_stationary()
    span = span_two_way.is_stationary()
    assert inf.stationary and bool(inf)
    assert not span.stationary
    # the span's mean deviates by tens of standard errors (p ~ 0), the infinite beam's not
    assert span.mean_p < 1e-10 and span.mean_z > 20
    assert inf.mean_p > 0.01 and inf.var_p > 0.01 and inf.corr_p > 0.01
    assert "Bonferroni" in inf.test and "NOT stationary" in str(span)


def test_ensemble_variance_matches_spectral_prediction(infinite_two_way):
    """Var z_r(t) = sum_k G(n_k) dn |T H/(1 + T H)|^2 over the synthesised harmonics."""
    st = infinite_two_way
    v, dx = 20.0, 0.1
    nsamp = int(round((st.approach + st.x[-1]) / dx)) + 1
    k = np.arange(1, nsamp // 2 + 1)
    n = k / (nsamp * dx)
    dn = 1.0 / (nsamp * dx)
    _, _, w_r = dr.roughness.transfer(TRUCK, ASPHALT, 2 * np.pi * n * v, speed=v)
    pred = float(np.sum(ROAD.evaluate(n) * dn * np.abs(w_r) ** 2))
    est = float(np.mean(st.std_zr() ** 2))
    # the ensemble variance at one t has relative sd sqrt(2/(N-1)) = 10 %; averaged over the
    # 200 m window (zr decorrelates within ~1 s = 20 m: ~10 independent stretches) ~3 %;
    # 10 % is a > 3 sigma bound
    assert abs(est / pred - 1) < 0.10


def test_autocorrelation(infinite_two_way):
    st = infinite_two_way
    t1, t2 = 1.0, 1.7
    r12 = st.autocorrelation(t1, t2)
    assert r12 == pytest.approx(st.autocorrelation(t2, t1), rel=1e-12)
    # R(t, t) = var + mean^2 (population moments of the ensemble)
    zr = st._interp_rows(np.array([t1]))[:, 0]
    assert st.autocorrelation(t1, t1) == pytest.approx(np.mean(zr**2), rel=1e-12)
    assert st.autocorrelation(t1, t1, centered=True) == pytest.approx(np.var(zr), rel=1e-12)
    # broadcasting: a lag profile
    lags = st.autocorrelation(1.0, 1.0 + np.array([0.0, 0.5, 1.0]), centered=True)
    assert lags.shape == (3,) and lags[0] >= abs(lags[1])
    with pytest.raises(ValueError, match="t must be within"):
        st.mean_zr(1e6)


def test_piecewise_psd_span_vs_infinite():
    """Segment-wise PSDs: along the span the low-frequency content of z_r changes with the
    position (the static bowl's ends), on the infinite beam it does not."""
    p = dr.synthesize(ROAD, length=400.0, dx=0.05, seed=9)
    inf = dr.dynamic_roughness(p, TRUCK, ASPHALT, speed=20.0, coupling="two-way")
    pw = dr.piecewise_psd(inf, which="zr", window=50.0)
    assert pw.G.shape[0] == 8 and pw.domain == "spatial"
    band = pw.band_variance(0.05, 2.0)
    # stationary: segment variances scatter only statistically (a few independent
    # wavelengths per segment at the body-mode band: factor < 3)
    assert np.max(band) / np.min(band) < 3
    temporal = dr.piecewise_psd(inf.zr, dt=inf.dx / 20.0, window=2.5)
    np.testing.assert_allclose(temporal.freq, pw.freq * 20.0)
    # exact scaling between the spatial and temporal densities: G(f) = G(n)/v
    np.testing.assert_allclose(temporal.G, pw.G / 20.0, rtol=1e-12)
    with pytest.raises(ValueError, match="exactly one"):
        dr.piecewise_psd(inf.zr)
    with pytest.raises(ValueError, match="window"):
        dr.piecewise_psd(inf.zr, dx=0.05, window=0.1)


def test_bad_arguments():
    with pytest.raises(ValueError, match="n must"):
        dr.ensemble_statistics(ROAD, TRUCK, ASPHALT, speed=20.0, n=1)
    with pytest.raises(ValueError, match="speed"):
        dr.ensemble_statistics(ROAD, TRUCK, ASPHALT, speed=-1.0)
    st = dr.ensemble_statistics(ROAD, TRUCK, ASPHALT, speed=20.0, n=5, length=20.0, dx=0.1,
                                approach=50.0)
    with pytest.raises(ValueError, match="at least 10"):
        st.is_stationary()
    assert math.isclose(st.approach, 50.0)


def test_ensemble_progress_bar(capsys):
    # progress=True draws a tqdm bar on stderr and leaves the numbers unchanged
    args = (dr.ISO8608("C"), dr.QuarterCar.truck(), dr.Pavement.asphalt())
    kw = dict(speed=20.0, n=3, length=20.0, dx=0.1, approach=20.0, seed=5)
    a = dr.ensemble_statistics(*args, progress=True, **kw)
    assert "ensemble" in capsys.readouterr().err
    b = dr.ensemble_statistics(*args, progress=False, **kw)
    np.testing.assert_array_equal(a.zr, b.zr)

"""dr.psd against scipy.signal (the authority for the Welch density convention),
Parseval, unit conversions, band averages, and bad input."""
import numpy as np
import pytest
import scipy.signal as ss

import dynrough as dr
from dynrough import _core


@pytest.fixture
def z(rng):
    # a random-walk profile with a trend: red spectrum, non-zero mean and slope
    return np.cumsum(rng.standard_normal(5001)) * 1e-3 + 2e-4 * np.arange(5001) + 0.3


SCIPY_DETREND = {"constant": "constant", "linear": "linear", "none": False}


@pytest.mark.parametrize("window", ["hann", "hamming", "boxcar"])
@pytest.mark.parametrize("detrend", ["constant", "linear", "none"])
@pytest.mark.parametrize("nperseg, overlap", [(256, 0.5), (255, 0.3), (1000, 0.0), (513, 0.75),
                                              (9999, 0.5)])
def test_welch_equals_scipy(z, window, detrend, nperseg, overlap):
    dx = 0.05
    spec = dr.psd(z, dx=dx, nperseg=nperseg, overlap=overlap, window=window, detrend=detrend)
    L = min(nperseg, z.size)  # scipy also falls back to the data length
    f, P = ss.welch(z, fs=1 / dx, window=window, nperseg=L, noverlap=int(np.floor(overlap * L)),
                    detrend=SCIPY_DETREND[detrend], scaling="density")
    assert spec.nperseg == L and spec.nsegments == (z.size - spec.noverlap) // (L - spec.noverlap)
    np.testing.assert_allclose(spec.n, f, rtol=1e-14, atol=0)
    # Same sums in a different order (FFTW vs pocketfft): ~1e-13 relative observed; the issue
    # asks for 1e-10.  atol: with boxcar + detrend the DC bin is exactly 0 in exact arithmetic
    # and both sides hold rounding noise ~(eps * sum|z|)^2, ~1e-29 of the peak, so 1e-20 of
    # the peak separates "rounding of zero" from any real discrepancy.
    np.testing.assert_allclose(spec.G, P, rtol=1e-10, atol=1e-20 * P.max())


@pytest.mark.parametrize("window", ["boxcar", "hann"])
@pytest.mark.parametrize("size", [4096, 4097])
def test_periodogram_equals_scipy(rng, window, size):
    z = rng.standard_normal(size)
    spec = dr.psd(z, dx=0.1, method="periodogram", window=window)
    f, P = ss.periodogram(z, fs=10.0, window=window)
    assert spec.nsegments == 1 and spec.nperseg == size
    np.testing.assert_allclose(spec.n, f, rtol=1e-14)
    np.testing.assert_allclose(spec.G, P, rtol=1e-10, atol=1e-20 * P.max())  # as above


def test_periodogram_default_window_is_boxcar(z):
    assert dr.psd(z, dx=0.1, method="periodogram").window == "boxcar"
    assert dr.psd(z, dx=0.1).window == "hann"


@pytest.mark.parametrize("size", [1000, 1001])
def test_parseval(rng, size):
    # boxcar periodogram: sum G dn is the mean square of the detrended samples, an identity
    # (rounding only: 1e-12 for ~1e3 terms)
    z = rng.standard_normal(size) * 0.01 + 5.0
    spec = dr.psd(z, dx=0.02, method="periodogram", window="boxcar", detrend="constant")
    assert spec.variance() == pytest.approx(np.var(z), rel=1e-12)
    spec = dr.psd(z, dx=0.02, method="periodogram", window="boxcar", detrend="none")
    assert spec.variance() == pytest.approx(np.mean(z ** 2), rel=1e-12)


def test_sinusoid_peak_and_variance():
    # a cosine at a bin frequency: all its power (amplitude^2/2) in the Hann main lobe
    dx, L = 0.1, 200  # dn = 0.05 cycles/m: 0.5 is bin 10
    z = 0.02 * np.cos(2 * np.pi * 0.5 * np.arange(8192) * dx)
    spec = dr.psd(z, dx=dx, nperseg=L)
    assert spec.n[np.argmax(spec.G)] == 0.5
    # Hann's sum over bins of |W|^2 equals sum w^2 * L (Parseval): variance exact to rounding
    assert spec.variance() == pytest.approx(0.02 ** 2 / 2, rel=1e-12)


def test_profile_and_array_agree(z):
    p = dr.Profile(z, 0.05)
    a, b = dr.psd(p), dr.psd(z, dx=0.05)
    np.testing.assert_array_equal(a.G, b.G)
    n, G = a  # unpacks
    assert n is a.n and G is a.G


def test_noncontiguous_and_int_input(z):
    big = np.repeat(z, 2)
    view = big[::2]
    assert not view.flags.c_contiguous
    np.testing.assert_array_equal(dr.psd(view, dx=0.05, nperseg=512).G,
                                  dr.psd(np.ascontiguousarray(view), dx=0.05, nperseg=512).G)
    zi = (np.arange(3000) % 7).astype(np.int32)
    np.testing.assert_array_equal(dr.psd(zi, dx=0.1, nperseg=300).G,
                                  dr.psd(zi.astype(float), dx=0.1, nperseg=300).G)


def test_nperseg_larger_than_data(z):
    spec = dr.psd(z[:1000], dx=0.05, nperseg=4096)
    assert spec.nperseg == 1000 and spec.nsegments == 1


def test_temporal_and_angular(z):
    spec = dr.psd(z, dx=0.05, nperseg=512)
    v = 20.0
    f, Gf = spec.to_temporal(v)
    np.testing.assert_allclose(f, spec.n * v)
    # eq. 2: the variance is the same in n and in f (df = v dn)
    assert np.sum(Gf) * (f[1] - f[0]) == pytest.approx(spec.variance(), rel=1e-13)
    w, S = spec.to_angular(v)
    assert np.sum(S) * (w[1] - w[0]) == pytest.approx(spec.variance(), rel=1e-13)
    with pytest.raises(ValueError, match="speed"):
        spec.to_temporal(0.0)


def test_bands_are_bin_means(z):
    spec = dr.psd(z, dx=0.05, nperseg=2048)
    for frac in (1, 3, 6):
        b = spec.bands(frac)
        k = np.round(frac * np.log2(b.centre)).astype(int)
        np.testing.assert_allclose(b.centre, 2.0 ** (k / frac), rtol=1e-15)
        np.testing.assert_allclose(b.lower, 2.0 ** ((k - 0.5) / frac), rtol=1e-15)
        for j in range(len(b)):
            sel = (spec.n >= b.lower[j]) & (spec.n < b.upper[j])
            assert b.count[j] == np.count_nonzero(sel)
            assert b.G[j] == pytest.approx(spec.G[sel].mean(), rel=1e-13)
        assert b.count.sum() == spec.n.size - 1  # every bin but DC, once
    # ISO 8608 octave bands: centres 2^k, the 0.011..2.83 range is 2^-6.5..2^1.5
    b = spec.bands(1)
    assert 0.125 in b.centre and 1.0 in b.centre and 2.0 in b.centre
    assert b.upper[list(b.centre).index(2.0)] == pytest.approx(2.83, abs=0.002)


@pytest.mark.parametrize("kwargs, match", [
    (dict(nperseg=1), "nperseg"),
    (dict(nperseg=0), "nperseg"),
    (dict(nperseg=256.0), "nperseg"),
    (dict(overlap=1.0), "overlap"),
    (dict(overlap=-0.1), "overlap"),
    (dict(overlap=np.nan), "overlap"),
    (dict(window="kaiser"), "window"),
    (dict(detrend="quadratic"), "detrend"),
    (dict(method="mtm"), "method"),
])
def test_bad_settings(z, kwargs, match):
    with pytest.raises(ValueError, match=match):
        dr.psd(z, dx=0.05, **kwargs)


@pytest.mark.parametrize("data, dx, match", [
    (np.array([1.0, np.nan, 2.0]), 0.1, "NaN"),
    (np.array([1.0, np.inf, 2.0]), 0.1, "NaN or Inf"),
    (np.array([]), 0.1, "at least 2"),
    (np.array([3.0]), 0.1, "at least 2"),
    (np.full(100, 0.25), 0.1, "constant"),
    (np.zeros(100), 0.1, "constant"),
    (np.ones(100) + np.arange(100), 0.0, "dx"),
    (np.ones(100) + np.arange(100), -0.1, "dx"),
    (np.ones(100) + np.arange(100), None, "dx"),
    (np.array(["a", "b", "c"]), 0.1, "numbers"),
    (np.array([1 + 1j, 2.0, 3.0]), 0.1, "real"),
    (np.ones((10, 10)), 0.1, "1-dimensional"),
])
def test_bad_data(data, dx, match):
    with pytest.raises(ValueError, match=match):
        dr.psd(data, dx=dx)


def test_bad_band_fraction(z):
    spec = dr.psd(z, dx=0.05, nperseg=512)
    for bad in (0, 25, 2.5, "3"):
        with pytest.raises(ValueError, match="fraction"):
            spec.bands(bad)


def test_profile_with_dx_rejected(z):
    with pytest.raises(ValueError, match="dx must not be given"):
        dr.psd(dr.Profile(z, 0.05), dx=0.05)


def test_core_refuses_unchecked_arguments(z):
    # the private entry point maps C statuses, never crashes
    with pytest.raises(dr.DynroughError):
        _core._welch(z, 0.05, 256, 256, 1, 1)
    with pytest.raises(dr.DynroughError):
        _core._welch(z, 0.05, 256, 128, 9, 1)
    with pytest.raises(dr.DynroughError):
        _core._welch(z[:10], 0.05, 256, 128, 1, 1)
    with pytest.raises(dr.DynroughError, match="NaN"):
        _core._welch(np.array([1.0, np.nan, 3.0, 4.0]), 0.05, 4, 0, 1, 1)


def test_threads_share_the_plan_cache(z):
    # the GIL is released around the C call; plans are cached and reference counted under
    # the planner mutex: concurrent calls of mixed sizes give the serial results exactly
    from concurrent.futures import ThreadPoolExecutor

    sizes = [256, 512, 255, 1024, 256, 512, 255, 1024]
    serial = [dr.psd(z, dx=0.05, nperseg=L).G for L in sizes]
    with ThreadPoolExecutor(4) as pool:
        par = list(pool.map(lambda L: dr.psd(z, dx=0.05, nperseg=L).G, sizes))
    for a, b in zip(serial, par):
        np.testing.assert_array_equal(a, b)

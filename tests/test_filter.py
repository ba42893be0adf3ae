"""The shared FFT filter kernel against numpy."""
import numpy as np
import pytest

from dynrough import _core


def test_fft_filter_matches_numpy(rng):
    n, m = 1000, 1536
    x = rng.standard_normal(n)
    w = 2 * np.pi * np.fft.rfftfreq(m, d=0.01)
    H = np.vstack([1 / (1 + 1j * w / 30.0), np.exp(-1j * w * 0.05)])
    y = _core._fft_filter(x, m, H, 0)
    xp = np.concatenate([x, np.zeros(m - n)])
    ref = np.fft.irfft(H * np.fft.rfft(xp), n=m)[:, :n]
    # two FFT implementations of the same product: rounding, O(1e-15) on O(1) data
    np.testing.assert_allclose(y, ref, rtol=0, atol=1e-12)
    # a pure delay of 5 samples is exact away from the start
    np.testing.assert_allclose(y[1, 5:], x[:-5], atol=1e-12)


def test_fft_filter_mean_mode(rng):
    n, m = 500, 1024
    x = 3.0 + rng.standard_normal(n)
    H = np.full((1, m // 2 + 1), 0.5 + 0j)
    # a constant gain passes the mean and the rest unchanged
    np.testing.assert_allclose(_core._fft_filter(x, m, H, 1)[0], 0.5 * x, atol=1e-12)


def test_fft_filter_shape_checked():
    with pytest.raises(ValueError, match="shape"):
        _core._fft_filter(np.ones(4), 8, np.ones((1, 4), complex), 0)


def test_good_size():
    assert [_core._fft_good_size(n) for n in (1, 11, 1021)] == [1, 12, 1024]

"""The two-slope fit (paper eq. 1), the ISO 8608 classes and grade, the PSD models,
and the docstring examples of dynrough.spectrum."""
import doctest

import numpy as np
import pytest

import dynrough as dr
import dynrough.spectrum


def test_docstring_examples():
    res = doctest.testmod(dynrough.spectrum, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert res.attempted > 10 and res.failed == 0


# physics.md section 2 table, in 1e-6 m^3 at n0 = 0.1 cycle/m
ISO_MEAN = [16, 64, 256, 1024, 4096, 16384, 65536, 262144]
ISO_UPPER = [32, 128, 512, 2048, 8192, 32768, 131072, np.inf]


@pytest.mark.parametrize("i, cls", list(enumerate("ABCDEFGH")))
def test_iso_class_values(i, cls):
    c = dr.ISO8608(cls.lower())
    assert c.cls == cls and c.n0 == 0.1 and c.w == 2.0
    # the class value, not its upper bound (a common mistake, physics.md section 2)
    assert c.Gd_n0 == pytest.approx(ISO_MEAN[i] * 1e-6, rel=1e-15)
    assert c.upper == pytest.approx(ISO_UPPER[i] * 1e-6, rel=1e-15)
    assert c.lower == (0.0 if i == 0 else pytest.approx(ISO_UPPER[i - 1] * 1e-6, rel=1e-15))
    # w = 2: G(1 cycle/m) = G(0.1)/100; at n = 1/(2 pi) cycles/m (Omega = 1 rad/m) the value is
    # G(0.1) (0.1 * 2 pi)^2 -- not the "Omega0" table value G(0.1)/16 another common mistake uses
    assert c.evaluate([1.0])[0] == pytest.approx(c.Gd_n0 / 100, rel=1e-14)
    assert c.evaluate([1 / (2 * np.pi)])[0] == pytest.approx(c.Gd_n0 * (0.2 * np.pi) ** 2, rel=1e-13)


def test_iso_bad_class():
    for bad in ("I", "", "AB", 3):
        with pytest.raises(ValueError, match="cls"):
            dr.ISO8608(bad)


def test_two_slope_model():
    m = dr.TwoSlope(2e-6, 2.5, 1.5, n0=1.0)
    n = np.array([0.0, 0.1, 1.0, 10.0])
    np.testing.assert_allclose(m.evaluate(n), [0.0, 2e-6 * 10 ** 2.5, 2e-6, 2e-6 * 10 ** -1.5],
                               rtol=1e-14)
    assert m.evaluate(np.ones((2, 3))).shape == (2, 3)
    with pytest.raises(ValueError, match="n must be >= 0"):
        m.evaluate([-1.0])
    with pytest.raises(ValueError, match="n0"):
        dr.TwoSlope(1e-6, 2, 2, n0=0.0)
    with pytest.raises(ValueError, match="Gq_n0"):
        dr.TwoSlope(-1e-6, 2, 2)


def test_tabulated_psd():
    t = dr.TabulatedPSD([0.01, 0.1, 1.0, 10.0], 1e-6 * np.array([0.01, 0.1, 1.0, 10.0]) ** -2.0)
    q = np.geomspace(0.01, 10.0, 37)
    # log-log interpolation is exact for a power law (rounding of pow/log)
    np.testing.assert_allclose(t.evaluate(q), 1e-6 * q ** -2.0, rtol=1e-12)
    np.testing.assert_array_equal(t.evaluate([0.0, 0.005, 11.0]), [0.0, 0.0, 0.0])
    te = dr.TabulatedPSD(t.n, t.G, extrapolate=True)
    np.testing.assert_allclose(te.evaluate([0.005, 20.0]), 1e-6 * np.array([0.005, 20.0]) ** -2.0,
                               rtol=1e-12)
    with pytest.raises(ValueError, match="increasing"):
        dr.TabulatedPSD([0.1, 0.1, 1.0], [1, 2, 3])
    with pytest.raises(ValueError, match="G must be > 0"):
        dr.TabulatedPSD([0.1, 1.0], [1.0, 0.0])
    with pytest.raises(ValueError, match="length"):
        dr.TabulatedPSD([0.1, 1.0], [1.0, 2.0, 3.0])


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_fit_recovers_two_slope_road(seed):
    # the requirement: w1, w2 and Gq(n0) of a synthesised 2 km road within 5 %.
    # Welch (nperseg 4096, 18 segments) on band averages: the 22 third-octave bands in
    # 0.05..8 cycles/m each average >= 2 bins x 18 segments, a scatter of a few % per band that
    # the least squares over 22 bands reduces further; 5 % is the bound.
    true = dr.TwoSlope(1e-6, 2.5, 1.6, n0=1.0)
    p = dr.synthesize(true, length=2000.0, dx=0.05, seed=seed)
    fit = dr.fit_psd(dr.psd(p), n0=1.0, n_range=(0.05, 8.0))
    assert fit.nbands == 22 and fit.fixed_w is None
    assert fit.w1 == pytest.approx(2.5, rel=0.05)
    assert fit.w2 == pytest.approx(1.6, rel=0.05)
    assert fit.Gq_n0 == pytest.approx(1e-6, rel=0.05)
    assert fit.r2 > 0.99
    np.testing.assert_allclose(fit.evaluate([0.5, 2.0]), fit.model.evaluate([0.5, 2.0]))


def test_fit_fixed_w_is_iso():
    p = dr.synthesize(dr.ISO8608("D"), length=2000.0, dx=0.05, seed=5)
    fit = dr.fit_psd(dr.psd(p), n0=0.1, w=2, n_range=(0.011, 2.83))
    assert fit.w1 == fit.w2 == 2.0 and fit.fixed_w == 2.0
    # same Welch scatter argument as above: the level within 5 % of the generating class value
    assert fit.Gq_n0 == pytest.approx(1024e-6, rel=0.05)
    assert "w fixed at 2" in str(fit)


def test_fit_default_range_and_errors():
    p = dr.synthesize(dr.TwoSlope(1e-6, 2.0, 2.0), length=500.0, dx=0.1, seed=1)
    spec = dr.psd(p, nperseg=1024)
    fit = dr.fit_psd(spec)
    assert fit.n_range == (3 * spec.dn, spec.n[-1])
    with pytest.raises(ValueError, match="both sides of n0"):
        dr.fit_psd(spec, n0=1.0, n_range=(1.5, 4.0))
    with pytest.raises(ValueError, match="at least 2"):
        dr.fit_psd(spec, w=2.0, n_range=(1.0, 1.1))
    with pytest.raises(ValueError, match="n_min < n_max"):
        dr.fit_psd(spec, n_range=(2.0, 1.0))
    with pytest.raises(ValueError, match="n_range"):
        dr.fit_psd(spec, n_range=3.0)
    with pytest.raises(ValueError, match="Spectrum"):
        dr.fit_psd(p)
    with pytest.raises(ValueError, match="n0"):
        dr.fit_psd(spec, n0=-1.0)


def test_grade_reports_non_iso_slope():
    # a w = 3 road: the w = 2 fit still grades it, the free fit shows w ~ 3 (bands in
    # 0.011..2.83 of a 2 km Welch estimate; 0.1 absolute is ~3 %, the fit scatter above)
    p = dr.synthesize(dr.TwoSlope(256e-6, 3.0, 3.0, n0=0.1), length=2000.0, dx=0.05, seed=4)
    g = dr.iso8608_class(p)
    assert g.free_fit.w1 == pytest.approx(3.0, abs=0.1)
    assert g.fit.fixed_w == 2.0 and g.fit.n_range == (0.011, 2.83)
    assert g.fit.r2 < g.free_fit.r2
    s = str(g)
    assert s.startswith(f"ISO 8608 class {g.cls}: Gd(0.1) = ") and "free-w fit: w = 3.0" in s


def test_grade_from_spectrum_and_array():
    p = dr.synthesize(dr.ISO8608("B"), length=1000.0, dx=0.05, seed=9)
    a = dr.iso8608_class(p)
    # grading a profile uses linear detrend and the automatic segment length
    b = dr.iso8608_class(dr.psd(p, detrend="linear", nperseg=dr.spectrum.auto_nperseg(len(p))))
    c = dr.iso8608_class(p.z, dx=0.05)
    assert a.cls == b.cls == c.cls == "B" and a.Gd_n0 == b.Gd_n0 == c.Gd_n0
    with pytest.raises(ValueError, match="dx"):
        dr.iso8608_class(p.z)
    with pytest.raises(ValueError, match="must not be given"):
        dr.iso8608_class(dr.psd(p), nperseg=1024)

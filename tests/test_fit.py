"""The two-slope fit (paper eq. 1), the ISO 8608 classes and grade, the PSD models,
and the docstring examples of dynrough.spectrum."""
import doctest

import numpy as np
import pytest
import scipy.signal as ss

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
    # A synthesised 2 km road, the default PSD (nperseg 4096, 18 segments) and the default
    # band.  Scatter of the fit over seeds at this length (measured, 12 seeds of an ISO C
    # road): sd 1.4 % of Gq, 0.5 % of w1, 1.3 % of w2; 5 % is > 3.5 sd.
    true = dr.TwoSlope(1e-6, 2.5, 1.6, n0=1.0)
    p = dr.synthesize(true, length=2000.0, dx=0.05, seed=seed)
    fit = dr.fit_psd(dr.psd(p), n0=1.0)
    assert fit.fixed_w is None and fit.nbins > 1000
    assert fit.w1 == pytest.approx(2.5, rel=0.05)
    assert fit.w2 == pytest.approx(1.6, rel=0.05)
    assert fit.Gq_n0 == pytest.approx(1e-6, rel=0.05)
    assert fit.r2 > 0.99
    np.testing.assert_allclose(fit.evaluate([0.5, 2.0]), fit.model.evaluate([0.5, 2.0]))


# ------------------------------------------------------------------ issue 9: unbiased fits

@pytest.mark.parametrize("nperseg", [256, 512, 1024, 2048, 4096])
@pytest.mark.parametrize("band", ["default", "iso"])
def test_exact_two_slope_within_1_percent(nperseg, band):
    # The reproducer: a 12 km road with an exact two-slope spectrum (G(1) 2.2e-6,
    # w1 2.3, w2 1.6); the old ISO-band fit gave w2 1.658 at nperseg 1024 and 1.550 at 4096,
    # the same for every seed (a bias).  Asked: within 1 % at any nperseg.  The fit's own
    # scatter at 12 km (measured over 10 seeds) is up to 0.5 % (sd) at nperseg 4096, so the
    # mean of three seeds (sd <= 0.3 %) is held to 1 % and each seed to 2 % (4 sd).
    true = np.array([2.2e-6, 2.3, 1.6])
    est = []
    for seed in (1, 2, 3):
        p = dr.synthesize(dr.TwoSlope(*true, n0=1.0), length=12000.0, dx=0.05, seed=seed)
        fit = dr.fit_psd(dr.psd(p, nperseg=nperseg), n0=1.0,
                         n_range=dr.spectrum.ISO_RANGE if band == "iso" else None)
        est.append([fit.Gq_n0, fit.w1, fit.w2])
    rel = np.array(est) / true - 1.0
    assert np.all(np.abs(rel.mean(axis=0)) < 0.01), rel
    assert np.all(np.abs(rel) < 0.02), rel


def test_exact_two_slope_long_segments():
    # nperseg 16384 (820 m segments): 120 km so that the scatter (sd ~0.3 %) stays well
    # inside the 1 %
    true = np.array([2.2e-6, 2.3, 1.6])
    p = dr.synthesize(dr.TwoSlope(*true, n0=1.0), length=120000.0, dx=0.05, seed=4)
    fit = dr.fit_psd(dr.psd(p, nperseg=16384), n0=1.0)
    np.testing.assert_allclose([fit.Gq_n0, fit.w1, fit.w2], true, rtol=0.01)


def test_exact_iso_spectrum_within_1_percent():
    # an exact ISO C spectrum (w = 2), 12 km: the grade and the two-slope fit (mean of three
    # seeds, as above)
    g, f = [], []
    for seed in (1, 2, 3):
        p = dr.synthesize(dr.ISO8608("C"), length=12000.0, dx=0.05, seed=seed)
        grade = dr.iso8608_class(p)
        fit = dr.fit_psd(dr.psd(p, nperseg=1024), n0=1.0)
        g.append([grade.Gd_n0 / 256e-6, grade.free_fit.w1 / 2.0])
        f.append([fit.Gq_n0 / 2.56e-6, fit.w1 / 2.0, fit.w2 / 2.0])
    assert np.all(np.abs(np.mean(g, axis=0) - 1.0) < 0.01), g
    assert np.all(np.abs(np.mean(f, axis=0) - 1.0) < 0.01), f


def _held_out_roads():
    # roads not used while the method was developed (other laws, seeds, lengths)
    T = dr.TwoSlope(1.6e-6, 2.62, 1.45, n0=1.0)
    p = dr.synthesize(T, length=3000.0, dx=0.05, seed=101)
    x = p.x
    T2 = dr.TwoSlope(2.7e-6, 2.4, 1.85, n0=1.0)
    q = dr.synthesize(T2, length=1200.0, dx=0.02, seed=103, n_range=(0.0, 20.0))
    r = dr.synthesize(T2, length=1200.0, dx=0.02, seed=104)
    sos = ss.butter(4, 0.6, output="sos")   # an anti-alias filter at 0.6 Nyquist, zero phase
    return {
        "grade 2 %": (dr.Profile(p.z + 0.02 * x, 0.05), T),
        "crest R = 5000 m": (dr.Profile(p.z - (x - 1500.0) ** 2 / (2 * 5000.0), 0.05), T),
        "content to 20 of 25 cycles/m": (q, T2),
        "anti-alias roll-off": (dr.Profile(ss.sosfiltfilt(sos, r.z), 0.02), T2),
    }


@pytest.mark.parametrize("name", list(_held_out_roads()))
def test_readme_recipe_on_real_road_shapes(name):
    # the README recipe, fit_psd(psd(p, nperseg=1024), n0=1.0), with the defaults: on the old
    # main a 2 % grade gave G(1) -10 % and w1 2.64 for 2.46, a 5000 m curve -46 % / 3.88, a
    # band-limited road +11 %.  Asked: within 5 %; the scatter at these lengths (59-116
    # segments) is ~1 % (sd), so 5 % is a bias test.
    road, true = _held_out_roads()[name]
    fit = dr.fit_psd(dr.psd(road, nperseg=1024), n0=1.0)
    np.testing.assert_allclose([fit.Gq_n0, fit.w1, fit.w2], [true.Gq_n0, true.w1, true.w2],
                               rtol=0.05)
    assert fit.n_range[1] < 0.5 / road.dx          # the top (empty or rolled off) is left out
    if name.startswith("content"):
        assert fit.n_range[1] <= 20.0
    assert "content detected" in fit.band_rule and "band " in str(fit)


def _held_out_iso():
    a = dr.synthesize(dr.ISO8608("B"), length=3000.0, dx=0.05, seed=201)
    b = dr.synthesize(dr.ISO8608("D"), length=1500.0, dx=0.05, seed=202)
    c = dr.synthesize(dr.ISO8608("C"), length=3000.0, dx=0.01, seed=203)
    d = dr.synthesize(dr.ISO8608("E"), length=2000.0, dx=0.02, seed=204, n_range=(0.0, 20.0))
    return {
        "B, grade 2 %": (dr.Profile(a.z + 0.02 * a.x, 0.05), "B"),
        "D, crest R = 5000 m": (dr.Profile(b.z - (b.x - 750.0) ** 2 / 1e4, 0.05), "D"),
        # a profiler reporting every 0.25 m: FIR anti-alias filter, then decimation -- its
        # Nyquist (2 cycles/m) is inside the ISO band, and the filter's roll-off below it
        "C, 0.25 m anti-aliased": (dr.Profile(ss.decimate(c.z, 25, ftype="fir",
                                                          zero_phase=True), 0.25), "C"),
        "E, content to 20 cycles/m": (d, "E"),
    }


@pytest.mark.parametrize("name", list(_held_out_iso()))
def test_iso_grade_on_real_road_shapes(name):
    # iso8608_class with its defaults: Gd(0.1) and the free slope w within 5 % (measured
    # scatter at these lengths ~1.5 %)
    road, cls = _held_out_iso()[name]
    g = dr.iso8608_class(road)
    assert g.cls == cls
    assert g.Gd_n0 == pytest.approx(dr.ISO8608(cls).Gd_n0, rel=0.05)
    assert g.free_fit.w1 == pytest.approx(2.0, rel=0.05)
    assert 0.011 <= g.fit.n_range[0] and g.fit.n_range[1] <= 2.83
    assert g.fit.n_range == g.free_fit.n_range


@pytest.mark.slow
def test_synth_then_analyze_round_trip(tmp_path):
    # issue 9: `dynrough synth` (ISO band 0.011..2.83 only, no content above) then
    # `dynrough analyze` gave w1 0.965, w2 16.  5 km: scatter ~0.6 % (sd), asked 5 %.
    import json
    from dynrough import cli
    f = tmp_path / "c.csv"
    assert cli.main(["synth", "--class", "C", "--length", "5000", "--dx", "0.05", "-o",
                     str(f)]) == 0
    assert cli.main(["analyze", str(f), "--out", str(tmp_path / "out")]) == 0
    out = json.loads((tmp_path / "out" / "summary.json").read_text())["profiles"][0]
    fit, grade = out["two_slope_fit"], out["grade"]      # docs/formats.md, Outputs
    np.testing.assert_allclose([fit["gq_n0_m3"], fit["w1"], fit["w2"]], [2.56e-6, 2.0, 2.0],
                               rtol=0.05)
    assert grade["iso_class"] == "C"
    assert grade["gd_0p1_m3"] == pytest.approx(256e-6, rel=0.05)
    assert grade["free_slope_w"] == pytest.approx(2.0, rel=0.05)
    assert fit["n_range_cycles_per_m"][1] <= 2.83


def _gaussian_road(G, N, dx, rng):
    """A stationary Gaussian road with one-sided PSD G(n) [m^3]: independent normal cosine
    and sine amplitudes of variance G(n_k) dn at every harmonic (random amplitudes, unlike
    dr.synthesize's fixed ones), so that every periodogram bin is chi-squared."""
    dn = 1.0 / (N * dx)
    n = np.arange(N // 2 + 1) * dn
    g = np.zeros_like(n)
    g[1:] = G(n[1:])
    s = np.sqrt(g * dn)
    X = (N / 2) * (rng.standard_normal(n.size) * s - 1j * rng.standard_normal(n.size) * s)
    return np.fft.irfft(X, n=N)


def test_no_log_bias_with_few_segments():
    # A Welch bin of a Gaussian road averages K segments: E ln G = ln E G + psi(K') - ln K'
    # (K' = 4.79 equivalent segments here: -0.108), so a least-squares fit of ln G is ~10 %
    # low.  The quasi-likelihood fit uses G itself.  40 Gaussian ISO C roads of 700 m at
    # dx 0.1 (5 segments of 2048): the mean of ln(Gd_fit/Gd) over the 40 is within 2.5 % of
    # 0 (its standard error, measured, ~0.7 %), the log fit of the same bins ~10 % low.
    rng = np.random.default_rng(77)
    law = dr.ISO8608("C").evaluate
    ours, logfit = [], []
    for _ in range(40):
        spec = dr.psd(_gaussian_road(law, 7001, 0.1, rng), dx=0.1)
        assert spec.nsegments == 5
        fit = dr.fit_psd(spec, n0=0.1, w=2.0)
        sel = (spec.n >= fit.n_range[0]) & (spec.n <= fit.n_range[1])
        G0, _, _, _ = dr._core._fit_two_slope(spec.n[sel], spec.G[sel], 0.1, 2, 2.0)
        ours.append(np.log(fit.Gq_n0 / 256e-6))
        logfit.append(np.log(G0 / 256e-6))
    assert abs(np.mean(ours)) < 0.025, np.mean(ours)
    assert np.mean(logfit) < -0.06, np.mean(logfit)


def test_band_is_stated():
    p = dr.synthesize(dr.TwoSlope(1e-6, 2.0, 2.0), length=500.0, dx=0.1, seed=1)
    spec = dr.psd(p, nperseg=1024)
    fit = dr.fit_psd(spec)
    # the default band starts at bin 6 (Hann, linear detrend) and ends below the last bin
    assert fit.n_range[0] == pytest.approx(6 * spec.dn) and fit.n_range[1] <= spec.n[-2]
    assert fit.nbins == round((fit.n_range[1] - fit.n_range[0]) / spec.dn) + 1
    s = str(fit)
    assert f"band {fit.n_range[0]:.4g}..{fit.n_range[1]:.4g} cycles/m" in s and "bins k >= 6" in s
    given = dr.fit_psd(spec, n_range=(0.1, 2.0))
    assert given.band_rule.startswith("n_range 0.1..2 cycles/m given")
    assert 0.1 <= given.n_range[0] < 0.1 + spec.dn and 2.0 - spec.dn < given.n_range[1] <= 2.0
    # other windows and detrends leak more: from bin 16
    assert dr.fit_psd(dr.psd(p, nperseg=1024, detrend="constant")).n_range[0] == pytest.approx(
        16 * spec.dn)


def test_fit_errors():
    p = dr.synthesize(dr.TwoSlope(1e-6, 2.0, 2.0), length=500.0, dx=0.1, seed=1)
    spec = dr.psd(p, nperseg=1024)
    with pytest.raises(ValueError, match="both sides of n0"):
        dr.fit_psd(spec, n0=1.0, n_range=(1.5, 4.0))
    with pytest.raises(ValueError, match="resolves too little"):
        dr.fit_psd(spec, w=2.0, n_range=(1.0, 1.01))
    with pytest.raises(ValueError, match="n_min < n_max"):
        dr.fit_psd(spec, n_range=(2.0, 1.0))
    with pytest.raises(ValueError, match="n_range"):
        dr.fit_psd(spec, n_range=3.0)
    with pytest.raises(ValueError, match="Spectrum"):
        dr.fit_psd(p)
    with pytest.raises(ValueError, match="n0"):
        dr.fit_psd(spec, n0=-1.0)
    with pytest.raises(ValueError, match="resolves too little"):
        dr.fit_psd(dr.psd(p, nperseg=16))        # bins 6 and 7 only
    z = np.zeros(8192)
    z[::2] = 1e-3
    with pytest.raises(ValueError, match="no band with content|zero"):
        dr.fit_psd(dr.psd(z, dx=0.1, detrend="none", window="boxcar", nperseg=4096))


def test_grade_reports_non_iso_slope():
    # a w = 3 road: the w = 2 fit still grades it, the free fit shows w ~ 3 (scatter of a
    # 2 km estimate ~1 %; 0.1 absolute is ~3 %)
    p = dr.synthesize(dr.TwoSlope(256e-6, 3.0, 3.0, n0=0.1), length=2000.0, dx=0.05, seed=4)
    g = dr.iso8608_class(p)
    assert g.free_fit.w1 == pytest.approx(3.0, abs=0.1)
    assert g.fit.fixed_w == 2.0 and 0.011 <= g.fit.n_range[0] and g.fit.n_range[1] <= 2.83
    assert g.fit.r2 < g.free_fit.r2
    s = str(g)
    assert s.startswith(f"ISO 8608 class {g.cls}: Gd(0.1) = ") and "free-w fit: w = 3.0" in s


def test_grade_from_spectrum_array_and_chunks():
    p = dr.synthesize(dr.ISO8608("B"), length=1000.0, dx=0.05, seed=9)
    a = dr.iso8608_class(p)
    # grading a profile uses psd's defaults: linear detrend and the automatic segment length
    b = dr.iso8608_class(dr.psd(p, detrend="linear", nperseg=dr.spectrum.auto_nperseg(len(p))))
    c = dr.iso8608_class(p.z, dx=0.05)
    assert a.cls == b.cls == c.cls == "B" and a.Gd_n0 == b.Gd_n0 == c.Gd_n0
    parts = np.array_split(np.arange(len(p)), 4)
    chunks = [dr.Profile(p.z[i], 0.05, x0=i[0] * 0.05) for i in parts]
    d = dr.iso8608_class(chunks, nperseg=4096)
    assert d.Gd_n0 == dr.iso8608_class(p, nperseg=4096).Gd_n0
    with pytest.raises(ValueError, match="dx"):
        dr.iso8608_class(p.z)
    with pytest.raises(ValueError, match="must not be given"):
        dr.iso8608_class(dr.psd(p), nperseg=1024)

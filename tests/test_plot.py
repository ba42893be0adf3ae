"""Every plotting function makes a figure that saves to a non-empty PNG, with the artists
it promises (lines, collections, labels with units)."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import dynrough as dr  # noqa: E402
from dynrough import plot  # noqa: E402


@pytest.fixture(autouse=True)
def close_figures():
    yield
    plt.close("all")


def saved(ax, tmp_path, name):
    fig = (np.ravel(ax)[0]).figure
    path = tmp_path / f"{name}.png"
    fig.savefig(path, dpi=60)
    assert path.stat().st_size > 3000
    return path


@pytest.fixture(scope="module")
def road():
    return dr.synthesize(dr.ISO8608("C"), length=400.0, dx=0.1, seed=5, n_range=(0.011, 2.83))


def test_road_psd(tmp_path, road):
    spec = dr.psd(road, nperseg=1024)
    ax = plot.road_psd(spec, fit=dr.fit_psd(spec, n_range=(0.011, 2.83)),
                       grade=dr.iso8608_class(road))
    # PSD, bands, fit and the ISO line; eight class shadings
    assert len(ax.lines) == 4 and len(ax.collections) == 8
    assert "cycles/m" in ax.get_xlabel() and "m³" in ax.get_ylabel()
    assert ax.get_xscale() == "log" and ax.get_yscale() == "log"
    saved(ax, tmp_path, "psd")


def test_profile_and_result(tmp_path, road):
    ax = plot.profile(road)
    assert len(ax.lines) == 1 and "[mm]" in ax.get_ylabel()
    saved(ax, tmp_path, "profile")
    res = dr.dynamic_roughness(road, dr.QuarterCar.truck(), dr.Pavement.asphalt(), speed=20.0)
    axes = plot.profile(res, max_columns=None)      # every sample (4001 would be thinned)
    assert len(axes) == 2 and len(axes[0].lines) == 2 and len(axes[1].lines) == 1
    # the lower axis shows zr = zd - z0
    np.testing.assert_allclose(axes[1].lines[0].get_ydata(), 1e3 * (res.zd - res.z0), atol=1e-9)
    saved(axes, tmp_path, "result")


def test_result_panels_share_a_reference_and_shade_the_transients(road):
    res = dr.dynamic_roughness(road, dr.QuarterCar.truck(), dr.Pavement.asphalt(), speed=20.0,
                               coupling="two-way")
    axes = plot.profile(res, highpass=30.0, title="road C, truck at 72 km/h, two-way",
                        max_columns=None)
    z0_line, zd_line = axes[0].lines[:2]
    # z0 and zd about the same reference: their difference on the plot is zr itself
    # (rounding of O(10) mm values)
    np.testing.assert_allclose(zd_line.get_ydata() - z0_line.get_ydata(), 1e3 * res.zr,
                               atol=1e-9)
    # the long waves are gone: the high-passed z0 has a smaller RMS than z0's trend removed
    assert np.std(z0_line.get_ydata()) < np.std(1e3 * road.detrend("linear").z)
    # the samples the summary leaves out are shaded on both axes, one span at each end
    on, settle = res.steady()
    assert settle > 0
    for a in axes:
        spans = [p for p in a.patches]
        assert len(spans) == 2
        x_left = spans[0].get_x() + spans[0].get_width()
        assert x_left == pytest.approx(res.x[np.argmax(on)], abs=res.dx)
    assert "left out of the statistics" in axes[0].get_legend().get_texts()[2].get_text()
    assert axes[0].figure._suptitle.get_text() == "road C, truck at 72 km/h, two-way"
    assert "30 m" in axes[0].get_ylabel() and axes[1].get_ylabel() == "zd − z0 = zr [mm]"


def test_highpass_removes_long_waves_only():
    dx = 0.1
    x = dx * np.arange(20000)                      # 2 km
    short, long_ = 1e-3 * np.sin(2 * np.pi * x / 5.0), 0.1 * np.sin(2 * np.pi * x / 400.0)
    p = dr.Profile(short + long_ + 0.01 * x, dx)   # with a grade
    ax = plot.profile(p, highpass=30.0, max_columns=None)
    y = ax.lines[0].get_ydata()
    # from one cut-off length (30 m) of the ends inwards: the record is detrended and its
    # reflected extensions taper to zero, so neither the ends nor the FFT's wrap ring
    # into it. Closer to an end, the odd reflection pins the long-wave part to the end
    # sample (as scipy's filtfilt padding does), which shows only in the shaded margins.
    inner = slice(300, -300)
    # the low pass 1/(1+(n 30 m)^4) keeps 1 - 3.2e-5 of the 400 m wave (0.1 m: 3.2e-3 mm
    # of it stays in the high-passed part) and takes 7.7e-4 of the 5 m wave (1 mm:
    # 7.7e-4 mm): 4.0e-3 mm in all
    np.testing.assert_allclose(y[inner], 1e3 * short[inner], rtol=0, atol=4.0e-3)


def test_long_series_are_thinned_to_an_envelope():
    rng = np.random.default_rng(3)
    z = rng.standard_normal(100_000) * 1e-3
    p = dr.Profile(z, 0.05)
    ax = plot.profile(p, max_columns=500)
    line = ax.lines[0]
    y = line.get_ydata()
    k = -(-z.size // 500)
    assert y.size == 2 * 500
    cols = [1e3 * z[i:i + k] for i in range(0, z.size, k)]
    np.testing.assert_allclose(np.minimum(y[0::2], y[1::2]), [c.min() for c in cols])
    np.testing.assert_allclose(np.maximum(y[0::2], y[1::2]), [c.max() for c in cols])
    assert any(f"min to max of {k:,}" in t.get_text() for t in ax.texts)
    ax = plot.profile(dr.Profile(z[:900], 0.05), max_columns=500)     # short: every sample
    assert ax.lines[0].get_ydata().size == 900 and not ax.texts


def test_load_figure_carries_the_summary_dlc(road):
    car = dr.QuarterCar.truck()
    res = dr.dynamic_roughness(road, car, dr.Pavement.asphalt(), speed=20.0)
    r = car.response_psd(dr.psd(road, nperseg=1024), 20.0)
    ax = plot.load_psd(r, result=res, title="t")
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    assert len(ax.lines) == 2
    # the time-domain line's DLC is the summary's, to the printed digits
    assert f"DLC = {res.summary().dlc_one_way:.4g}" in texts[0] and "one-way" in texts[0]
    assert f"DLC = {r.rms().dlc:.4g}" in texts[1] and "road spectrum" in texts[1]
    with pytest.raises(ValueError, match="needs a response"):
        plot.load_psd()


def test_frf_and_load(tmp_path, road):
    car = dr.QuarterCar.passenger_car()
    ax = plot.frf(car)
    assert len(ax.lines) == 3 + 2 and "[Hz]" in ax.get_xlabel()   # 3 FRFs, 2 mode markers
    saved(ax, tmp_path, "frf")
    r = car.response_psd(dr.psd(road, nperseg=1024), speed=20.0)
    ax = plot.load_psd(r)
    assert "DLC" in ax.get_legend().get_texts()[0].get_text() and "N²/Hz" in ax.get_ylabel()
    saved(ax, tmp_path, "load")


def test_pavement_figures(tmp_path):
    pav = dr.Pavement.concrete()
    ax = plot.deflection_bowl(pav, 50e3, 30.0)
    assert len(ax.lines) == 3   # moving bowl, static bowl, load marker
    # the moving bowl's deepest point is about the static Pβ/2K (alpha = 0.08)
    assert -ax.lines[0].get_ydata().min() == pytest.approx(1e3 * pav.static_deflection(50e3),
                                                           rel=0.02)
    saved(ax, tmp_path, "bowl")
    x = np.linspace(0, 50, 51)
    F = np.full(300, 50e3)
    W = pav.deflection_field(F, 0.01, 20.0, span=50.0, x=x)
    t = 0.01 * np.arange(300)
    ax = plot.span_field(W, x, t, speed=20.0)
    assert len(ax.images) == 1 and "[s]" in ax.get_ylabel()
    saved(ax, tmp_path, "field")


def test_ensemble_figure(tmp_path):
    st = dr.ensemble_statistics(dr.ISO8608("C"), dr.QuarterCar.passenger_car(),
                                dr.Pavement.asphalt(), speed=20.0, n=8, span=30.0, seed=1)
    ax = plot.ensemble(st)
    assert len(ax.lines) == 1 and len(ax.collections) == 1 and "8 roads" in \
        ax.get_legend().get_texts()[0].get_text()
    saved(ax, tmp_path, "ensemble")


def test_given_axes_are_used():
    fig, ax = plt.subplots()
    assert plot.frf(dr.QuarterCar.golden(), ax=ax) is ax

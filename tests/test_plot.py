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
    axes = plot.profile(res)
    assert len(axes) == 2 and len(axes[0].lines) == 2 and len(axes[1].lines) == 1
    # the lower axis shows zr = zd - z0
    np.testing.assert_allclose(axes[1].lines[0].get_ydata(), 1e3 * (res.zd - res.z0), atol=1e-9)
    saved(axes, tmp_path, "result")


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

"""Held-out survey files in the styles of issue 10, read and analysed from the shell with
flags only: the numbers agree with the known road each file was written from.

Each file is written from a synthesised road z [m]; the elevations are printed with 4
decimals of mm (0.1 um) or of inches (2.5 um): the quantisation changes slopes by at most
2.5e-6 m / 0.076 m = 3e-5, which the IRI's golden car (a 0.25 m moving average, then a
resonant filter of the slope) carries into the IRI by well under 0.05 %; the tolerances
below are 0.1 % of the IRI.
The styles that need the importer of the io branch (a text preamble, decimal commas) are in
test_cli_surveys_io.py.
"""
import json
import re

import numpy as np
import pytest

import dynrough as dr
from cli_text import table_rows

IRI_RTOL = 1e-3          # see the module docstring


@pytest.fixture(scope="module")
def roads():
    left = dr.synthesize(dr.ISO8608("B"), length=5000.0, dx=0.1, seed=21, n_range=(0.011, 2.83))
    right = dr.synthesize(dr.ISO8608("C"), length=5000.0, dx=0.1, seed=22,
                          n_range=(0.011, 2.83))
    return left, right


def _numbers(pattern, text):
    return [float(v) for v in re.findall(pattern, text)]


def test_semicolon_mm_on_a_crest_curve(tmp_path, shell, roads):
    """station_m;left_mm;right_mm over 5 km, the road on a 2 % grade with a crest curve."""
    left, right = roads
    x = left.x
    g = 0.02
    crest = np.where(x < 2000, g * x, np.where(x < 3000, 40 + g * (x - 2000) - (x - 2000) ** 2
                                               / 25000.0, 40 + 20 - 40 - g * (x - 3000)))
    f = tmp_path / "survey.csv"
    with open(f, "w") as fh:
        fh.write("station_m;left_mm;right_mm\n")
        for a, b, c in zip(x, 1e3 * (250 + crest + left.z), 1e3 * (250 + crest + right.z)):
            fh.write(f"{a:.2f};{b:.4f};{c:.4f}\n")
    status, out, err = shell("analyze", f, "--column", "left_mm", "--column", "right_mm",
                             "--segment", 1000, "--out", tmp_path / "o", "--no-figures",
                             "--no-series")
    assert status == 0, err
    assert "warning" not in err
    doc = json.loads((tmp_path / "o" / "summary.json").read_text())
    for prof, road in zip(doc["profiles"], roads):
        # the grade and the crest are long waves: the ISO class is the roughness's
        assert prof["grade"]["iso_class"] == dr.iso8608_class(road).cls
        # the IRI is the file's road: the crest's curvature (1/12.5 km) moves it by 0.6 %
        whole = dr.Profile(250 + crest + road.z, road.dx)
        assert prof["iri_m_per_km"] == pytest.approx(dr.iri(whole), rel=IRI_RTOL)
        t = dr.iri(whole, segment=1000.0, partial=True)
        np.testing.assert_allclose([s["iri_z0_m_per_km"] for s in prof["segments"]], t.iri,
                                   rtol=IRI_RTOL)
    # chainage printed with the file's 1 decimal of dx, never 1e+03
    assert re.search(r"\n\s+1000\.0\s+2000\.0\s", out) and "e+0" not in out


def test_feet_and_inches_at_a_quarter_foot(tmp_path, shell, roads):
    """Distance (ft), Elevation (in) at 0.25 ft: IRI per 100 m and per 0.1 mile."""
    z = dr.synthesize(dr.ISO8608("C"), length=3000 * 0.3048, dx=0.25 * 0.3048, seed=23,
                      n_range=(0.011, 2.83))
    f = tmp_path / "us.csv"
    with open(f, "w") as fh:
        fh.write("Distance (ft), Elevation (in)\n")
        for i, v in enumerate(z.z / 0.0254):
            fh.write(f"{0.25 * i:.2f}, {v:.4f}\n")
    status, out, err = shell("iri", f, "--segment", 100)
    assert status == 0, err
    # a file in feet: US units, for the values typed (100 ft) and printed (ft, in/mi)
    assert "IRI per 100 ft segment:" in out and "from [ft]" in out and "[in/mi]" in out
    total = _numbers(r"IRI ([\d.]+) in/mi", out)[0]
    assert total == pytest.approx(63.36 * dr.iri(z), rel=IRI_RTOL)
    t = dr.iri(z, segment=100 * 0.3048, partial=True)
    rows = table_rows(out)
    np.testing.assert_allclose([float(r[2]) / 63.36 for r in rows], t.iri, rtol=IRI_RTOL)
    status, out, err = shell("iri", f, "--segment", "100m")
    assert status == 0, err
    assert re.search(r"\n\s+0\.00\s+328\.00\s", out)         # 100 m = 1312 samples of 0.25 ft
    status, out, err = shell("iri", f, "--segment", "0.1mi", "--units", "si")
    assert status == 0, err
    # 0.1 mile = 528 ft = 2112 samples exactly: dr.iri's own table, in m/km
    t = dr.iri(z, segment=160.9344, partial=True)
    assert "IRI per 160.934 m segment:" in out and "from [m]" in out
    rows = table_rows(out)
    np.testing.assert_allclose([float(r[2]) for r in rows], t.iri, rtol=IRI_RTOL)
    assert [r[0] for r in rows[:3]] == ["0.0000", "160.9344", "321.8688"]


def test_two_channel_erd(tmp_path, shell, roads):
    left, right = roads
    f = tmp_path / "run.erd"
    dr.write_profile([dr.Profile(left.z, left.dx, name="f:LEFT"),
                      dr.Profile(right.z, right.dx, name="f:RIGHT")], f)
    status, out, err = shell("grade", f, "--all-channels")
    assert status == 0, err
    assert re.search(rf"run.erd:LEFT\s+{dr.iso8608_class(left).cls}\b", out)
    assert re.search(rf"run.erd:RIGHT\s+{dr.iso8608_class(right).cls}\b", out)
    status, out, err = shell("iri", f, "--column", "RIGHT")
    assert status == 0 and "run.erd:RIGHT" in out
    # printed with 3 decimals (the file holds the road to 9 digits)
    assert _numbers(r"IRI ([\d.]+) m/km", out)[0] == pytest.approx(dr.iri(right), abs=5e-4)
    status, out, err = shell("iri", f, "--column", 0)
    assert status == 0 and "run.erd:LEFT" in out
    status, out, err = shell("iri", f, "--column", "MIDDLE")
    assert status == 2 and "has no channel 'MIDDLE'; its channels: LEFT, RIGHT" in err


def test_unitless_millimetres(tmp_path, shell, roads):
    left, _ = roads
    f = tmp_path / "mm.csv"
    with open(f, "w") as fh:
        fh.write("chainage,elevation\n")
        for a, b in zip(left.x[:20001], 1e3 * left.z[:20001]):
            fh.write(f"{a:.2f},{b:.4f}\n")
    status, out, err = shell("iri", f)
    assert status == 0
    assert err.count("warning") == 1 and "--units mm" in err       # names the fix
    status, out, err = shell("iri", f, "--units", "mm")
    assert status == 0 and err == ""
    road = dr.Profile(left.z[:20001], left.dx)
    assert _numbers(r"IRI ([\d.]+) m/km", out)[0] == pytest.approx(dr.iri(road), rel=IRI_RTOL)


def test_no_station_column_with_dx(tmp_path, shell, roads):
    left, _ = roads
    f = tmp_path / "z.txt"
    np.savetxt(f, 1e3 * left.z[:5001], fmt="%.4f", header="z_mm", comments="")
    status, out, err = shell("iri", f, "--dx", "10cm", "--segment", 100)
    assert status == 0, err
    t = dr.iri(dr.Profile(left.z[:5001], 0.1), segment=100.0, partial=True)
    rows = table_rows(out)
    np.testing.assert_allclose([float(r[2]) for r in rows], t.iri, rtol=IRI_RTOL)

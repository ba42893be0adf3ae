"""Held-out survey files whose style needs the importer of the io branch (issue 10):
a text preamble above the header, decimal commas. Read and analysed with flags only.
Quantisation and tolerances as in test_cli_surveys.py."""
import re

import numpy as np
import pytest

import dynrough as dr
from cli_text import table_rows

IRI_RTOL = 1e-3


def test_feet_inches_with_a_preamble(tmp_path, shell):
    z = dr.synthesize(dr.ISO8608("C"), length=2000 * 0.3048, dx=0.25 * 0.3048, seed=31,
                      n_range=(0.011, 2.83))
    f = tmp_path / "sr99.csv"
    with open(f, "w") as fh:
        fh.write("Project: SR-99 northbound, lane 1\nDate: 2024-05-01\nOperator: J. Doe\n\n")
        fh.write("Distance (ft), Elevation (in)\n")
        for i, v in enumerate(z.z / 0.0254):
            fh.write(f"{0.25 * i:.2f}, {v:.4f}\n")
    status, out, err = shell("iri", f, "--segment", 100)
    assert status == 0, err
    assert "from [ft]" in out
    total = float(re.search(r"IRI ([\d.]+) in/mi", out).group(1))
    assert total == pytest.approx(63.36 * dr.iri(z), rel=IRI_RTOL)
    status, out, err = shell("analyze", f, "--vehicle", "car", "--speed", "45mph", "--out",
                             tmp_path / "o", "--no-figures", "--no-series")
    assert status == 0, err
    assert "speed 45 mph" in out


def test_decimal_comma(tmp_path, shell):
    z = dr.synthesize(dr.ISO8608("B"), length=1000.0, dx=0.1, seed=32, n_range=(0.011, 2.83))
    f = tmp_path / "komma.csv"
    with open(f, "w") as fh:
        fh.write("station_m;z_mm\n")
        for a, b in zip(z.x, 1e3 * z.z):
            fh.write(f"{a:.2f};{b:.4f}\n".replace(".", ","))
    status, out, err = shell("iri", f, "--decimal", ",", "--segment", 250)
    assert status == 0, err
    t = dr.iri(z, segment=250.0, partial=True)
    rows = table_rows(out)
    np.testing.assert_allclose([float(r[2]) for r in rows], t.iri, rtol=IRI_RTOL)
    # without the flag: one line naming it
    status, out, err = shell("iri", f)
    assert status == 1 and len(err.strip().splitlines()) == 1 and "--decimal" in err

"""Result files: the C fixed-decimal formatter against Python's formatting, tables as
CSV/JSON/Parquet, everything atomic and 0644 under umask 022."""
import json
import os
import stat

import numpy as np
import pytest

from dynrough import _core, _output


def py_fixed(v, d):
    s = f"{v:.{d}f}"
    return s[1:] if s.startswith("-") and not s.strip("-0.") else s


def test_format_fixed_matches_python(rng):
    # magnitudes of stations, elevations in mm, loads in N, times in s
    cols = np.vstack([np.sort(rng.uniform(0, 1e5, 5000)), rng.normal(0, 10, 5000),
                      rng.normal(5e4, 3e3, 5000), rng.uniform(0, 5e3, 5000)])
    dec = [3, 6, 3, 9]
    text = _core._format_fixed(cols, dec, ",").decode()
    lines = text.splitlines()
    assert len(lines) == 5000 and text.endswith("\n")
    ties = 0
    for i, line in enumerate(lines):
        got = line.split(",")
        want = [py_fixed(cols[j, i], dec[j]) for j in range(4)]
        if got != want:
            # allowed only at a half-integer tie of |v| 10^d (the C side rounds the double
            # |v| 10^d; Python rounds the exact binary value): within 1e-15 relative
            for j in range(4):
                if got[j] != want[j]:
                    a = abs(cols[j, i]) * 10.0 ** dec[j]
                    assert abs(a - np.floor(a) - 0.5) <= 1e-15 * a, (got[j], want[j])
                    ties += 1
    assert ties <= 2
    # every field reads back to the value within half a unit of its last decimal
    back = np.array([[float(x) for x in ln.split(",")] for ln in lines]).T
    for j in range(4):
        assert np.all(np.abs(back[j] - cols[j]) <= 0.5 * 10.0 ** -dec[j] * (1 + 1e-9))


def test_format_fixed_refusals():
    with pytest.raises(ValueError, match="NaN or Inf"):
        _core._format_fixed(np.array([[1.0, np.nan]]), [1], ",")
    with pytest.raises(ValueError, match="out of its accepted range"):
        _core._format_fixed(np.array([[1.0]]), [18], ",")
    with pytest.raises(ValueError, match="one int per column"):
        _core._format_fixed(np.array([[1.0], [2.0]]), [1], ",")
    with pytest.raises(ValueError, match="shape"):
        _core._format_fixed(np.array([1.0, 2.0]), [1], ",")
    assert _core._format_fixed(np.zeros((2, 0)), [1, 2], ",") == b""


def test_series_csv_in_chunks(tmp_path, monkeypatch):
    monkeypatch.setattr(_output, "SERIES_CHUNK", 7)      # several chunks, a partial last one
    n = 50
    x = 0.25 * np.arange(n)
    z = np.sin(x)
    seen = []
    _output.write_series_csv(tmp_path / "s.csv", ["x_m", "z_mm"], [x, 1e3 * z], [2, 6],
                             progress=seen.append)
    rows = (tmp_path / "s.csv").read_text().splitlines()
    assert rows[0] == "x_m,z_mm" and len(rows) == n + 1
    assert rows[5] == f"{x[4]:.2f},{1e3 * z[4]:.6f}"
    assert seen == [7, 14, 21, 28, 35, 42, 49, 50]


def test_tables_and_modes(tmp_path):
    old = os.umask(0o022)
    try:
        t = _output.Table([("profile", ["a", "b"]), ("start_m", [12000.0, 12100.0], 2),
                           ("iri_m_per_km", [3.3, None]), ("steady", [True, False])])
        _output.write_csv(tmp_path / "t.csv", t)
        _output.write_json(tmp_path / "t.json", {"rows": t.records(), "x": np.float64(1.5),
                                                 "bad": float("nan")})
        assert (tmp_path / "t.csv").read_text().splitlines() == [
            "profile,start_m,iri_m_per_km,steady", "a,12000.00,3.3,true",
            "b,12100.00,,false"]
        doc = json.loads((tmp_path / "t.json").read_text())
        assert doc["rows"][0] == {"profile": "a", "start_m": 12000.0, "iri_m_per_km": 3.3,
                                  "steady": True}
        assert doc["x"] == 1.5 and doc["bad"] is None
        names = ["t.csv", "t.json"]
        if _output.have_pyarrow():
            import pyarrow.parquet as pq
            _output.write_parquet(tmp_path / "t.parquet", t)
            assert pq.read_table(tmp_path / "t.parquet").to_pydict()["start_m"] == \
                [12000.0, 12100.0]
            _output.write_series_parquet(tmp_path / "s.parquet", ["x"], [np.arange(3.0)])
            names += ["t.parquet", "s.parquet"]
        for name in names:
            assert stat.S_IMODE(os.stat(tmp_path / name).st_mode) == 0o644
        assert sorted(os.listdir(tmp_path)) == sorted(names)     # no temporaries left
    finally:
        os.umask(old)

"""Measured-profile import: CSV/TXT and ERD, units, channels, malformed files."""
import numpy as np
import pytest

import dynrough as dr

Z_MM = np.array([1.0, 2.5, -0.5, 3.0, 0.0, 1.5])


def write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return p


def erd_text(nchan=3, npts=6, dx="0.0250", units="mm      mm      mm", xunits="m", data=None,
             short="LEFT    RIGHT   CENTRE"):
    rows = data if data is not None else [
        " ".join(f"{(c + 1) * z:.4f}" for c in range(nchan)) for z in Z_MM[:npts]]
    head = [
        "ERDFILEV2.00",
        f"    {nchan},     {npts},    -1,     1,     5,  {dx},   -1,",
        "TITLE   test profile",
        f"SHORTNAM{short}",
        f"UNITSNAM{units}",
        f"XUNITS  {xunits}",
        "END",
    ]
    return "\n".join(head + rows) + "\n"


@pytest.mark.parametrize("unit, factor", [("mm", 1e-3), ("m", 1.0), ("in", 0.0254),
                                          ("ft", 0.3048)])
@pytest.mark.parametrize("style", ["{}_mm", "{} ({})", "{} [{}]", "{}_{}"])
def test_csv_units_from_header(tmp_path, unit, factor, style):
    name = style.format("elev", unit) if "{}_mm" != style else f"elev_{unit}"
    text = f"station_m,{name}\n" + "".join(f"{0.1 * i:.2f},{z}\n" for i, z in enumerate(Z_MM))
    p = dr.read_profile(write(tmp_path, "a.csv", text))
    # exact unit conversion of short decimals: one rounding of the product
    np.testing.assert_allclose(p.z, Z_MM * factor, rtol=1e-15)
    assert p.dx == pytest.approx(0.1, rel=1e-12) and p.x0 == 0.0


def test_units_argument_and_station_units(tmp_path):
    text = "x,z\n" + "".join(f"{i * 1.0},{z}\n" for i, z in enumerate(Z_MM))
    p = dr.read_profile(write(tmp_path, "a.txt", text), units="in", station_units="ft")
    np.testing.assert_allclose(p.z, Z_MM * 0.0254, rtol=1e-15)
    assert p.dx == pytest.approx(0.3048, rel=1e-12)


@pytest.mark.parametrize("sep", [",", ";", "\t", "   "])
def test_delimiters_and_comments(tmp_path, sep):
    lines = ["# a survey", "# station [m], elevation [m]"]
    lines += [f"{10 + 0.25 * i}{sep}{z / 1000}  # sample {i}" for i, z in enumerate(Z_MM)]
    p = dr.read_profile(write(tmp_path, "a.txt", "\n".join(lines) + "\n"))
    np.testing.assert_allclose(p.z, Z_MM / 1000, rtol=1e-15)
    assert (p.x0, p.dx) == (10.0, 0.25)


def test_single_column_needs_dx(tmp_path):
    path = write(tmp_path, "z.txt", "".join(f"{z}\n" for z in Z_MM))
    with pytest.raises(ValueError, match="pass dx="):
        dr.read_profile(path)
    p = dr.read_profile(path, dx=0.05, units="mm")
    assert p.dx == 0.05 and len(p) == 6


def test_column_choice(tmp_path):
    text = "distance,left_mm,right_mm\n" + "".join(
        f"{i},{z},{2 * z}\n" for i, z in enumerate(Z_MM))
    path = write(tmp_path, "lr.csv", text)
    with pytest.raises(ValueError, match="2 elevation columns"):
        dr.read_profile(path)
    right = dr.read_profile(path, column="right")
    np.testing.assert_allclose(right.z, 2e-3 * Z_MM)
    np.testing.assert_allclose(dr.read_profile(path, column=1).z, 1e-3 * Z_MM)
    np.testing.assert_allclose(dr.read_profile(path, channel=1).z, 2e-3 * Z_MM)
    both = dr.read_profiles(path)
    assert [p.name for p in both] == ["lr.csv:left", "lr.csv:right"]
    with pytest.raises(ValueError, match="no column column named 'middle'"):
        dr.read_profile(path, column="middle")
    with pytest.raises(ValueError, match="channel must be an integer in"):
        dr.read_profile(path, channel=5)


def test_erd_multichannel(tmp_path):
    path = write(tmp_path, "run.erd", erd_text())
    with pytest.raises(ValueError, match="3 channels .LEFT, RIGHT, CENTRE."):
        dr.read_profile(path)
    for c in range(3):
        p = dr.read_profile(path, channel=c)
        np.testing.assert_allclose(p.z, (c + 1) * Z_MM * 1e-3, rtol=1e-12)
        assert p.dx == 0.025
    assert [p.name for p in dr.read_profiles(path)] == ["run.erd:LEFT", "run.erd:RIGHT",
                                                       "run.erd:CENTRE"]


@pytest.mark.parametrize("units, xunits, zf, xf", [("in      in      in", "ft", 0.0254, 0.3048),
                                                   ("m       m       m", "m", 1.0, 1.0),
                                                   ("ft      ft      ft", "m", 0.3048, 1.0)])
def test_erd_units(tmp_path, units, xunits, zf, xf):
    p = dr.read_profile(write(tmp_path, "u.erd", erd_text(units=units, xunits=xunits)), channel=0)
    np.testing.assert_allclose(p.z, Z_MM * zf, rtol=1e-12)
    assert p.dx == pytest.approx(0.025 * xf, rel=1e-14)


def test_erd_wrapped_data_and_detection(tmp_path):
    # free-format data: values may wrap across lines; format detected from the first line
    values = " ".join(f"{z:.4f} {2 * z:.4f}" for z in Z_MM).split()
    rows = [" ".join(values[i:i + 5]) for i in range(0, len(values), 5)]
    text = erd_text(nchan=2, units="mm      mm", short="L       R", data=rows)
    p = dr.read_profile(write(tmp_path, "wrapped.dat", text), channel=1)
    np.testing.assert_allclose(p.z, 2e-3 * Z_MM, rtol=1e-12)


@pytest.mark.parametrize("text, match", [
    ("ERDFILEV2.00\n 3, x, -1, 1, 5, 0.025, -1,\nEND\n", r"line 2: .*integer"),
    ("ERDFILEV2.00\n 3, 6, -1\nEND\n", r"line 2: ERD storage line has 3 field"),
    ("ERDFILEV2.00\n 1, 6, -1, 1, 5, 0.0, -1,\nEND\n", r"line 2: .*interval must be > 0"),
    ("ERDFILEV2.00\n 1, 6, -1, 1, 5, 0.025, -1,\nUNITSNAMmm\n1\n2\n", "no END line"),
])
def test_erd_malformed_header(tmp_path, text, match):
    with pytest.raises(ValueError, match=match):
        dr.read_profile(write(tmp_path, "bad.erd", text))


def test_erd_short_and_long_data(tmp_path):
    rows = [f"{z} {z} {z}" for z in Z_MM]
    with pytest.raises(ValueError, match=r"line 12: ERD data ends after 15 value\(s\); .* = 18"):
        dr.read_profile(write(tmp_path, "s.erd", erd_text(data=rows[:5])), channel=0)
    with pytest.raises(ValueError, match=r"line 14: more ERD data"):
        dr.read_profile(write(tmp_path, "l.erd", erd_text(data=rows + ["1 1 1"])), channel=0)
    with pytest.raises(ValueError, match=r"line 9: column 2 is 'abc', expected a number"):
        bad = rows[:1] + ["1.0 abc 2.0"] + rows[2:]
        dr.read_profile(write(tmp_path, "t.erd", erd_text(data=bad)), channel=0)
    with pytest.raises(ValueError, match="line 1: expected 'ERDFILEV2.00'"):
        dr.read_profile(write(tmp_path, "h.erd", "ERDFILE\n"), format="erd")
    with pytest.raises(ValueError, match="no elevation units"):
        dr.read_profile(write(tmp_path, "nu.erd", erd_text(units="")), channel=0)


@pytest.mark.parametrize("text, match", [
    ("x,z\n0,1\n0.25,abc\n", r"line 3: column 2 is 'abc', expected a number"),
    ("x,z\n0,1\n0.25,2,3\n", r"line 3: 3 column\(s\), expected 2"),
    ("x,z\n", "no data lines"),
    ("", "no data lines"),
    ("# only comments\n\n", "no data lines"),
    ("x,z\n0,1\n", "line 2: only one data line"),
    ("x,z\n0,1\n0.5,2\n0.25,3\n", r"line 4: station 0.25 does not increase"),
    ("x,z\n0,1\n1,2\n", None),
])
def test_csv_malformed(tmp_path, text, match):
    path = write(tmp_path, "bad.csv", text)
    if match is None:
        assert len(dr.read_profile(path)) == 2
    else:
        with pytest.raises(ValueError, match=match) as info:
            dr.read_profile(path)
        assert "bad.csv" in str(info.value)


def test_irregular_spacing_reported_then_resampled(tmp_path):
    x = np.array([0.0, 0.25, 0.5, 0.8, 1.0, 1.25])
    path = write(tmp_path, "irr.csv", "".join(f"{a},{b}\n" for a, b in zip(x, Z_MM)))
    with pytest.raises(ValueError, match=r"irregular: it ranges from 0.2 to 0.3 m .*line 4"):
        dr.read_profile(path)
    p = dr.read_profile(path, resample=0.25)
    np.testing.assert_allclose(p.z, np.interp(np.arange(6) * 0.25, x, Z_MM))


def test_nan_gaps_reported_and_filled(tmp_path):
    z = ["1", "nan", "", "4", "5", "NaN", "7"]
    path = write(tmp_path, "gap.csv", "x,z\n" + "".join(f"{i},{v}\n" for i, v in enumerate(z)))
    with pytest.raises(ValueError, match=r"3 missing value\(s\) \(NaN\) in 2 gap\(s\), the longest 2 "
                                         r"sample\(s\) from sample 1"):
        dr.read_profile(path)
    with pytest.raises(ValueError, match="longer than fill_gaps=1"):
        dr.read_profile(path, fill_gaps=1)
    p = dr.read_profile(path, fill_gaps=2)
    np.testing.assert_allclose(p.z, [1, 2, 3, 4, 5, 6, 7])
    edge = write(tmp_path, "edge.csv", "x,z\n0,nan\n1,2\n2,3\n")
    with pytest.raises(ValueError, match="start or end"):
        dr.read_profile(edge, fill_gaps=5)


def test_missing_file_and_binary(tmp_path):
    with pytest.raises(ValueError, match="cannot read profile file"):
        dr.read_profile(tmp_path / "nope.csv")
    b = tmp_path / "b.bin"
    b.write_bytes(b"\x00\x01\x02")
    with pytest.raises(ValueError, match="binary file"):
        dr.read_profile(b)
    with pytest.raises(ValueError, match="format must be"):
        dr.read_profile(b, format="xls")
    with pytest.raises(ValueError, match="unknown elevation unit 'furlong'"):
        dr.read_profile(write(tmp_path, "u.csv", "x,z\n0,1\n1,2\n"), units="furlong")


def test_bundled_real_profile():
    # our reader against numpy's on the bundled copy of ../shared/data/profiles/czech-road
    p = dr.datasets.czech_road()
    ref = np.loadtxt(dr.datasets.czech_road_path())
    assert len(p) == 2177 and p.dx == 0.25 and p.x0 == 478.0
    np.testing.assert_array_equal(p.z, ref[:, 1])
    np.testing.assert_allclose(p.x, ref[:, 0], atol=1e-9)


@pytest.mark.parametrize("ext", ["csv", "erd"])
def test_write_read_round_trip(tmp_path, rng, ext):
    z = rng.standard_normal((2, 500)) * 1e-3
    ps = [dr.Profile(z[0], 0.05, x0=12.5, name="f:left"), dr.Profile(z[1], 0.05, x0=12.5,
                                                                      name="f:right")]
    path = tmp_path / f"r.{ext}"
    dr.write_profile(ps, path, units="mm")
    back = dr.read_profiles(path)
    assert len(back) == 2
    for a, b in zip(ps, back):
        # 9 significant digits printed: the rounding is at most half a unit of the 9th
        # digit, 0.5e-8 relative to a value whose leading digit is 1
        np.testing.assert_allclose(b.z, a.z, rtol=5e-9, atol=0)
        assert b.dx == pytest.approx(0.05, rel=1e-12) and b.x0 == pytest.approx(12.5)
    assert [p.name.split(":")[1] for p in back] == ["left", "right"]
    assert [f.name for f in tmp_path.iterdir()] == [f"r.{ext}"]  # no temporary left behind


def test_write_rejects_mismatched_grids(tmp_path):
    with pytest.raises(ValueError, match="one grid"):
        dr.write_profile([dr.Profile([0, 1], 1.0), dr.Profile([0, 1, 2], 1.0)], tmp_path / "a.csv")
    with pytest.raises(ValueError, match="profiles must be"):
        dr.write_profile([], tmp_path / "a.csv")
    assert list(tmp_path.iterdir()) == []


def test_erd_channel_names_in_fixed_fields(tmp_path):
    # 8-character SHORTNAM fields with no separating blank ("LEFTWHEELRIGHTWHL") still split
    text = erd_text(nchan=2, units="mm      mm", short="LEFTWHEERIGHTWHL",
                    data=[f"{z} {z}" for z in Z_MM])
    names = [p.name for p in dr.read_profiles(write(tmp_path, "f.erd", text))]
    assert names == ["f.erd:LEFTWHEE", "f.erd:RIGHTWHL"]

"""Measured-profile import: CSV/TXT and ERD, survey styles, units, channels, malformed files,
bounded work on hostile inputs (issues 10 and 14)."""
import io
import os
import re
import stat
import tracemalloc
import warnings
from decimal import Decimal

import numpy as np
import pytest

import dynrough as dr
from dynrough.io import _slope_change

Z_MM = np.array([1.0, 2.5, -0.5, 3.0, 0.0, 1.5])


def write(tmp_path, name, text, encoding="utf-8"):
    p = tmp_path / name
    p.write_bytes(text.encode(encoding) if isinstance(text, str) else text)
    return p


def exact(tokens, factor):
    """The correctly rounded values of decimal tokens times an exact decimal factor (the
    reader's promise: one rounding), by Python's Decimal and float()."""
    return np.array([float(Decimal(t) * Decimal(factor)) for t in tokens])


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


# ---------------------------------------------------------------- units

@pytest.mark.parametrize("unit, factor", [("mm", "0.001"), ("m", "1"), ("in", "0.0254"),
                                          ("ft", "0.3048")])
@pytest.mark.parametrize("style", ["{}_{}", "{} ({})", "{} [{}]"])
def test_csv_units_from_header(tmp_path, unit, factor, style):
    name = style.format("elev", unit)
    toks = [str(z) for z in Z_MM]
    text = f"station_m,{name}\n" + "".join(f"{0.1 * i:.2f},{t}\n" for i, t in enumerate(toks))
    p = dr.read_profile(write(tmp_path, "a.csv", text))
    # the unit's decimal factor is applied exactly: one rounding of token x factor
    np.testing.assert_array_equal(p.z, exact(toks, factor))
    assert p.dx == 0.1 and p.x0 == 0.0


@pytest.mark.parametrize("header, factor", [
    ("z_inches", "0.0254"), ("z (inches)", "0.0254"), ("z_inch", "0.0254"), ('z ["]', "0.0254"),
    ("z_millimetres", "0.001"), ("z_millimeters", "0.001"), ("z (millimetre)", "0.001"),
    ("z_feet", "0.3048"), ("z_foot", "0.3048"), ("z [ft]", "0.3048"), ("Elevation (in)", "0.0254"),
    ("z_mm", "0.001"), ("z (mm)", "0.001"), ("z_um", "0.000001"), ("z_µm", "0.000001"),
    ("z_μm", "0.000001"), ("z (microns)", "0.000001"), ("z_micron", "0.000001"),
    ("z_cm", "0.01"), ("z_metres", "1"), ("z (m)", "1"), ("left-mm", "0.001"),
    ("Elevation in mm", "0.001")])
def test_unit_spellings(tmp_path, header, factor):
    # issue 14: every common spelling of a unit, never silently metres
    text = f"x,{header}\n0,1.5\n0.25,2\n0.5,-3\n"
    p = dr.read_profile(write(tmp_path, "u.csv", text))
    np.testing.assert_array_equal(p.z, exact(["1.5", "2", "-3"], factor))


def test_latin1_micrometres(tmp_path):
    # issue 14: a Latin-1 encoded µ (byte 0xB5) is still micrometres
    path = write(tmp_path, "l1.csv", "x,z_\xb5m\n0,1\n0.25,2\n", encoding="latin-1")
    np.testing.assert_array_equal(dr.read_profile(path).z, [1e-6, 2e-6])


@pytest.mark.parametrize("header", ["z (furlong)", "z [left]", "z (mils)"])
def test_unknown_bracketed_unit_refused(tmp_path, header):
    # a unit we do not know is refused with the header shown, never read as metres
    path = write(tmp_path, "u.csv", f"x,{header}\n0,1\n0.25,2\n")
    with pytest.raises(ValueError, match=r"the header '.*' gives the elevation unit .* units=UNIT "
                                         r"\(--units UNIT\)"):
        dr.read_profile(path)
    assert len(dr.read_profile(path, units="mm")) == 2   # stating the unit reads it


def test_station_units(tmp_path):
    text = "station_feet,z_mm\n0,1\n1,2\n2,3\n"
    assert dr.read_profile(write(tmp_path, "f.csv", text)).dx == 0.3048
    text = "x,z\n" + "".join(f"{i * 1.0},{z / 1000}\n" for i, z in enumerate(Z_MM))
    p = dr.read_profile(write(tmp_path, "a.txt", text), units="in", station_units="ft")
    np.testing.assert_array_equal(p.z, exact([str(z / 1000) for z in Z_MM], "0.0254"))
    assert p.dx == 0.3048
    with pytest.raises(ValueError, match=r"station_units= \(--station-units\) given, but there "
                                         r"is no station column"):
        dr.read_profile(write(tmp_path, "z.txt", "1\n2\n"), dx=0.1, station_units="ft")


def test_unitless_millimetres_warn(tmp_path, rng):
    # issue 10: a unitless header over millimetre values gave "IRI 8557 m/km" silently; now
    # a one-line warning names the fix.  The rule (docs/formats.md): the median change of
    # slope over ~1 m must stay below 0.5 m/m for a profile in metres.
    road = dr.datasets.czech_road()
    lines = "".join(f"{float(x)!r},{float(z) * 1000!r}\n" for x, z in zip(road.x, road.z))
    path = write(tmp_path, "mm.csv", "station,elevation\n" + lines)
    with pytest.warns(dr.DynroughWarning, match=r"elevation has no unit .* units='mm' \(--units "
                                                r"mm\)") as rec:
        p = dr.read_profile(path)
    assert len(rec) == 1 and "\n" not in str(rec[0].message)
    np.testing.assert_allclose(p.z, road.z * 1000, rtol=1e-15)  # still read as asked
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        q = dr.read_profile(path, units="mm")
        dr.read_profile(dr.datasets.czech_road_path())        # metres: no warning
    np.testing.assert_allclose(q.z, road.z, rtol=1e-15)


@pytest.mark.parametrize("dx", [0.025, 0.25])
def test_plausibility_threshold_separates_classes(dx):
    # The threshold 0.5 m/m against ISO 8608 roads (docs/formats.md): class H in metres is
    # below it by a factor > 2 (measured 0.20-0.22), class A in millimetres above it by a
    # factor > 3 (measured 1.6-1.7), on three seeds each.
    from dynrough.io import _PLAUSIBLE_SLOPE
    for seed in range(3):
        h = dr.synthesize(dr.ISO8608("H"), length=1000.0, dx=dx, seed=seed)
        a = dr.synthesize(dr.ISO8608("A"), length=1000.0, dx=dx, seed=seed)
        assert _slope_change(h.z, dx)[0] < _PLAUSIBLE_SLOPE / 2
        assert _slope_change(a.z * 1000, dx)[0] > 3 * _PLAUSIBLE_SLOPE


def test_unitless_station_spacing_warns(tmp_path):
    # stations in mm read as metres give a 25 m spacing: warned, with the flag
    text = "station,z_mm\n" + "".join(f"{25 * i},{z}\n" for i, z in enumerate(Z_MM))
    with pytest.warns(dr.DynroughWarning, match=r"spacing of 25 m.*station_units=UNIT"):
        dr.read_profile(write(tmp_path, "s.csv", text))


# ---------------------------------------------------------------- survey styles (issue 10)

def test_semicolon_two_wheel_paths(tmp_path, rng):
    # station_m;left_mm;right_mm over 5 km on a crest curve (a vertical curve of radius 5 km)
    x = 0.25 * np.arange(20001)
    crest = -(x - 2500.0) ** 2 / (2 * 5000.0) * 1000
    left = crest + rng.standard_normal(x.size)
    right = crest + rng.standard_normal(x.size)
    lt, rt = [f"{v:.2f}" for v in left], [f"{v:.2f}" for v in right]
    body = "".join(f"{a:.2f};{b};{c}\n" for a, b, c in zip(x, lt, rt))
    path = write(tmp_path, "survey.csv", "station_m;left_mm;right_mm\n" + body)
    ps = dr.read_profiles(path)
    assert [p.name for p in ps] == ["survey.csv:left", "survey.csv:right"]
    np.testing.assert_array_equal(ps[0].z, exact(lt, "0.001"))
    np.testing.assert_array_equal(ps[1].z, exact(rt, "0.001"))
    assert ps[0].dx == 0.25 and ps[0].x0 == 0.0 and len(ps[0]) == 20001
    np.testing.assert_array_equal(dr.read_profile(path, column="right").z, ps[1].z)


def test_us_file_with_preamble(tmp_path, rng):
    # Distance (ft), Elevation (in), a preamble of text, 0.25 ft spacing
    n = 4000
    el = [f"{v:.4f}" for v in rng.standard_normal(n) * 0.1]
    head = ["Profiler survey, Route 9 northbound", "Operator: J. Smith", "Date: 2019-05-01",
            "Sample interval: 0.25 ft", "", "Distance (ft), Elevation (in)"]
    body = [f"{0.25 * i:.2f}, {e}" for i, e in enumerate(el)]
    path = write(tmp_path, "us.txt", "\r\n".join(head + body) + "\r\n")
    p = dr.read_profile(path)
    assert p.dx == 0.0762 and p.x0 == 0.0 and len(p) == n   # 0.25 ft, exactly
    np.testing.assert_array_equal(p.z, exact(el, "0.0254"))
    assert p.name == "us.txt:Distance" or p.name == "us.txt:Elevation"
    assert p.name == "us.txt:Elevation"


def test_decimal_comma(tmp_path):
    text = "station_m;z_mm\n0,00;1,5\n0,25;-2,25\n0,50;3\n"
    path = write(tmp_path, "dc.csv", text)
    with pytest.raises(ValueError, match=r"decimal comma .*: pass decimal=',' \(--decimal ,\)"):
        dr.read_profile(path)
    p = dr.read_profile(path, decimal=",")
    np.testing.assert_array_equal(p.z, [0.0015, -0.00225, 0.003])
    assert p.dx == 0.25
    # blank separated with decimal commas
    p = dr.read_profile(write(tmp_path, "b.txt", "x z_mm\n0,0 1,5\n0,5 2,5\n"), decimal=",")
    np.testing.assert_array_equal(p.z, [0.0015, 0.0025])


def test_decimal_comma_read_as_delimiter_refused(tmp_path):
    # one column "0,05" would silently become station 0, elevation 5: refused with the hint
    path = write(tmp_path, "one.txt", "0,05\n0,10\n0,15\n")
    with pytest.raises(ValueError, match=r"look like decimal commas .*decimal=',' \(--decimal ,\)"
                                         r" .*delimiter=',' \(--delimiter ,\)"):
        dr.read_profile(path)
    assert len(dr.read_profile(path, decimal=",", dx=0.1, units="m")) == 3
    # stating the delimiter reads two columns (here without stations)
    np.testing.assert_array_equal(dr.read_profile(path, delimiter=",", dx=0.1, column=1,
                                                  units="m").z, [5, 10, 15])


def test_decimal_comma_hint_on_a_later_line(tmp_path):
    path = write(tmp_path, "late.csv", "x,z_mm\n0,1\n0.25,2\n0.5\t1,5\n")
    with pytest.raises(ValueError, match="line 4"):
        dr.read_profile(path)


def test_skip_and_numeric_preamble(tmp_path):
    # a numeric preamble line (a point count) is skipped with skip=
    text = "2000\nx,z_mm\n0,1\n0.25,2\n0.5,3\n"
    path = write(tmp_path, "n.csv", text)
    p = dr.read_profile(path, skip=1)
    np.testing.assert_array_equal(p.z, [0.001, 0.002, 0.003])
    # without it the preamble line is found not to match the data
    np.testing.assert_array_equal(dr.read_profile(path).z, p.z)


def test_numpy_savetxt_header_comment(tmp_path):
    # np.savetxt(header=...) writes the header as a comment right above the data
    x = np.arange(5) * 0.25
    path = tmp_path / "np.txt"
    np.savetxt(path, np.column_stack([x, np.arange(5.0)]), header="station_m z_mm")
    p = dr.read_profile(path)
    np.testing.assert_array_equal(p.z, np.arange(5.0) / 1000)
    assert p.name == "np.txt:z" and p.dx == 0.25
    # a comment of free text above the data is no header (its "in mm" gives no unit)
    path.write_text("# measured 2019, in mm\n0,1\n0.25,3\n0.5,2\n")
    with pytest.warns(dr.DynroughWarning, match="no unit"):
        assert dr.read_profile(path).name == "np.txt:column 2"


def test_trailing_delimiter_and_quotes(tmp_path):
    text = '"station_m";"z_mm";\n"0";"1.5";\n"0.25";"2";\n'
    p = dr.read_profile(write(tmp_path, "q.csv", text))
    np.testing.assert_array_equal(p.z, [0.0015, 0.002])


def test_bom_crlf_and_old_mac_line_breaks(tmp_path):
    for name, raw in [("bom.csv", b"\xef\xbb\xbfx,z_mm\r\n0,1\r\n0.5,2\r\n"),
                      ("cr.csv", b"x,z_mm\r0,1\r0.5,2\r")]:
        p = dr.read_profile(write(tmp_path, name, raw))
        np.testing.assert_array_equal(p.z, [0.001, 0.002])
        assert p.dx == 0.5
    with pytest.raises(ValueError, match="UTF-16"):
        dr.read_profile(write(tmp_path, "u16.csv", "x,z\n0,1\n".encode("utf-16")))


@pytest.mark.parametrize("sep", ["\f", "\u2028", "\v", "\x85"])
def test_form_feed_and_unicode_separators_are_not_line_breaks(tmp_path, sep):
    # issue 14: str.splitlines() splits at these; a file's lines end only at \n, \r\n or \r
    path = write(tmp_path, "ff.csv", f"x,z_mm\n# comment{sep}0,1\n0.25,2\n0.5,3\n")
    p = dr.read_profile(path)
    np.testing.assert_array_equal(p.z, [0.002, 0.003])
    with pytest.raises(ValueError, match=r"line 3: column 2"):
        dr.read_profile(write(tmp_path, "bad.csv", f"x,z_mm\n0,1\n0.25,2{sep}5\n"))


# ---------------------------------------------------------------- layouts

@pytest.mark.parametrize("sep", [",", ";", "\t", "   ", "|"])
def test_delimiters_and_comments(tmp_path, sep):
    lines = ["# a survey", "# station [m], elevation [m]"]
    lines += [f"{10 + 0.25 * i}{sep}{z / 1000}  # sample {i}" for i, z in enumerate(Z_MM)]
    p = dr.read_profile(write(tmp_path, "a.txt", "\n".join(lines) + "\n"))
    np.testing.assert_array_equal(p.z, [float(f"{z / 1000}") for z in Z_MM])
    assert (p.x0, p.dx) == (10.0, 0.25)


def test_single_column_needs_dx(tmp_path):
    path = write(tmp_path, "z.txt", "".join(f"{z}\n" for z in Z_MM))
    with pytest.raises(ValueError, match=r"give the sample interval with dx=DX \(--dx DX\)"):
        dr.read_profile(path)
    p = dr.read_profile(path, dx=0.05, units="mm")
    assert p.dx == 0.05 and len(p) == 6


def test_column_choice(tmp_path):
    text = "distance,left_mm,right_mm\n" + "".join(
        f"{i},{z},{2 * z}\n" for i, z in enumerate(Z_MM))
    path = write(tmp_path, "lr.csv", text)
    with pytest.raises(ValueError, match=r"2 elevation columns .*column=NAME or channel=N "
                                         r"\(--column NAME\|N\).*--all-channels"):
        dr.read_profile(path)
    right = dr.read_profile(path, column="right")
    np.testing.assert_array_equal(right.z, exact([str(2 * z) for z in Z_MM], "0.001"))
    np.testing.assert_array_equal(dr.read_profile(path, column=1).z,
                                  exact([str(z) for z in Z_MM], "0.001"))
    np.testing.assert_array_equal(dr.read_profile(path, channel=1).z, right.z)
    both = dr.read_profiles(path)
    assert [p.name for p in both] == ["lr.csv:left", "lr.csv:right"]
    with pytest.raises(ValueError, match="no column column named 'middle'"):
        dr.read_profile(path, column="middle")
    with pytest.raises(ValueError, match="channel must be an integer in"):
        dr.read_profile(path, channel=5)


def test_guessed_station_column_hint(tmp_path):
    # two wheel paths without a station column: the first is taken as stations; the error
    # says how to state the spacing
    path = write(tmp_path, "lr.csv", "left_mm,right_mm\n1,2\n0.5,1\n")
    with pytest.raises(ValueError, match=r"does not increase .*dx=DX \(--dx DX\)"):
        dr.read_profile(path, column="right")
    assert len(dr.read_profiles(path, dx=0.1)) == 2


def test_erd_multichannel(tmp_path):
    path = write(tmp_path, "run.erd", erd_text())
    with pytest.raises(ValueError, match=r"3 channels .LEFT, RIGHT, CENTRE.: choose one with "
                                         r"channel=N \(--column N"):
        dr.read_profile(path)
    for c in range(3):
        p = dr.read_profile(path, channel=c)
        np.testing.assert_array_equal(p.z, exact([f"{(c + 1) * z:.4f}" for z in Z_MM], "0.001"))
        assert p.dx == 0.025
    assert [p.name for p in dr.read_profiles(path)] == ["run.erd:LEFT", "run.erd:RIGHT",
                                                       "run.erd:CENTRE"]


@pytest.mark.parametrize("units, xunits, zf, xf", [("in      in      in", "ft", "0.0254", 0.0076199999999999995),
                                                   ("m       m       m", "m", "1", 0.025),
                                                   ("ft      ft      ft", "m", "0.3048", 0.025)])
def test_erd_units(tmp_path, units, xunits, zf, xf):
    p = dr.read_profile(write(tmp_path, "u.erd", erd_text(units=units, xunits=xunits)), channel=0)
    np.testing.assert_array_equal(p.z, exact([f"{z:.4f}" for z in Z_MM], zf))
    assert p.dx == float(Decimal("0.0250") * Decimal(str(0.3048 if xunits == "ft" else 1)))
    assert p.dx == pytest.approx(xf, rel=1e-15)


def test_erd_wrapped_data_and_detection(tmp_path):
    # free-format data: values may wrap across lines; format detected from the first line
    values = " ".join(f"{z:.4f} {2 * z:.4f}" for z in Z_MM).split()
    rows = [" ".join(values[i:i + 5]) for i in range(0, len(values), 5)]
    text = erd_text(nchan=2, units="mm      mm", short="L       R", data=rows)
    p = dr.read_profile(write(tmp_path, "wrapped.dat", text), channel=1)
    np.testing.assert_array_equal(p.z, exact([f"{2 * z:.4f}" for z in Z_MM], "0.001"))


@pytest.mark.parametrize("text, match", [
    ("ERDFILEV2.00\n 3, x, -1, 1, 5, 0.025, -1,\nEND\n", r"line 2: .*integer"),
    ("ERDFILEV2.00\n 3, 6, -1\nEND\n", r"line 2: ERD storage line has 3 field"),
    ("ERDFILEV2.00\n 1, 6, -1, 1, 5, 0.0, -1,\nUNITSNAMmm\nEND\n1\n2\n3\n4\n5\n6\n",
     r"line 2: .*interval must be > 0"),
    ("ERDFILEV2.00\n 1, 6, -1, 1, 5, 0.025, -1,\nUNITSNAMmm\n1\n2\n", "no END line"),
    ("ERDFILEV2.00\n 1, 1000000000000, -1, 1, 5, 0.025, -1,\nUNITSNAMmm\nEND\n1\n2\n",
     r"promises 1 channel\(s\) x 1000000000000 samples .* bytes"),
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
    with pytest.raises(ValueError, match=r"no elevation units .*units='mm' \(--units mm\)"):
        dr.read_profile(write(tmp_path, "nu.erd", erd_text(units="")), channel=0)


def test_erd_rejects_csv_options(tmp_path):
    path = write(tmp_path, "o.erd", erd_text())
    with pytest.raises(ValueError, match="decimal= are for CSV/TXT files"):
        dr.read_profile(path, channel=0, decimal=",")


@pytest.mark.parametrize("text, match", [
    ("x,z\n0,1\n0.25,abc\n", r"line 3: column 2 is 'abc', expected a number"),
    ("x,z\n0,1\n0.25,2,3\n", r"line 3: 3 column\(s\), expected 2 as on line 1"),
    ("x,z\n0,1\n0.25,inf\n", r"line 3: column 2 is 'inf', which is not a finite number"),
    ("x,z\n0,1\n0.25,1e999\n", r"line 3: column 2 is '1e999', which is not a finite number"),
    ("x,z\n", "no data lines"),
    ("", "no data lines"),
    ("# only comments\n\n", "no data lines"),
    ("x,z\n0,1\n", "line 2: only one data line"),
    ("x,z\n0,1\n0.5,2\n0.25,3\n", r"line 4: station 0.25 does not increase"),
    ("x,z\n0,1\n\n# c\n0.5,2\n0.5,3\n", r"line 6: station 0.5 does not increase"),
    ("x,z\n0,1\nnan,2\n", r"line 3: missing station value"),
    ("x,z\n0,1\n1,2\n", None),
])
def test_csv_malformed(tmp_path, text, match):
    path = write(tmp_path, "bad.csv", text)
    if match is None:
        assert len(dr.read_profile(path, units="mm")) == 2
    else:
        with pytest.raises(dr.io.ProfileFileError, match=match) as info:
            dr.read_profile(path, units="mm")
        assert "bad.csv" in str(info.value)
        # the line as an attribute, for a table of errors
        named = re.search(r"line (\d+)", str(info.value))
        assert info.value.line == (int(named.group(1)) if named else None)


def test_irregular_spacing_reported_then_resampled(tmp_path):
    x = np.array([0.0, 0.25, 0.5, 0.8, 1.0, 1.25])
    path = write(tmp_path, "irr.csv", "".join(f"{a},{b}\n" for a, b in zip(x, Z_MM)))
    with pytest.raises(ValueError, match=r"irregular: it ranges from 0.2 to 0.3 m .*line 4.*"
                                         r"resample=DX \(--resample DX\)"):
        dr.read_profile(path, units="mm")
    p = dr.read_profile(path, resample=0.25, units="mm")
    np.testing.assert_array_equal(p.z, np.interp(np.arange(6) * 0.25, x, Z_MM / 1000))


def test_slow_drift_from_the_grid_refused(tmp_path):
    # every step within 0.1 % of dx, but the spacing grows steadily along the file (an
    # odometer whose calibration drifts by 0.09 % end to end): the stations bow away from
    # the uniform grid by 1.1 m in the middle; refused where the offset passes dx/2
    n = 40000
    steps = 0.25 * (1 + 0.0009 * (np.arange(n - 1) / n - 0.5))
    x = np.concatenate(([0.0], np.cumsum(steps)))
    lines = "".join(f"{float(a)!r},{i % 7}\n" for i, a in enumerate(x))
    path = write(tmp_path, "drift.csv", "x,z_mm\n" + lines)
    with pytest.raises(ValueError, match=r"line \d+: station .* from the uniform grid .*"
                                         r"resample=DX"):
        dr.read_profile(path)
    assert dr.read_profile(path, resample=0.25).dx == 0.25


def test_spacing_snapped_to_the_decimal_the_stations_show(tmp_path):
    # stations printed to 1 mm at dx = 1 inch (0.0254 m): 0.025, 0.051, 0.076, ...: steps of
    # 25 and 26 mm are uniform to the print resolution (1 mm), and the mean spacing of the
    # first stations is 0.0254 to within it: the reader returns the decimal 0.0254
    x = 0.0254 * np.arange(3000)
    path = write(tmp_path, "in.csv", "x,z_mm\n" + "".join(f"{a:.3f},1\n" for a in x))
    assert dr.read_profile(path).dx == 0.0254


def test_nan_gaps_reported_by_line_and_filled(tmp_path):
    z = ["1", "nan", "", "4", "5", "NaN", "7"]
    path = write(tmp_path, "gap.csv", "x,z_m\n# a comment\n" +
                 "".join(f"{i},{v}\n" for i, v in enumerate(z)))
    # issue 10: by file line, not by sample index (samples 1-2 are lines 4-5, sample 5 line 8)
    with pytest.raises(ValueError, match=r"3 missing value\(s\) \(NaN\) in 2 gap\(s\) from line 4, "
                                         r"the longest 2 sample\(s\) from line 4; pass fill_gaps=N "
                                         r"\(--fill-gaps N\)"):
        dr.read_profile(path)
    with pytest.raises(ValueError, match="longer than fill_gaps=1"):
        dr.read_profile(path, fill_gaps=1)
    p = dr.read_profile(path, fill_gaps=2)
    np.testing.assert_allclose(p.z, [1, 2, 3, 4, 5, 6, 7], rtol=1e-15)
    edge = write(tmp_path, "edge.csv", "x,z_m\n0,nan\n1,2\n2,3\n")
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
    with pytest.raises(ValueError, match=r"unknown elevation unit 'furlong' \(units= / --units\)"):
        dr.read_profile(write(tmp_path, "u.csv", "x,z\n0,1\n1,2\n"), units="furlong")
    # binary content after text lines, at its line
    with pytest.raises(ValueError, match=r"line 3: binary content"):
        dr.read_profile(write(tmp_path, "c.csv", b"x,z\n0,1\n1,\x01\x02\n2,3\n"), units="mm")


def test_bundled_real_profile():
    # our reader against numpy's on the bundled copy of ../shared/data/profiles/czech-road
    p = dr.datasets.czech_road()
    ref = np.loadtxt(dr.datasets.czech_road_path())
    assert len(p) == 2177 and p.dx == 0.25 and p.x0 == 478.0
    np.testing.assert_array_equal(p.z, ref[:, 1])
    np.testing.assert_allclose(p.x, ref[:, 0], atol=1e-9)


# ---------------------------------------------------------------- sources (issue 14)

@pytest.mark.parametrize("dev, kind", [("/dev/zero", "character device"),
                                       ("/dev/urandom", "character device")])
def test_devices_refused(dev, kind):
    if not os.path.exists(dev):
        pytest.importorskip("this_platform_has_" + dev.strip("/").replace("/", "_"))
    with pytest.raises(ValueError, match=f"is a {kind}: dynrough reads profiles from regular "
                                         f"files only"):
        dr.read_profile(dev)


def test_fifo_and_directory_refused(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    # opening a FIFO for reading blocks until a writer comes: the reader must not block
    with pytest.raises(ValueError, match=r"is a FIFO \(named pipe\)"):
        dr.read_profile(fifo)
    with pytest.raises(ValueError, match="is a directory"):
        dr.read_profile(tmp_path)


def test_sparse_file_refused_after_a_small_sniff(tmp_path):
    path = tmp_path / "sparse.csv"
    with open(path, "wb") as f:
        f.truncate(2 * 10 ** 9)          # 2 GB of holes: no disk used
    with open(path, "rb") as f:
        with pytest.raises(ValueError, match="binary file"):
            dr.read_profile(f)
        assert f.tell() <= 2 << 20       # refused after reading at most a block or two


def test_ten_to_six_columns_short_message(tmp_path):
    # issue 14: a 10^6-column CSV gave a 14.9 MB error message
    names = ",".join(f"c{i}" for i in range(10 ** 6))
    path = write(tmp_path, "wide.csv", names + "\n" + ",".join("1" * 10 ** 6) + "\n" +
                 ",".join("2" * 10 ** 6) + "\n")
    with pytest.raises(ValueError) as info:
        dr.read_profile(path)
    assert len(str(info.value)) < 700 and "line 1" in str(info.value)
    many = write(tmp_path, "many.csv", ",".join(["1"] * 5000) + "\n" + ",".join(["2"] * 5000) + "\n")
    with pytest.raises(ValueError, match="5000 fields, more than the 4096") as info:
        dr.read_profile(many)
    assert len(str(info.value)) < 700


def test_long_tokens_and_lines_cut_in_messages(tmp_path):
    path = write(tmp_path, "t.csv", "x,z\n0,1\n1," + "y" * 100_000 + "\n")
    with pytest.raises(ValueError, match="line 3") as info:
        dr.read_profile(path, units="mm")
    assert len(str(info.value)) < 700
    path = write(tmp_path, "l.csv", "x,z\n0,1\n1," + "1" * 300_000 + "\n")
    with pytest.raises(ValueError, match=r"line 3: longer than 256 KiB"):
        dr.read_profile(path, units="mm")


def test_resample_refused_before_allocating(tmp_path):
    # issue 14: resample=1e-9 on a 2.25 m file was killed by the OOM killer (17.8 GB)
    path = write(tmp_path, "short.csv", "".join(f"{0.25 * i},{i % 3}\n" for i in range(10)))
    tracemalloc.start()
    try:
        with pytest.raises(dr.WorkLimitError, match=r"resample: resampling .*2.25e\+09 samples"):
            dr.read_profile(path, resample=1e-9, units="mm")
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 20 << 20   # nothing near the 18 GB the grid would need


def test_memory_of_a_large_read_is_bounded(tmp_path):
    # issue 14: a 10^7-line CSV peaked at 2.9 GiB (about 300 B/line). The reader now holds
    # the station and elevation columns (16 B/line), over-allocated by at most ~10 % from
    # the estimate of the line count: 40 B/line bounds it with room for the line map and
    # the head of the file (measured 17.7 B/line on this file).
    n = 200_000
    body = "".join(f"{0.025 * i:.3f},{(i * 7919) % 1000 / 100:.2f}\n" for i in range(n))
    path = write(tmp_path, "big.csv", "station_m,z_mm\n" + body)
    tracemalloc.start()
    try:
        p = dr.read_profile(path)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert len(p) == n and peak / n < 40, peak / n


def test_descriptor_and_file_object_left_open(tmp_path):
    path = write(tmp_path, "a.csv", "x,z_mm\n0,1\n0.5,2\n")
    fd = os.open(path, os.O_RDONLY)
    try:
        p = dr.read_profile(fd)
        os.fstat(fd)   # still open
        assert p.name == "file descriptor " + str(fd) + ":z" and len(p) == 2
    finally:
        os.close(fd)
    with open(path, "rb") as f:
        assert len(dr.read_profile(f)) == 2 and not f.closed
    with open(path, "r") as f:        # text mode
        assert len(dr.read_profile(f)) == 2 and not f.closed
    assert len(dr.read_profile(io.BytesIO(path.read_bytes()))) == 2
    assert len(dr.read_profile(io.StringIO(path.read_text()))) == 2
    assert len(dr.read_profile(os.fsencode(str(path)))) == 2        # bytes path
    with pytest.raises(TypeError, match="path must be a file name"):
        dr.read_profile(3.5)


def test_pipe_descriptor_refused(tmp_path):
    r, w = os.pipe()
    try:
        with pytest.raises(ValueError, match="FIFO"):
            dr.read_profile(r)
    finally:
        os.close(r)
        os.close(w)


# ---------------------------------------------------------------- writing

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
        # bit-identical: the writer prints the shortest decimal that reads back exactly
        np.testing.assert_array_equal(b.z, a.z)
        assert b.dx == a.dx and b.x0 == a.x0
    assert [p.name.split(":")[1] for p in back] == ["left", "right"]
    assert [f.name for f in tmp_path.iterdir()] == [f"r.{ext}"]  # no temporary left behind


@pytest.mark.parametrize("ext", ["csv", "erd"])
@pytest.mark.parametrize("case", ["x0 1e5 dx 0.5 mm",
                                  pytest.param("1e6 samples dx 1/3", marks=pytest.mark.slow),
                                  "z near 1e306", "same 7 characters"])
def test_issue14_round_trips(tmp_path, rng, ext, case):
    n = 10 ** 6 if case.startswith("1e6") else 1000
    z = rng.standard_normal(n) * 1e-3
    if case.startswith("x0"):
        ps = [dr.Profile(z, 0.0005, x0=1e5)]
    elif case.startswith("1e6"):
        ps = [dr.Profile(z, 1 / 3)]
    elif case.startswith("z near"):
        ps = [dr.Profile(z * 1e306 * 1e3, 0.25)]   # |z| ~ 1e306 m: 1e309 mm, not 'inf'
    else:
        ps = [dr.Profile(z, 0.25, name="a:leftwheelpath"), dr.Profile(-z, 0.25,
                                                                      name="a:leftwheelpath2")]
    path = tmp_path / f"r.{ext}"
    dr.write_profile(ps, path)
    back = dr.read_profiles(path)
    for a, b in zip(ps, back):
        assert np.array_equal(a.z, b.z) and a.dx == b.dx and a.x0 == b.x0
    assert len({p.name for p in back}) == len(back)   # distinct channel names


def test_write_refusals(tmp_path):
    p = dr.Profile(np.zeros(10), 0.25)
    for title in ["two\nlines", "cr\rhere", "ls\u2028sep", "nul\x00"]:
        with pytest.raises(ValueError, match="title must be one line of text"):
            dr.write_profile(p, tmp_path / "t.erd", title=title)
    # stations that cannot be told apart in double precision: CSV refused, ERD fine
    tiny = dr.Profile(np.zeros(10), 1e-12, x0=1e5)
    with pytest.raises(ValueError, match=r"write ERD \(format='erd'\)"):
        dr.write_profile(tiny, tmp_path / "t.csv")
    dr.write_profile(tiny, tmp_path / "t.erd")
    back = dr.read_profile(tmp_path / "t.erd")
    assert back.dx == 1e-12 and back.x0 == 1e5
    with pytest.raises(ValueError, match="unknown elevation unit 'furlong'"):
        dr.write_profile(p, tmp_path / "u.csv", units="furlong")
    assert sorted(f.name for f in tmp_path.iterdir()) == ["t.erd"]


def test_write_rejects_mismatched_grids(tmp_path):
    with pytest.raises(ValueError, match="one grid"):
        dr.write_profile([dr.Profile([0, 1], 1.0), dr.Profile([0, 1, 2], 1.0)], tmp_path / "a.csv")
    with pytest.raises(ValueError, match="profiles must be"):
        dr.write_profile([], tmp_path / "a.csv")
    assert list(tmp_path.iterdir()) == []


def test_write_atomic_mode_symlink_and_stale(tmp_path):
    # through dynrough._atomic: 0644 under umask 022, a symlink written through
    p = dr.Profile(np.array([0.0, 1e-3, 2e-3]), 0.25)
    old = os.umask(0o022)
    try:
        dr.write_profile(p, tmp_path / "m.csv")
    finally:
        os.umask(old)
    assert stat.S_IMODE(os.stat(tmp_path / "m.csv").st_mode) == 0o644
    target = tmp_path / "real.erd"
    dr.write_profile(p, target)
    link = tmp_path / "link.erd"
    link.symlink_to(target)
    dr.write_profile(dr.Profile(np.array([5e-3, 6e-3]), 0.5), link)
    assert link.is_symlink() and len(dr.read_profile(target)) == 2


@pytest.mark.parametrize("units", ["m", "mm", "um", "cm", "in", "ft", "mi", "km"])
def test_write_every_unit_exactly(tmp_path, rng, units):
    z = rng.standard_normal(2000) * 10.0 ** rng.integers(-6, 3, 2000)
    p = dr.Profile(z, 0.1, x0=-3.7)
    for ext in ("csv", "erd"):
        dr.write_profile(p, tmp_path / f"u.{ext}", units=units)
        q = dr.read_profile(tmp_path / f"u.{ext}")
        assert np.array_equal(q.z, p.z) and q.dx == p.dx and q.x0 == p.x0


def test_erd_channel_names_in_fixed_fields(tmp_path):
    # 8-character SHORTNAM fields with no separating blank ("LEFTWHEELRIGHTWHL") still split
    text = erd_text(nchan=2, units="mm      mm", short="LEFTWHEERIGHTWHL",
                    data=[f"{z} {z}" for z in Z_MM])
    names = [p.name for p in dr.read_profiles(write(tmp_path, "f.erd", text))]
    assert names == ["f.erd:LEFTWHEE", "f.erd:RIGHTWHL"]

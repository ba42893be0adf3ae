"""The command line: every command runs and writes what it says; every reported case of
issues 10 and 14 is one line on stderr with the documented exit status (0 ok, 1 error,
2 usage, 130 interrupted), never a traceback."""
import json
import os
import re
import signal
import stat
import subprocess
import sys
import time

import numpy as np
import pytest

import dynrough as dr
from dynrough import cli


def run(*args):
    """The installed console entry (python -m dynrough) in a subprocess."""
    return subprocess.run([sys.executable, "-m", "dynrough", *map(str, args)],
                          capture_output=True, text=True, timeout=300)


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """Survey files in the styles of issue 10, from known roads."""
    d = tmp_path_factory.mktemp("surveys")
    left = dr.synthesize(dr.ISO8608("B"), length=1500.0, dx=0.1, seed=2, n_range=(0.011, 2.83))
    right = dr.synthesize(dr.ISO8608("C"), length=1500.0, dx=0.1, seed=3,
                          n_range=(0.011, 2.83))
    x = 11000.0 + left.x                     # chainage past 10 km: no 1.1e+04 in tables
    with open(d / "semicolon.csv", "w") as f:
        f.write("station_m;left_mm;right_mm\n")
        for a, b, c in zip(x, 1e3 * left.z, 1e3 * right.z):
            f.write(f"{a:.2f};{b:.3f};{c:.3f}\n")
    with open(d / "unitless.csv", "w") as f:    # millimetres under a header without units
        f.write("station,elevation\n")
        for a, b in zip(left.x, 1e3 * left.z):
            f.write(f"{a:.2f},{b:.3f}\n")
    dr.write_profile([dr.Profile(left.z, left.dx, name="f:LEFT"),
                      dr.Profile(right.z, right.dx, name="f:RIGHT")], d / "two.erd")
    short = dr.Profile(left.z[:201], 0.1, name="short")        # 20 m
    dr.write_profile(short, d / "short20m.csv")
    (d / "three.csv").write_text("station,z_mm\n0,1\n0.25,2\n0.5,1\n")
    (d / "bad.csv").write_text("station,z\n0,1\n0.25,x\n")
    return dict(dir=d, left=left, right=right, x=x)


# ---------------------------------------------------------------- commands

def test_help_of_every_command(shell):
    for cmd in ("demo", "analyze", "grade", "iri", "synth", "compare"):
        status, out, _ = shell(cmd, "--help")
        assert status == 0 and out.startswith("usage: dynrough " + cmd)
        assert "exit status: 0 done, 1 error" in " ".join(out.split())
    status, out, _ = shell("--help")
    assert status == 0 and "COMMAND" in out


def test_demo_main_job(tmp_path):
    old = os.umask(0o022)
    try:
        r = run("demo", "--out", tmp_path / "o")
    finally:
        os.umask(old)
    assert r.returncode == 0, r.stderr
    out = r.stdout
    for needle in ("road grade: ISO 8608 class", "IRI of the whole record (ASTM E1926): 3.335 "
                   "m/km", "DLC (time domain)", "one-way", "two-way", "in plain words",
                   "statistics over 665.75..1019.75 m (1417 samples); left out: the first "
                   "9.38 s = 187.6 m (the car's start-up transient), the last 9 samples",
                   "478.00   578.00"):
        assert needle in out, needle
    d = tmp_path / "o"
    doc = json.loads((d / "summary.json").read_text())
    prof = doc["profiles"][0]
    # the summary carries the same numbers as the library on the bundled profile
    p = dr.datasets.czech_road()
    assert prof["iri_m_per_km"] == pytest.approx(dr.iri(p), rel=1e-12)
    res = dr.dynamic_roughness(p, dr.QuarterCar.truck(), dr.Pavement.asphalt(), speed=20.0,
                               coupling="two-way")
    s = res.summary()
    two = prof["dynamic_roughness"]["two_way"]
    assert two["dlc"] == pytest.approx(s.dlc_two_way, rel=1e-12)
    assert two["rms_zr_mm"] == pytest.approx(1e3 * s.rms_zr, rel=1e-12)
    assert prof["dynamic_roughness"]["one_way"]["dlc"] == pytest.approx(s.dlc_one_way,
                                                                         rel=1e-12)
    assert [seg["start_m"] for seg in prof["segments"]] == [478.0, 578.0, 678.0, 778.0,
                                                             878.0, 978.0]
    rows = (d / "segments.csv").read_text().splitlines()
    assert rows[0].startswith("profile,start_m,end_m,iri_z0_m_per_km") and len(rows) == 7
    assert rows[1].split(",")[1:3] == ["478.00", "578.00"]
    for png in ("road_psd", "profile", "frf", "load_psd", "deflection_bowl"):
        assert (d / f"{png}.png").stat().st_size > 10_000
    # every file 0644 under umask 022, no temporaries
    for f in d.iterdir():
        assert stat.S_IMODE(f.stat().st_mode) == 0o644, f.name
        assert not f.name.startswith(".")
    # the wrote-line names the folder and the files
    assert f"wrote {len(list(d.iterdir()))} files to {d}" in r.stderr


def _leaf_keys(obj, path=""):
    if isinstance(obj, dict):
        for k, v in obj.items():
            yield from _leaf_keys(v, f"{path}.{k}")
    elif isinstance(obj, list):
        for v in obj:
            yield from _leaf_keys(v, path)
    else:
        yield path.rsplit(".", 1)[-1], obj


UNIT_SUFFIX = re.compile(r"_(m|mm|km|ft|in|mi|s|Hz|N|lbf|kg|m3|Pa|km_per_h|mph|m_per_s|"
                         r"m_per_km|in_per_mi|N_per_m|N_s_per_m|N_m2|kg_per_m|N_per_m2|"
                         r"N_s_per_m2|kg_per_m3|N_per_m3|cycles_per_m|percent)$")
COUNT = re.compile(r"(^n_|(^|_)samples($|_))")       # counts: samples, n_lift_off, ...
DIMENSIONLESS = {"dlc", "r2", "w1", "w2", "free_slope_w", "damping_ratio", "samples",
                 "n_lift_off", "seed", "nperseg", "dlc_one_way", "dlc_two_way"}


def _check_units_in_keys(doc):
    for key, value in _leaf_keys(doc):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            continue
        assert UNIT_SUFFIX.search(key) or key in DIMENSIONLESS or COUNT.search(key), key


def test_json_schema_carries_units_in_every_key(tmp_path, shell, files):
    d = files["dir"]
    assert shell("demo", "--out", tmp_path / "a", "--no-figures")[0] == 0
    assert shell("grade", d / "two.erd", "--all-channels", "--out", tmp_path / "g")[0] == 0
    assert shell("iri", d / "two.erd", "--channel", 0, "--segment", 250, "--out",
                  tmp_path / "i")[0] == 0
    assert shell("compare", "A", "C", "--length", 300, "--out", tmp_path / "c",
                  "--no-figures")[0] == 0
    assert shell("synth", "--class", "B", "--length", 500, "--dx", 0.1, "-o",
                  tmp_path / "s.csv", "--out", tmp_path / "s")[0] == 0
    for name in ("a/summary.json", "g/grade.json", "i/iri.json", "c/compare.json",
                 "s/synth.json"):
        doc = json.loads((tmp_path / name).read_text())
        assert doc["schema"] == "dynrough-output/1" and doc["units"]["station"] == "m"
        _check_units_in_keys(doc)
        csv_name = name.replace(".json", ".csv")
        header = (tmp_path / csv_name).read_text().splitlines()[0].split(",")
        for col in header:
            leaf = col.rsplit(".", 1)[-1]
            assert not leaf.startswith(("rms", "iri", "mean", "max", "min", "dx", "length",
                                        "start", "end", "speed")) or UNIT_SUFFIX.search(leaf), col
    if dr._output.have_pyarrow():
        import pyarrow.parquet as pq
        t = pq.read_table(tmp_path / "c" / "compare.parquet").to_pydict()
        assert t["dlc_two_way"] == [r["dlc_two_way"] for r in
                                    json.loads((tmp_path / "c/compare.json").read_text())["rows"]]


def test_analyze_writes_the_time_series(tmp_path, shell, files):
    d = files["dir"]
    status, out, err = shell("analyze", d / "semicolon.csv", "--column", "left_mm",
                              "--out", tmp_path, "--no-figures")
    assert status == 0, err
    rows = (tmp_path / "timeseries.csv").read_text().splitlines()
    head = rows[0].split(",")
    assert head == ["x_m", "t_s", "z0_mm", "zr_one_way_mm", "zd_one_way_mm",
                    "force_one_way_N", "zr_two_way_mm", "zd_two_way_mm", "force_two_way_N",
                    "in_statistics"]
    left = files["left"]
    assert len(rows) == 1 + len(left)
    data = np.loadtxt(tmp_path / "timeseries.csv", delimiter=",", skiprows=1)
    # stations with the decimals of dx (0.1 m: one), times at dx/v = 0.005 s
    assert rows[1].startswith("11000.0,0.000,") and rows[2].startswith("11000.1,0.005,")
    p = dr.read_profile(d / "semicolon.csv", column="left_mm")
    res = dr.dynamic_roughness(p, dr.QuarterCar.truck(), dr.Pavement.asphalt(), speed=20.0,
                               coupling="two-way")
    # 6 decimals of mm and 3 of N: half a unit of the last decimal
    np.testing.assert_allclose(data[:, 6], 1e3 * res.zr, rtol=0, atol=5e-7)
    np.testing.assert_allclose(data[:, 8], res.force, rtol=0, atol=5e-4)
    np.testing.assert_allclose(data[:, 3], 1e3 * res.zr_other, rtol=0, atol=5e-7)
    np.testing.assert_allclose(data[:, 7] - data[:, 2], data[:, 6], rtol=0, atol=1.5e-6)
    on, _ = res.steady()
    assert np.array_equal(data[:, 9].astype(bool), on)
    if dr._output.have_pyarrow():
        import pyarrow.parquet as pq
        t = pq.read_table(tmp_path / "timeseries.parquet").to_pydict()
        np.testing.assert_array_equal(t["zr_two_way_mm"], res.zr / 1e-3)   # m to mm as written
        assert t["in_statistics"][0] is False


def test_several_channels(tmp_path, shell, files):
    d = files["dir"]
    status, out, err = shell("analyze", d / "two.erd", "--all-channels", "--out", tmp_path,
                              "--no-series", "--segment", 500)
    assert status == 0, err
    assert "two.erd:LEFT" in out and "two.erd:RIGHT" in out
    doc = json.loads((tmp_path / "summary.json").read_text())
    assert [p["name"] for p in doc["profiles"]] == ["two.erd:LEFT", "two.erd:RIGHT"]
    assert (tmp_path / "profile-LEFT.png").exists() and (tmp_path / "profile-RIGHT.png").exists()
    seg = (tmp_path / "segments.csv").read_text().splitlines()
    assert len(seg) == 1 + 2 * 3
    # --column twice, by name, gives the same two profiles from the semicolon file
    status, out, _ = shell("grade", d / "semicolon.csv", "--column", "left_mm", "--column",
                            "right_mm")
    assert status == 0 and "semicolon.csv:left" in out and "semicolon.csv:right" in out
    g = [dr.iso8608_class(q).cls for q in (files["left"], files["right"])]
    assert re.search(rf"semicolon.csv:left\s+{g[0]}\b", out)
    assert re.search(rf"semicolon.csv:right\s+{g[1]}\b", out)


def test_analyze_span_and_channel(shell, tmp_path):
    p = dr.synthesize(dr.ISO8608("C"), length=400.0, dx=0.1, seed=4, n_range=(0.011, 2.83))
    q = dr.Profile(p.z * 0.5, p.dx, name="half")
    path = tmp_path / "two.erd"
    dr.write_profile([p, q], path)
    status, out, err = shell("analyze", path, "--channel", 1, "--span", 50, "--span-start",
                              100, "--vehicle", "car", "--speed", 50)
    assert status == 0, err
    assert "simply supported span of 50 m from 100 m" in out and "two.erd:half" in out


def test_grade_iri_synth_compare(tmp_path, shell):
    out = tmp_path / "d.csv"
    status, text, err = shell("synth", "--class", "D", "--length", 1000, "--dx", 0.05,
                               "--seed", 3, "-o", out)
    assert status == 0 and out.exists() and "class D (measured: D" in text
    assert np.isclose(dr.read_profile(out).dx, 0.05)
    status, text, _ = shell("grade", out)
    assert status == 0 and " D " in text
    status, text, _ = shell("iri", out, "--segment", 250)
    assert status == 0 and text.count("\n") >= 6
    t = dr.iri(dr.read_profile(out), segment=250.0, partial=True)
    assert f"{t.iri[1]:.3f}" in text
    status, text, err = shell("compare", "A", "C", "--speed", 50, 90, "--vehicle", "car",
                               "truck", "--length", 300, "--out", tmp_path / "cmp")
    assert status == 0, err
    rows = (tmp_path / "cmp" / "compare.csv").read_text().splitlines()
    assert len(rows) == 1 + 2 * 2 * 2  # classes x speeds x vehicles
    assert (tmp_path / "cmp" / "compare.png").stat().st_size > 10_000


def test_compare_figure_shows_a_readable_change(tmp_path):
    import matplotlib
    matplotlib.use("Agg")
    recs = [{"profile": f"ISO 8608 class {c} (synthetic)", "iri_m_per_km": i,
             "speed_km_per_h": 72.0, "vehicle": "truck", "dlc_two_way": 0.1 * i,
             "dlc_change_percent": 0.9622 + 1e-13 * i} for c, i in (("A", 1.0), ("C", 4.0))]
    axes = cli._compare_figure(recs, cli.Units(), dr._config.pavement("asphalt"))
    lo, hi = axes[1].get_ylim()
    assert hi - lo >= 1.0                     # not a round-off range
    assert all(line.get_linestyle() == "None" for a in axes for line in a.lines[:1])
    assert "the same for every road" in axes[1].texts[0].get_text()
    assert axes[1].yaxis.get_major_formatter().get_useOffset() is False


def test_units_us(tmp_path, shell):
    status, out, err = shell("demo", "--units", "us", "--speed", "45mph", "--segment",
                              "0.1mi", "--out", tmp_path, "--no-figures", "--no-series")
    assert status == 0, err
    assert "speed 45 mph" in out and "IRI of the whole record (ASTM E1926): 211.3" in out
    assert "from [ft]" in out and "[in]" in out and "in/mi" in out
    doc = json.loads((tmp_path / "summary.json").read_text())
    assert doc["units"]["elevation"] == "in" and doc["speed_mph"] == pytest.approx(45.0)
    prof = doc["profiles"][0]
    assert prof["iri_in_per_mi"] == pytest.approx(63.36 * dr.iri(dr.datasets.czech_road()))
    assert prof["segment_ft"] == pytest.approx(528.0)
    assert "rms_zr_in" in prof["dynamic_roughness"]["two_way"]
    _check_units_in_keys(doc)


def test_segments_off_the_sample_grid(shell, tmp_path):
    # 0.25 ft spacing: 100 m is not a whole number of samples (1312.34)
    z = dr.synthesize(dr.ISO8608("C"), length=600 * 0.3048, dx=0.25 * 0.3048, seed=9).z
    f = tmp_path / "ft.csv"
    with open(f, "w") as fh:
        fh.write("station_ft,z_in\n")
        for i, v in enumerate(z / 0.0254):
            fh.write(f"{0.25 * i:.2f},{v:.5f}\n")
    status, out, err = shell("iri", f, "--segment", "100m")
    assert status == 0, err
    p = dr.read_profile(f)
    # stations shown in the file's feet; the boundary nearest 100 m is sample 1312 = 328 ft
    assert "IRI per 328.084 ft segment (1312 samples of 0.25 ft: 328 ft each)" in out
    assert re.search(r"\n\s+0\.00\s+328\.00\s+\d", out) and "IRI [in/mi]" in out
    # a segment that is a whole number of samples gives dr.iri's own table
    status, out, _ = shell("iri", f, "--segment", "164ft", "--units", "si")
    t = dr.iri(p, segment=164 * 0.3048, partial=True)
    assert status == 0 and f"{t.iri[0]:.3f}" in out and "49.987" in out   # metres asked


def test_segments_off_the_grid_are_dr_iris():
    p = dr.synthesize(dr.ISO8608("C"), length=500.0, dx=0.25, seed=1)
    st, en, vals = cli._iri_segments(p, 100.1, [])     # 400.4 samples: 400 each
    t = dr.iri(p, segment=100.1, partial=True)
    assert st == t.start.tolist() and en == t.end.tolist() and vals[0] == t.iri.tolist()
    assert en[0] == 100.0


def test_vehicle_and_pavement_flags(tmp_path, shell):
    f = tmp_path / "fleet.toml"
    f.write_text('[vehicle]\nname = "tipper"\npreset = "truck"\ncs = 8000\n'
                 '[pavement]\nE = 5e9\nh = 0.18\nk = 4e7\nzeta = 0.2\n')
    status, out, err = shell("demo", "--vehicle", f, "--pavement", f)
    assert status == 0, err
    assert "vehicle: tipper (ms 4500 kg" in out and "cs 8000 N s/m" in out
    assert "pavement: custom pavement (EI 2.43e6 N m²" in out
    status, out, _ = shell("demo", "--vehicle", "ms=400,mt=40,ks=2e4,cs=1500,kt=2e5,ct=100",
                            "--pavement", "concrete,zeta=0.05")
    s = dr.dynamic_roughness(dr.datasets.czech_road(), dr.QuarterCar.passenger_car(),
                             dr.Pavement.concrete(damping_ratio=0.05), speed=20.0,
                             coupling="two-way").summary()
    assert status == 0 and f"{s.dlc_two_way:.4g}" in out


def test_example_fleet_file(shell):
    import pathlib
    fleet = pathlib.Path(__file__).resolve().parents[1] / "examples" / "fleet.toml"
    status, out, err = shell("demo", "--vehicle", fleet, "--pavement", fleet, "-q")
    assert status == 0, err
    assert "vehicle: 3-axle tipper, rear axle (one wheel) (ms 5200 kg" in out
    assert "pavement: thin asphalt on a soft subgrade (EI 4.32e5 N m²" in out


# ---------------------------------------------------------------- messages

@pytest.mark.parametrize("args, status, needle", [
    # issue 10: the speed a km/h user typed, not m/s
    (("demo", "--speed", "-10"), 2, "argument --speed: must be > 0, got -10 (km/h"),
    # issue 14: values silently replaced by defaults
    (("demo", "--segment", "0"), 2, "argument --segment: must be > 0"),
    (("demo", "--segment", "nan"), 2, "argument --segment: must be a finite number"),
    (("demo", "--segment", "7000"), 2, "argument --segment: 7000 is longer than the record"),
    (("compare", "A", "--dx", "0"), 2, "argument --dx: must be > 0"),
    (("compare", "A", "--length", "0"), 2, "argument --length: must be > 0"),
    (("grade", "{three}", "--nperseg", "0"), 2, "argument --nperseg: must be at least 16"),
    (("demo", "--span", "1e9"), 2, "argument --span: the span (1e9) does not fit in the "
                                   "record czech-road profile_1 (544 m)"),
    (("demo", "--span", "500", "--span-start", "100"), 2,
     "argument --span: the span (500 from --span-start 100 m) does not fit"),
    (("synth", "--class", "C", "--length", "1000", "--dx", "1e-6", "-o", "{tmp}/x.csv"), 2,
     "argument --dx: synthesising 1e+09 samples needs about"),
    (("demo", "--speed", "72 furlongs"), 2, "argument --speed: unknown unit 'furlongs'"),
    (("demo", "--vehicle", "mss=3"), 2, "argument --vehicle: unknown vehicle parameter 'mss'"),
    (("demo", "--pavement", "E=5e9,h=0.18"), 2, "argument --pavement: a pavement needs"),
    (("analyze", "{three}", "--units", "parsecs"), 2, "argument --units: expected si or us"),
    (("demo", "--span-start", "10"), 2, "argument --span-start: needs --span"),
    (("synth", "--class", "Z", "--length", "1", "--dx", "0.1", "-o", "x.csv"), 2,
     "invalid choice: 'Z'"),
    # a 3-sample file is not "IRI 0.000 m/km" with exit 0
    (("iri", "{three}"), 1, "the record (three.csv:z) is 0.5 m long (3 samples); an IRI needs "
                            "at least 11 m"),
    (("analyze", "{three}"), 1, "is 0.5 m long"),
    (("iri", "/no/such/file.csv"), 1, "cannot read profile file"),
    (("grade", "{bad}"), 1, "line 3: column 2 is 'x'"),
    (("analyze", "{semicolon}"), 1, "2 elevation columns (left_mm, right_mm): choose one with "
                                    "--column"),
    (("analyze", "{erd}"), 1, "2 channels (LEFT, RIGHT): choose one with --column|"
                              "--all-channels"),
])
def test_errors_are_one_line(tmp_path, files, args, status, needle):
    d = files["dir"]
    subs = {"{three}": d / "three.csv", "{bad}": d / "bad.csv", "{tmp}": tmp_path,
            "{semicolon}": d / "semicolon.csv", "{erd}": d / "two.erd"}
    argv = []
    for a in args:
        for k, v in subs.items():
            a = a.replace(k, str(v))
        argv.append(a)
    r = run(*argv)
    assert r.returncode == status, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert lines[0].startswith(f"dynrough {args[0]}: error:"), lines[0]
    rest = lines[0]
    for part in needle.split("|"):      # "a|b": both, in this order
        assert part in rest, lines[0]
        rest = rest[rest.index(part) + len(part):]
    assert "Traceback" not in r.stderr and "IRI 0.000" not in r.stdout
    if "-10" in args:
        assert "m/s" not in lines[0] and "-2.7" not in lines[0]
    # flags, not Python keywords (fill_gaps=, channel=)
    assert not re.search(r"\b[a-z_]+=(?!\d|5e9)", lines[0].split("error:")[1]), lines[0]


def test_warnings_once_one_line_each(files, tmp_path):
    # a rough road at a high speed on a soft pavement: lift-off (a C warning raised by
    # the one-way and two-way solutions, the summaries...), speed out of range, the
    # critical speed (the library's own warning is replaced by one in the user's units)
    soft = "E=5e8,h=0.1,k=1e7,zeta=0.1"
    r = run("compare", "H", "--length", "300", "--speed", "280", "--vehicle", "car",
            "--pavement", soft)
    assert r.returncode == 0, r.stderr
    warn = [ln for ln in r.stderr.splitlines() if ln.startswith("dynrough: warning:")]
    assert warn and len(warn) == len(set(warn)) == len(r.stderr.strip().splitlines())
    text = " ".join(warn)
    assert "km/h" in text and "m/s" not in text
    assert "critical speed" in text and "outside the speeds of road vehicles" in text
    assert "site-packages" not in r.stderr and ".py:" not in r.stderr
    r2 = run("compare", "H", "--length", "300", "--speed", "280", "--vehicle", "car",
             "--pavement", soft, "-qq")
    assert r2.returncode == 0 and r2.stderr == "" and r2.stdout == r.stdout
    r3 = run("compare", "H", "--length", "300", "--speed", "280", "--vehicle", "car",
             "--pavement", soft, "--verbose")
    assert "[DynroughWarning at" in r3.stderr


def test_guard_rails(shell, files):
    d = files["dir"]
    # millimetres read as metres: the warning names the fix, and the fix works
    status, out, err = shell("iri", d / "unitless.csv")
    # one warning (the reader's, or the IRI's when the reader has none), naming the fix
    assert status == 0 and err.count("warning") == 1 and "--units mm" in err
    status, out, err = shell("iri", d / "unitless.csv", "--units", "mm")
    assert status == 0 and err == ""
    assert f"IRI {dr.iri(files['left']):.3f} m/km" in out
    # a 20 m record: the ISO band is not covered, and the IRI is indicative
    status, out, err = shell("analyze", d / "short20m.csv", "--vehicle", "car")
    assert status == 0
    assert "the ISO 8608 grade is fitted over" in err and "the class is an extrapolation" in err
    assert "a record of at least 273 m covers the band" in err
    assert "shorter than the car's start-up transient" in err      # the library's warning
    # a coarse interval at a low speed does not excite the wheel hop
    status, out, err = shell("demo", "--speed", "10")
    assert "resolves road frequencies up to 5.56 Hz only" in err


def test_quiet_verbose_and_progress(shell, files):
    d = files["dir"]
    status, out, err = shell("analyze", d / "semicolon.csv", "--channel", 0, "--progress")
    assert status == 0 and "reading" in err and "wheel load and pavement" in err
    status, out2, err = shell("analyze", d / "semicolon.csv", "--channel", 0)
    assert status == 0 and err == "" and out2 == out     # stderr is not a terminal here
    status, out3, err = shell("analyze", d / "semicolon.csv", "--channel", 0, "-v")
    assert "reading" in err and " s, " in err              # step timings
    status, _, err = shell("iri", d / "unitless.csv", "-q")
    assert "warning" in err
    status, _, err = shell("iri", d / "unitless.csv", "-qq")
    assert err == ""


def test_missing_matplotlib_is_checked_before_writing(tmp_path):
    code = ("import sys; sys.modules['matplotlib'] = None\n"
            "from dynrough.cli import main\n"
            "sys.exit(main(sys.argv[1:]))\n")
    out = tmp_path / "o"
    r = subprocess.run([sys.executable, "-c", code, "demo", "--out", str(out)],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 1
    assert r.stderr.strip() == ("dynrough demo: error: --out writes figures, which need "
                                "matplotlib: pip install 'dynrough[plot]' (or add "
                                "--no-figures)")
    assert not out.exists() and r.stdout == ""
    r = subprocess.run([sys.executable, "-c", code, "demo", "--out", str(out), "--no-figures"],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert (out / "summary.json").exists() and not list(out.glob("*.png"))


def test_ctrl_c_is_one_line_and_leaves_no_file(tmp_path):
    target = tmp_path / "big.csv"
    p = subprocess.Popen([sys.executable, "-m", "dynrough", "synth", "--class", "C",
                          "--length", "400km", "--dx", "0.01", "-o", str(target),
                          "--progress"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True)
    try:
        time.sleep(1.5)          # past start-up, inside the synthesis or the writing
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=60)
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode == 130, err
    last = err.strip().splitlines()[-1].split("\r")[-1].strip()
    assert last == "dynrough synth: interrupted"
    assert "Traceback" not in err
    assert os.listdir(tmp_path) == []            # no partial file, no temporary


def test_main_returns_status_in_process(shell):
    status, out, err = shell("iri", "/no/such.csv")
    assert status == 1 and "cannot read" in err
    status, out, err = shell("iri")
    assert status == 2 and err.startswith("dynrough iri: error: the following arguments")

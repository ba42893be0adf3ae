"""The command line: every command runs, writes what it says, and fails in one line."""
import json
import subprocess
import sys

import numpy as np
import pytest

import dynrough as dr
from dynrough import cli


def run(*args):
    """Run the installed console entry (python -m dynrough) in a subprocess."""
    return subprocess.run([sys.executable, "-m", "dynrough", *args], capture_output=True,
                          text=True, timeout=300)


def test_help_of_every_command():
    for cmd in ("demo", "analyze", "grade", "iri", "synth", "compare"):
        r = run(cmd, "--help")
        assert r.returncode == 0 and "usage: dynrough " + cmd in r.stdout
    assert "COMMAND" in run("--help").stdout


def test_demo_main_job(tmp_path):
    r = run("demo", "--out", str(tmp_path))
    assert r.returncode == 0, r.stderr
    out = r.stdout
    for needle in ("road grade: ISO 8608 class", "IRI: 3.335 m/km", "wheel load (rigid road",
                   "dynamic roughness (one-way", "dynamic roughness (two-way", "in plain words"):
        assert needle in out
    summary = json.loads((tmp_path / "summary.json").read_text())
    # the summary carries the same IRI as dr.iri on the bundled profile
    assert summary["iri_m_per_km"] == pytest.approx(dr.iri(dr.datasets.czech_road()), rel=1e-12)
    assert summary["dynamic_roughness"]["two-way"]["coupling"] == "two-way"
    rows = (tmp_path / "segments.csv").read_text().splitlines()
    assert rows[0].startswith("start_m,end_m") and len(rows) == 1 + 6
    for png in ("road_psd", "profile", "frf", "load_psd", "deflection_bowl"):
        assert (tmp_path / f"{png}.png").stat().st_size > 10_000


def test_analyze_span_and_channel(tmp_path):
    p = dr.synthesize(dr.ISO8608("C"), length=400.0, dx=0.1, seed=4, n_range=(0.011, 2.83))
    q = dr.Profile(p.z * 0.5, p.dx, name="half")
    path = tmp_path / "two.erd"
    dr.write_profile([p, q], path)
    r = run("analyze", str(path), "--channel", "1", "--span", "50", "--span-start", "100",
            "--vehicle", "car", "--speed", "50")
    assert r.returncode == 0, r.stderr
    assert "simply supported span 50 m" in r.stdout and "two.erd:half" in r.stdout


def test_grade_iri_synth_compare(tmp_path):
    out = tmp_path / "d.csv"
    r = run("synth", "--class", "D", "--length", "1000", "--dx", "0.05", "--seed", "3", "-o",
            str(out))
    assert r.returncode == 0 and out.exists()
    assert np.isclose(dr.read_profile(out).dx, 0.05)
    r = run("grade", str(out))
    assert r.returncode == 0 and " D " in r.stdout
    r = run("iri", str(out), "--segment", "250")
    assert r.returncode == 0 and r.stdout.count("\n") >= 6
    r = run("compare", "A", "C", "--speed", "50", "90", "--vehicle", "car", "truck",
            "--length", "300", "--out", str(tmp_path / "cmp"))
    assert r.returncode == 0, r.stderr
    rows = (tmp_path / "cmp" / "compare.csv").read_text().splitlines()
    assert len(rows) == 1 + 2 * 2 * 2  # classes x speeds x vehicles
    assert (tmp_path / "cmp" / "compare.png").stat().st_size > 10_000


@pytest.mark.parametrize("args, needle", [
    (("iri", "/no/such/file.csv"), "cannot read profile file"),
    (("grade", "{bad}"), "line 3: column 2 is 'x'"),
    (("analyze", "{bad}"), "line 3"),
])
def test_errors_are_one_line(tmp_path, args, needle):
    bad = tmp_path / "bad.csv"
    bad.write_text("station,z\n0,1\n0.25,x\n")
    r = run(*[a.replace("{bad}", str(bad)) for a in args])
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("dynrough: error:") and needle in lines[0]


def test_bad_option_value_is_refused():
    r = run("synth", "--class", "Z", "--length", "1", "--dx", "0.1", "-o", "x.csv")
    assert r.returncode == 2 and "invalid choice" in r.stderr


def test_main_returns_status_in_process(capsys):
    assert cli.main(["iri", "/no/such.csv"]) == 2
    assert "cannot read" in capsys.readouterr().err

"""The example scripts run (so they cannot rot) and print what they promise."""
import pathlib
import subprocess
import sys

import pytest

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"


def run(script, *args, cwd=None):
    r = subprocess.run([sys.executable, str(EXAMPLES / script), *args], capture_output=True,
                       text=True, timeout=600, cwd=cwd)
    assert r.returncode == 0, r.stderr
    return r.stdout


def test_grade_file():
    out = run("grade_file.py")
    assert "ISO 8608 class" in out and "IRI: 3.34 m/km" in out


def test_synth_and_batch_iri(tmp_path):
    out = run("synth_road.py", "--class", "B", "--length", "1000", "--dx", "0.05", "-o",
              str(tmp_path / "b.csv"))
    assert "class B" in out
    run("synth_road.py", "--class", "D", "--length", "1000", "--dx", "0.05", "-o",
        str(tmp_path / "d.erd"))
    out = run("batch_iri.py", str(tmp_path), "--out", str(tmp_path / "iri.csv"))
    assert (tmp_path / "iri.csv").read_text().count("\n") == 1 + 2 * 10


@pytest.mark.slow
def test_compare_coupling():
    out = run("compare_coupling.py", "--length", "300")
    assert out.count("%") == 10   # 5 classes x 2 beams

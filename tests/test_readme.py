"""The README's Python block runs, on the bundled measured profile, as written."""
import re
from pathlib import Path

import numpy as np
import pytest

import dynrough as dr

README = Path(__file__).resolve().parents[1] / "README.md"


def _python_blocks():
    return re.findall(r"```python\n(.*?)```", README.read_text(encoding="utf-8"), re.S)


@pytest.mark.filterwarnings("ignore::dynrough.DynroughWarning")
def test_ten_lines_run_on_the_bundled_profile(tmp_path, monkeypatch, capsys):
    blocks = _python_blocks()
    assert blocks, "README has no python block"
    code = blocks[0]
    assert len([ln for ln in code.splitlines() if ln.strip()]) <= 12
    monkeypatch.chdir(tmp_path)
    dr.write_profile(dr.datasets.czech_road(), "survey.erd")   # the file the block reads
    ns = {}
    exec(compile(code, str(README), "exec"), ns)               # noqa: S102 -- our own README
    out = capsys.readouterr().out
    assert "ISO 8608 class" in out and "two-way" in out
    res, one, span = ns["res"], ns["one"], ns["span"]
    # what the block promises: the two couplings on the same samples, the CSV written
    assert res.coupling == "two-way" and one.coupling == "one-way"
    assert np.array_equal(res.z0, one.z0)
    assert (tmp_path / "dynamic_roughness.csv").stat().st_size > 0
    assert span.summary().dlc_one_way > 0

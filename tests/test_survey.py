"""The survey batch (dynrough.survey, `dynrough batch`): results equal the public API's on
every file, broken files become rows of `errors` with their line, a re-run after a kill
finishes only the rest, and the threaded scheduler and a 2-process LocalCluster write
identical tables. Timings are never asserted (benchmarks/bench_survey.py measures them)."""
import hashlib
import json
import os
import shutil
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import dynrough as dr

dask = pytest.importorskip("dask")
distributed = pytest.importorskip("distributed")
pa = pytest.importorskip("pyarrow")
pd = pytest.importorskip("pandas")

survey = dr.survey
BROKEN_LINES = {   # the line each broken file of synthetic_network is refused at
    "broken_empty.csv": 1,          # no data at all: line 1, where it should start
    "broken_units.csv": 1,          # the header naming the unknown unit 'furlong'
    "broken_non-numeric.csv": 59,   # the header, then data row 58 holds 'n/q'
}


def _broken_truncated_line(folder):
    # the truncated ERD stops in the middle of its data: refused at its last line
    with open(os.path.join(folder, "broken_truncated.erd")) as f:
        return len(f.read().splitlines())


@pytest.fixture(scope="module")
def network(tmp_path_factory):
    """>= 500 files: 5 roads x 2 directions x 2 lanes x 25 sections of 100 m at 0.25 m,
    two wheel paths each, ERD and CSV, plus the four broken files."""
    folder = str(tmp_path_factory.mktemp("network"))
    cat = survey.synthetic_network(folder, roads=5, lanes=2, sections=25, length=100.0,
                                   dx=0.25, seed=11)
    return folder, cat


@pytest.fixture(scope="module")
def network_run(network, tmp_path_factory):
    folder, cat = network
    out = str(tmp_path_factory.mktemp("out"))
    res = survey.run(cat, out, tasks="iri,mri", segment=25.0, progress=False)
    return out, res


def _files(out, table):
    return sorted(os.path.join(r, f) for r, _, fs in os.walk(os.path.join(out, table))
                  for f in fs)


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    """12 files of 700 m (every task has windows), for the all-task and scheduler tests."""
    folder = str(tmp_path_factory.mktemp("small"))
    cat = survey.synthetic_network(folder, roads=3, lanes=1, sections=2, length=700.0,
                                   dx=0.25, seed=5, broken=("non-numeric", "empty"))
    return folder, cat


ALL = dict(tasks="iri,mri,grade,fit,dynamic", segment=100.0, window=300.0,
           vehicles=("truck", "car"), pavements=("asphalt",), speeds=(15.0, 25.0))


@pytest.fixture(scope="module")
def small_run(small, tmp_path_factory):
    folder, cat = small
    out = str(tmp_path_factory.mktemp("small-out"))
    res = survey.run(cat, out, progress=False, **ALL)
    return out, res


def _tables(out):
    return {t: survey.read_table(out, t) for t in survey.TABLES}


def _assert_same(a, b):
    for t in survey.TABLES:
        pd.testing.assert_frame_equal(a[t], b[t], check_exact=True)


# ---------------------------------------------------------------- the network

@pytest.mark.slow
def test_network_iri_equals_dr_iri_on_every_file(network, network_run):
    folder, cat = network
    out, res = network_run
    assert res.units == 504 and res.computed == 504 and res.failed == 0
    seg = survey.read_table(out, "segments")
    files = survey.read_table(out, "files")
    good = sorted(f for f in os.listdir(folder) if f.startswith("R"))
    assert len(good) == 500
    iri = seg[seg.task == "iri"]
    mri = seg[seg.task == "mri"]
    for name in good:
        path = os.path.join(folder, name)
        left, right = dr.read_profiles(path)
        for ch, p in enumerate((left, right)):
            want = dr.iri(p, segment=25.0, partial=True)
            got = iri[(iri.file == path) & (iri.channel == ch)]
            # the same kernel on the same samples: bit-identical
            np.testing.assert_array_equal(got.iri_m_per_km.to_numpy(), want.iri)
            np.testing.assert_array_equal(got.start_m.to_numpy(), want.start)
            np.testing.assert_array_equal(got.end_m.to_numpy(), want.end)
        want = dr.mri(left, right, segment=25.0, partial=True)
        got = mri[mri.file == path]
        np.testing.assert_array_equal(got.iri_m_per_km.to_numpy(), want.iri)
        np.testing.assert_array_equal(got.iri_left_m_per_km.to_numpy(), want.left)
        assert set(got.wheel_path) == {"left+right"}
    ok = files[files.status == "ok"]
    assert len(ok) == 1000 and set(ok.samples) == {401}
    # the catalogue's metadata on every row
    assert set(iri.road) == {"R1", "R2", "R3", "R4", "R5"}
    assert set(iri.direction) == {"N", "S"} and set(iri.lane) == {"1", "2"}
    assert set(iri.wheel_path) == {"left", "right"}


@pytest.mark.slow
def test_network_every_broken_file_in_errors_with_its_line(network, network_run):
    folder, _ = network
    out, _ = network_run
    err = survey.read_table(out, "errors")
    want = dict(BROKEN_LINES, **{"broken_truncated.erd": _broken_truncated_line(folder)})
    got = {os.path.basename(f): int(line) for f, line in zip(err.file, err.line)}
    assert got == want
    assert (err.task == "read").all()
    msg = dict(zip(err.file.map(os.path.basename), err.message))
    assert "'furlong'" in msg["broken_units.csv"]
    assert "'n/q'" in msg["broken_non-numeric.csv"]
    assert "ERD data ends" in msg["broken_truncated.erd"]
    # the message is the sentence; the file and the line are columns of their own
    assert not any(m.startswith(folder) for m in err.message)
    files = survey.read_table(out, "files")
    bad = files[files.status == "error"]
    assert sorted(bad.file.map(os.path.basename)) == sorted(want)


@pytest.mark.slow
def test_network_provenance(network, network_run):
    folder, _ = network
    out, _ = network_run
    seg = survey.read_table(out, "segments")
    row = seg.iloc[0]
    with open(row.file, "rb") as f:
        assert row.file_sha256 == hashlib.sha256(f.read()).hexdigest()
    assert set(seg.dynrough_version) == {dr.__version__}
    assert set(seg.fftw_version) == {dr.fftw_version()}
    assert seg.settings_hash.nunique() == 1
    st = json.loads(seg.settings.iloc[0])
    assert st["tasks"] == ["iri", "mri"] and st["segment_m"] == 25.0
    assert st["dynrough"] == dr.__version__
    for col in ("file", "file_sha256", "start_m", "end_m", "result_id", "settings"):
        assert seg[col].notna().all(), col


@pytest.mark.slow
def test_network_rerun_skips_everything(network, network_run):
    _, cat = network
    out, _ = network_run
    before = _tables(out)
    res = survey.run(cat, out, tasks="iri,mri", segment=25.0, progress=False)
    assert (res.computed, res.skipped, res.failed) == (0, 504, 0)
    assert res.tasks == 6        # 5 roads + the broken files' road, each < TASK_SIZE (8 MiB)
    _assert_same(before, _tables(out))


# ---------------------------------------------------------------- every task

def test_all_tasks_equal_the_public_api(small, small_run):
    folder, cat = small
    out, res = small_run
    assert res.units == 14 and res.failed == 0
    seg = survey.read_table(out, "segments")
    path = os.path.join(folder, "R2_N_L1_0001.csv")
    profiles = dr.read_profiles(path)
    assert len(profiles[0]) == 2801
    # windows of 1200 samples: [0, 1200), [1200, 2400), then 401 left, less than half a
    # window: added to the last one
    bounds = [(0, 1200), (1200, 2801)]
    here = seg[seg.file == path]
    for ch, p in enumerate(profiles):
        rows = here[here.channel == ch]
        g = rows[rows.task == "grade"]
        f = rows[rows.task == "fit"]
        assert len(g) == len(f) == 2
        assert p.x0 == 700.0                     # the second 700 m section
        for k, (i, j) in enumerate(bounds):
            w = dr.Profile(p.z[i:j], p.dx, x0=p.x0 + i * p.dx)
            grade = dr.iso8608_class(w)
            assert g.iso_class.iloc[k] == grade.cls
            assert g.gd_01_m3.iloc[k] == grade.Gd_n0
            assert g.free_w.iloc[k] == grade.free_fit.w1
            # stations: the window's first to the next window's (the last: the record's end)
            assert (g.start_m.iloc[k], g.end_m.iloc[k]) == \
                (700 + i * 0.25, 700 + min(j, p.z.size - 1) * 0.25)
            fit = dr.fit_psd(dr.psd(w, nperseg=dr.spectrum.auto_nperseg(j - i),
                                    detrend="linear"), n0=1.0)
            assert (f.w1.iloc[k], f.w2.iloc[k], f.gq_n0_m3.iloc[k]) == \
                (fit.w1, fit.w2, fit.Gq_n0)
        d = rows[rows.task == "dynamic"]
        assert len(d) == 2 * 2 * 1 * 2           # windows x vehicles x pavements x speeds
        car, pav = dr.QuarterCar.passenger_car(), dr.Pavement.asphalt()
        v = 25.0
        probe = dr.dynamic_roughness(p, car, pav, speed=v, coupling="two-way")
        m = int(np.ceil(probe.settle_time * v / p.dx - 1e-9))   # the start-up, in samples
        lag = probe.end_samples               # the summary's end samples (two-way: >= 1)
        assert survey._margins(car, pav, v, p.dx) == (m, lag)
        for k, (i, j) in enumerate(bounds):
            lo, hi = max(0, i - m), min(p.z.size, j + lag)
            r = dr.dynamic_roughness(dr.Profile(p.z[lo:hi], p.dx, x0=p.x0 + lo * p.dx), car, pav,
                                     speed=v, coupling="two-way")
            want = r.summary(settle=m * p.dx / v)
            # the samples summarised are the window's (less the start-up at the record's
            # start and the outputs' lag at its end)
            on, _ = r.steady(m * p.dx / v, want.end_samples)
            assert np.flatnonzero(on)[[0, -1]].tolist() == \
                [max(i, m) - lo, min(j, p.z.size - lag) - 1 - lo]
            got = d[(d.vehicle == "car") & (d.speed_m_s == v)].iloc[k]
            assert got.dlc_two_way == want.dlc_two_way
            assert got.dlc_one_way == want.dlc_one_way
            assert got.rms_zd_m == want.rms_zd and got.iri_zd_m_per_km == want.iri_zd
            assert got.settle_s == want.settle == m * p.dx / v
            assert got.coupling == "two-way" and got.pavement == "asphalt"


def test_dynamic_window_statistics_cover_the_window_not_its_run_in():
    # the run-in makes the statistics of a window the window's own: a road rough only
    # inside [300, 600) m (tapered in and out, no step), windows of 300 m
    dx = 0.25
    z = np.zeros(3600)
    rough = dr.synthesize(dr.ISO8608("C"), length=300.0, dx=dx, seed=1)
    z[1200:2400] = rough.z[:1200] * np.sin(np.pi * np.arange(1200) / 1199) ** 2
    car, pav = dr.QuarterCar.passenger_car(), dr.Pavement.asphalt()
    st = survey.settings(tasks="dynamic", window=300.0, vehicles=[("car", car)],
                         pavements=[("asphalt", pav)], speeds=(10.0,))
    tabs = {"segments": survey._Table(survey._schemas()["segments"])}
    errors = []
    survey._window_tasks(dr.Profile(z, dx), st, {}, tabs, lambda *a: errors.append(a))
    assert errors == []
    seg = tabs["segments"].table().to_pandas()
    assert survey._margins(car, pav, 10.0, dx)[0] > 100      # the run-in reaches the rough part
    one, two = seg.dlc_one_way.to_numpy(), seg.dlc_two_way.to_numpy()
    # the causal models: the car has not reached the rough road in window 0 (two-way: zero
    # to the rounding of its kernels, 1.5e-13 measured)
    assert one[0] == 0.0 and two[0] < 1e-9 * two[1] and one[1] > 0.01
    # and the free response after it has decayed within the run-in of window 2 (measured
    # about 3e-5 of window 1's DLC after the taper)
    assert one[2] < 1e-2 * one[1] and np.argmax(two) == 1


@pytest.mark.parametrize("n, window, margin", [(1000, 300.0, 0), (1000, 400.0, 37),
                                                (1000, 300.0, 260), (1150, 300.0, 10),
                                                (150, 300.0, 20), (5, 300.0, 3)])
@pytest.mark.parametrize("size", [2, 7, 333, 5000])
def test_window_stream_from_chunks_equals_the_whole_record(n, window, margin, size, rng):
    # the windows and their run-in/run-out samples are the same whether the record comes
    # whole or in chunks
    z = rng.standard_normal(n)
    whole = dr.Profile(z, dx=1.0, x0=50.0)
    cuts = list(range(0, n, size)) + [n]
    if cuts[-1] - cuts[-2] < 2:                   # a Profile holds 2 samples at least
        del cuts[-2]
    chunks = [dr.Profile(z[a:b], dx=1.0, x0=50.0 + a) for a, b in zip(cuts, cuts[1:])]
    consumed = [0]

    def fed(parts):
        for c in parts:
            consumed[0] += len(c)
            yield c

    got = []
    w = int(window)
    for src in ([whole], chunks):
        rec = survey._Record()
        got.append([])
        consumed[0] = 0
        for i, j, lo, zz in survey._window_stream(fed(src), window, lambda dx: margin, rec):
            got[-1].append((i, j, lo, zz.copy()))
            if src is chunks and consumed[0] < n:
                # lazy: a window comes out as soon as what follows it has arrived, so the
                # stream never holds more than ~1.5 windows + 2 margins + a chunk
                assert consumed[0] <= j + max(-(-w // 2), margin) + 2 * size
        assert (rec.n, rec.dx, rec.x0) == (n, 1.0, 50.0)
    assert [g[:3] for g in got[0]] == [g[:3] for g in got[1]]
    assert [(i, j) for i, j, _, _ in got[0]] == survey._windows(whole, window)
    for (i, j, lo, a), (_, _, _, b) in zip(*got):
        assert lo == max(0, i - margin)
        np.testing.assert_array_equal(a, z[lo:min(n, j + margin)])
        np.testing.assert_array_equal(b, a)


def test_windows_remainder_rule():
    p = dr.Profile(np.zeros(1000), dx=1.0)
    assert survey._windows(p, 300.0) == [(0, 300), (300, 600), (600, 1000)]   # 100 < 150
    assert survey._windows(p, 400.0) == [(0, 400), (400, 800), (800, 1000)]   # 200 >= 200
    assert survey._windows(p, 5000.0) == [(0, 1000)]


# ---------------------------------------------------------------- schedulers

@pytest.mark.slow
def test_threaded_and_localcluster_give_identical_tables(small, small_run, tmp_path):
    _, cat = small
    out, _ = small_run
    res = survey.run(cat, str(tmp_path / "lc"), workers=2, progress=False, **ALL)
    assert res.computed == 14 and "LocalCluster of 2" in res.scheduler
    _assert_same(_tables(out), _tables(str(tmp_path / "lc")))


@pytest.mark.slow
def test_existing_cluster_by_client_and_by_address(small, small_run, tmp_path):
    _, cat = small
    out, _ = small_run
    kw = dict(ALL, tasks="iri,mri,grade")
    ref = survey.run(cat, str(tmp_path / "ref"), scheduler="sync", progress=False, **kw)
    assert "synchronous" in ref.scheduler
    import logging
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=":0", silence_logs=logging.ERROR) as c, \
            distributed.Client(c) as client:
        a = survey.run(cat, str(tmp_path / "a"), scheduler=client, progress=False, **kw)
        b = survey.run(cat, str(tmp_path / "b"), scheduler=c.scheduler_address,
                       progress=False, **kw)
    assert a.computed == b.computed == 14
    want = _tables(str(tmp_path / "ref"))
    _assert_same(want, _tables(str(tmp_path / "a")))
    _assert_same(want, _tables(str(tmp_path / "b")))


# ---------------------------------------------------------------- resuming

def test_rerun_after_deleting_outputs_recomputes_only_those(small, tmp_path):
    _, cat = small
    out = str(tmp_path / "out")
    res = survey.run(cat, out, progress=False, task_size=1, **ALL)     # a task a file
    assert res.tasks == 14
    before = _tables(out)
    for m in _files(out, "files")[:5]:
        os.unlink(m)                      # as if killed before these 5 committed
    res = survey.run(cat, out, progress=False, task_size=1, **ALL)
    assert (res.computed, res.skipped) == (5, 9)
    _assert_same(before, _tables(out))


def test_grouping_changes_only_result_ids(small, small_run, tmp_path):
    # a task per file or a task per road: the same rows; regrouping replaces the old
    # results instead of leaving them beside the new ones
    _, cat = small
    out0, res0 = small_run
    assert res0.tasks == 4                # R1, R2, R3 and the broken files' road
    out = str(tmp_path / "out")
    shutil.copytree(out0, out)
    res = survey.run(cat, out, progress=False, task_size=1, **ALL)
    assert (res.tasks, res.computed) == (14, 14)
    a, b = _tables(out0), _tables(out)
    for t in survey.TABLES:
        assert a[t].result_id.nunique() < b[t].result_id.nunique()
        pd.testing.assert_frame_equal(a[t].drop(columns="result_id"),
                                      b[t].drop(columns="result_id"), check_exact=True)
    assert len(_files(out, "files")) == 14 and len(_files(out, "segments")) == 12


def test_a_partial_rerun_keeps_the_other_files_results(small, small_run, tmp_path):
    # the first run grouped each road's files into one task; re-running one file alone
    # (another grouping) must replace that file's result and keep its neighbours'
    folder, cat = small
    out0, _ = small_run
    out = str(tmp_path / "out")
    shutil.copytree(out0, out)
    one = [e for e in survey.catalogue(cat) if os.path.basename(e.path) == "R1_N_L1_0000.erd"]
    res = survey.run(one, out, progress=False, **ALL)
    assert (res.units, res.computed) == (1, 1)
    a, b = _tables(out0), _tables(out)
    for t in survey.TABLES:
        assert len(a[t]) == len(b[t])         # no file twice, none lost
        pd.testing.assert_frame_equal(a[t].drop(columns="result_id"),
                                      b[t].drop(columns="result_id"), check_exact=True)
    # the neighbours are recomputed when grouped with it again, then everything is as before
    res = survey.run(cat, out, progress=False, **ALL)
    assert res.computed == 4 and res.skipped == 10     # road R1's group
    _assert_same(a, _tables(out))


def test_changed_file_or_settings_replace_their_results(small, tmp_path):
    folder, cat = small
    net = str(tmp_path / "net")
    shutil.copytree(folder, net)
    cat = os.path.join(net, "catalogue.csv")
    out = str(tmp_path / "out")
    survey.run(cat, out, tasks="iri", progress=False, task_size=1)
    n_files = sum(len(fs) for _, _, fs in os.walk(os.path.join(out, "segments")))
    # a re-surveyed file: new content, same name
    path = os.path.join(net, "R1_N_L1_0000.erd")
    left, right = dr.read_profiles(path)
    dr.write_profile([dr.Profile(left.z * 2, left.dx, name="left"),
                      dr.Profile(right.z, right.dx, name="right")], path)
    res = survey.run(cat, out, tasks="iri", progress=False, task_size=1)
    assert (res.computed, res.skipped) == (1, 13)
    seg = survey.read_table(out, "segments")
    want = dr.iri(dr.read_profiles(path)[0], segment=100.0, partial=True).iri
    got = seg[(seg.file == path) & (seg.channel == 0)].iri_m_per_km.to_numpy()
    np.testing.assert_array_equal(got, want)
    # the old result is gone, not left beside the new one
    assert sum(len(fs) for _, _, fs in os.walk(os.path.join(out, "segments"))) == n_files
    # other settings: every file again, the old results replaced
    res = survey.run(cat, out, tasks="iri", segment=50.0, progress=False, task_size=1)
    assert res.computed == 14
    seg = survey.read_table(out, "segments")
    assert set(seg.settings_hash) == {survey.settings(tasks="iri", segment=50.0).hash}
    assert sum(len(fs) for _, _, fs in os.walk(os.path.join(out, "segments"))) == n_files


KILLED = """
import os, sys, time
import dynrough as dr
slow = dr.survey.compute_unit
def compute_unit(*a, **k):      # slow each file down so that the kill lands midway
    out = slow(*a, **k)
    time.sleep(0.05)
    return out
dr.survey.compute_unit = compute_unit
dr.survey.run(sys.argv[1], sys.argv[2], tasks="iri,mri,grade", window=300.0,
              scheduler="sync", progress=False, task_size=1)
"""


@pytest.mark.slow
def test_rerun_after_a_kill_finishes_only_the_rest(small, small_run, tmp_path):
    _, cat = small
    out = str(tmp_path / "out")
    script = tmp_path / "child.py"
    script.write_text(KILLED)
    child = subprocess.Popen([sys.executable, str(script), cat, out],
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    fdir = os.path.join(out, "files")

    def committed():
        return sorted(f for _, _, fs in os.walk(fdir) for f in fs if not f.startswith("."))

    import time
    t0 = time.monotonic()
    try:
        while len(committed()) < 4:
            assert child.poll() is None, child.stderr.read().decode()
            assert time.monotonic() - t0 < 120, "the child made no progress"
            time.sleep(0.005)
        child.kill()
    finally:
        child.wait()
    done = committed()
    assert 4 <= len(done) < 14, "the kill should land midway"
    # after the kill, only committed results are visible
    seg = survey.read_table(out, "segments")
    assert set(seg.result_id) <= {d[:-8] for d in done}
    res = survey.run(cat, out, tasks="iri,mri,grade", window=300.0, progress=False,
                     task_size=1)
    assert (res.computed, res.skipped) == (14 - len(done), len(done))
    ref = str(tmp_path / "ref")
    survey.run(cat, ref, tasks="iri,mri,grade", window=300.0, progress=False, task_size=1)
    _assert_same(_tables(ref), _tables(out))
    left = [f for _, _, fs in os.walk(out) for f in fs if f.startswith(".dynrough-tmp")]
    assert left == []                   # temporaries of the killed writer cleaned


# ---------------------------------------------------------------- inputs

def test_catalogue_forms(small, tmp_path):
    folder, cat = small
    by_cat = survey.catalogue(cat)
    assert len(by_cat) == 12 * 2 + 2 and by_cat[0].wheel_path == "left"
    by_folder = survey.catalogue(folder)
    assert {e.path for e in by_folder} == {e.path for e in by_cat}
    assert all(e.road is None and e.channel is None for e in by_folder)
    by_glob = survey.catalogue(os.path.join(folder, "R1_*.erd"))
    assert [os.path.basename(e.path) for e in by_glob] == ["R1_N_L1_0000.erd",
                                                          "R1_S_L1_0000.erd"]
    frame = pd.read_csv(cat)
    frame["path"] = [os.path.join(folder, p) for p in frame.path]
    assert survey.catalogue(frame) == by_cat
    pq = tmp_path / "cat.parquet"
    pa.parquet.write_table(pa.Table.from_pandas(pd.read_csv(cat)), str(pq))
    shutil.copy(cat, tmp_path / "copy.csv")
    # relative paths are relative to the catalogue's folder
    assert {e.path for e in survey.catalogue(str(pq))} == \
        {os.path.join(str(tmp_path), os.path.basename(e.path)) for e in by_cat}
    assert survey.catalogue([os.path.join(folder, "R1_N_L1_0000.erd")])[0].channel is None


def test_folder_input_and_channel_names(small, tmp_path):
    folder, _ = small
    one = tmp_path / "one"
    one.mkdir()
    shutil.copy(os.path.join(folder, "R1_N_L1_0000.erd"), one)
    out = str(tmp_path / "out")
    survey.run(str(one), out, tasks="iri,mri", progress=False)
    seg = survey.read_table(out, "segments")
    assert set(seg.wheel_path) == {"left", "right", "left+right"}   # the ERD's names
    assert seg.road.isna().all()
    # a catalogue selecting one channel by name: no MRI, and the errors row says why
    rows = [{"path": str(one / "R1_N_L1_0000.erd"), "road": "A 1/x", "channel": "right"}]
    out2 = str(tmp_path / "out2")
    res = survey.run(rows, out2, tasks="iri,mri", progress=False)
    assert res.error_rows == 1
    seg = survey.read_table(out2, "segments")
    assert set(seg.channel) == {1} and set(seg.road) == {"A 1/x"}
    err = survey.read_table(out2, "errors")
    assert err.task.tolist() == ["mri"] and "two wheel paths" in err.message.iloc[0]
    assert os.listdir(os.path.join(out2, "segments")) == ["A_1_x-" + hashlib.sha256(
        b"A 1/x").hexdigest()[:6]]


def test_missing_and_unreadable_files_are_rows(tmp_path, small):
    folder, _ = small
    rows = [{"path": str(tmp_path / "nowhere.erd"), "road": "Z"},
            {"path": os.path.join(folder, "R1_N_L1_0000.erd"), "road": "Z", "channel": 5},
            {"path": os.path.join(folder, "R1_S_L1_0000.erd"), "road": "Z"}]
    out = str(tmp_path / "out")
    res = survey.run(rows, out, tasks="iri", progress=False)
    assert res.units == 3 and res.error_rows == 2
    err = survey.read_table(out, "errors")
    msg = dict(zip(err.file.map(os.path.basename), err.message))
    assert "No such file" in msg["nowhere.erd"]
    assert "channel 5 requested, the file has 2" in msg["R1_N_L1_0000.erd"]
    assert len(survey.read_table(out, "segments")) == 2 * 7


def _refusal(message, line):
    exc = dr.io.ProfileFileError(message)
    exc.line = line
    return exc


@pytest.mark.parametrize("make, want", [
    # the importer's attribute is the line, whatever the sentence says (or does not say)
    (lambda p: _refusal(f"{p}: the data stops in the middle of a record", 42), 42),
    (lambda p: _refusal(f"{p}, line 7: a value is not a number", 9), 9),
    (lambda p: _refusal(f"{p}: 'x' is not a number", np.int64(3)), 3),
    # no usable attribute: read off the message, as before
    (lambda p: _refusal(f"{p}, line 7: a value is not a number", None), 7),
    (lambda p: _refusal(f"{p}, line 7: a value is not a number", True), 7),
    (lambda p: _refusal(f"{p}, line 7: a value is not a number", "12"), 7),
    (lambda p: _refusal(f"{p}, line 7: a value is not a number", 0), 7),
    (lambda p: ValueError(f"{p}, line 5: a value is not a number"), 5),
    (lambda p: ValueError(f"{p}: nothing about a line"), None),
])
def test_errors_line_is_the_importers_line_attribute(tmp_path, monkeypatch, make, want):
    path = str(tmp_path / "f.csv")
    with open(path, "w") as f:
        f.write("station_m,z_mm\n0,1\n0.25,2\n0.5,3\n")
    exc = make(path)

    def read_profiles(path, **kw):          # an importer refusing the file with `exc`
        raise exc

    monkeypatch.setattr(dr.io, "read_profiles", read_profiles)
    unit = survey._units(survey.catalogue([path]))[0]
    err = survey.compute_unit(unit, survey.settings())["errors"].to_pylist()
    assert len(err) == 1 and err[0]["task"] == "read"
    assert err[0]["line"] == want
    assert not err[0]["message"].startswith(path)      # the file is a column of its own


def test_a_failing_task_is_a_row_and_the_others_go_on(small, tmp_path):
    folder, _ = small
    out = str(tmp_path / "out")
    bare = dr.Pavement(EI=2.4e6, m=432.0, K=0.0)     # no foundation: no infinite beam
    res = survey.run([os.path.join(folder, "R1_N_L1_0000.erd")], out,
                     tasks="iri,grade,dynamic", window=300.0, vehicles=("car",),
                     pavements=[("bare", bare)], speeds=(20.0,), progress=False)
    err = survey.read_table(out, "errors")
    assert res.error_rows == 2 * 2 and set(err.task) == {"dynamic"}   # 2 windows x 2 paths
    assert all("K must be > 0" in m for m in err.message)
    assert err.start_m.notna().all() and set(err.vehicle) == {"car"}
    seg = survey.read_table(out, "segments")
    assert set(seg.task) == {"iri", "grade"}      # the other tasks went on
    files = survey.read_table(out, "files")
    assert set(files.status) == {"error"} and set(files.error_rows) == {2}


# ---------------------------------------------------------------- readers

def test_readable_with_pyarrow_dask_and_duckdb(small_run):
    out, _ = small_run
    n = len(survey.read_table(out, "segments"))
    import pyarrow.dataset as ds
    assert ds.dataset(os.path.join(out, "segments")).count_rows() == n
    dd = pytest.importorskip("dask.dataframe")
    assert len(dd.read_parquet(os.path.join(out, "segments")).compute()) == n
    duckdb = pytest.importorskip("duckdb")
    q = f"select count(*) from read_parquet('{out}/segments/*/*.parquet')"
    assert duckdb.sql(q).fetchall() == [(n,)]


# ---------------------------------------------------------------- bad input

@pytest.mark.parametrize("kw, match", [
    (dict(tasks="iri,spline"), "tasks: unknown task 'spline'"),
    (dict(tasks=""), "tasks must name at least one"),
    (dict(segment=0), "segment"),
    (dict(segment=float("nan")), "segment"),
    (dict(window=-1), "window"),
    (dict(tasks="dynamic", speeds=(0.0,)), "speeds"),
    (dict(tasks="dynamic", speeds=()), "needs at least one vehicle, pavement and speed"),
    (dict(tasks="dynamic", vehicles=("bus",)), "vehicles must be one of golden, car, truck"),
    (dict(tasks="dynamic", pavements=(3,)), "pavements must be one of"),
    (dict(tasks="dynamic", speeds=(10.0, 10.0)), "speeds must be distinct"),
    (dict(read_options={"colour": 1}), "read_options: unknown option 'colour'"),
])
def test_bad_settings(kw, match):
    with pytest.raises(ValueError, match=match):
        survey.settings(**kw)


def test_bad_run_arguments(small, tmp_path):
    folder, cat = small
    afile = tmp_path / "a-file"
    afile.write_text("x")
    cases = [
        (dict(source=str(tmp_path / "nothing")), "source: .* is not a folder, a glob or a file"),
        (dict(source=str(tmp_path / "*.erd")), "the glob .* matches no profile file"),
        (dict(source=str(tmp_path)), "no profile files"),
        (dict(source=42), "source must be a folder"),
        (dict(source=[{"road": "A"}]), "row 1: no path"),
        (dict(out=str(afile)), "out: .* exists and is not a folder"),
        (dict(workers=0), "workers must be"),
        (dict(workers=2, scheduler="tcp://127.0.0.1:1"), "not both"),
        (dict(scheduler=3.5), "scheduler must be"),
        (dict(threads=0), "threads must be"),
    ]
    for kw, match in cases:
        args = dict(source=cat, out=str(tmp_path / "out"))
        args.update(kw)
        with pytest.raises(ValueError, match=match):
            survey.run(args.pop("source"), args.pop("out"), progress=False, **args)


def test_read_table_rejects_unknown_table(tmp_path):
    with pytest.raises(ValueError, match="table must be one of segments, files, errors"):
        survey.read_table(str(tmp_path), "segment")
    assert len(survey.read_table(str(tmp_path), "errors")) == 0    # empty, typed


def test_limits_bound_the_rows_of_one_file(small, tmp_path):
    folder, _ = small
    out = str(tmp_path / "out")
    # 700 m in 0.25 m segments: ~5600 rows of 2 kB a wheel path; the limits of the
    # caller's context reach the tasks on every scheduler
    for scheduler in ("sync", "threads"):
        with dr.limits(max_memory=1e5):
            res = survey.run([os.path.join(folder, "R1_N_L1_0000.erd")], out, tasks="iri",
                             segment=0.25, progress=False, scheduler=scheduler)
        assert res.failed == 0 and res.error_rows == 2
        err = survey.read_table(out, "errors")
        assert set(err.task) == {"limits"}
        assert err.message.iloc[0].startswith("segment: the result rows of 2801 samples")
        assert "max_memory" in err.message.iloc[0]
        shutil.rmtree(out)


# ---------------------------------------------------------------- command line

def _cli(argv, capsys):
    from dynrough.cli import main
    try:
        code = main(argv)
    except SystemExit as exc:
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


def test_cli_batch(small, tmp_path, capsys):
    folder, cat = small
    out = str(tmp_path / "ds")
    code, stdout, err = _cli(["batch", cat, "--tasks", "iri,grade,dynamic", "--out", out,
                              "--window", "300", "--speed", "54,90", "--vehicle", "car",
                              "-q"], capsys)
    assert code == 1          # two broken files: rows in errors
    assert "14 files in 4 tasks: 14 computed" in stdout
    assert err.strip().splitlines() == [f"dynrough batch: 2 error row(s) in {out}/errors"]
    seg = survey.read_table(out, "segments")
    assert sorted(set(seg.speed_m_s.dropna())) == [15.0, 25.0]       # km/h on the CLI
    good = str(tmp_path / "good")
    os.mkdir(good)
    shutil.copy(os.path.join(folder, "R1_N_L1_0000.erd"), good)
    code, stdout, err = _cli(["batch", good, "--out", str(tmp_path / "g"), "-q"], capsys)
    assert code == 0 and err == "" and "1 files in 1 tasks: 1 computed" in stdout


@pytest.mark.parametrize("extra, message", [
    (["--tasks", "iri,foo"], "--tasks: unknown task 'foo'"),
    (["--segment", "abc"], "--segment must be a number, got 'abc'"),
    (["--segment", "0"], "--segment must be > 0, got 0"),
    (["--speed", "-10", "--tasks", "dynamic"], "--speed must be > 0 km/h, got -10"),
    (["--vehicle", "bus", "--tasks", "dynamic"], "--vehicle must be one of"),
    (["--workers", "1.5"], "--workers must be a whole number, got '1.5'"),
])
def test_cli_usage_errors_are_one_line_exit_2(small, tmp_path, capsys, extra, message):
    _, cat = small
    code, stdout, err = _cli(["batch", cat, "--out", str(tmp_path / "o")] + extra, capsys)
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("dynrough batch: error: " + message)


def test_cli_input_matching_nothing(tmp_path, capsys):
    code, _, err = _cli(["batch", str(tmp_path / "*.erd"), "--out", str(tmp_path / "o")],
                        capsys)
    assert code == 2 and err.count("\n") == 1 and "INPUT: the glob" in err


def test_cli_unreachable_scheduler_is_exit_1(small, tmp_path, capsys):
    _, cat = small
    with dask.config.set({"distributed.comm.timeouts.connect": "1s"}):   # default 30 s
        code, _, err = _cli(["batch", cat, "--out", str(tmp_path / "o"), "--scheduler",
                             "tcp://127.0.0.1:9", "-q"], capsys)
    assert code == 1 and err.count("\n") == 1
    assert "cannot reach the Dask scheduler at tcp://127.0.0.1:9" in err


WITHOUT = """
import sys
class Block:
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in ("dask", "distributed", "pyarrow"):
            raise ImportError(f"No module named {name!r}")
sys.meta_path.insert(0, Block())
import dynrough as dr
print("imported", dr.survey.TASKS[0])
try:
    dr.survey.run(".", "out")
except ImportError as exc:
    print("run:", exc)
from dynrough.cli import main
sys.exit(main(["batch", ".", "--out", "o"]))
"""


def test_without_dask_and_pyarrow(tmp_path):
    r = subprocess.run([sys.executable, "-c", WITHOUT], capture_output=True, text=True,
                       cwd=str(tmp_path))
    assert r.returncode == 1, r.stderr
    assert r.stdout.splitlines() == [
        "imported iri",
        "run: dynrough.survey needs dask[distributed]: pip install 'dynrough[survey]'"]
    assert r.stderr == ("dynrough batch: error: dynrough.survey needs dask[distributed]: "
                        "pip install 'dynrough[survey]'\n")


UNGUARDED = """
import dynrough as dr, tempfile
cat = dr.survey.synthetic_network(tempfile.mkdtemp(), roads=1, lanes=1, sections=1,
                                  length=100.0, broken=())
try:
    dr.survey.run(cat, tempfile.mkdtemp(), workers=1, progress=False)
except RuntimeError as exc:
    print("RuntimeError:", exc)
"""


@pytest.mark.slow
def test_localcluster_in_an_unguarded_script_says_why(tmp_path):
    # the worker processes import the main script: without the __main__ guard they cannot
    # start; the user is told the fix instead of only Dask's tracebacks
    script = tmp_path / "unguarded.py"
    script.write_text(UNGUARDED)
    r = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                       cwd=str(tmp_path), timeout=120)
    line = [ln for ln in r.stdout.splitlines() if ln.startswith("RuntimeError:")]
    assert len(line) == 1, r.stdout + r.stderr
    assert "worker processes did not start" in line[0]
    assert 'if __name__ == "__main__":' in line[0]


# ---------------------------------------------------------------- large files, in chunks

@pytest.fixture(scope="module")
def long_file(tmp_path_factory):
    """One file of 100 km at 0.25 m, two wheel paths (4e5 samples each, 15 MB of ERD)."""
    folder = tmp_path_factory.mktemp("long")
    n = 400_001
    tracks = [dr.synthesize(dr.ISO8608("C"), length=(n - 1) * 0.25, dx=0.25, seed=s)
              for s in (1, 2)]
    path = str(folder / "long.erd")
    dr.write_profile([dr.Profile(t.z[:n], 0.25, name=wp)
                      for t, wp in zip(tracks, ("left", "right"))], path)
    return path


class _Chunks:
    """A stand-in for a streaming importer: the file read whole by dynrough's importer,
    handed out in consecutive chunks (lists, one Profile per channel) of `chunksize`
    samples, the last of 2 to chunksize + 1."""

    def __init__(self, profiles, chunksize):
        n = len(profiles[0])
        cuts = list(range(0, n, chunksize)) + [n]
        if cuts[-1] - cuts[-2] < 2:
            del cuts[-2]
        self._it = iter([[dr.Profile(p.z[a:b], p.dx, x0=p.x0 + a * p.dx, name=p.name)
                          for p in profiles] for a, b in zip(cuts, cuts[1:])])
        self.closed = False

    def __iter__(self):
        return self

    def __next__(self):
        return next(self._it)

    def close(self):
        self.closed = True


@pytest.fixture
def chunked_reader(monkeypatch):
    """dr.io.read_profiles taking chunksize=: the importer's own when it streams, else
    the stand-in above (so that the survey's streaming path is tested either way)."""
    import inspect
    whole = dr.io.read_profiles
    if "chunksize" in inspect.signature(whole).parameters:
        return whole
    opened = []

    def read_profiles(path, *, chunksize=None, **kw):
        ps = whole(path, **kw)
        if chunksize is None:
            return ps
        opened.append(_Chunks(ps, chunksize))
        return opened[-1]

    monkeypatch.setattr(dr.io, "read_profiles", read_profiles)
    read_profiles.opened = opened
    return read_profiles


@pytest.mark.slow
def test_chunked_results_equal_whole_file_results(long_file, chunked_reader):
    unit = survey._units(survey.catalogue([long_file]))[0]
    kw = dict(tasks="iri,mri,grade,fit,dynamic", vehicles=("car",), speeds=(25.0,))
    small = survey.compute_unit(unit, survey.settings(chunksize=2 ** 14, **kw))
    whole = survey.compute_unit(unit, survey.settings(chunksize=2 ** 22, **kw))
    assert small["errors"].num_rows == whole["errors"].num_rows == 0
    for t in ("segments", "files"):
        a, b = small[t].to_pandas(), whole[t].to_pandas()
        # the streaming kernels carry their state across chunks: equal to rounding
        # (the core's promise, 1e-12 relative), bit-identical as measured here
        pd.testing.assert_frame_equal(a, b, check_exact=False, rtol=1e-12)
    seg = small["segments"].to_pandas()
    want = dr.iri(dr.read_profiles(long_file)[0], segment=100.0, partial=True)
    got = seg[(seg.task == "iri") & (seg.channel == 0)]
    np.testing.assert_allclose(got.iri_m_per_km.to_numpy(), want.iri, rtol=1e-12, atol=0)
    assert len(got) == 1000 and (seg.task == "grade").sum() == 2 * 100
    if hasattr(chunked_reader, "opened"):       # every chunk iterator closed
        assert chunked_reader.opened and all(c.closed for c in chunked_reader.opened)



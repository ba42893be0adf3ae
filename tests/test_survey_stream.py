"""The survey's per-file work on a real streaming read (dr.io.read_profiles(...,
chunksize=N), no stand-in): a 15 MB CSV of 8e5 samples is read in 13 chunks and gives
the same tables as the same file read whole, holding a fraction of the memory; a file
refused 300 000 lines in is an errors row with that line. Memory is measured
(tracemalloc), timings are never asserted."""
import os
import tracemalloc

import numpy as np
import pytest

import dynrough as dr

pytest.importorskip("dask")
pa = pytest.importorskip("pyarrow")
pd = pytest.importorskip("pandas")

survey = dr.survey
N = 800_000            # samples (rows) of the long file, 0.25 m apart: 200 km
DX = 0.25
CHUNK = 2 ** 16        # samples a chunk: 13 chunks of the long file
BAD_LINE = 300_000     # the file line refused in the broken copy (the header is line 1)


def _write(path, z, bad_line=None):
    """An agency-style CSV: a header, then `station_m,z_mm` with fixed decimals; with
    `bad_line`, that file line holds text in the elevation column."""
    x = np.arange(z.size) * DX
    data = np.column_stack([x, z * 1e3])
    with open(path, "w") as f:
        f.write("station_m,z_mm\n")
        if bad_line is None:
            np.savetxt(f, data, fmt=["%.2f", "%.4f"], delimiter=",")
        else:
            k = bad_line - 2                     # the data row on that line
            np.savetxt(f, data[:k], fmt=["%.2f", "%.4f"], delimiter=",")
            f.write(f"{x[k]:.2f},12.3x4\n")
            np.savetxt(f, data[k + 1:], fmt=["%.2f", "%.4f"], delimiter=",")


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    folder = tmp_path_factory.mktemp("stream")
    z = dr.synthesize(dr.ISO8608("C"), length=(N - 1) * DX, dx=DX, seed=3).z[:N]
    long, bad = str(folder / "long.csv"), str(folder / "bad.csv")
    _write(long, z)
    _write(bad, z, bad_line=BAD_LINE)
    small = str(folder / "small.csv")
    _write(small, z[:4000])
    return long, bad, small


class _Counted:
    """A ProfileChunks, counting the chunks it hands out."""

    def __init__(self, chunks, log):
        self.chunks, self.log = chunks, log
        log.append(0)

    def __iter__(self):
        return self

    def __next__(self):
        chunk = next(self.chunks)
        self.log[-1] += 1
        return chunk

    def close(self):
        self.chunks.close()


@pytest.fixture
def counting(monkeypatch):
    """dr.io.read_profiles as it is (it streams), counting the chunks of each read."""
    real = dr.io.read_profiles
    log = []

    def read_profiles(path, *, chunksize=None, **kw):
        out = real(path, chunksize=chunksize, **kw)
        return out if chunksize is None else _Counted(out, log)

    monkeypatch.setattr(dr.io, "read_profiles", read_profiles)
    return log


@pytest.fixture
def whole(monkeypatch):
    """dr.io.read_profiles without chunksize=: the survey reads each file whole (its
    path for an importer that does not stream)."""
    real = dr.io.read_profiles

    def read_profiles(path, **kw):
        return real(path, **kw)

    def use():
        monkeypatch.setattr(dr.io, "read_profiles", read_profiles)
    return use


def _unit(path):
    return survey._units(survey.catalogue([path]))[0]


def _peak(fn):
    """(fn(), tracemalloc peak [bytes] while it ran)."""
    started = not tracemalloc.is_tracing()
    if started:
        tracemalloc.start()
    tracemalloc.reset_peak()
    base = tracemalloc.get_traced_memory()[0]
    try:
        out = fn()
        return out, tracemalloc.get_traced_memory()[1] - base
    finally:
        if started:
            tracemalloc.stop()


def test_a_long_file_in_chunks_equals_it_read_whole_in_a_fraction_of_the_memory(
        files, counting, whole):
    long, _, small = files
    assert 14e6 < os.path.getsize(long) < 17e6
    st = survey.settings(tasks="iri,grade,fit", segment=100.0, window=1000.0,
                         chunksize=CHUNK)
    unit = _unit(long)
    survey.compute_unit(_unit(small), st)          # first calls' imports and caches
    chunked, peak_chunked = _peak(lambda: survey.compute_unit(unit, st))
    full, rest = divmod(N, CHUNK)
    assert counting[-1] == full + (rest >= 2) == 13      # the last chunk: the 13 568 left
    whole()
    survey.compute_unit(_unit(small), st)
    read_whole, peak_whole = _peak(lambda: survey.compute_unit(unit, st))
    assert chunked["errors"].num_rows == 0 and chunked["samples"] == N
    # Exact equality: the IRI stream carries the filter's state from chunk to chunk and
    # runs the whole-record kernel's code on each chunk, the windows are cut from the
    # same samples (the same parsed values: the reader's arithmetic does not depend on
    # where a chunk ends), and the chunk size is not part of the settings or result id.
    for t in survey.TABLES:
        pd.testing.assert_frame_equal(chunked[t].to_pandas(), read_whole[t].to_pandas(),
                                      check_exact=True)
    seg = chunked["segments"].to_pandas()
    iri = seg[seg.task == "iri"]
    assert len(iri) == 2000 and (seg.task == "grade").sum() == 200
    # against the public API on the whole record: the survey's segments are dr.iri's
    want = dr.iri(dr.read_profile(long), segment=100.0, partial=True)
    np.testing.assert_array_equal(iri.iri_m_per_km.to_numpy(), want.iri)
    np.testing.assert_array_equal(iri.start_m.to_numpy(), want.start)
    # Memory. Measured here: 5.6 MB chunked, 17.7 MB whole (ratio 0.31, the same in 3
    # repeats). The chunked figure is the reader's fixed buffers (1.5 MB of text,
    # 2**16-row columns, the chunk handed on) and the 1 km windows' buffer, and does not
    # grow with the file; the whole figure is the file's parsed columns (2 x 8e5 x 8 B,
    # 10 % over-allocated: 14 MB) and grows with it. tracemalloc sees NumPy's buffers but
    # not the C core's work buffers, which only the whole read has at full length, so it
    # understates the whole figure: the ratio is conservative. The bound 0.5 (1.6x the
    # ratio measured) still catches a chunked path that kept the record: its elevations
    # alone, 6.4 MB, would put it at 5.6 + 6.4 = 12 MB > 0.5 x 17.7 MB.
    assert peak_chunked < 0.5 * peak_whole, (peak_chunked, peak_whole)


def test_a_file_refused_300000_lines_in_is_an_errors_row_with_that_line(files, counting,
                                                                       tmp_path):
    _, bad, _ = files
    out = str(tmp_path / "out")
    res = survey.run([bad], out, tasks="iri", chunksize=CHUNK, scheduler="sync",
                     progress=False)
    # the refusal came mid-stream: chunks before the bad line were read and fed (3 here:
    # the reader hands a chunk on once it has parsed the next), none after it
    assert 1 <= counting[-1] <= (BAD_LINE - 2) // CHUNK, counting
    assert res.units == 1 and res.error_rows == 1
    err = survey.read_table(out, "errors")
    assert len(err) == 1 and err.task.iloc[0] == "read"
    assert int(err.line.iloc[0]) == BAD_LINE
    assert err.message.iloc[0] == "column 2 is '12.3x4', expected a number"
    assert err.error_type.iloc[0] == "ProfileFileError"
    # As survey.py documents: a file refused partway gives no result rows (its results
    # are all or nothing), even for the segments it read before the bad line, and its
    # files row says so.
    assert len(survey.read_table(out, "segments")) == 0
    f = survey.read_table(out, "files")
    assert f[["status", "segment_rows", "error_rows"]].values.tolist() == [["error", 0, 1]]
    assert pd.isna(f.samples.iloc[0])

"""Streaming import (issue 11 item 1): read_profile(path, chunksize=N) yields consecutive
Profile chunks equal, sample for sample, to the whole read, without holding the file."""
import os
import tracemalloc

import numpy as np
import pytest

import dynrough as dr
from dynrough.profile import iter_chunks

N = 150_001


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("stream")
    rng = np.random.default_rng(11)
    z = np.cumsum(rng.standard_normal(N)) * 1e-4
    ps = [dr.Profile(z, 0.025, x0=12.5, name="f:left"), dr.Profile(-z, 0.025, x0=12.5,
                                                                    name="f:right")]
    out = {}
    for ext in ("csv", "erd"):
        out[ext] = d / f"s.{ext}"
        dr.write_profile(ps, out[ext])
    # a survey-style file: stations with 3 decimals, a comment block in the middle, gaps
    lines = ["station_m;left_mm;right_mm"]
    zs = np.round(z * 1000, 2)
    for i in range(N):
        a = "" if i in (70_000, 70_001, 100_000) else f"{zs[i]:.2f}"
        lines.append(f"{0.025 * i:.3f};{a};{-zs[i]:.2f}")
        if i == 50_000:
            lines.append("# operator note: bridge joint")
    out["survey"] = d / "survey.csv"
    out["survey"].write_text("\n".join(lines) + "\n")
    return out


def concat(chunks):
    return np.concatenate([c.z for c in chunks])


@pytest.mark.parametrize("kind", ["csv", "erd", "survey"])
@pytest.mark.parametrize("chunksize", [2, 977, 65536, 70_000, N - 1, N, 10 ** 6])
def test_chunks_equal_whole(files, kind, chunksize):
    kw = {"fill_gaps": 3} if kind == "survey" else {}
    whole = dr.read_profile(files[kind], channel=0, **kw)
    chunks = list(dr.read_profile(files[kind], channel=0, chunksize=chunksize, **kw))
    # every sample equal (the same code runs on each block), the same grid and name
    np.testing.assert_array_equal(concat(chunks), whole.z)
    assert {c.dx for c in chunks} == {whole.dx} and {c.name for c in chunks} == {whole.name}
    sizes = [len(c) for c in chunks]
    assert all(s == chunksize for s in sizes[:-1]) and 2 <= sizes[-1] <= chunksize + 1
    # consecutive: x0 of each chunk continues the previous one on the grid x0 + i dx
    starts = np.concatenate(([0], np.cumsum(sizes[:-1])))
    assert [c.x0 for c in chunks] == [whole.x0 + whole.dx * int(i) for i in starts]
    assert len(list(iter_chunks(chunks))) == len(chunks)


def test_read_profiles_chunks_and_iterator_protocol(files):
    whole = dr.read_profiles(files["erd"])
    with dr.read_profiles(files["erd"], chunksize=40_000) as it:
        parts = list(it)
    assert all(len(p) == 2 for p in parts)
    for c in range(2):
        np.testing.assert_array_equal(np.concatenate([p[c].z for p in parts]), whole[c].z)
    chunks = dr.read_profile(files["csv"], channel=1, chunksize=1000)
    first = next(chunks)
    assert len(first) == 1000 and first.x0 == 12.5
    chunks.close()          # stops reading and closes the file
    with pytest.raises(StopIteration):
        next(chunks)
    # an iterable of chunks is what the streaming consumers take
    assert sum(len(c) for c in iter_chunks(dr.read_profile(files["csv"], channel=0,
                                                           chunksize=50_000))) == N


def test_streamed_resample_equals_whole(files):
    whole = dr.read_profile(files["survey"], channel=1, resample=0.1)
    chunks = list(dr.read_profile(files["survey"], channel=1, resample=0.1, chunksize=7000))
    np.testing.assert_array_equal(concat(chunks), whole.z)
    assert whole.dx == 0.1 and chunks[-1].dx == 0.1 and len(whole) == 37501


def test_gap_across_a_chunk_seam(tmp_path):
    # a gap of 3 samples straddling the first block's end (65536 rows) is filled the same
    text = ["x_m,z_mm"] + [f"{0.25 * i},{'' if 65534 <= i <= 65536 else i % 11}"
                           for i in range(70_000)]
    path = tmp_path / "seam.csv"
    path.write_text("\n".join(text) + "\n")
    whole = dr.read_profile(path, fill_gaps=3)
    for cs in (1000, 65535, 65536):
        np.testing.assert_array_equal(concat(dr.read_profile(path, fill_gaps=3, chunksize=cs)),
                                      whole.z)
    with pytest.raises(ValueError, match=r"from line 65536 .*fill_gaps=N \(--fill-gaps N\)"):
        list(dr.read_profile(path, chunksize=1000))
    with pytest.raises(ValueError, match="longer than fill_gaps=2|more than fill_gaps=2"):
        list(dr.read_profile(path, fill_gaps=2, chunksize=1000))


def test_errors_in_a_later_chunk_carry_the_file_line(tmp_path):
    lines = ["station_m,z_mm", "# two comment lines", "# before the data"]
    lines += [f"{0.5 * i},{i % 5}" for i in range(200_000)]
    lines[150_003] = "75000.0,x"          # data row 150000 is line 150004
    path = tmp_path / "late.csv"
    path.write_text("\n".join(lines) + "\n")
    chunks = dr.read_profile(path, chunksize=10_000)
    got = []
    with pytest.raises(ValueError, match=r"line 150004: column 2 is 'x', expected a number"):
        for c in chunks:
            got.append(len(c))
    assert sum(got) >= 65_536          # the chunks before the bad line were delivered
    lines[150_003] = "70000.0,1"          # a station going backwards, far into the file
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(ValueError, match=r"line 150004: station 70000 does not increase"):
        list(dr.read_profile(path, chunksize=10_000))


def test_streaming_memory_is_bounded_by_the_chunk(files):
    # the whole read holds the file's columns; the streamed read one block of at most
    # max(chunksize, 65536) rows of the stored columns plus the chunk being assembled
    tracemalloc.start()
    try:
        total = 0
        for c in dr.read_profile(files["csv"], channel=0, chunksize=5000):
            total += len(c)
            del c
        streamed = tracemalloc.get_traced_memory()[1]
        tracemalloc.reset_peak()
        whole = dr.read_profile(files["csv"], channel=0)
        full = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert total == N == len(whole)
    # one block: 65536 rows x 2 stored columns x 8 B = 1 MiB, twice while a chunk is cut
    # from it, plus the 2.5 MiB read buffer: 6 MiB bounds it whatever the file's length
    assert streamed < 6 << 20, streamed
    assert full > 2 * N * 8


def test_unstarted_stream_closes_its_file(files):
    import gc
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error", ResourceWarning)
        chunks = dr.read_profile(files["erd"], channel=0, chunksize=1000)
        f = chunks._src.file
        chunks.close()                      # never iterated: the file is closed all the same
        assert f.closed
        chunks = dr.read_profile(files["erd"], channel=0, chunksize=1000)
        f = chunks._src.file
        del chunks
        gc.collect()
        assert f.closed


def test_stream_leaves_a_callers_descriptor_open(files):
    fd = os.open(files["erd"], os.O_RDONLY)
    try:
        assert sum(len(c) for c in dr.read_profile(fd, channel=0, chunksize=30_000)) == N
        os.fstat(fd)
    finally:
        os.close(fd)


def test_chunks_feed_the_streaming_consumers(files):
    # the chunks go straight into dr.iri's streaming path; its contract is the whole-array
    # result to 1e-12 relative (issue 11), and the chunks carry exactly the whole samples
    whole = dr.read_profile(files["survey"], channel=1)
    a = dr.iri(whole, segment=100.0)
    b = dr.iri(dr.read_profile(files["survey"], channel=1, chunksize=20_000), segment=100.0)
    np.testing.assert_allclose(np.asarray(b.iri), np.asarray(a.iri), rtol=1e-12, atol=0)
    assert dr.iri(dr.read_profile(files["csv"], channel=0, chunksize=50_000)) == \
        pytest.approx(dr.iri(dr.read_profile(files["csv"], channel=0)), rel=1e-12)

"""Atomic output files: permissions from the umask, symlinks written through, nothing left
behind by an exception, stale temporaries of killed writers cleaned (issue 14 'Writers')."""
import os
import stat
import subprocess
import sys

import pytest

from dynrough._atomic import PREFIX, atomic_path, atomic_write


def _mode(p):
    return stat.S_IMODE(os.stat(p).st_mode)


def test_umask_gives_0644(tmp_path):
    old = os.umask(0o022)
    try:
        with atomic_write(tmp_path / "a.csv") as f:
            f.write("x\n")
        with atomic_path(tmp_path / "b.png") as tmp:
            open(tmp, "wb").write(b"\x89PNG")
    finally:
        os.umask(old)
    assert _mode(tmp_path / "a.csv") == 0o644
    assert _mode(tmp_path / "b.png") == 0o644
    assert sorted(os.listdir(tmp_path)) == ["a.csv", "b.png"]


def test_existing_mode_kept_and_symlink_written_through(tmp_path):
    real = tmp_path / "real.csv"
    real.write_text("old")
    os.chmod(real, 0o600)
    link = tmp_path / "link.csv"
    link.symlink_to(real)
    with atomic_write(link) as f:
        f.write("new")
    assert link.is_symlink() and real.read_text() == "new"
    assert _mode(real) == 0o600


def test_exception_leaves_target_untouched_and_no_temp(tmp_path):
    target = tmp_path / "t.csv"
    target.write_text("keep")
    with pytest.raises(RuntimeError):
        with atomic_write(target) as f:
            f.write("partial")
            raise RuntimeError("boom")
    assert target.read_text() == "keep"
    assert os.listdir(tmp_path) == ["t.csv"]


def test_stale_temporary_of_a_killed_writer_is_cleaned(tmp_path):
    # a writer killed mid-write (here: a child that creates its temporary and exits
    # without cleaning up) leaves a recognisable file; the next write removes it
    code = ("import os, sys\n"
            "from dynrough import _atomic\n"
            "fd, tmp = _atomic._new_temp(os.path.join(sys.argv[1], 'x.csv'))\n"
            "os.write(fd, b'half'); print(os.path.basename(tmp)); os._exit(9)\n")
    out = subprocess.run([sys.executable, "-c", code, str(tmp_path)], capture_output=True,
                         text=True).stdout.strip()
    assert out.startswith(PREFIX) and (tmp_path / out).exists()
    (tmp_path / ".dynrough-tmp-otherhost-1-ab").write_text("another host's: kept")
    with atomic_write(tmp_path / "x.csv") as f:
        f.write("full")
    assert sorted(os.listdir(tmp_path)) == [".dynrough-tmp-otherhost-1-ab", "x.csv"]


def test_mode_checked(tmp_path):
    with pytest.raises(ValueError, match="mode"):
        with atomic_write(tmp_path / "a", "a"):
            pass


def test_temporary_can_hide_its_extension(tmp_path):
    # a Parquet dataset being written must not show a half-written *.parquet to a reader
    with atomic_path(tmp_path / "part-0.parquet", keep_extension=False) as tmp:
        assert tmp.endswith(".tmp") and not tmp.endswith(".parquet")
        open(tmp, "wb").write(b"PAR1")
    assert os.listdir(tmp_path) == ["part-0.parquet"]

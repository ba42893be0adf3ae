"""Output files that appear complete or not at all.

Every file dynrough writes goes through :func:`atomic_write` (text or bytes written
by Python) or :func:`atomic_path` (a path handed to another writer: pyarrow,
matplotlib). The data goes to a temporary file beside the target, named
``.dynrough-tmp-<host>-<pid>-<random><ext>`` so that it is recognisable; it is
flushed and fsynced, renamed over the target, and the directory is fsynced.

- Permissions: a new file gets ``0666 & ~umask`` (0644 under umask 022), like any
  file the user creates; an existing target keeps its permission bits.
- Symbolic links: writing to a link replaces the file it points to, not the link.
- Interrupted writers: a temporary left by a process of this host that no longer
  runs (SIGKILL, power loss) is removed by the next atomic write into that folder.
"""
import contextlib
import os
import re
import secrets
import socket
import stat

PREFIX = ".dynrough-tmp-"
_HOST = re.sub(r"[^A-Za-z0-9_.]", "_", socket.gethostname())[:40] or "host"
_STALE = re.compile(re.escape(PREFIX) + re.escape(_HOST) + r"-(\d+)-[0-9a-f]+")


def _pid_alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def clean_stale(directory):
    """Remove the temporaries of dead writers of this host in `directory`; returns their
    names. Files of live processes, of other hosts and anything else are left alone."""
    removed = []
    try:
        names = os.listdir(directory)
    except OSError:
        return removed
    for name in names:
        m = _STALE.match(name)
        if m and int(m.group(1)) != os.getpid() and not _pid_alive(int(m.group(1))):
            try:
                os.unlink(os.path.join(directory, name))
                removed.append(name)
            except OSError:
                pass
    return removed


def _target(path):
    from ._validate import path as _path

    path = _path(path, "path")
    if not path:
        raise ValueError("path is empty: give the file to write")
    if isinstance(path, bytes):
        path = os.fsdecode(path)
    # through symbolic links: replace the file the link points to
    return os.path.realpath(path) if os.path.islink(path) else os.path.abspath(path)


def _fsync_dir(directory):
    try:
        fd = os.open(directory, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _new_temp(target, keep_extension=True):
    directory = os.path.dirname(target)
    clean_stale(directory)
    ext = os.path.splitext(target)[1] if keep_extension else ".tmp"
    mode = 0o666
    try:
        mode = stat.S_IMODE(os.stat(target).st_mode)
        keep = True
    except OSError:
        keep = False
    for _ in range(100):
        tmp = os.path.join(directory, f"{PREFIX}{_HOST}-{os.getpid()}-{secrets.token_hex(6)}{ext}")
        try:
            fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)  # umask applies
        except FileExistsError:
            continue
        except OSError as exc:     # name the user's path, not the temporary's
            raise _about(exc, target) from None
        if keep:
            os.fchmod(fd, mode)
        return fd, tmp
    raise FileExistsError(f"could not create a temporary file in {directory}")


def _about(exc, target):
    """`exc` (an OSError about a temporary) re-made about the target path."""
    return type(exc)(exc.errno, exc.strerror, target)


def _commit(tmp, target):
    try:
        os.replace(tmp, target)
    except OSError as exc:
        raise _about(exc, target) from None
    _fsync_dir(os.path.dirname(target))


@contextlib.contextmanager
def atomic_write(path, mode="w", *, encoding="utf-8", newline=""):
    """Open `path` for writing, atomically (see the module docstring).

    Parameters
    ----------
    path : str or path-like
        The file to create or replace.
    mode : {'w', 'wb'}
        Text (UTF-8, newlines as written) or binary.

    Yields
    ------
    file object
        Write to it inside the ``with`` block; on a clean exit the file replaces
        `path`, on an exception (KeyboardInterrupt included) nothing is left behind.

    Examples
    --------
    >>> import os, tempfile
    >>> from dynrough._atomic import atomic_write
    >>> path = os.path.join(tempfile.mkdtemp(), "out.csv")
    >>> with atomic_write(path) as f:
    ...     _ = f.write("x_m\\n0\\n")
    >>> open(path).read()
    'x_m\\n0\\n'
    """
    if mode not in ("w", "wb"):
        raise ValueError(f"mode must be 'w' or 'wb', got {mode!r}")
    target = _target(path)
    fd, tmp = _new_temp(target)
    try:
        if mode == "w":
            f = os.fdopen(fd, "w", encoding=encoding, newline=newline)
        else:
            f = os.fdopen(fd, "wb")
        with f:
            yield f
            f.flush()
            os.fsync(f.fileno())
        _commit(tmp, target)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


@contextlib.contextmanager
def atomic_path(path, *, keep_extension=True):
    """A temporary path (same folder, and the extension of `path` unless `keep_extension` is
    False: then ``.tmp``, so that a reader globbing ``*.parquet`` never sees it) for a writer
    that takes a file name (pyarrow, matplotlib's savefig, which reads the format from the
    extension); renamed over `path` on a clean exit.

    Examples
    --------
    >>> import os, tempfile
    >>> from dynrough._atomic import atomic_path
    >>> path = os.path.join(tempfile.mkdtemp(), "a.txt")
    >>> with atomic_path(path) as tmp:
    ...     _ = open(tmp, "w").write("done")
    >>> open(path).read()
    'done'
    """
    target = _target(path)
    fd, tmp = _new_temp(target, keep_extension)
    os.close(fd)
    try:
        yield tmp
        fd = os.open(tmp, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
        _commit(tmp, target)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise

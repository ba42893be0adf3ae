"""Network surveys: a batch of profile files on Dask, results as Parquet datasets.

A road agency surveys ~1e5 lane-km a year in thousands of files. :func:`run` takes
a folder, a glob or a catalogue table of those files, computes the chosen tasks
for every file, and writes three Parquet datasets (pyarrow) under one output folder,
readable with pandas, Dask or DuckDB::

    OUT/segments/<road>/<group>-<version>.parquet   per segment or window results
    OUT/files/<road>/<group>-<version>.parquet      one row per wheel path read
    OUT/errors/<road>/<group>-<version>.parquet     what went wrong, file and line

The layer is thin: each task is a plain function of (file, settings) -> small tables
(:func:`compute_unit`), run for a few consecutive files of one road at a time (a
:class:`Group` of about `task_size` bytes, so that a task outweighs its fixed costs),
that calls the public dynrough API -- :func:`dynrough.iri`,
:func:`dynrough.mri` (the mean of the two wheel paths' IRI), :func:`dynrough.iso8608_class`,
:func:`dynrough.fit_psd`, :func:`dynrough.dynamic_roughness` -- and Dask schedules,
retries and shows progress: the local threaded scheduler by default (the C kernels
release the GIL), a ``distributed.LocalCluster`` for ``workers=N``, or any existing
cluster (``scheduler="tcp://host:8786"`` or a ``distributed.Client``).

Tasks (``tasks=``)
------------------
``iri``      IRI per `segment` (ASTM E1926, one continuous run per wheel path, the last
             shorter segment included) [m/km].
``mri``      MRI per segment: the mean of the IRI of the file's two wheel paths (those
             named left and right, or the only two), as :func:`dynrough.mri`.
``grade``    ISO 8608 class per `window` (default 1 km): Gd(0.1) of the w = 2 fit and
             the free-slope fit.
``fit``      the two-slope law (paper eq. 1, n0 = 1 cycle/m) fitted per window.
``dynamic``  dynamic load coefficient and dynamic-roughness statistics per window for
             every vehicle x pavement x speed (two-way coupled infinite beam, with the
             one-way values beside it): :func:`dynrough.dynamic_roughness` runs from one
             settle distance (the vehicle's settle time x speed, ``settle_s``) before the
             window to the few samples after it by which its outputs lag the road, and
             :meth:`~dynrough.DynamicRoughness.summary` leaves both out, so that the
             statistics are the window's own; at the record's start, where there is no
             run-in, the first window is summarised after the start-up transient, and at
             its end the last window less the lag.

Windows start at the first sample and hold ``round(window/dx)`` samples; a remainder
shorter than half a window is added to the last window, a longer one is a window of
its own.

Provenance, resuming and errors
-------------------------------
Every row carries the file (absolute path) and its SHA-256, the catalogue fields (road,
lane, direction, date, wheel path), the channel, the stations (``start_m``, ``end_m``),
the settings (their hash and JSON), the dynrough and FFTW versions, and ``result_id``
(the output file's name). A result's name is a hash of its files' content, their
catalogue rows and the settings: a re-run skips every group whose result exists, so a
batch killed midway finishes only the rest, and a changed file or setting replaces the
old result. Each table file is written atomically
(complete or absent) and the ``files`` table last, as the commit marker;
:func:`read_table` shows only committed results. A file that cannot be read, or a task
that fails on it, becomes a row of ``errors`` (file, line, message) and the batch goes on.
A file the importer refuses partway (a bad line deep in a file read in chunks) gives its
``errors`` row (the line is the importer's) and no ``segments`` rows, not even for the
chunks before the bad line: a file's results are all or nothing, so that a table never
mixes complete files with a truncated one.

Needs the optional dependencies ``pip install 'dynrough[survey]'`` (dask[distributed],
pyarrow); :func:`read_table` also needs pandas.
"""
import contextlib
import dataclasses
import errno
import glob
import hashlib
import importlib
import inspect
import itertools
import json
import math
import os
import re
import stat
import sys
import time
from dataclasses import dataclass

import numpy as np

from . import _limits
from ._validate import flag, integer, positive, show
from ._validate import path as _path

__all__ = ["TASKS", "Entry", "Unit", "Group", "Settings", "BatchResult", "catalogue",
           "settings", "compute_unit", "run_group", "run", "read_table", "synthetic_network",
           "add_cli"]

#: Task names accepted by ``tasks=`` (``dlc`` is an alias of ``dynamic``).
TASKS = ("iri", "mri", "grade", "fit", "dynamic")
_ALIASES = {"dlc": "dynamic"}
#: Output tables (sub-folders of the dataset).
TABLES = ("segments", "files", "errors")
#: Profile file suffixes picked up from a folder or a glob.
SUFFIXES = (".csv", ".txt", ".erd")
#: Bumped when a table's columns change (part of the settings hash: old results recompute).
SCHEMA_VERSION = 1
INSTALL_HINT = "pip install 'dynrough[survey]'"
#: Bytes per output row while a file's tables are built: measured on a 1e5-row IRI table
#: 0.73 kB of Python lists (tracemalloc peak / rows) and 0.63 kB of Arrow buffers
#: (Table.nbytes / rows; the settings JSON repeated in each row is most of it), CPython
#: 3.11, pyarrow 26; 2 kB keeps a margin.
ROW_BYTES = 2048
#: Largest number of files (units) in one batch: the task graph holds ~10 kB a unit.
MAX_UNITS = 10_000_000
#: Default input bytes of one Dask task: ~0.2 s of reading, IRI and MRI (40 MiB/s of
#: profile files measured on one thread with the C tokenizer) against ~11 ms of fixed
#: costs a task (two atomic Parquet writes, each fsyncing file and folder, 3.3 ms
#: measured on this machine's ext4; Dask's scheduling, 4.3 ms a no-op task measured on a
#: loaded 1-worker LocalCluster). Chosen by measurement (`benchmarks/bench_survey.py
#: --task-size`): one IRI+MRI batch of 504 files of 1 km at 0.25 m (80 MiB), medians of
#: 5, 7 and 5 interleaved rounds in three runs, 2-core machine shared with other work
#: (load average 0.7-2.9). Threaded scheduler (the default), 1 thread: 2.18/2.13/2.26 s
#: at 2 MiB (46 tasks), 1.98/2.14/2.19 s at 4 MiB (23), 1.96/2.03/1.99 s at 8 MiB (13),
#: 1.99/1.96/2.19 s at 16 MiB (8); 2 threads: 2.10/2.45/2.47, 2.07/2.15/2.29,
#: 2.01/2.08/2.21, 1.96/2.10/2.20 s. 8 MiB is 1-9 % faster than 4 MiB in all six series;
#: 16 MiB gains nothing more. A LocalCluster of 2 workers (third run): 1.47, 1.22, 1.28,
#: 1.38 s: 8 and 16 MiB are 5 % and 13 % over 4 MiB there, the tail of 13 and 8 tasks on
#: 2 workers, a cost that shrinks as a batch grows (a real survey has thousands of
#: tasks); 16 MiB would also lose twice the work to a killed task. A
#: task's memory does not grow with its size beyond its result rows (files are read in
#: chunks).
TASK_SIZE = 8 * 2 ** 20
#: Default samples of one chunk read from a file (8 MiB a wheel path): a task holds one
#: chunk, the analysis windows and their run-ins, never the whole file.
CHUNKSIZE = 2 ** 20

_VEHICLES = {"golden": "golden", "car": "passenger_car", "truck": "truck"}
_PAVEMENTS = {"concrete": "concrete", "asphalt": "asphalt"}
_LINE = re.compile(r"^,\s*line (\d+)")
_LINE_ANY = re.compile(r"\bline (\d+)\b")
_QUOTED = re.compile(r"'([^']{1,200})'")


def _need(module):
    """Import an optional dependency, or one actionable line."""
    try:
        return importlib.import_module(module)
    except ImportError:
        top = module.split(".")[0]
        pkg = {"distributed": "dask[distributed]", "dask": "dask[distributed]"}.get(top, top)
        raise ImportError(f"dynrough.survey needs {pkg}: {INSTALL_HINT}") from None


# ---------------------------------------------------------------- catalogue

@dataclass(frozen=True)
class Entry:
    """One catalogue row: a wheel path (or all channels) of one file.

    Attributes
    ----------
    path : str
        Absolute path of the profile file.
    road, lane, direction, date : str or None
        As the catalogue gives them (None from a folder or a glob).
    wheel_path : str or None
        Name of the wheel path ('left', 'right', ...); None: the channel's own name.
    channel : int, str or None
        The file's elevation channel, 0-based, or its name (a CSV column, an ERD
        SHORTNAM); None: every channel of the file.
    """

    path: str
    road: object = None
    lane: object = None
    direction: object = None
    date: object = None
    wheel_path: object = None
    channel: object = None

    def meta(self):
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}


@dataclass(frozen=True)
class Unit:
    """The work of one task: one file and the catalogue rows that refer to it.

    Attributes
    ----------
    path : str
        Absolute path of the file.
    entries : tuple of Entry
    """

    path: str
    entries: tuple

    @property
    def key(self):
        """16 hex digits identifying the file (its absolute path)."""
        return hashlib.sha256(self.path.encode("utf-8", "surrogateescape")).hexdigest()[:16]

    @property
    def road(self):
        return self.entries[0].road

    @property
    def partition(self):
        """The folder of this unit's results inside each table: the road, made safe."""
        return _partition(self.road)


def _partition(road):
    if road is None:
        return "no-road"
    slug = re.sub(r"[^A-Za-z0-9_.=-]+", "_", str(road)).strip("._") or "road"
    if slug != str(road):     # keep distinct roads apart after the substitution
        slug = f"{slug[:60]}-{hashlib.sha256(str(road).encode()).hexdigest()[:6]}"
    return slug


_COLUMN_ALIASES = {"path": "path", "file": "path", "filename": "path", "road": "road",
                   "lane": "lane", "direction": "direction", "dir": "direction", "date": "date",
                   "wheel_path": "wheel_path", "wheelpath": "wheel_path", "wheel path": "wheel_path",
                   "track": "wheel_path", "channel": "channel", "column": "channel"}


def _cell(v):
    if v is None:
        return None
    if isinstance(v, float) and math.isnan(v):
        return None
    if hasattr(v, "isoformat"):
        v = v.isoformat()
    if isinstance(v, (bool, np.bool_)):
        return str(v)
    if isinstance(v, (np.integer,)):
        v = int(v)
    if isinstance(v, float) and v.is_integer():
        v = int(v)
    s = str(v).strip()
    return s or None


def _channel(v, where):
    v = _cell(v)
    if v is None:
        return None
    if re.fullmatch(r"[+-]?\d+", v):
        c = int(v)
        if c < 0:
            raise ValueError(f"{where}: channel must be >= 0 (0-based) or a channel name, got {c}")
        return c
    return v


def _entries_from_records(records, base, where):
    out = []
    for i, rec in enumerate(records):
        row = {}
        for k, v in rec.items():
            key = _COLUMN_ALIASES.get(str(k).strip().lower())
            if key is not None:
                row[key] = v
        here = f"{where}, row {i + 1}"
        path = _cell(row.get("path"))
        if path is None:
            raise ValueError(f"{here}: no path (the catalogue needs a 'path' column naming "
                             f"each profile file)")
        path = os.path.abspath(os.path.join(base, os.path.expanduser(path)))
        out.append(Entry(path=path, road=_cell(row.get("road")), lane=_cell(row.get("lane")),
                         direction=_cell(row.get("direction")), date=_cell(row.get("date")),
                         wheel_path=_cell(row.get("wheel_path")),
                         channel=_channel(row.get("channel"), here)))
    return out


def _read_catalogue_table(path):
    if path.lower().endswith(".parquet"):
        pq = _need("pyarrow.parquet")
        return pq.read_table(path).to_pylist()
    import csv
    # a catalogue row of ~100 bytes becomes a dict of ~1 kB
    _limits.check(f"the catalogue {path}", arg="source", memory=10.0 * os.path.getsize(path))
    with open(path, newline="", encoding="utf-8-sig") as f:
        lines = [ln for ln in f if ln.strip() and not ln.lstrip().startswith("#")]
    if not lines:
        raise ValueError(f"source: the catalogue {path} is empty")
    delim = ";" if ";" in lines[0] and "," not in lines[0] else \
        "\t" if "\t" in lines[0] else ","
    return list(csv.DictReader(lines, delimiter=delim))


def _is_catalogue_csv(path):
    """A CSV whose header names a path/file column is a catalogue, not a profile."""
    try:
        with open(path, encoding="utf-8-sig", errors="replace") as f:
            for _ in range(50):
                line = f.readline()
                if not line:
                    return False
                s = line.strip()
                if s and not s.startswith("#"):
                    cols = [c.strip().strip('"').lower() for c in re.split(r"[,;\t]", s)]
                    return "path" in cols or "file" in cols or "filename" in cols
    except OSError:
        return False
    return False


def _profile_files(paths):
    """Profile files among `paths`, sorted; hidden files and catalogue tables left out."""
    return sorted(os.path.abspath(p) for p in paths
                  if os.path.isfile(p) and p.lower().endswith(SUFFIXES)
                  and not os.path.basename(p).startswith(".")
                  and not (p.lower().endswith(".csv") and _is_catalogue_csv(p)))


def catalogue(source):
    """The files of a survey and what they are, as a list of :class:`Entry`.

    Parameters
    ----------
    source : str, path-like, sequence or table
        A folder (every ``.csv``/``.txt``/``.erd`` file below it, hidden files left
        out), a glob (``"survey/**/*.erd"``), a single profile file, a catalogue
        table (``.csv`` with a ``path`` column, or ``.parquet``; relative paths are
        relative to the table's folder), a pandas DataFrame or a sequence of dicts
        with the catalogue's columns, or a sequence of file paths.

        Catalogue columns: ``path`` (required; alias ``file``), ``road``, ``lane``,
        ``direction``, ``date``, ``wheel_path`` (alias ``track``), ``channel``
        (0-based index or channel/column name; alias ``column``). A row without a
        channel stands for every channel of its file.

    Returns
    -------
    list of Entry
        In the catalogue's order (folders and globs: sorted by path).

    Raises
    ------
    ValueError
        `source` names nothing, matches no profile file, or a row has no path.

    Examples
    --------
    >>> import os, tempfile, dynrough as dr
    >>> folder = tempfile.mkdtemp()
    >>> cat = dr.survey.synthetic_network(folder, roads=1, lanes=1, directions=("N",),
    ...                                   sections=2, length=200.0, broken=())
    >>> entries = dr.survey.catalogue(cat)
    >>> len(entries), entries[0].road, entries[0].wheel_path, entries[0].channel
    (4, 'R1', 'left', 0)
    """
    if hasattr(source, "to_dict") and hasattr(source, "columns"):      # a pandas DataFrame
        return _entries_from_records(source.to_dict("records"), os.getcwd(), "source")
    if isinstance(source, (list, tuple)):
        if not source:
            raise ValueError("source: the sequence is empty")
        if all(isinstance(s, dict) for s in source):
            return _entries_from_records(source, os.getcwd(), "source")
        if all(isinstance(s, Entry) for s in source):
            return list(source)
        if all(isinstance(s, (str, os.PathLike)) for s in source):
            return [Entry(path=os.path.abspath(os.fspath(s))) for s in source]
        raise ValueError("source: a sequence must hold file paths, dicts (catalogue rows) or "
                         "Entry objects")
    if not isinstance(source, (str, os.PathLike)):
        raise ValueError(f"source must be a folder, a glob, a catalogue table or a file, got "
                         f"{type(source).__name__}")
    src = os.path.expanduser(os.fspath(source))
    if os.path.isdir(src):
        found = []
        for root, dirs, files in os.walk(src):
            dirs[:] = sorted(d for d in dirs if not d.startswith("."))
            found += [os.path.join(root, f) for f in files]
        paths = _profile_files(found)
        if not paths:
            raise ValueError(f"source: no profile files ({', '.join(SUFFIXES)}) in the folder "
                             f"{src}")
        return [Entry(path=p) for p in paths]
    if os.path.isfile(src):
        if src.lower().endswith(".parquet") or (src.lower().endswith((".csv", ".tsv"))
                                                 and _is_catalogue_csv(src)):
            rows = _read_catalogue_table(src)
            entries = _entries_from_records(rows, os.path.dirname(os.path.abspath(src)), src)
            if not entries:
                raise ValueError(f"source: the catalogue {src} has no rows")
            return entries
        return [Entry(path=os.path.abspath(src))]
    if glob.has_magic(src):
        paths = _profile_files(glob.glob(src, recursive=True))
        if not paths:
            raise ValueError(f"source: the glob {src!r} matches no profile file "
                             f"({', '.join(SUFFIXES)})")
        return [Entry(path=p) for p in paths]
    raise ValueError(f"source: {src!r} is not a folder, a glob or a file")


def _units(entries):
    """Group catalogue rows by file, in the order of first appearance."""
    by_path = {}
    for e in entries:
        by_path.setdefault(e.path, []).append(e)
    return [Unit(path=p, entries=tuple(es)) for p, es in by_path.items()]


# ---------------------------------------------------------------- settings

def _named(obj, presets, cls, what):
    """(name, object) from a preset name or an instance."""
    from .pavement import Pavement
    from .vehicle import QuarterCar

    klass = {"QuarterCar": QuarterCar, "Pavement": Pavement}[cls]
    if isinstance(obj, str):
        key = obj.strip().lower()
        if key not in presets:
            raise ValueError(f"{what} must be one of {', '.join(presets)} or a dynrough.{cls}, "
                             f"got {obj!r}")
        return key, getattr(klass, presets[key])()
    if isinstance(obj, tuple) and len(obj) == 2 and isinstance(obj[0], str) \
            and isinstance(obj[1], klass):
        return obj
    if isinstance(obj, klass):
        params = dataclasses.astuple(obj)
        return "custom-" + hashlib.sha256(repr(params).encode()).hexdigest()[:8], obj
    raise ValueError(f"{what} must be one of {', '.join(presets)}, a dynrough.{cls} or a "
                     f"(name, {cls}) pair, got {type(obj).__name__}")


def _as_tuple(x, name="settings"):
    if x is None:
        return ()
    if isinstance(x, (str, bytes)) or not hasattr(x, "__iter__"):
        return (x,)
    if (isinstance(x, np.ndarray) and x.ndim != 1) or (hasattr(x, "__len__") and len(x) > 1000):
        raise ValueError(f"{name} must be a value or a short sequence of values, got "
                         f"{show(x)}")
    return tuple(x)


@dataclass(frozen=True)
class Settings:
    """What a batch computes (see :func:`settings`); hashable into result names."""

    tasks: tuple
    segment: float
    window: float
    vehicles: tuple
    pavements: tuple
    speeds: tuple
    read: tuple
    chunksize: int = 2 ** 20

    def as_dict(self):
        """The settings as plain JSON-able values (vehicles and pavements by parameters)."""
        from . import __version__, fftw_version

        return {"schema": SCHEMA_VERSION, "dynrough": __version__, "fftw": fftw_version(),
                "tasks": list(self.tasks), "segment_m": self.segment, "window_m": self.window,
                "vehicles": {n: dataclasses.asdict(c) for n, c in self.vehicles}
                if "dynamic" in self.tasks else {},
                "pavements": {n: dataclasses.asdict(p) for n, p in self.pavements}
                if "dynamic" in self.tasks else {},
                "speeds_m_s": list(self.speeds) if "dynamic" in self.tasks else [],
                "read": dict(self.read)}

    @property
    def json(self):
        return json.dumps(self.as_dict(), sort_keys=True, separators=(",", ":"))

    @property
    def hash(self):
        """16 hex digits of the settings (their JSON, versions included)."""
        return hashlib.sha256(self.json.encode()).hexdigest()[:16]


_READ_OPTIONS = ("units", "station_units", "dx", "resample", "fill_gaps", "format")


def settings(*, tasks=("iri",), segment=100.0, window=1000.0, vehicles=("truck",),
             pavements=("asphalt",), speeds=(20.0,), read_options=None, chunksize=CHUNKSIZE):
    """The settings of a batch, validated (see :func:`run` for the meaning of each).

    Returns
    -------
    Settings

    Examples
    --------
    >>> import dynrough as dr
    >>> s = dr.survey.settings(tasks="iri,grade", segment=100.0)
    >>> s.tasks, s.segment, len(s.hash)
    (('iri', 'grade'), 100.0, 16)
    """
    if isinstance(tasks, str):
        tasks = [t for t in re.split(r"[,\s]+", tasks) if t]
    names = []
    for t in _as_tuple(tasks, "tasks"):
        key = _ALIASES.get(str(t).strip().lower(), str(t).strip().lower())
        if key not in TASKS:
            raise ValueError(f"tasks: unknown task {t!r}; accepted: {', '.join(TASKS)} "
                             f"(dlc = dynamic)")
        if key not in names:
            names.append(key)
    if not names:
        raise ValueError(f"tasks must name at least one of {', '.join(TASKS)}")
    names = tuple(t for t in TASKS if t in names)           # a canonical order
    seg = positive(segment, "segment", "m")
    win = positive(window, "window", "m")
    veh = tuple(_named(v, _VEHICLES, "QuarterCar", "vehicles")
                for v in _as_tuple(vehicles, "vehicles"))
    pav = tuple(_named(p, _PAVEMENTS, "Pavement", "pavements")
                for p in _as_tuple(pavements, "pavements"))
    spd = tuple(positive(v, "speeds", "m/s") for v in _as_tuple(speeds, "speeds"))
    if "dynamic" in names and not (veh and pav and spd):
        raise ValueError("the dynamic task needs at least one vehicle, pavement and speed "
                         "(vehicles=, pavements=, speeds=)")
    for what, items in (("vehicles", veh), ("pavements", pav)):
        seen = [n for n, _ in items]
        if len(set(seen)) != len(seen):
            raise ValueError(f"{what}: names must be distinct, got {', '.join(seen)}")
    if len(set(spd)) != len(spd):
        raise ValueError(f"speeds must be distinct, got {spd}")
    if read_options is not None and not isinstance(read_options, dict):
        raise TypeError(f"read_options must be a dict of read_profiles options, got "
                        f"{show(read_options)}")
    read = dict(read_options or {})
    for k in read:
        if k not in _READ_OPTIONS:
            raise ValueError(f"read_options: unknown option {k!r}; accepted: "
                             f"{', '.join(_READ_OPTIONS)}")
    read = tuple(sorted((k, v) for k, v in read.items() if v is not None))
    chunksize = integer(chunksize, "chunksize", lo=2, hi=2 ** 40)
    return Settings(tasks=names, segment=seg, window=win, vehicles=veh, pavements=pav,
                    speeds=spd, read=read, chunksize=chunksize)


# ---------------------------------------------------------------- tables

def _schemas():
    pa = _need("pyarrow")
    s, f64, i64, i32 = pa.string(), pa.float64(), pa.int64(), pa.int32()
    prov = [("file", s), ("file_sha256", s), ("road", s), ("lane", s), ("direction", s),
            ("date", s), ("wheel_path", s), ("channel", i32), ("channel_name", s)]
    tail = [("settings_hash", s), ("settings", s), ("dynrough_version", s),
            ("fftw_version", s), ("result_id", s)]
    seg = prov + [
        ("task", s), ("start_m", f64), ("end_m", f64),
        ("iri_m_per_km", f64), ("iri_left_m_per_km", f64), ("iri_right_m_per_km", f64),
        ("iso_class", s), ("gd_01_m3", f64), ("grade_r2", f64), ("free_w", f64),
        ("free_gd_01_m3", f64),
        ("gq_n0_m3", f64), ("n0_cycles_per_m", f64), ("w1", f64), ("w2", f64),
        ("fit_r2", f64), ("fit_bands", i32),
        ("vehicle", s), ("pavement", s), ("speed_m_s", f64), ("coupling", s),
        ("dlc_one_way", f64), ("dlc_two_way", f64), ("rms_z0_m", f64), ("rms_zd_m", f64),
        ("rms_zr_one_way_m", f64), ("rms_zr_two_way_m", f64), ("mean_zr_m", f64),
        ("max_abs_zr_m", f64), ("iri_z0_m_per_km", f64), ("iri_zd_m_per_km", f64),
        ("n_lift_off", i64), ("settle_s", f64)] + tail
    files = prov + [("status", s), ("samples", i64), ("dx_m", f64), ("x0_m", f64),
                    ("length_m", f64), ("tasks", s), ("segment_rows", i64),
                    ("error_rows", i64)] + tail
    errors = prov + [("task", s), ("start_m", f64), ("end_m", f64), ("vehicle", s),
                     ("pavement", s), ("speed_m_s", f64), ("line", i64), ("message", s),
                     ("error_type", s)] + tail
    return {"segments": pa.schema(seg), "files": pa.schema(files), "errors": pa.schema(errors)}


class _Table:
    """Columns of one output table, filled block by block (each block: n rows, constant
    provenance), then made into a pyarrow Table with the fixed schema."""

    def __init__(self, schema):
        self.schema = schema
        self.cols = {name: [] for name in schema.names}
        self.n = 0

    def add(self, n, const, **cols):
        if n == 0:
            return
        for name in self.schema.names:
            if name in cols:
                v = cols[name]
                v = v.tolist() if isinstance(v, np.ndarray) else list(v)
                if len(v) != n:
                    raise RuntimeError(f"column {name}: {len(v)} values for {n} rows")
                self.cols[name].extend(v)
            else:
                self.cols[name].extend([const.get(name)] * n)
        self.n += n

    def extend(self, other):
        """Append the rows of another table of the same schema."""
        for name in self.schema.names:
            self.cols[name].extend(other.cols[name])
        self.n += other.n

    def table(self):
        pa = _need("pyarrow")
        return pa.Table.from_pydict(self.cols, schema=self.schema)


def _sha256(path):
    if not stat.S_ISREG(os.stat(path).st_mode):     # a pipe named in a catalogue would block
        raise OSError(errno.EINVAL, "not a regular file (a folder, device or pipe)", path)
    h = hashlib.sha256()
    with open(path, "rb") as f:
        while True:
            b = f.read(1 << 20)
            if not b:
                break
            h.update(b)
    return h.hexdigest()


def _version(unit, sha, settings_hash):
    """16 hex digits of one file's result: its content, its catalogue rows, the settings."""
    meta = json.dumps([e.meta() for e in unit.entries], sort_keys=True, default=str)
    return hashlib.sha256(f"{sha}\n{settings_hash}\n{meta}".encode(
        "utf-8", "surrogateescape")).hexdigest()[:16]


def _file_line(exc):
    """The file line an exception says it is about: its ``line`` attribute
    (:class:`dynrough.io.ProfileFileError` has one) when that is a line number (an int
    >= 1), else None."""
    line = getattr(exc, "line", None)
    if isinstance(line, (int, np.integer)) and not isinstance(line, (bool, np.bool_)) \
            and line >= 1:
        return int(line)
    return None


def _error_line(path, message):
    """The file line an importer's message names (``path, line N: ...``); otherwise the
    first line (within the first MiB) holding a value the message quotes, 1 for a file
    without content, else None. Only for exceptions that do not carry their line
    (:func:`_file_line`)."""
    rest = message[len(path):] if message.startswith(path) else None
    m = _LINE.match(rest) if rest is not None else _LINE_ANY.search(message)
    if m:
        return int(m.group(1))
    try:
        with open(path, "rb") as f:
            head = f.read(1 << 20)
    except OSError:
        return None
    if not head.strip():
        return 1
    tokens = [t for t in _QUOTED.findall(message) if t != path and len(t) >= 1]
    if tokens:
        lines = head.decode("utf-8", "replace").splitlines()
        for tok in tokens:
            for i, ln in enumerate(lines, start=1):
                if tok in ln:
                    return i
    return None


def _short_message(path, message):
    """The importer's sentence without the leading 'path, line N: ' (both are columns)."""
    if message.startswith(path):
        rest = message[len(path):]
        m = re.match(r"^(,\s*line \d+)?:\s*", rest)
        if m:
            return rest[m.end():]
    return message


# ---------------------------------------------------------------- the work of one file

class _Channel:
    """One wheel path of a file: its profile and its labels."""

    def __init__(self, index, name, wheel_path, entry, profile):
        self.index, self.name, self.wheel_path, self.entry = index, name, wheel_path, entry
        self.profile = profile


def _channel_name(profile, index):
    name = profile.name or ""
    return name.split(":", 1)[1] if ":" in name else (name or f"channel {index}")


def _resolve_channels(unit, profiles):
    """The catalogue rows of a unit matched to the channels of its file (`profiles`, one
    per channel): a list of :class:`_Channel`."""
    names = [_channel_name(p, i) for i, p in enumerate(profiles)]
    out = []
    for e in unit.entries:
        if e.channel is None:
            idx = list(range(len(profiles)))
            if e.wheel_path is not None and len(idx) > 1:
                raise ValueError(f"{unit.path}: the catalogue names wheel path "
                                 f"{e.wheel_path!r} but no channel, and the file has "
                                 f"{len(idx)} channels ({', '.join(names)}): give the channel")
        elif isinstance(e.channel, int):
            if e.channel >= len(profiles):
                raise ValueError(f"{unit.path}: channel {e.channel} requested, the file has "
                                 f"{len(profiles)} (0..{len(profiles) - 1}: "
                                 f"{', '.join(names)})")
            idx = [e.channel]
        else:
            low = [n.lower() for n in names]
            c = e.channel.lower()
            if c not in low:
                raise ValueError(f"{unit.path}: no channel named {e.channel!r}; channels: "
                                 f"{', '.join(names)}")
            idx = [low.index(c)]
        for i in idx:
            wp = e.wheel_path if e.wheel_path is not None else names[i]
            out.append(_Channel(i, names[i], wp, e, profiles[i]))
    seen = set()
    for ch in out:
        if (ch.index, ch.wheel_path) in seen:
            raise ValueError(f"{unit.path}: channel {ch.index} ({ch.name}) is listed twice "
                             f"in the catalogue")
        seen.add((ch.index, ch.wheel_path))
    return out


def _streams(read_profiles):
    """True when the importer reads a file in chunks (``read_profiles(..., chunksize=)``)."""
    try:
        return "chunksize" in inspect.signature(read_profiles).parameters
    except (TypeError, ValueError):
        return False


class _Done:
    """No further chunks (the file was read whole)."""

    def __iter__(self):
        return iter(())

    def close(self):
        pass


def _open_channels(unit, st):
    """(channels, first, chunks): the unit's channels (a list of :class:`_Channel`), the
    file's first chunk (a list, one Profile per channel) and an iterator of the chunks that
    follow, read as they are consumed (`chunksize` samples each), so that no task holds a
    whole file. An importer that does not stream gives the whole file as the first chunk."""
    from . import io

    read = dict(st.read)
    if not _streams(io.read_profiles):
        profiles = io.read_profiles(unit.path, **read)
        return _resolve_channels(unit, profiles), profiles, _Done()
    chunks = io.read_profiles(unit.path, chunksize=st.chunksize, **read)
    try:
        first = next(chunks)
    except BaseException:
        chunks.close()
        raise
    return _resolve_channels(unit, first), first, chunks


def _windows(profile, window, *, n=None, w=None):
    """(start index, stop index) of the analysis windows of a profile (see module doc)."""
    n = profile.z.size if n is None else n
    w = max(2, int(round(window / profile.dx))) if w is None else w
    full, rem = divmod(n, w)
    if full == 0:
        return [(0, n)]
    bounds = [(k * w, (k + 1) * w) for k in range(full)]
    if rem:
        if rem >= w / 2:
            bounds.append((full * w, n))
        else:
            bounds[-1] = (bounds[-1][0], n)
    return bounds


class _Record:
    """What the window stream learnt of a record: samples, dx [m], x0 [m]."""

    def __init__(self):
        self.n, self.dx, self.x0 = 0, None, None


class _Windows:
    """The analysis windows of a record fed in consecutive Profile chunks, with bounded
    memory: :meth:`feed` and :meth:`finish` return ``(i, j, lo, z)`` for each window
    [i, j) (sample indices of the record; the windows of :func:`_windows` on the whole
    record), `z` the samples [lo, hi) with ``lo = max(0, i - m)``, ``hi = min(n, j + m)``,
    ``m = margin_of(dx)`` samples. It holds at most about 1.5 windows + 2 margins + one
    chunk of samples. ``record`` (a :class:`_Record`) tells n, dx and x0 so far."""

    def __init__(self, window, margin_of):
        self.window, self.margin_of = window, margin_of
        self.record = _Record()
        self.buf = np.empty(0)
        self.start = 0       # record index of buf[0]
        self.k = 0           # next full window to emit
        self.w = self.m = None

    def feed(self, chunk):
        rec = self.record
        if self.w is None:
            rec.dx, rec.x0 = chunk.dx, chunk.x0
            self.w = w = max(2, int(round(self.window / chunk.dx)))
            self.m = m = int(self.margin_of(chunk.dx))
            _limits.check(f"analysis windows of {w} samples with run-ins of {m}",
                          arg="window", memory=8.0 * (2 * w + 2 * m), samples=w + 2 * m)
        w, m = self.w, self.m
        self.buf = chunk.z if self.buf.size == 0 else np.concatenate([self.buf, chunk.z])
        rec.n += chunk.z.size
        out = []
        # window k is final once half a window or more follows it (it is not merged with
        # the record's remainder) and its run-out has arrived
        while rec.n >= (self.k + 1) * w + max(-(-w // 2), m):
            i, j = self.k * w, (self.k + 1) * w
            lo = max(0, i - m)
            out.append((i, j, lo, self.buf[lo - self.start:j + m - self.start]))
            self.k += 1
            drop = max(0, self.k * w - m) - self.start
            if drop > 0:
                self.buf, self.start = self.buf[drop:], self.start + drop
        return out

    def finish(self):
        if self.w is None:
            return []
        n, w, m = self.record.n, self.w, self.m
        return [(i, j, max(0, i - m), self.buf[max(0, i - m) - self.start:min(n, j + m)
                                               - self.start])
                for i, j in _windows(None, self.window, n=n, w=w) if i >= self.k * w]


def _window_stream(chunks, window, margin_of, record=None):
    """:class:`_Windows` over an iterable of chunks, as a generator (`record`, if given, is
    filled as the chunks arrive)."""
    win = _Windows(window, margin_of)
    if record is not None:
        win.record = record
    for chunk in chunks:
        yield from win.feed(chunk)
    yield from win.finish()


def _sub(profile, i, j):
    from .profile import Profile

    return Profile(profile.z[i:j], profile.dx, x0=profile.x0 + i * profile.dx,
                   name=profile.name)


def _grade_cols(p):
    from .spectrum import iso8608_class

    g = iso8608_class(p)
    return dict(iso_class=g.cls, gd_01_m3=g.Gd_n0, grade_r2=g.fit.r2, free_w=g.free_fit.w1,
                free_gd_01_m3=g.free_fit.Gq_n0)


def _fit_cols(p):
    from .spectrum import auto_nperseg, fit_psd, psd

    f = fit_psd(psd(p, nperseg=auto_nperseg(p.z.size), detrend="linear"), n0=1.0)
    return dict(gq_n0_m3=f.Gq_n0, n0_cycles_per_m=f.n0, w1=f.w1, w2=f.w2, fit_r2=f.r2,
                fit_bands=f.nbands)


_MARGINS = {}


def _margins(car, pav, v, dx):
    """(run-in, run-out) samples of a window's dynamic run: the distance the vehicle covers
    in its settle time (its start-up transient, which
    :meth:`dynrough.DynamicRoughness.summary` leaves out at the start), and the samples
    the summary leaves out at the end (the outputs' lag behind the road), read off a run
    of a few samples with the same car, pavement, speed and dx."""
    from .profile import Profile
    from .roughness import dynamic_roughness

    key = (dataclasses.astuple(car), dataclasses.astuple(pav), float(v), float(dx))
    if key not in _MARGINS:
        probes = [dynamic_roughness(Profile(np.zeros(8), dx), car, pav, speed=v,
                                    coupling=c) for c in ("two-way", "one-way")]
        lag = max(r.end_samples for r in probes)     # the summary compares both couplings
        run_in = int(math.ceil(probes[0].settle_time * v / dx - 1e-9))
        _MARGINS[key] = (run_in, lag)
    return _MARGINS[key]


def _dynamic_cols(p, car, pav, v, run_in):
    """Dynamic statistics of one window: `p` runs from `run_in` samples before the window
    (fewer at the record's start) to the summary's end lag after it, and the summary leaves
    out the first `run_in` samples (the start-up transient) and the lag: what it covers is
    the window (less the start-up at the record's start)."""
    from .roughness import dynamic_roughness

    res = dynamic_roughness(p, car, pav, speed=v, coupling="two-way")
    try:
        s = res.summary(settle=run_in * p.dx / v)
    except ValueError:      # a window shorter than the transient: summarised whole
        s = res.summary()
    return dict(coupling="two-way", dlc_one_way=s.dlc_one_way, dlc_two_way=s.dlc_two_way,
                rms_z0_m=s.rms_z0, rms_zd_m=s.rms_zd, rms_zr_one_way_m=s.rms_zr_one_way,
                rms_zr_two_way_m=s.rms_zr_two_way, mean_zr_m=s.mean_zr,
                max_abs_zr_m=s.max_abs_zr, iri_z0_m_per_km=s.iri_z0, iri_zd_m_per_km=s.iri_zd,
                n_lift_off=s.n_lift_off, settle_s=s.settle)


class _WindowTasks:
    """The grade, fit and dynamic rows of one wheel path, window by window as its chunks
    are fed (:meth:`feed`, then :meth:`finish`)."""

    def __init__(self, st, const, tabs, error):
        self.st, self.const, self.tabs, self.error = st, const, tabs, error
        self.dyn = "dynamic" in st.tasks
        self.win = _Windows(st.window, self._margin_of)

    def _margin_of(self, dx):
        st = self.st
        out = 0
        if self.dyn:
            for _, car in st.vehicles:
                for _, pav in st.pavements:
                    for v in st.speeds:
                        try:
                            out = max(out, *_margins(car, pav, v, dx))
                        except Exception:   # the same error is each window's errors row
                            pass
        return out

    def feed(self, chunk):
        for w in self.win.feed(chunk):
            self._window(*w)

    def finish(self):
        for w in self.win.finish():
            self._window(*w)

    def _window(self, i, j, lo, z):
        from .profile import Profile

        st, const, tabs, error = self.st, self.const, self.tabs, self.error
        rec = self.win.record
        dx, x0 = rec.dx, rec.x0
        # from the window's first station to the next window's (the record's last station
        # for the last window)
        a, b = x0 + i * dx, x0 + (j - 1 if j == rec.n else j) * dx
        w = Profile(z[i - lo:j - lo], dx, x0=a)
        for task, cols in (("grade", _grade_cols), ("fit", _fit_cols)):
            if task in st.tasks:
                try:
                    tabs["segments"].add(1, const, task=[task], start_m=[a], end_m=[b],
                                         **{k: [v] for k, v in cols(w).items()})
                except Exception as exc:
                    error(const, task, exc, a, b)
        if not self.dyn:
            return
        n_known = lo + z.size            # the record's samples up to this window's run-out
        for vname, car in st.vehicles:
            for pname, pav in st.pavements:
                for v in st.speeds:
                    try:
                        run_in, lag = _margins(car, pav, v, dx)
                        lo2, hi2 = max(0, i - run_in), min(n_known, j + lag)
                        p = Profile(z[lo2 - lo:hi2 - lo], dx, x0=x0 + lo2 * dx)
                        cols = _dynamic_cols(p, car, pav, v, run_in)
                        tabs["segments"].add(
                            1, const, task=["dynamic"], start_m=[a], end_m=[b],
                            vehicle=[vname], pavement=[pname], speed_m_s=[v],
                            **{k: [c] for k, c in cols.items()})
                    except Exception as exc:
                        error(dict(const, vehicle=vname, pavement=pname, speed_m_s=v),
                              "dynamic", exc, a, b)


def _window_tasks(chunks, st, const, tabs, error):
    """The grade, fit and dynamic rows of one wheel path (a Profile, or consecutive Profile
    chunks)."""
    work = _WindowTasks(st, const, tabs, error)
    for chunk in _chunks(chunks):
        work.feed(chunk)
    work.finish()


def _chunks(obj):
    from .profile import Profile, iter_chunks

    return [obj] if isinstance(obj, Profile) else iter_chunks(obj, "profile")


class _ChannelRun:
    """Every task of one wheel path, fed its record (:meth:`feed`, then :meth:`finish`):
    the IRI table, the window tasks' rows, the ``files`` row. ``iri`` and ``grid``
    ((samples, dx, x0)) are what the MRI pairs."""

    def __init__(self, ch, st, const, schemas, error):
        self.ch, self.st, self.const = ch, st, const
        self.tabs = tabs = {k: _Table(schemas[k]) for k in TABLES}    # this path's rows

        def own_error(const, task, exc, start=None, end=None):
            error(const, task, exc, start, end, table=tabs["errors"])

        self.error = own_error
        self.windows = _WindowTasks(st, const, tabs, own_error) \
            if any(t in st.tasks for t in ("grade", "fit", "dynamic")) else None
        self.n, self.dx, self.x0 = 0, None, None
        self.iri = self.grid = None
        self.iri_stream, self.iri_failed = None, False
        self.refused = False

    def _rows(self, n, dx):
        """Refuse, before building them, result rows beyond the limits."""
        st = self.st
        length = n * dx
        nwin = length / st.window + 1
        rows = 2 * (length / st.segment + 1) + nwin * (
            2 + len(st.vehicles) * len(st.pavements) * len(st.speeds))
        _limits.check(f"the result rows of {n} samples ({rows:.3g} rows)",
                      arg="segment" if length / st.segment > nwin else "window",
                      memory=ROW_BYTES * rows, samples=rows)

    def feed(self, chunk):
        if self.refused:
            return
        if self.dx is None:
            self.dx, self.x0 = chunk.dx, chunk.x0
        try:
            self._rows(self.n + chunk.z.size, chunk.dx)
        except ValueError as exc:
            self.error(self.const, "limits", exc)
            self.refused = True
            return
        self.n += chunk.z.size
        if "iri" in self.st.tasks or "mri" in self.st.tasks:
            self._iri(chunk)
        if self.windows is not None:
            self.windows.feed(chunk)

    def _iri(self, chunk):
        from .iri import IRIStream

        if self.iri_failed:
            return
        try:
            if self.iri_stream is None:
                self.iri_stream = IRIStream(chunk.dx, segment=self.st.segment, partial=True,
                                            station=chunk.x0)
            self.iri_stream.update(chunk)
        except Exception as exc:
            self.error(self.const, "iri", exc)
            self.iri_failed = True

    def _iri_finish(self):
        st, const, tabs = self.st, self.const, self.tabs
        if self.iri_stream is None or self.iri_failed:
            return
        try:
            t = self.iri_stream.finish()
        except Exception as exc:
            self.error(const, "iri", exc)
            return
        self.iri = t
        if "iri" in st.tasks:
            tabs["segments"].add(len(t), const, task=["iri"] * len(t), start_m=t.start,
                                 end_m=t.end, iri_m_per_km=t.iri)

    def finish(self):
        if not self.refused:
            if "iri" in self.st.tasks or "mri" in self.st.tasks:
                self._iri_finish()
            if self.windows is not None:
                self.windows.finish()
        self.grid = (self.n, self.dx, self.x0)
        tabs = self.tabs
        status = "ok" if tabs["errors"].n == 0 else "error"
        length = (self.n - 1) * self.dx if self.n else None
        tabs["files"].add(1, self.const, status=[status], samples=[self.n], dx_m=[self.dx],
                          x0_m=[self.x0], length_m=[length], tasks=[",".join(self.st.tasks)],
                          segment_rows=[tabs["segments"].n], error_rows=[tabs["errors"].n])


def _pick_pair(channels):
    """The two wheel paths of the MRI: those named left and right, else the only two."""
    left = [c for c in channels if "left" in str(c.wheel_path).lower()]
    right = [c for c in channels if "right" in str(c.wheel_path).lower()]
    if len(left) == 1 and len(right) == 1 and left[0] is not right[0]:
        return left[0], right[0]
    if len(channels) == 2:
        return channels[0], channels[1]
    names = ", ".join(str(c.wheel_path) for c in channels) or "none"
    raise ValueError(f"the MRI needs the file's two wheel paths (named left and right, or "
                     f"exactly two channels); it has {len(channels)}: {names}")


def compute_unit(unit, st, *, sha256=None, result_id=None):
    """Compute every task of `st` for one file: a plain function of (file, settings).

    Parameters
    ----------
    unit : Unit
        The file and its catalogue rows.
    st : Settings
        From :func:`settings`.
    sha256 : str, optional
        The file's SHA-256 if already known (it is computed otherwise).
    result_id : str, optional
        The ``result_id`` column (the batch's result file); default the file's own.

    Returns
    -------
    dict
        ``{"segments": Table, "files": Table, "errors": Table, "samples": int}``: three
        small ``pyarrow.Table`` with the fixed schemas of the datasets, and the number of
        samples read. Bad input never raises: it becomes rows of ``errors``.

    Examples
    --------
    >>> import tempfile, dynrough as dr
    >>> cat = dr.survey.synthetic_network(tempfile.mkdtemp(), roads=1, lanes=1, sections=1,
    ...                                   length=300.0)
    >>> unit = dr.survey._units(dr.survey.catalogue(cat))[0]
    >>> out = dr.survey.compute_unit(unit, dr.survey.settings(tasks="iri,mri"))
    >>> out["segments"].num_rows, out["errors"].num_rows      # 3 segments x (2 tracks + MRI)
    (9, 0)
    """
    if not isinstance(unit, Unit):
        raise TypeError(f"unit must be a dynrough.survey.Unit, got {type(unit).__name__}")
    if not isinstance(st, Settings):
        raise TypeError(f"st must be a dynrough.survey.Settings (from settings()), got "
                        f"{type(st).__name__}")
    for name, v in (("sha256", sha256), ("result_id", result_id)):
        if v is not None and not isinstance(v, str):
            raise TypeError(f"{name} must be a str or None, got {show(v)}")
    tabs, samples = _compute_unit(unit, st, sha256, result_id)
    return {k: t.table() for k, t in tabs.items()} | {"samples": samples}


def _compute_unit(unit, st, sha256, result_id):
    """compute_unit's work: (the three tables as column lists, samples). A batch task
    joins its files' columns and makes one Arrow table of each kind (one a file cost
    0.6 ms, a fifth of a 1 km file's work)."""
    from . import __version__, fftw_version
    from .iri import iri

    schemas = _schemas()
    tabs = {k: _Table(schemas[k]) for k in TABLES}
    if sha256 is None:
        try:
            sha256 = _sha256(unit.path)
        except OSError:
            sha256 = None
    rid = result_id or f"{unit.key}-{_version(unit, sha256, st.hash)}"
    base = dict(file=unit.path, file_sha256=sha256, settings_hash=st.hash, settings=st.json,
                dynrough_version=__version__, fftw_version=fftw_version(), result_id=rid)

    def prov(entry, ch=None, wheel=None, name=None):
        d = dict(base, road=entry.road, lane=entry.lane, direction=entry.direction,
                 date=entry.date)
        if ch is not None:
            d.update(channel=ch.index, channel_name=ch.name, wheel_path=str(ch.wheel_path))
        if wheel is not None:
            d.update(wheel_path=wheel, channel_name=name)
        return d

    def error(const, task, exc, start=None, end=None, table=None):
        msg = str(exc) or type(exc).__name__
        if isinstance(exc, OSError) and exc.strerror:
            msg = f"cannot read the file: {exc.strerror}"
        line = _file_line(exc)          # the importer's own line number, when it has one
        if line is None and task == "read":
            line = _error_line(unit.path, msg)     # else read off the message or the file
        (table or tabs["errors"]).add(1, const, task=[task], start_m=[start], end_m=[end],
                                      line=[line], message=[_short_message(unit.path, msg)],
                                      error_type=[type(exc).__name__])

    chunks = None
    try:
        channels, first, chunks = _open_channels(unit, st)
        runs = [_ChannelRun(ch, st, prov(ch.entry, ch), schemas, error) for ch in channels]
        for part in itertools.chain([first], chunks):    # one pass feeds every wheel path
            for run in runs:
                run.feed(part[run.ch.index])
        for run in runs:
            run.finish()
    except Exception as exc:            # a bad file: one errors row, the batch goes on
        const = prov(unit.entries[0])   # (what its first chunks gave is dropped)
        error(const, "read", exc)
        tabs["files"].add(1, dict(const, status="error", tasks=",".join(st.tasks),
                                  segment_rows=0, error_rows=1))
        return tabs, 0
    finally:
        if chunks is not None:
            chunks.close()
    for run in runs:
        for k in TABLES:
            tabs[k].extend(run.tabs[k])
    samples = sum(r.n for r in runs)
    iri_of = {(r.ch.index, r.ch.wheel_path): (r.iri, r.grid) for r in runs if r.iri is not None}

    if "mri" in st.tasks:
        const = prov(unit.entries[0])
        try:
            left, right = _pick_pair(channels)
            (tl, gl), (tr, gr) = iri_of[left.index, left.wheel_path], \
                iri_of[right.index, right.wheel_path]
            if gl != gr:
                raise ValueError(f"the MRI needs both wheel paths on one grid; "
                                 f"{left.wheel_path} has {gl[0]} x {gl[1]:g} m from "
                                 f"{gl[2]:g} m, {right.wheel_path} {gr[0]} x {gr[1]:g} m "
                                 f"from {gr[2]:g} m")
            both = f"{left.wheel_path}+{right.wheel_path}"
            tabs["segments"].add(len(tl), prov(unit.entries[0], wheel=both,
                                               name=f"{left.name}+{right.name}"),
                                 task=["mri"] * len(tl), start_m=tl.start, end_m=tl.end,
                                 iri_m_per_km=0.5 * (tl.iri + tr.iri),
                                 iri_left_m_per_km=tl.iri, iri_right_m_per_km=tr.iri)
        except KeyError:
            error(const, "mri", ValueError("the MRI needs the IRI of both wheel paths, and "
                                           "one of them failed (see its iri error)"))
        except Exception as exc:
            error(const, "mri", exc)
    return tabs, samples


def _write(table, path):
    from ._atomic import atomic_path

    pq = _need("pyarrow.parquet")
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with atomic_path(path, keep_extension=False) as tmp:   # never a *.parquet half-written
        pq.write_table(table, tmp)


@dataclass(frozen=True)
class Group:
    """The files one Dask task computes: consecutive files of one road, about
    `task_size` bytes of input in all (one file if it is larger), so that a task is
    long against its fixed costs (scheduling, two atomic Parquet writes with fsync).

    Attributes
    ----------
    partition : str
        The road's folder in each table.
    units : tuple of Unit
    """

    partition: str
    units: tuple

    @property
    def key(self):
        """16 hex digits naming the group (its road and files)."""
        text = "\n".join([self.partition] + [u.key for u in self.units])
        return hashlib.sha256(text.encode()).hexdigest()[:16]


def _groups(units, task_size):
    """Files into groups: by road, in path order, cut when `task_size` bytes are reached.
    The cut depends on the files alone (not on the workers), so a re-run on any cluster
    finds the same groups."""
    by_part = {}
    for u in units:
        by_part.setdefault(u.partition, []).append(u)
    out = []
    for part in sorted(by_part):
        cur, size = [], 0
        for u in sorted(by_part[part], key=lambda u: u.path):
            try:
                n = os.stat(u.path).st_size
            except OSError:
                n = 0
            if cur and size + n > task_size:
                out.append(Group(part, tuple(cur)))
                cur, size = [], 0
            cur.append(u)
            size += n
        if cur:
            out.append(Group(part, tuple(cur)))
    return out


def _group_name(group, shas, st):
    text = "\n".join(_version(u, sha, st.hash) for u, sha in zip(group.units, shas))
    return f"{group.key}-{hashlib.sha256(text.encode()).hexdigest()[:16]}"


def run_group(group, st, out, existing=()):
    """One task of a batch: skip the group if its result exists, else compute each file
    (:func:`compute_unit`) and write the group's tables atomically, ``files`` last.

    Parameters
    ----------
    group : Group
    st : Settings
    out : str
        The dataset folder.
    existing : sequence of str
        Paths (relative to `out`) of earlier results of this group, removed once the new
        result is complete.

    Returns
    -------
    dict
        ``status`` ('computed' or 'skipped'), ``result_id``, ``files``, ``samples``,
        ``error_rows``, ``seconds`` (wall time of this task) and ``cpu_seconds`` (the CPU
        time of the thread that ran it).
    """
    _need("pyarrow")            # the one-line message when it is missing
    if not isinstance(group, Group):
        raise TypeError(f"group must be a dynrough.survey.Group, got {type(group).__name__}")
    if not isinstance(st, Settings):
        raise TypeError(f"st must be a dynrough.survey.Settings (from settings()), got "
                        f"{type(st).__name__}")
    out = _path(out, "out")
    if isinstance(existing, (str, bytes)) or not all(isinstance(e, str)
                                                     for e in _as_tuple(existing, "existing")):
        raise TypeError(f"existing must be a sequence of str paths, got {show(existing)}")
    existing = _as_tuple(existing, "existing")
    t0, c0 = time.perf_counter(), time.thread_time()
    shas = []
    for u in group.units:
        try:
            shas.append(_sha256(u.path))
        except OSError:
            shas.append(None)
    name = _group_name(group, shas, st)
    marker = os.path.join(out, "files", group.partition, name + ".parquet")
    if None not in shas and os.path.exists(marker):
        return {"status": "skipped", "result_id": name, "files": len(group.units),
                "samples": 0, "error_rows": 0, "seconds": time.perf_counter() - t0,
                "cpu_seconds": time.thread_time() - c0}
    schemas = _schemas()
    joined = {t: _Table(schemas[t]) for t in TABLES}
    samples = 0
    for u, sha in zip(group.units, shas):
        tabs, n = _compute_unit(u, st, sha, name)
        for t in TABLES:
            joined[t].extend(tabs[t])
        samples += n
    tables = {t: joined[t].table() for t in TABLES}
    for table in ("segments", "errors", "files"):
        path = os.path.join(out, table, group.partition, name + ".parquet")
        if tables[table].num_rows:
            _write(tables[table], path)
        elif table != "files":
            with contextlib.suppress(FileNotFoundError):
                os.unlink(path)         # a result of an earlier, killed attempt
    keep = {os.path.join(t, group.partition, name + ".parquet") for t in TABLES}
    for rel in existing:
        if rel not in keep:
            with contextlib.suppress(OSError):
                os.unlink(os.path.join(out, rel))
    return {"status": "computed", "result_id": name, "files": len(group.units),
            "samples": samples,
            "error_rows": tables["errors"].num_rows, "seconds": time.perf_counter() - t0,
            "cpu_seconds": time.thread_time() - c0}


def _safe_run_group(group, st, out, existing=(), lim=None):
    """run_group under the client's limits (`lim`, a :class:`dynrough.Limits`: a context
    variable does not follow a task into Dask's threads or workers); an exception that
    escapes it (output not writable, ...) is returned."""
    try:
        if lim is None:
            return run_group(group, st, out, existing)
        with _limits.limits(**dataclasses.asdict(lim)):
            return run_group(group, st, out, existing)
    except Exception as exc:
        return {"status": "failed", "error": f"{type(exc).__name__}: {exc}",
                "files": len(group.units), "samples": 0, "error_rows": 0, "seconds": 0.0,
                "cpu_seconds": 0.0}


# ---------------------------------------------------------------- the batch

@dataclass(frozen=True)
class BatchResult:
    """What a batch did.

    Attributes
    ----------
    out : str
        The dataset folder.
    units : int
        Files in the batch.
    tasks : int
        Dask tasks (groups of files, see `task_size` in :func:`run`).
    computed, skipped, failed : int
        Files computed now, skipped (their result existed), and whose task failed
        (recorded in ``errors``; a re-run retries them).
    error_rows : int
        Rows written to ``errors`` by this batch.
    samples : int
        Samples read by the computed files (every wheel path).
    seconds : float
        Wall time of the tasks [s] (from the first submitted to the last done; a
        LocalCluster's start-up is not included).
    cpu_seconds : float
        CPU time the tasks took [s], summed over the workers (on a machine shared with
        other work, ``samples / cpu_seconds`` is the rate of one dedicated core).
    scheduler : str
        Where it ran.
    """

    out: str
    units: int
    tasks: int
    computed: int
    skipped: int
    failed: int
    error_rows: int
    samples: int
    seconds: float
    cpu_seconds: float
    scheduler: str

    def __str__(self):
        rate = f", {self.samples / self.seconds:.3g} samples/s" if self.seconds > 0 else ""
        return (f"{self.units} files in {self.tasks} tasks: {self.computed} computed, "
                f"{self.skipped} already done, "
                f"{self.failed} failed; {self.error_rows} error rows; {self.samples} samples "
                f"in {self.seconds:.3g} s{rate} on {self.scheduler}; results in {self.out}")


def _scan(out):
    """Existing result files: {group key: [path relative to out, ...]}."""
    found = {}
    for table in TABLES:
        top = os.path.join(out, table)
        if not os.path.isdir(top):
            continue
        for part in os.scandir(top):
            if not part.is_dir():
                continue
            for f in os.scandir(part.path):
                if f.name.endswith(".parquet") and not f.name.startswith("."):
                    found.setdefault(f.name.split("-", 1)[0], []).append(
                        os.path.join(table, part.name, f.name))
    return found


def _remove_superseded(out, existing, groups):
    """Results of an earlier grouping (groups not in this batch) that hold files of this
    batch: those files now have results of their own. An old result that holds only such
    files goes; one that also holds other files is rewritten without them, under a name
    that no group will be skipped for (so its files are recomputed the next time they are
    grouped with the ones that left). Tables are rewritten ``files`` last, as in a task."""
    pq = _need("pyarrow.parquet")
    pc = _need("pyarrow.compute")
    current = {g.key for g in groups}
    paths = {u.path for g in groups for u in g.units}
    for key, rels in existing.items():
        if key in current:
            continue
        tables = {}
        for rel in rels:
            try:
                tables[rel] = pq.read_table(os.path.join(out, rel))
            except Exception:           # unreadable: not a result of ours to judge
                continue
        held = set()
        for t in tables.values():
            held |= set(t.column("file").to_pylist())
        if not held & paths:
            continue
        rest = sorted(held - paths)
        if rest:
            part = os.path.basename(os.path.dirname(next(iter(tables))))
            old = os.path.basename(next(iter(tables)))[:-8]
            ukeys = [Unit(path=p, entries=()).key for p in rest]
            nkey = hashlib.sha256("\n".join([part] + ukeys).encode()).hexdigest()[:16]
            name = f"{nkey}-{hashlib.sha256((old + chr(10)).encode()).hexdigest()[:16]}"
            pa = _need("pyarrow")
            keep = pa.array(rest)
            for rel in sorted(tables, key=lambda r: r.split(os.sep)[0] == "files"):
                t = tables[rel].filter(pc.is_in(tables[rel].column("file"), value_set=keep))
                if t.num_rows:
                    t = t.set_column(t.schema.get_field_index("result_id"), "result_id",
                                     pa.array([name] * t.num_rows))
                    _write(t, os.path.join(out, rel.split(os.sep)[0], part, name + ".parquet"))
        for rel in sorted(tables, key=lambda r: r.split(os.sep)[0] != "files"):
            with contextlib.suppress(OSError):
                os.unlink(os.path.join(out, rel))   # the commit mark first


def _clean_temps(out):
    from ._atomic import clean_stale

    for table in TABLES:
        top = os.path.join(out, table)
        if os.path.isdir(top):
            for part in os.scandir(top):
                if part.is_dir():
                    clean_stale(part.path)


def _is_client(obj):
    return hasattr(obj, "map") and hasattr(obj, "gather") and hasattr(obj, "submit")


def _key(i, g):
    return f"dynrough-batch-{i}-{g.key}"


def _in_notebook():
    """True inside a Jupyter kernel (where stderr is no terminal but progress is wanted)."""
    shell = sys.modules.get("IPython")
    try:
        ip = shell.get_ipython() if shell is not None else None
    except Exception:
        return False
    return ip is not None and type(ip).__name__ == "ZMQInteractiveShell"


def _threaded(work, st, out, threads, progress):
    dask = _need("dask")
    task = dask.delayed(_safe_run_group, pure=False)
    lim = _limits.get_limits()
    graph = [task(g, st, out, ex, lim, dask_key_name=_key(i, g))
             for i, (g, ex) in enumerate(work)]
    bar = contextlib.nullcontext()
    if progress:
        from dask.diagnostics import ProgressBar
        bar = ProgressBar(out=sys.stdout if _in_notebook() else sys.stderr)
    t0 = time.perf_counter()
    with bar:
        res = list(dask.compute(*graph, scheduler="threads" if threads != 0 else "sync",
                                num_workers=threads or None))
    return res, time.perf_counter() - t0


def _distributed(client, work, st, out, progress, retries):
    distributed = _need("distributed")
    if progress:
        link = getattr(client, "dashboard_link", None)
        if link:
            print(f"dynrough batch: Dask dashboard {link}",
                  file=sys.stdout if _in_notebook() else sys.stderr, flush=True)
    lim = _limits.get_limits()
    n = len(work)
    t0 = time.perf_counter()
    futures = client.map(_safe_run_group, [g for g, _ in work], [st] * n, [out] * n,
                         [tuple(ex) for _, ex in work], [lim] * n,
                         key=[_key(i, g) for i, (g, _) in enumerate(work)], retries=retries,
                         pure=False)
    if progress:
        widget = _in_notebook()          # Dask's widget in Jupyter, if ipywidgets is there
        if widget:
            try:
                import ipywidgets  # noqa: F401
            except ImportError:
                widget = False
        distributed.progress(futures, notebook=widget)
    distributed.wait(futures)
    done = client.gather(futures, errors="skip")
    it = iter(done)
    results = []
    for (g, _), fut in zip(work, futures):
        if fut.status == "finished":
            results.append(next(it))
        else:                           # the worker died on this task, even after retries
            exc = fut.exception()
            results.append({"status": "failed", "error": f"{type(exc).__name__}: {exc}",
                            "files": len(g.units), "samples": 0, "error_rows": 0,
                            "seconds": 0.0, "cpu_seconds": 0.0})
    return results, time.perf_counter() - t0


def _record_failure(group, st, out, message):
    """errors rows (one a file) for a task that did not complete, written by the client."""
    from . import __version__, fftw_version

    schemas = _schemas()
    t = _Table(schemas["errors"])
    rid = f"{group.key}-failed"
    for u in group.units:
        e = u.entries[0]
        t.add(1, dict(file=u.path, road=e.road, lane=e.lane, direction=e.direction,
                      date=e.date, settings_hash=st.hash, settings=st.json,
                      dynrough_version=__version__, fftw_version=fftw_version(),
                      result_id=rid),
              task=["batch"], message=[message], error_type=["TaskFailed"])
    _write(t.table(), os.path.join(out, "errors", group.partition, rid + ".parquet"))


def _check_out(out):
    if not isinstance(out, (str, os.PathLike)):
        raise ValueError(f"out must be a folder path, got {type(out).__name__}")
    out = os.path.abspath(os.path.expanduser(_path(out, "out")))
    if os.path.exists(out) and not os.path.isdir(out):
        raise ValueError(f"out: {out} exists and is not a folder")
    os.makedirs(out, exist_ok=True)
    return out


def run(source, out, *, tasks=("iri",), segment=100.0, window=1000.0, vehicles=("truck",),
        pavements=("asphalt",), speeds=(20.0,), read_options=None, task_size=TASK_SIZE,
        chunksize=CHUNKSIZE, scheduler=None, workers=None, threads=None, progress=None,
        retries=2):
    """Run a survey batch: every file of `source`, the chosen tasks, Parquet results.

    Parameters
    ----------
    source : str, path-like, sequence or table
        A folder, a glob, a catalogue table or a list of files (see :func:`catalogue`).
    out : str or path-like
        The dataset folder (created); holds ``segments/``, ``files/``, ``errors/``.
    tasks : str or sequence of str
        Any of ``iri``, ``mri``, ``grade``, ``fit``, ``dynamic`` (``"iri,grade"`` works).
    segment : float
        IRI and MRI segment length [m], a multiple of each file's dx (default 100).
    window : float
        Window of the grade, fit and dynamic tasks [m] (default 1000).
    vehicles, pavements : sequence
        For ``dynamic``: presets ('golden', 'car', 'truck'; 'concrete', 'asphalt') or
        ``dr.QuarterCar`` / ``dr.Pavement`` objects (or (name, object) pairs).
    speeds : sequence of float
        For ``dynamic``: vehicle speeds [m/s], > 0.
    read_options : dict, optional
        Passed to :func:`dynrough.read_profiles` (units, station_units, dx, resample,
        fill_gaps, format).
    chunksize : int
        Samples a task reads from a file at a time (default 2**20): memory stays that of a
        chunk and the analysis windows, whatever the file's length. The results do not
        depend on it (the streaming kernels carry their state across chunks), so it is
        not part of the settings hash.
    task_size : int
        Input bytes of one Dask task (default 8 MiB, about 0.2 s of work): small files are
        grouped, consecutive files of one road, so that each task outweighs its fixed
        costs; a file is never split. Results are kept, skipped and replaced by group.
    scheduler : None, 'threads', 'sync', str or distributed.Client
        None or 'threads': Dask's local threaded scheduler (default); 'sync': one thread,
        in order (debugging); an address ('tcp://host:8786'): an existing cluster; a
        ``distributed.Client``: that client's cluster.
    workers : int, optional
        Start a ``distributed.LocalCluster`` of this many worker processes (not with
        `scheduler`).
    threads : int, optional
        Threads of the threaded scheduler (default: the cores), or per LocalCluster worker
        (default 1).
    progress : bool, optional
        Dask's progress bar (and the dashboard link on a cluster); default: when stderr is
        a terminal, and in Jupyter (where a cluster's progress is Dask's widget).
    retries : int
        Cluster only: times Dask re-runs a task whose worker died (default 2).

    Returns
    -------
    BatchResult
        Counts of files computed, skipped and failed, samples and wall time.

    Raises
    ------
    ValueError
        Bad settings, a `source` that names no file, an `out` that is not a folder.
    ImportError
        dask or pyarrow missing (one line: ``pip install 'dynrough[survey]'``).
    RuntimeError
        The LocalCluster of `workers` did not start (in a script: the call must be under
        ``if __name__ == "__main__":``, since the worker processes import the script).

    Examples
    --------
    >>> import os, tempfile, dynrough as dr
    >>> top = tempfile.mkdtemp()
    >>> cat = dr.survey.synthetic_network(os.path.join(top, "net"), roads=2, lanes=1,
    ...                                   directions=("N",), sections=2, length=300.0,
    ...                                   broken=("empty",))
    >>> res = dr.survey.run(cat, os.path.join(top, "out"), tasks="iri,mri", progress=False)
    >>> res.units, res.computed, res.error_rows
    (5, 5, 1)
    >>> dr.survey.run(cat, os.path.join(top, "out"), tasks="iri,mri", progress=False).skipped
    5
    >>> seg = dr.survey.read_table(os.path.join(top, "out"), "segments")
    >>> sorted(set(seg.task)), len(seg)
    (['iri', 'mri'], 36)
    """
    _need("dask")
    _need("pyarrow")
    st = settings(tasks=tasks, segment=segment, window=window, vehicles=vehicles,
                  pavements=pavements, speeds=speeds, read_options=read_options,
                  chunksize=chunksize)
    if workers is not None:
        workers = integer(workers, "workers", lo=1, hi=4096)
        if scheduler is not None:
            raise ValueError("give workers= (a LocalCluster) or scheduler= (an existing "
                             "cluster), not both")
    if threads is not None:
        threads = integer(threads, "threads", lo=1, hi=4096)
    retries = integer(retries, "retries", lo=0, hi=100)
    if scheduler is not None and not (_is_client(scheduler) or isinstance(scheduler, str)):
        raise ValueError(f"scheduler must be 'threads', 'sync', an address or a "
                         f"distributed.Client, got {type(scheduler).__name__}")
    units = _units(catalogue(source))
    _limits.check(f"a batch of {len(units)} files", arg="source", memory=10e3 * len(units),
                  samples=len(units))
    if len(units) > MAX_UNITS:
        raise ValueError(f"source: {len(units)} files, more than {MAX_UNITS} in one batch: "
                         f"split the catalogue")
    task_size = integer(task_size, "task_size", lo=1, hi=2 ** 50)
    out = _check_out(out)
    if progress is None:
        progress = sys.stderr.isatty() or _in_notebook()
    progress = flag(progress, "progress")
    groups = _groups(units, task_size)
    _clean_temps(out)
    existing = _scan(out)
    work = [(g, tuple(existing.get(g.key, ()))) for g in groups]
    if _is_client(scheduler):
        where = f"the cluster of {scheduler!r}"
        results, elapsed = _distributed(scheduler, work, st, out, progress, retries)
    elif isinstance(scheduler, str) and scheduler not in ("threads", "sync"):
        if not re.fullmatch(r"(\w+://)?[\w.\-\[\]:]+:\d+", scheduler.strip()):
            raise ValueError(f"scheduler must be 'threads', 'sync', a scheduler address "
                             f"('tcp://host:8786') or a distributed.Client, got "
                             f"{show(scheduler)}")
        distributed = _need("distributed")
        try:
            client = distributed.Client(scheduler)   # distributed.comm.timeouts.connect
        except (OSError, TimeoutError, ValueError) as exc:   # ValueError: not an address
            raise OSError(f"scheduler: cannot reach the Dask scheduler at {scheduler}: "
                          f"{exc}") from None
        with client:
            where = f"the cluster at {scheduler}"
            results, elapsed = _distributed(client, work, st, out, progress, retries)
    elif workers is not None:
        distributed = _need("distributed")
        import logging
        try:
            cluster = distributed.LocalCluster(n_workers=workers,
                                               threads_per_worker=threads or 1,
                                               processes=True, dashboard_address=":0",
                                               silence_logs=logging.ERROR)
        except Exception as exc:
            raise RuntimeError(
                f"workers={workers}: the LocalCluster's worker processes did not start "
                f"({exc}); in a script, call dr.survey.run under "
                f"`if __name__ == \"__main__\":` (its workers import the script)") from None
        with cluster, distributed.Client(cluster) as client:
            where = f"a LocalCluster of {workers} worker process(es)"
            results, elapsed = _distributed(client, work, st, out, progress, retries)
    else:
        sync = scheduler == "sync"
        where = "Dask's synchronous scheduler" if sync else \
            f"Dask's threaded scheduler ({threads or os.cpu_count()} threads)"
        results, elapsed = _threaded(work, st, out, 0 if sync else threads, progress)
    failed = 0
    for (g, _), r in zip(work, results):
        if r["status"] == "failed":
            failed += len(g.units)
            _record_failure(g, st, out, f"the task did not complete: {r['error']}")
    _remove_superseded(out, existing, groups)
    _clean_temps(out)

    def files(status):
        return sum(r["files"] for r in results if r["status"] == status)

    return BatchResult(out=out, units=len(units), tasks=len(groups), computed=files("computed"),
                       skipped=files("skipped"), failed=failed,
                       error_rows=sum(r["error_rows"] for r in results) + failed,
                       samples=sum(r["samples"] for r in results), seconds=elapsed,
                       cpu_seconds=sum(r["cpu_seconds"] for r in results), scheduler=where)


def _nullable_ints(arrow_type):
    import pandas as pd
    pa = _need("pyarrow")
    return {pa.int64(): pd.Int64Dtype(), pa.int32(): pd.Int32Dtype()}.get(arrow_type)


_SORT = ("file", "channel", "wheel_path", "task", "start_m", "vehicle", "pavement",
         "speed_m_s")


def read_table(out, table="segments", *, complete=True):
    """One table of a batch's dataset as a pandas DataFrame, rows in a fixed order.

    Parameters
    ----------
    out : str or path-like
        The dataset folder given to :func:`run`.
    table : {'segments', 'files', 'errors'}
    complete : bool
        True (default): only rows of committed results (those with their ``files`` rows
        written), as the dataset stands after a killed batch; False: every file found.

    Returns
    -------
    pandas.DataFrame
        Sorted by file, channel, wheel path, task, start station, vehicle, pavement, speed.

    Examples
    --------
    >>> import os, tempfile, dynrough as dr
    >>> top = tempfile.mkdtemp()
    >>> cat = dr.survey.synthetic_network(os.path.join(top, "net"), roads=1, lanes=1,
    ...                                   directions=("N",), sections=1, length=200.0,
    ...                                   broken=())
    >>> _ = dr.survey.run(cat, os.path.join(top, "out"), progress=False)
    >>> files = dr.survey.read_table(os.path.join(top, "out"), "files")
    >>> files[["wheel_path", "status", "samples"]].values.tolist()
    [['left', 'ok', 801], ['right', 'ok', 801]]
    """
    if not (isinstance(table, str) and table in TABLES):
        raise ValueError(f"table must be one of {', '.join(TABLES)}, got {show(table)}")
    ds = _need("pyarrow.dataset")
    try:
        import pandas  # noqa: F401
    except ImportError:
        raise ImportError("read_table needs pandas (pip install pandas); or read the "
                          "dataset with pyarrow.dataset, Dask or DuckDB") from None
    out = _path(out, "out")
    if not os.path.isdir(out):
        raise FileNotFoundError(errno.ENOENT, "out: no survey dataset folder", out)
    schema = _schemas()[table]
    top = os.path.join(out, table)
    files = []
    if os.path.isdir(top):
        for part in sorted(os.scandir(top), key=lambda e: e.name):
            if part.is_dir():
                files += sorted(f.path for f in os.scandir(part.path)
                                if f.name.endswith(".parquet") and not f.name.startswith("."))
    tab = ds.dataset(files, schema=schema, format="parquet").to_table() if files \
        else schema.empty_table()
    if flag(complete, "complete") and table != "files":
        fmark = os.path.join(out, "files")
        done = set()
        if os.path.isdir(fmark):
            for part in os.scandir(fmark):
                if part.is_dir():
                    done |= {f.name[:-8] for f in os.scandir(part.path)
                             if f.name.endswith(".parquet") and not f.name.startswith(".")}
        df = tab.to_pandas(types_mapper=_nullable_ints)
        keep = df["result_id"].isin(done) | df["result_id"].str.endswith("-failed")
        df = df[keep]
    else:
        df = tab.to_pandas(types_mapper=_nullable_ints)
    by = [c for c in _SORT if c in df.columns]
    return df.sort_values(by, kind="mergesort", na_position="first").reset_index(drop=True)


# ---------------------------------------------------------------- a synthetic network

_BROKEN = ("truncated", "units", "non-numeric", "empty")


def synthetic_network(folder, *, roads=5, lanes=2, directions=("N", "S"), sections=25,
                      length=1000.0, dx=0.25, broken=_BROKEN, seed=0, date="2026-06-01"):
    """Write a synthetic survey network: files of two wheel paths and a catalogue.

    Roads ``R1..`` x directions x lanes x consecutive sections of `length` metres, each
    a file (ERD and CSV alternately) with a left and a right wheel path synthesised
    from an ISO 8608 class (A..D, by road) with independent phases, then one broken
    file per name in `broken`: 'truncated' (an ERD whose data stops early),
    'units' (an unknown elevation unit), 'non-numeric' (a data line with text),
    'empty' (0 bytes).

    Parameters
    ----------
    folder : str or path-like
        Created if missing.
    roads, lanes, sections : int
        Counts (>= 1).
    directions : sequence of str
    length, dx : float
        Section length and sample interval [m].
    broken : sequence of str
    seed : int
    date : str

    Returns
    -------
    str
        The catalogue (``catalogue.csv`` in `folder`): path, road, lane, direction, date,
        wheel_path, channel; two rows a file.

    Examples
    --------
    >>> import tempfile, dynrough as dr
    >>> cat = dr.survey.synthetic_network(tempfile.mkdtemp(), roads=1, lanes=1,
    ...                                   directions=("N",), sections=1, length=100.0,
    ...                                   broken=("empty",))
    >>> len(dr.survey.catalogue(cat))          # two wheel paths of one file, a broken file
    3
    """
    import csv

    from ._atomic import atomic_write
    from .io import write_profile
    from .spectrum import ISO8608, ISO_RANGE, synthesize

    roads = integer(roads, "roads", lo=1, hi=10_000)
    lanes = integer(lanes, "lanes", lo=1, hi=100)
    sections = integer(sections, "sections", lo=1, hi=1_000_000)
    length = positive(length, "length", "m")
    dx = positive(dx, "dx", "m")
    directions = tuple(_as_tuple(directions, "directions")) or ("N",)
    for d in directions:
        if not (isinstance(d, str) and re.fullmatch(r"[A-Za-z0-9_-]{1,32}", d)):
            raise ValueError(f"directions must be short names (letters, digits, _ or -), "
                             f"got {show(d)}")
    broken = _as_tuple(broken, "broken")
    for b in broken:
        if not (isinstance(b, str) and b in _BROKEN):
            raise ValueError(f"broken: unknown kind {show(b)}; accepted: {', '.join(_BROKEN)}")
    seed = integer(seed, "seed", lo=0, hi=2 ** 32)
    if not isinstance(date, str):
        raise TypeError(f"date must be a str, got {show(date)}")
    if not length / dx < 2 ** 31:
        raise ValueError(f"length/dx = {length:g} m / {dx:g} m is more than 2**31 samples "
                         f"a section")
    n = int(round(length / dx)) + 1
    nfiles = roads * len(directions) * lanes * sections
    _limits.check(f"a network of {nfiles} files of {n} samples", arg="sections, length/dx",
                  memory=2 * 8 * n * 4, samples=n, seconds=nfiles * n * 4e-6)
    folder = _path(folder, "folder")
    os.makedirs(folder, exist_ok=True)
    rows = []
    k = 0
    for r in range(roads):
        cls = "ABCD"[r % 4]
        for d in directions:
            for lane in range(1, lanes + 1):
                for s in range(sections):
                    x0 = s * length
                    tracks = []
                    for t, wp in enumerate(("left", "right")):
                        p = synthesize(ISO8608(cls), length=length, dx=dx,
                                       seed=seed * 1_000_003 + 2 * k + t, n_range=ISO_RANGE,
                                       x0=x0)
                        tracks.append(type(p)._trusted(p.z[:n].copy(), dx, x0, name=wp))
                    ext = ".erd" if k % 2 == 0 else ".csv"
                    name = f"R{r + 1}_{d}_L{lane}_{s:04d}{ext}"
                    write_profile(tracks, os.path.join(folder, name), units="mm",
                                  title=f"R{r + 1} {d} lane {lane} section {s}")
                    for t, wp in enumerate(("left", "right")):
                        rows.append([name, f"R{r + 1}", str(lane), d, date, wp, t])
                    k += 1
    good = rows[0][0]
    for b in broken:
        name = f"broken_{b}" + (".erd" if b == "truncated" else ".csv")
        path = os.path.join(folder, name)
        if b == "empty":
            text = ""
        elif b == "truncated":
            with open(os.path.join(folder, good)) as f:
                lines = f.read().splitlines()
            text = "\n".join(lines[:len(lines) // 2]) + "\n"
        elif b == "units":
            text = "station_m,z (furlong)\n" + "".join(f"{i * dx:.3f},0.001\n"
                                                       for i in range(200))
        else:
            body = [f"{i * dx:.3f},{0.001 * (i % 7):.4f}" for i in range(200)]
            body[57] = f"{57 * dx:.3f},n/q"
            text = "station_m,z_mm\n" + "\n".join(body) + "\n"
        with atomic_write(path) as f:
            f.write(text)
        rows.append([name, "X", "1", directions[0], date, None, None])
    cat = os.path.join(folder, "catalogue.csv")
    with atomic_write(cat) as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["path", "road", "lane", "direction", "date", "wheel_path", "channel"])
        w.writerows(rows)
    return cat


# ---------------------------------------------------------------- command line

def add_cli(subparsers):
    """Add the ``dynrough batch`` subcommand to an argparse subparsers object."""
    from .cli import _folder, _input_file

    p = subparsers.add_parser(
        "batch", help="a survey batch on Dask: many files -> Parquet tables",
        description="Compute the chosen tasks for every profile file of a folder, a glob or "
                    "a catalogue table (CSV/Parquet: path, road, lane, direction, date, "
                    "wheel_path, channel) on Dask, and write the Parquet datasets "
                    "DATASET/segments, DATASET/files, DATASET/errors. A re-run skips the "
                    "files already done. Exit status 0: every file ok; 1: some files or "
                    "tasks failed (rows in DATASET/errors), or the batch could not run; "
                    "2: a usage error. Speeds in km/h.")
    p.add_argument("input", metavar="INPUT", type=_input_file,
                   help="folder, glob (quote it) or catalogue table")
    p.add_argument("--tasks", default="iri", metavar="LIST",
                   help=f"comma-separated tasks: {', '.join(TASKS)} (default iri)")
    p.add_argument("--out", required=True, metavar="DATASET", type=_folder, help="output dataset folder")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--workers", metavar="N", default=None,
                   help="start a Dask LocalCluster of N worker processes")
    g.add_argument("--scheduler", metavar="ADDR", default=None,
                   help="an existing Dask scheduler (tcp://host:8786); default Dask's "
                        "threaded scheduler on this machine")
    p.add_argument("--threads", metavar="N", default=None,
                   help="threads (threaded scheduler) or threads per LocalCluster worker")
    p.add_argument("--segment", metavar="M", default="100",
                   help="IRI/MRI segment length [m] (default 100)")
    p.add_argument("--window", metavar="M", default="1000",
                   help="window of the grade, fit and dynamic tasks [m] (default 1000)")
    p.add_argument("--vehicle", metavar="LIST", default="truck",
                   help="dynamic task: vehicles, comma-separated: golden, car, truck "
                        "(default truck)")
    p.add_argument("--pavement", metavar="LIST", default="asphalt",
                   help="dynamic task: pavements, comma-separated: concrete, asphalt "
                        "(default asphalt)")
    p.add_argument("--speed", metavar="LIST", default="72",
                   help="dynamic task: speeds [km/h], comma-separated (default 72)")
    p.add_argument("--chunksize", metavar="N", default=None,
                   help="samples read from a file at a time (default 1048576)")
    p.add_argument("--task-mib", metavar="MIB", default=None,
                   help=f"input MiB of one Dask task: small files are grouped (default "
                        f"{TASK_SIZE // 2 ** 20})")
    p.add_argument("--units", default=None, help="elevation unit of the files, if not in "
                                                 "their headers (m, mm, in, ft, ...)")
    p.add_argument("--fill-gaps", metavar="N", default=None,
                   help="fill runs of up to N missing values by linear interpolation")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    p.add_argument("--progress", action="store_true",
                   help="a progress bar even when stderr is not a terminal")
    p.set_defaults(func=_cmd_batch)
    return p


class _Usage(ValueError):
    pass


def _number(text, flag, kind=float):
    try:
        v = kind(text)
    except (TypeError, ValueError):
        raise _Usage(f"{flag} must be a {'whole ' if kind is int else ''}number, "
                     f"got {text!r}") from None
    if kind is int and not v < 2 ** 53:
        raise _Usage(f"{flag} must be below 2**53, got {show(text)}")
    if not math.isfinite(v) or v <= 0:
        raise _Usage(f"{flag} must be > 0, got {text if len(text) <= 40 else show(text)}")
    return v


def _list(text):
    return [t for t in re.split(r"[,\s]+", text or "") if t]


def _cmd_batch(args):
    err = sys.stderr
    try:
        _need("dask")
        _need("distributed")
        _need("pyarrow")
    except ImportError as exc:
        print(f"dynrough batch: error: {exc}", file=err)
        return 1
    try:
        kw = dict(tasks=args.tasks, segment=_number(args.segment, "--segment"),
                  window=_number(args.window, "--window"))
        if args.workers is not None:
            kw["workers"] = _number(args.workers, "--workers", int)
        if args.threads is not None:
            kw["threads"] = _number(args.threads, "--threads", int)
        if args.chunksize is not None:
            kw["chunksize"] = _number(args.chunksize, "--chunksize", int)
        if args.task_mib is not None:
            mib = _number(args.task_mib, "--task-mib")
            if not mib < 2 ** 30:
                raise _Usage(f"--task-mib must be below 2**30, got {show(args.task_mib)}")
            kw["task_size"] = max(1, int(mib * 2 ** 20))
        speeds = []
        for s in _list(args.speed):
            try:
                v = float(s)
            except ValueError:
                raise _Usage(f"--speed must be speeds in km/h, got {s!r}") from None
            if not (math.isfinite(v) and v > 0):
                raise _Usage(f"--speed must be > 0 km/h, got {s}")
            speeds.append(v / 3.6)
        kw.update(vehicles=_list(args.vehicle), pavements=_list(args.pavement), speeds=speeds)
        read = {}
        if args.units:
            read["units"] = args.units
        if args.fill_gaps is not None:
            read["fill_gaps"] = _number(args.fill_gaps, "--fill-gaps", int)
        kw["read_options"] = read
        try:
            settings(**{k: kw[k] for k in ("tasks", "segment", "window", "vehicles",
                                           "pavements", "speeds", "read_options")})
        except ValueError as exc:
            flag = str(exc).split(":")[0].split(" ")[0]
            flags = {"tasks": "--tasks", "vehicles": "--vehicle", "pavements": "--pavement",
                     "speeds": "--speed", "segment": "--segment", "window": "--window"}
            msg = str(exc)
            if flag in flags:
                msg = flags[flag] + msg[len(flag):]
            raise _Usage(msg) from None
        progress = True if args.progress else (False if args.quiet else None)
        try:
            catalogue(args.input)
        except ValueError as exc:
            raise _Usage(str(exc).replace("source:", "INPUT:", 1)) from None
        res = run(args.input, args.out, scheduler=args.scheduler, progress=progress, **kw)
    except _Usage as exc:
        print(f"dynrough batch: error: {exc}", file=err)
        return 2
    except KeyboardInterrupt:
        print("dynrough batch: interrupted; the finished files are kept, run the same "
              "command again to do the rest", file=err)
        return 130
    except (ImportError, OSError, ValueError, RuntimeError) as exc:
        print(f"dynrough batch: error: {exc}", file=err)
        return 1
    print(res)
    if res.error_rows or res.failed:
        print(f"dynrough batch: {res.error_rows} error row(s) in "
              f"{os.path.join(res.out, 'errors')}", file=err)
        return 1
    return 0

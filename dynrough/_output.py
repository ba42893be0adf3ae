"""Result files of the command line: tables as CSV, JSON and Parquet, long series as
fixed-decimal CSV written by the C core, every file through :mod:`dynrough._atomic`
(complete or absent, 0644 under umask 022).

A :class:`Table` holds named columns; a column given ``decimals`` is written to CSV
with that many decimals (stations, lengths: no ``1.2e+04``), others as the shortest
text that reads back to the same number. JSON and Parquet carry the numbers
themselves (JSON: rounded to the same decimals where given).
"""
import csv
import json
import math

import numpy as np

from . import _core
from ._atomic import atomic_path, atomic_write

__all__ = ["Table", "have_pyarrow", "write_json", "write_csv", "write_parquet",
           "write_series_csv", "write_series_parquet", "SERIES_CHUNK"]

#: Rows formatted per call of the C formatter (a progress step; about 20 ms for 8 columns).
SERIES_CHUNK = 1 << 16


def have_pyarrow():
    """True if pyarrow (Parquet output) can be imported."""
    try:
        import pyarrow  # noqa: F401
        import pyarrow.parquet  # noqa: F401 (a separate module: may fail on its own)
    except ImportError:
        return False
    return True


class Table:
    """Named columns of equal length for CSV, JSON and Parquet output.

    Parameters
    ----------
    columns : list of (name, values) or (name, values, decimals)
        `values` a sequence of numbers, strings, booleans or None (missing).
    """

    def __init__(self, columns):
        self.names, self.values, self.decimals = [], [], []
        n = None
        for col in columns:
            name, values = col[0], list(col[1])
            d = col[2] if len(col) > 2 else None
            if n is not None and len(values) != n:
                raise ValueError(f"column {name!r} has {len(values)} rows, expected {n}")
            n = len(values)
            self.names.append(name)
            self.values.append(values)
            self.decimals.append(d)
        self.nrows = n or 0

    def rows(self):
        return [[col[i] for col in self.values] for i in range(self.nrows)]

    def records(self):
        """Rows as dicts (JSON), numbers rounded to their column's decimals."""
        out = []
        for i in range(self.nrows):
            rec = {}
            for name, col, d in zip(self.names, self.values, self.decimals):
                rec[name] = _json_value(col[i], d)
            out.append(rec)
        return out


def _json_value(v, decimals=None):
    if isinstance(v, (np.floating, np.integer, np.bool_)):
        v = v.item()
    if isinstance(v, float):
        if not math.isfinite(v):
            return None
        return round(v, decimals) if decimals is not None else v
    return v


def _csv_cell(v, decimals):
    if v is None:
        return ""
    if isinstance(v, (np.floating, np.integer, np.bool_)):
        v = v.item()
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        if not math.isfinite(v):
            return ""
        if decimals is not None:
            s = f"{v:.{decimals}f}"
            return s[1:] if s.startswith("-") and not s.strip("-0.") else s
        return repr(v)
    return str(v)


def jsonable(obj):
    """Plain JSON types of numpy scalars, tuples and nested containers (NaN/Inf -> None)."""
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    return _json_value(obj)


def write_json(path, obj):
    """`obj` (dicts, lists, numbers, strings) as indented JSON, atomically."""
    with atomic_write(path) as f:
        json.dump(jsonable(obj), f, indent=2, allow_nan=False, ensure_ascii=False)
        f.write("\n")


def write_csv(path, table):
    """A :class:`Table` as CSV (header line of column names), atomically."""
    with atomic_write(path) as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(table.names)
        for row in table.rows():
            w.writerow([_csv_cell(v, d) for v, d in zip(row, table.decimals)])


def write_parquet(path, table):
    """A :class:`Table` as Parquet (needs pyarrow), atomically."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    arrays = {}
    for name, col in zip(table.names, table.values):
        arrays[name] = pa.array([_json_value(v) for v in col])
    with atomic_path(path) as tmp:
        pq.write_table(pa.table(arrays), tmp)


def write_series_csv(path, names, columns, decimals, *, progress=None):
    """Equal-length float columns as CSV with fixed decimals per column, atomically.

    Formatted by the C core (``dr_format_fixed``) in chunks of :data:`SERIES_CHUNK` rows;
    `progress(rows_done)` is called after each chunk.
    """
    table = np.ascontiguousarray(np.vstack([np.asarray(c, dtype=float) for c in columns]))
    n = table.shape[1]
    dec = [int(d) for d in decimals]
    with atomic_write(path, "wb") as f:
        f.write((",".join(names) + "\n").encode())
        for a in range(0, n, SERIES_CHUNK):
            b = min(n, a + SERIES_CHUNK)
            f.write(_core._format_fixed(np.ascontiguousarray(table[:, a:b]), dec, ","))
            if progress is not None:
                progress(b)


def write_series_parquet(path, names, columns):
    """Equal-length float columns as Parquet (needs pyarrow), atomically."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    with atomic_path(path) as tmp:
        pq.write_table(pa.table({k: np.asarray(v) for k, v in zip(names, columns)}), tmp)

"""Import of measured road profiles: delimited text (CSV/TXT) and UMTRI ERD files.

Every reader returns :class:`dynrough.Profile` objects with elevations in metres
on a uniform grid.  A malformed file raises ``ValueError`` naming the file, the
line number and what was expected; missing values (NaN) are reported with their
count and longest run, and filled (linearly) only on request.

Supported layouts
-----------------
CSV/TXT
    Comma, semicolon, tab or whitespace separated columns (detected), an optional
    header line of column names, ``#`` comments.  Either a station column plus
    one or more elevation columns, or elevation columns alone with ``dx=`` given.
    Units come from ``units=``/``station_units=`` or from the header names
    (``z_mm``, ``z (mm)``, ``z [in]``, ``station_ft``, ...); default metres.
ERD (``ERDFILEV2.00``, UMTRI / ProVAL text form)
    Line 1 ``ERDFILEV2.00``; line 2 the storage description
    ``NCHAN, NPTS, ..., DX, ...`` (fields 1, 2 and 6 are used: channels, samples
    per channel, sample interval in XUNITS); keyword lines (8-character keyword
    field: ``TITLE``, ``SHORTNAM``, ``UNITSNAM``, ``XUNITS``, ...) up to ``END``;
    then NCHAN x NPTS numbers, one scan (all channels at one station) after
    another, free format.  Binary ERD data (a separate ``.bin`` file) is not read.
"""
import math
import os
import re
import tempfile

import numpy as np

from ._validate import integer, positive
from .profile import Profile

__all__ = ["read_profile", "read_profiles", "write_profile", "UNITS"]

#: Length units accepted in files and in ``units=`` (metres per unit).
UNITS = {"m": 1.0, "mm": 1e-3, "um": 1e-6, "µm": 1e-6, "cm": 1e-2, "in": 0.0254,
         "ft": 0.3048, "km": 1e3, "mi": 1609.344}

_STATION_NAMES = ("station", "stationing", "chainage", "distance", "dist", "x", "pos",
                  "position", "s", "sta")
_MISSING = {"", "nan", "na", "n/a", "null", "none", "-", "--"}


def _unit_factor(unit, what, source):
    key = unit.strip().lower()
    if key in ("inch", "inches", '"'):
        key = "in"
    if key in ("feet", "foot", "'"):
        key = "ft"
    if key in ("meter", "meters", "metre", "metres"):
        key = "m"
    if key in ("millimeter", "millimeters", "millimetre", "millimetres"):
        key = "mm"
    if key not in UNITS:
        raise ValueError(f"{source}: unknown {what} unit {unit!r}; accepted: {', '.join(UNITS)}")
    return UNITS[key]


def _split_name_unit(name):
    """'z (mm)' -> ('z', 'mm'); 'left_mm' -> ('left', 'mm'); 'z' -> ('z', None)."""
    s = name.strip()
    m = re.match(r"^(.*?)\s*[\(\[]\s*([^\)\]]+?)\s*[\)\]]\s*$", s)
    if m:
        return m.group(1).strip(), m.group(2)
    m = re.match(r"^(.*?)[_\s]+([A-Za-zµ]+)$", s)
    if m and m.group(2).lower() in UNITS:
        return m.group(1).strip(), m.group(2)
    return s, None


def _parse_float(tok, source, lineno, colno):
    t = tok.strip()
    if t.lower() in _MISSING:
        return math.nan
    try:
        return float(t)
    except ValueError:
        raise ValueError(f"{source}, line {lineno}: column {colno + 1} is {t!r}, "
                         f"expected a number") from None


def _gaps(z):
    """(count of NaN, number of gaps, longest run, start index of the longest run)."""
    bad = np.isnan(z)
    if not bad.any():
        return 0, 0, 0, -1
    d = np.diff(np.concatenate(([0], bad.view(np.int8), [0])))
    starts, ends = np.flatnonzero(d == 1), np.flatnonzero(d == -1)
    lengths = ends - starts
    k = int(np.argmax(lengths))
    return int(bad.sum()), len(starts), int(lengths[k]), int(starts[k])


def _handle_gaps(z, fill_gaps, source, label):
    count, ngaps, longest, start = _gaps(z)
    if count == 0:
        return z
    where = f"{source}: {label} has {count} missing value(s) (NaN) in {ngaps} gap(s), " \
            f"the longest {longest} sample(s) from sample {start}"
    if fill_gaps is None:
        raise ValueError(f"{where}; pass fill_gaps=N to fill gaps of up to N samples "
                         f"by linear interpolation")
    fill_gaps = integer(fill_gaps, "fill_gaps", lo=1)
    bad = np.isnan(z)
    if bad[0] or bad[-1]:
        raise ValueError(f"{where}; gaps at the start or end cannot be interpolated: "
                         f"trim the file")
    if longest > fill_gaps:
        raise ValueError(f"{where}, longer than fill_gaps={fill_gaps}")
    idx = np.arange(z.size)
    out = z.copy()
    out[bad] = np.interp(idx[bad], idx[~bad], z[~bad])
    return out


def _uniform(x, z, resample, source, first_line):
    """Check the station column; return (x0, dx, z) on a uniform grid."""
    d = np.diff(x)
    if np.any(d <= 0):
        i = int(np.flatnonzero(d <= 0)[0])
        raise ValueError(f"{source}, line {first_line[i + 1]}: station {x[i + 1]:g} does not "
                         f"increase (previous {x[i]:g}); stations must be strictly increasing")
    dx = (x[-1] - x[0]) / (x.size - 1)
    # stations printed with a few decimals: allow 0.1 % of dx of rounding
    dev = np.abs(d - dx)
    if resample is None:
        if dev.max() > 1e-3 * dx:
            i = int(np.argmax(dev))
            raise ValueError(
                f"{source}: the station spacing is irregular: it ranges from {d.min():g} to "
                f"{d.max():g} m (mean {dx:g} m; worst at line {first_line[i + 1]}); pass "
                f"resample=dx to interpolate linearly onto a uniform grid")
        return float(x[0]), float(dx), z
    step = positive(resample, "resample", "m")
    n = int(math.floor((x[-1] - x[0]) / step * (1 + 1e-12))) + 1
    if n < 2:
        raise ValueError(f"resample must be at most the profile length {x[-1] - x[0]:g} m, "
                         f"got {step:g}")
    xi = x[0] + step * np.arange(n)
    return float(x[0]), step, np.interp(xi, x, z)


def _detect_delimiter(line):
    for delim in ("\t", ";", ","):
        if delim in line:
            return delim
    return None  # whitespace


def _split(line, delim):
    return line.split(delim) if delim else line.split()


def _strip_comment(line):
    i = line.find("#")
    return (line[:i] if i >= 0 else line).strip()


def _looks_numeric(tokens):
    for t in tokens:
        s = t.strip()
        if s.lower() in _MISSING:
            continue
        try:
            float(s)
        except ValueError:
            return False
    return True


def _resolve(col, names, ncols, source, what):
    if isinstance(col, str):
        keys = [n.lower() for n in names] if names else []
        base = [_split_name_unit(n)[0].lower() for n in names] if names else []
        c = col.lower()
        if c in keys:
            return keys.index(c)
        if c in base:
            return base.index(c)
        raise ValueError(f"{source}: no {what} column named {col!r}; columns: "
                         f"{', '.join(names) if names else '(no header line)'}")
    i = integer(col, what, lo=-ncols, hi=ncols - 1)
    return i % ncols


def _parse_delimited(source, text):
    """(names or None, data (rows, ncols), line number of each row)."""
    names = None
    delim = None
    rows, linenos = [], []
    ncols = None
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = _strip_comment(raw)
        if not line:
            continue
        if ncols is None:
            delim = _detect_delimiter(line)
        tokens = [t.strip() for t in _split(line, delim)]
        if ncols is None:
            ncols = len(tokens)
            if not _looks_numeric(tokens):
                names = [t.strip().strip('"').strip("'") for t in tokens]
                continue
        if len(tokens) != ncols:
            raise ValueError(f"{source}, line {lineno}: {len(tokens)} column(s), expected "
                             f"{ncols} as on the first {'header' if names else 'data'} line")
        rows.append([_parse_float(t, source, lineno, c) for c, t in enumerate(tokens)])
        linenos.append(lineno)
    if not rows:
        raise ValueError(f"{source}: no data lines (the file is empty or only has a header "
                         f"and comments)")
    if len(rows) < 2:
        raise ValueError(f"{source}, line {linenos[0]}: only one data line; a profile needs "
                         f"at least 2 samples")
    return names, np.array(rows, dtype=np.float64), linenos


def _station_column(source, names, ncols, station, dx):
    if station is not None:
        if dx is not None:
            raise ValueError("give station= or dx=, not both")
        return _resolve(station, names, ncols, source, "station")
    if dx is not None:
        return None
    if names:
        for i, n in enumerate(names):
            if _split_name_unit(n)[0].lower() in _STATION_NAMES:
                return i
    if ncols >= 2:
        return 0
    raise ValueError(f"{source}: one column and no station column: pass dx= "
                     f"(the sample interval in m)")


def _delimited_profile(source, names, data, linenos, st_idx, z_idx, *, units, station_units,
                       dx, resample, fill_gaps, name):
    z_unit = units
    if z_unit is None and names:
        z_unit = _split_name_unit(names[z_idx])[1]
    zf = _unit_factor(z_unit or "m", "elevation", source)
    label = names[z_idx] if names else f"column {z_idx + 1}"
    z = _handle_gaps(data[:, z_idx] * zf, fill_gaps, source, label)
    short = _split_name_unit(label)[0] if names else label
    pname = name if name is not None else f"{os.path.basename(source)}:{short}"
    if st_idx is None:
        prof = Profile(z, positive(dx, "dx", "m"), name=pname)
        return prof.resample(positive(resample, "resample", "m")) if resample else prof
    x_unit = station_units
    if x_unit is None and names:
        x_unit = _split_name_unit(names[st_idx])[1]
    x = data[:, st_idx] * _unit_factor(x_unit or "m", "station", source)
    if np.isnan(x).any():
        i = int(np.flatnonzero(np.isnan(x))[0])
        raise ValueError(f"{source}, line {linenos[i]}: missing station value")
    x0, step, z = _uniform(x, z, resample, source, linenos)
    return Profile(z, step, x0=x0, name=pname)


def _erd_fields(line, source, lineno):
    toks = [t for t in re.split(r"[,\s]+", line.strip()) if t]
    if len(toks) < 6:
        raise ValueError(f"{source}, line {lineno}: ERD storage line has {len(toks)} field(s), "
                         f"expected at least 6 (NCHAN, NPTS, ..., DX, ...)")
    try:
        nchan, npts = int(toks[0]), int(toks[1])
    except ValueError:
        raise ValueError(f"{source}, line {lineno}: ERD storage line must start with the "
                         f"integer channel and sample counts, got {toks[0]!r}, {toks[1]!r}") from None
    try:
        step = float(toks[5])
    except ValueError:
        raise ValueError(f"{source}, line {lineno}: ERD field 6 (sample interval) is "
                         f"{toks[5]!r}, expected a number") from None
    if nchan < 1 or npts < 2:
        raise ValueError(f"{source}, line {lineno}: ERD needs at least 1 channel and 2 samples, "
                         f"got NCHAN={nchan}, NPTS={npts}")
    if not (step > 0 and math.isfinite(step)):
        raise ValueError(f"{source}, line {lineno}: ERD sample interval must be > 0, got {step:g}")
    return nchan, npts, step


def _erd_list(value, nchan):
    """Per-channel names: whitespace separated, else in 8-character fields."""
    parts = value.split()
    if len(parts) == nchan:
        return parts
    if nchan > 1 and len(value) > 8 * (nchan - 1):
        fields = [value[8 * i:8 * (i + 1)].strip() for i in range(nchan)]
        if all(fields):
            return fields
    return None


def _read_erd_all(path, text, *, units, resample, fill_gaps, name):
    source = os.fspath(path)
    lines = text.splitlines()
    if not lines or not lines[0].strip().upper().startswith("ERDFILEV"):
        raise ValueError(f"{source}, line 1: expected 'ERDFILEV2.00' (ERD header), "
                         f"got {lines[0][:20] if lines else ''!r}")
    if len(lines) < 3:
        raise ValueError(f"{source}: ERD file ends after {len(lines)} line(s); expected the "
                         f"storage line, keyword lines and END")
    nchan, npts, step = _erd_fields(lines[1], source, 2)
    keys = {}
    end = None
    for i in range(2, len(lines)):
        raw = lines[i]
        if raw.strip().upper() == "END":
            end = i
            break
        if raw.strip():
            keys[raw[:8].strip().upper()] = raw[8:].rstrip()
    if end is None:
        raise ValueError(f"{source}: ERD header has no END line (expected after the keyword "
                         f"lines, before the data)")
    values, where = [], []
    for i in range(end + 1, len(lines)):
        for tok in re.split(r"[,\s]+", lines[i].strip()):
            if tok:
                values.append(_parse_float(tok, source, i + 1, len(values) % nchan))
                where.append(i + 1)
    need = nchan * npts
    if len(values) < need:
        raise ValueError(f"{source}, line {len(lines)}: ERD data ends after {len(values)} "
                         f"value(s); the header promises {nchan} channel(s) x {npts} samples "
                         f"= {need}")
    if len(values) > need:
        raise ValueError(f"{source}, line {where[need]}: more ERD data than the header's "
                         f"{nchan} channel(s) x {npts} samples")
    data = np.array(values, dtype=np.float64).reshape(npts, nchan)

    xunit = keys.get("XUNITS", "").strip() or "m"
    step *= _unit_factor(xunit, "XUNITS", source)
    unames = _erd_list(keys.get("UNITSNAM", ""), nchan)
    shortn = _erd_list(keys.get("SHORTNAM", ""), nchan) or [f"channel {c}" for c in range(nchan)]
    x0 = 0.0
    if "XSTART" in keys:
        try:
            x0 = float(keys["XSTART"].split()[0]) * _unit_factor(xunit, "XUNITS", source)
        except (ValueError, IndexError):
            raise ValueError(f"{source}: XSTART {keys['XSTART']!r} is not a number") from None
    out = []
    for c in range(nchan):
        u = units if units is not None else (unames[c] if unames else None)
        if u is None:
            raise ValueError(f"{source}: no elevation units (UNITSNAM line missing or not one "
                             f"per channel): pass units=")
        z = _handle_gaps(data[:, c] * _unit_factor(u, "elevation", source), fill_gaps,
                         source, shortn[c])
        pname = name if name is not None else f"{os.path.basename(source)}:{shortn[c]}"
        p = Profile(z, step, x0=x0, name=pname)
        out.append(p.resample(positive(resample, "resample", "m")) if resample else p)
    return out, shortn


def _read_text(path):
    try:
        with open(path, "rb") as f:
            raw = f.read()
    except OSError as exc:
        raise ValueError(f"cannot read profile file {os.fspath(path)!r}: {exc.strerror}") from None
    if b"\x00" in raw[:4096]:
        raise ValueError(f"{os.fspath(path)}: binary file, expected text (CSV/TXT or ERD)")
    return raw.decode("utf-8", errors="replace").lstrip("\ufeff")


def _check_format(fmt):
    if fmt is not None and (not isinstance(fmt, str) or fmt.lower() not in ("csv", "txt", "erd")):
        raise ValueError(f"format must be 'csv', 'txt' or 'erd', got {fmt!r}")


def _format(path, text, fmt):
    if fmt is not None:
        return "erd" if fmt.lower() == "erd" else "csv"
    if text.lstrip()[:8].upper().startswith("ERDFILEV") or os.fspath(path).lower().endswith(".erd"):
        return "erd"
    return "csv"


def read_profile(path, *, format=None, channel=None, column=None, station=None, units=None,
                 station_units=None, dx=None, resample=None, fill_gaps=None, name=None):
    """Read one measured road profile from a CSV/TXT or ERD file.

    Parameters
    ----------
    path : str or path-like
        The file.
    format : {'csv', 'txt', 'erd'}, optional
        Default: ERD if the file starts with ``ERDFILEV`` or ends in ``.erd``, else CSV/TXT.
    channel : int, optional
        Which elevation channel (wheel path), 0-based: ERD channels, or the CSV
        elevation columns other than the station column.  Needed when there are several.
    column : str or int, optional
        CSV only: the elevation column by header name (with or without its unit) or index.
    station : str or int, optional
        CSV only: the station column; default a column named station/chainage/distance/x,
        else the first column (none if ``dx`` is given).
    units : str, optional
        Elevation unit ('m', 'mm', 'in', 'ft', ...), overriding the file's.  Default: from
        the header (``z_mm``, ``z (mm)``, ERD ``UNITSNAM``), else metres.
    station_units : str, optional
        CSV station unit, likewise; ERD uses ``XUNITS``.
    dx : float, optional
        CSV without a station column: the sample interval [m].
    resample : float, optional
        Interpolate linearly onto a uniform grid of this spacing [m].  Needed for an
        irregular station column, which is otherwise an error.
    fill_gaps : int, optional
        Fill runs of missing values (NaN, empty fields) of up to this many samples by
        linear interpolation.  Default: missing values are an error that reports them.
    name : str, optional
        Label of the returned profile; default ``file:column``.

    Returns
    -------
    Profile
        Elevations [m] on a uniform grid, ``x0`` the first station [m].

    Raises
    ------
    ValueError
        A malformed file (with the file name, line number and what was expected),
        missing values, irregular stations, or an ambiguous channel choice.

    Examples
    --------
    >>> import dynrough as dr
    >>> p = dr.read_profile(dr.datasets.czech_road_path())
    >>> p.dx, len(p)
    (0.25, 2177)
    """
    _check_format(format)
    text = _read_text(path)
    if _format(path, text, format) == "erd":
        if column is not None or station is not None or dx is not None or station_units is not None:
            raise ValueError("column=, station=, dx= and station_units= are for CSV/TXT files; "
                             "an ERD file states its channels, spacing and units")
        profiles, names = _read_erd_all(path, text, units=units, resample=resample,
                                        fill_gaps=fill_gaps, name=name)
        if channel is None:
            if len(profiles) > 1:
                raise ValueError(f"{os.fspath(path)}: {len(profiles)} channels "
                                 f"({', '.join(names)}): choose one with channel= "
                                 f"(0..{len(profiles) - 1}) or use read_profiles")
            return profiles[0]
        return profiles[integer(channel, "channel", lo=0, hi=len(profiles) - 1)]
    source = os.fspath(path)
    names, data, linenos = _parse_delimited(source, text)
    ncols = data.shape[1]
    st_idx = _station_column(source, names, ncols, station, dx)
    elev_cols = [i for i in range(ncols) if i != st_idx]
    if column is not None and channel is not None:
        raise ValueError("give column= or channel=, not both")
    if column is not None:
        z_idx = _resolve(column, names, ncols, source, "column")
        if z_idx == st_idx:
            raise ValueError(f"{source}: column {column!r} is the station column")
    elif channel is not None:
        z_idx = elev_cols[integer(channel, "channel", lo=0, hi=len(elev_cols) - 1)]
    elif len(elev_cols) > 1:
        listed = ", ".join(names[i] if names else f"column {i + 1}" for i in elev_cols)
        raise ValueError(f"{source}: {len(elev_cols)} elevation columns ({listed}): "
                         f"choose one with column= or channel=")
    else:
        z_idx = elev_cols[0]
    return _delimited_profile(source, names, data, linenos, st_idx, z_idx, units=units,
                              station_units=station_units, dx=dx, resample=resample,
                              fill_gaps=fill_gaps, name=name)


def read_profiles(path, *, format=None, units=None, station_units=None, dx=None,
                  resample=None, fill_gaps=None):
    """Read every elevation channel of a CSV/TXT or ERD file (e.g. left and right wheel paths).

    Same options as :func:`read_profile`; returns a list of :class:`Profile`, one per channel.

    Examples
    --------
    >>> import dynrough as dr
    >>> [p.dx for p in dr.read_profiles(dr.datasets.czech_road_path())]
    [0.25]
    """
    _check_format(format)
    text = _read_text(path)
    if _format(path, text, format) == "erd":
        return _read_erd_all(path, text, units=units, resample=resample, fill_gaps=fill_gaps,
                             name=None)[0]
    source = os.fspath(path)
    names, data, linenos = _parse_delimited(source, text)
    st_idx = _station_column(source, names, data.shape[1], None, dx)
    return [_delimited_profile(source, names, data, linenos, st_idx, i, units=units,
                               station_units=station_units, dx=dx, resample=resample,
                               fill_gaps=fill_gaps, name=None)
            for i in range(data.shape[1]) if i != st_idx]


def write_profile(profiles, path, *, format=None, units="mm", title=None):
    """Write one or several profiles (same grid) to a CSV or ERD file, atomically.

    The file appears complete or not at all: it is written to a temporary file
    beside `path` and renamed.  :func:`read_profile` reads it back exactly to the
    printed precision (9 significant digits in `units`).

    Parameters
    ----------
    profiles : Profile or sequence of Profile
        Channels on one grid (same length, dx and x0).
    path : str or path-like
        Destination; ``.erd`` selects ERD unless `format` is given.
    format : {'csv', 'erd'}, optional
        Default ERD for ``.erd``, else CSV (``station_m,<name>_<units>`` header).
    units : {'m', 'mm', 'in', 'ft', ...}
        Elevation unit in the file. Default 'mm'.
    title : str, optional
        ERD TITLE line / CSV comment.

    Examples
    --------
    >>> import os, tempfile, numpy as np, dynrough as dr
    >>> p = dr.Profile(np.array([0.0, 0.001, -0.002]), dx=0.25)
    >>> path = os.path.join(tempfile.mkdtemp(), "road.erd")
    >>> dr.write_profile(p, path)
    >>> np.allclose(dr.read_profile(path).z, p.z)
    True
    """
    if isinstance(profiles, Profile):
        profiles = [profiles]
    profiles = list(profiles)
    if not profiles or not all(isinstance(p, Profile) for p in profiles):
        raise ValueError("profiles must be a Profile or a non-empty sequence of Profile")
    first = profiles[0]
    for p in profiles[1:]:
        if len(p) != len(first) or p.dx != first.dx or p.x0 != first.x0:
            raise ValueError("profiles must share one grid (length, dx and x0)")
    _check_format(format)
    factor = _unit_factor(units, "elevation", "units")
    fmt = (format or ("erd" if os.fspath(path).lower().endswith(".erd") else "csv")).lower()
    z = np.column_stack([p.z for p in profiles]) / factor
    names = [re.sub(r"[^A-Za-z0-9]+", "_", (p.name or f"z{i}").split(":")[-1]).strip("_")[:7]
             or f"z{i}" for i, p in enumerate(profiles)]   # 7 + a space: fields stay apart
    if fmt == "erd":
        lines = ["ERDFILEV2.00",
                 f"{z.shape[1]:5d},{z.shape[0]:8d},{-1:6d},{1:6d},{5:6d},{first.dx:14.7g},{-1:6d},",
                 f"TITLE   {title or 'dynrough profile'}",
                 "SHORTNAM" + "".join(f"{n:<8s}" for n in names),
                 "UNITSNAM" + "".join(f"{units:<8s}" for _ in names),
                 "XUNITS  m", f"XSTART  {first.x0:.9g}", "END"]
        body = [" ".join(f"{v:.9g}" for v in row) for row in z]
    else:
        lines = [f"# {title}"] if title else []
        lines.append(",".join(["station_m"] + [f"{n}_{units}" for n in names]))
        x = first.x
        body = [",".join([f"{xi:.9g}"] + [f"{v:.9g}" for v in row]) for xi, row in zip(x, z)]
    directory = os.path.dirname(os.path.abspath(os.fspath(path)))
    fd, tmp = tempfile.mkstemp(prefix=".dynrough-", suffix=".tmp", dir=directory)
    try:
        with os.fdopen(fd, "w") as f:
            f.write("\n".join(lines + body) + "\n")
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise

"""Import and export of measured road profiles: delimited text (CSV/TXT) and UMTRI ERD.

Every reader returns :class:`dynrough.Profile` objects with elevations in metres on
a uniform grid, whole or, with ``chunksize=N``, as an iterator of consecutive
chunks that never holds the file in memory.  A malformed file raises
``ValueError`` naming the file, the line number and what was expected; every
message names the option that fixes it both as a keyword and as the command-line
flag (``fill_gaps=N`` / ``--fill-gaps N``) and quotes at most a few hundred
characters of the file.

Numbers are read by a C tokenizer (``csrc/tokenize.c``): the value of a token in
a unit is the double nearest to ``token x factor``, rounded once (the factors of
m, mm, um, cm, km, in, ft and mi are exact decimals), independent of the locale.
:func:`write_profile` writes the shortest decimals that read back bit-identical,
and refuses, before writing anything, what could not be read back.

Supported layouts
-----------------
CSV/TXT
    Comma, semicolon, tab, bar or blank separated columns (detected, or
    ``delimiter=``), decimal point or comma (``decimal=','``), ``#`` comments, an
    optional preamble of free text and an optional header line of column names
    with units (``z_mm``, ``z (inches)``, ``Distance (ft)``, ``z [µm]``); a station
    column plus elevation columns, or elevation columns alone with ``dx=``.
ERD (``ERDFILEV2.00``, UMTRI / ProVAL text form)
    Line 1 ``ERDFILEV2.00``; line 2 the storage description
    ``NCHAN, NPTS, ..., DX, ...`` (fields 1, 2 and 6: channels, samples per channel,
    sample interval in XUNITS); keyword lines (8-character keyword field:
    ``TITLE``, ``SHORTNAM``, ``UNITSNAM``, ``XUNITS``, ``XSTART``) up to ``END``; then
    NCHAN x NPTS numbers, one scan after another, free format.

See ``docs/formats.md`` for the rules (units, preambles, spacing, gaps, limits).
"""
import itertools
import math
import operator
import os
import re
import stat
import sys
import unicodedata
import warnings

import numpy as np

from . import _core, _limits
from ._atomic import atomic_write
from ._validate import integer, positive
from ._validate import path as _path_arg
from .profile import Profile

__all__ = ["read_profile", "read_profiles", "write_profile", "ProfileChunks",
           "ProfileFileError", "UNITS"]

#: Length units accepted in files and in ``units=`` (metres per unit).
UNITS = {"m": 1.0, "mm": 1e-3, "um": 1e-6, "cm": 1e-2, "km": 1e3, "in": 0.0254,
         "ft": 0.3048, "mi": 1609.344}

# The exact decimal factor of each unit: metres = value x mul x 10^exp10.
_EXACT = {"m": (1, 0), "mm": (1, -3), "um": (1, -6), "cm": (1, -2), "km": (1, 3),
          "in": (254, -4), "ft": (3048, -4), "mi": (1609344, -3)}

# Every spelling of a unit we recognise (lower case) -> the unit.
_SPELLINGS = {}
for _unit, _words in {
        "m": "m meter meters metre metres", "mm": "mm millimeter millimeters millimetre millimetres",
        "um": "um µm μm micron microns micrometer micrometers micrometre micrometres",
        "cm": "cm centimeter centimeters centimetre centimetres",
        "km": "km kilometer kilometers kilometre kilometres",
        "in": 'in in. inch inches "', "ft": "ft ft. foot feet '", "mi": "mi mile miles"}.items():
    for _w in _words.split():
        _SPELLINGS[_w] = _unit
_ACCEPTED = "m, mm, um (µm, micron), cm, km, in (inch, inches), ft (foot, feet), mi"

_STATION_NAMES = ("station", "stationing", "chainage", "distance", "dist", "x", "pos",
                  "position", "s", "sta", "odometer")
_MISSING = {"", "nan", "+nan", "-nan", "na", "n/a", "null", "none", "-", "--"}

# Bounds on what a profile file may look like (issue 14): refused beyond these.
MAX_LINE = 256 * 1024        # bytes in one line
MAX_COLUMNS = 4096           # fields in one line (the C tokenizer's DR_TOK_MAX_COLS)
_BLOCK = 1 << 20             # bytes read at a time
_HEAD_LINES = 2000           # lines looked at to find the header and the data
_WINDOW = 1 << 16            # stations the spacing is estimated from (whole or streamed)
_MSG = 300                   # characters of the file quoted in a message, at most

# Costs per operation for dr.limits, measured on the team's 2-core x86-64 machine under
# load (an estimate to within a factor of a few, rounded up): the tokenizer 52 ns a value
# (a whole read of a 4e6-row CSV), np.interp 6 ns an output sample, one streamed chunk
# 8 us of Python (Profile objects and a copy).
_SECONDS_PER_VALUE = 5e-8
_SECONDS_PER_RESAMPLED = 1e-8
_SECONDS_PER_CHUNK = 2e-5      # making one Profile chunk (Python objects, a copy)

_PKG_DIR = os.path.dirname(os.path.abspath(__file__))

_TOK_NUMBER, _TOK_FIELDS, _TOK_LONG, _TOK_BINARY, _TOK_RANGE, _TOK_DIGITS = 1, 2, 3, 4, 5, 6


# ---------------------------------------------------------------- messages

def _clip(text, limit=80):
    """A piece of the file, quoted and cut to `limit` characters."""
    text = str(text)
    if len(text) > limit:
        return repr(text[:limit]) + f"... ({len(text)} characters)"
    return repr(text)


def _names_list(names, limit=12):
    shown = ", ".join(str(n)[:40] for n in names[:limit])
    return shown + (f", ... ({len(names)} in all)" if len(names) > limit else "")


class ProfileFileError(ValueError):
    """A profile file or an importer option that cannot be read as asked (a ValueError).

    Attributes
    ----------
    line : int or None
        The file line the message is about (the first one it names), if any.

    Examples
    --------
    >>> import io, dynrough as dr
    >>> try:
    ...     dr.read_profile(io.StringIO("x,z_mm\\n0,1\\n0.25,oops\\n"))
    ... except dr.io.ProfileFileError as e:
    ...     e.line
    3
    """

    def __init__(self, msg):
        super().__init__(msg)
        m = re.search(r"\bline (\d+)", msg)
        self.line = int(m.group(1)) if m else None


def _fail(msg):
    """Raise ProfileFileError(msg), cut to a few hundred characters."""
    if len(msg) > 2 * _MSG:
        msg = msg[:2 * _MSG] + " ..."
    raise ProfileFileError(msg)


def _opt(key, value="N", flag=None):
    """How to pass an option, for the API and the command line: fill_gaps=N (--fill-gaps N)."""
    flag = flag or "--" + key.replace("_", "-")
    return f"{key}={value} ({flag} {value.strip(chr(39))})"


def _warn(msg):
    """A one-line DynroughWarning attributed to the caller outside dynrough."""
    level, f = 1, sys._getframe(1)
    while f is not None and f.f_code.co_filename.startswith(_PKG_DIR):
        f = f.f_back
        level += 1
    warnings.warn(msg, _core.DynroughWarning, stacklevel=level)


# ---------------------------------------------------------------- units

def _canonical_unit(unit, what, source, option=None):
    """The unit key of a spelling, or a ValueError naming `what` and the spellings."""
    how = f" ({option}= / --{option.replace('_', '-')})" if option else ""
    if not isinstance(unit, str):
        _fail(f"{what}{how} must be a unit name such as 'mm' or 'in', got {unit!r}")
    key = unit.strip().lower()
    if key in _SPELLINGS:
        return _SPELLINGS[key]
    _fail(f"{source}: unknown {what} {_clip(unit, 40)}{how}; accepted: {_ACCEPTED}")


def _split_name_unit(name):
    """'z (mm)' -> ('z', 'mm', True); 'left_inches' -> ('left', 'in', False);
    'z' -> ('z', None, False).  The flag says the unit text was bracketed (a
    bracketed text must be a known unit); the unit is the text as written."""
    s = name.strip()
    m = re.match(r"^(.*?)\s*[\(\[\{]\s*([^\)\]\}]*?)\s*[\)\]\}]\s*$", s)
    if m:
        return m.group(1).strip(), m.group(2), True
    m = re.match(r"^(.*?)[_\s\-]+([^\W\d_]+\.?|\"|')$", s)
    if m and m.group(2).lower() in _SPELLINGS and m.group(1).strip():
        return m.group(1).strip(), m.group(2), False
    return s, None, False


def _column_unit(name, what, source, option):
    """The unit key of a header name, None if it states none; refuses unknown units."""
    base, unit, bracketed = _split_name_unit(name)
    if unit is None:
        return None
    key = unit.strip().lower()
    if key in _SPELLINGS:
        return _SPELLINGS[key]
    _fail(f"{source}: the header {_clip(name, 60)} gives the {what} unit {_clip(unit, 30)}, "
          f"which dynrough does not know (it knows {_ACCEPTED}); state the unit with "
          f"{_opt(option, 'UNIT')}")


def _scale(unit):
    return _EXACT[unit] if unit is not None else (1, 0)


def _number(token, source, what, *, unit="m", decimal="."):
    """One number from a header field (ERD DX, XSTART, metadata), exactly as the data."""
    mul, e10 = _EXACT[unit]
    raw = token.encode("latin-1", "replace") if isinstance(token, str) else token
    status, value = _core._tok_number(raw, ord(decimal), mul, e10)
    if status != 0 or not math.isfinite(value):
        _fail(f"{source}: {what} is {_clip(token, 40)}, expected a finite number")
    return value


# ---------------------------------------------------------------- sources

class _Source:
    """A regular file open for bounded reads.  Closes only what it opened: a caller's
    descriptor or file object stays open (and positioned after what was read)."""

    def __init__(self, path):
        self.file = None
        self.owned = False
        self.text = False
        self.size = 0          # 0: unknown (an in-memory file)
        if isinstance(path, bool):
            raise TypeError(f"path must be a file name, an open file or a file descriptor, "
                            f"got {path!r}")
        if isinstance(path, int):
            self.name = f"file descriptor {path}"
            if not 0 <= path < 2 ** 31:
                _fail(f"path: file descriptor {_clip(str(path), 40)} is out of range")
            self._check_fd(path)
            self.file = open(path, "rb", buffering=0, closefd=False)
        elif isinstance(path, (str, bytes, os.PathLike)):
            p = os.fspath(path)
            self.name = os.fsdecode(p) if isinstance(p, bytes) else p
            if "\0" in self.name:
                _fail(f"the file name {_clip(self.name, 60)} contains a NUL character")
            flags = (os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0) |
                     getattr(os, "O_NOCTTY", 0) | getattr(os, "O_BINARY", 0))
            try:
                fd = os.open(p, flags)   # O_NONBLOCK: a FIFO does not block the open
            except OSError as exc:
                _fail(f"cannot read profile file {_clip(self.name, 200)}: "
                      f"{exc.strerror or exc}")
            try:
                self._check_fd(fd)
            except BaseException:
                os.close(fd)
                raise
            self.file = os.fdopen(fd, "rb", buffering=0)
            self.owned = True
        elif hasattr(path, "read"):
            name = getattr(path, "name", None)
            self.name = name if isinstance(name, str) else f"<{type(path).__name__}>"
            try:
                fd = path.fileno()
            except (OSError, AttributeError, ValueError):
                fd = None   # an in-memory file (io.BytesIO, io.StringIO)
            if fd is not None:
                self._check_fd(fd)
            self.file = path
            try:
                probe = path.read(0)
            except Exception as exc:
                _fail(f"cannot read from {_clip(self.name, 100)}: {exc}")
            self.text = isinstance(probe, str)
        else:
            raise TypeError(f"path must be a file name (str, bytes or os.PathLike), an open "
                            f"file or a file descriptor, got {type(path).__name__}")
        self.short = os.path.basename(self.name) or self.name

    def _check_fd(self, fd):
        try:
            st = os.fstat(fd)
        except OSError as exc:
            _fail(f"cannot read profile file {_clip(self.name, 200)}: {exc.strerror or exc}")
        if not stat.S_ISREG(st.st_mode):
            kind = ("a directory" if stat.S_ISDIR(st.st_mode) else
                    "a FIFO (named pipe)" if stat.S_ISFIFO(st.st_mode) else
                    "a character device" if stat.S_ISCHR(st.st_mode) else
                    "a block device" if stat.S_ISBLK(st.st_mode) else
                    "a socket" if stat.S_ISSOCK(st.st_mode) else "not a regular file")
            _fail(f"{_clip(self.name, 200)} is {kind}: dynrough reads profiles from regular "
                  f"files only (copy the data into a file first)")
        self.size = st.st_size

    def readinto(self, mv):
        if self.text:
            s = self.file.read(max(1, len(mv) // 4))
            b = s.encode("utf-8")
            mv[:len(b)] = b
            return len(b)
        f = self.file
        if hasattr(f, "readinto"):
            n = f.readinto(mv)
            return n or 0
        b = f.read(len(mv))
        mv[:len(b)] = b
        return len(b)

    def close(self):
        if self.owned and self.file is not None:
            self.file.close()
        self.file = None


class _Text:
    """A byte buffer over a source: bounded reads, complete lines for the tokenizer."""

    def __init__(self, src):
        self.src = src
        self.buf = bytearray(_BLOCK + 2 * MAX_LINE)
        self.pos = 0          # parse position in buf
        self.filled = 0       # bytes in buf
        self.offset = 0       # file offset of buf[0]
        self.eof = False
        self.last_byte = None

    def more(self):
        """Read another block (compacting the buffer first); False at end of file."""
        if self.eof:
            return False
        if self.pos:
            rest = self.filled - self.pos
            self.buf[:rest] = self.buf[self.pos:self.filled]
            self.offset += self.pos
            self.filled, self.pos = rest, 0
        room = len(self.buf) - self.filled
        if room == 0:
            return True   # a line longer than MAX_LINE: the tokenizer reports it
        n = self.src.readinto(memoryview(self.buf)[self.filled:])
        if n == 0:
            self.eof = True
            return False
        self.filled += n
        self.last_byte = self.buf[self.filled - 1]
        return True

    def head(self, nbytes):
        while self.filled - self.pos < nbytes and self.more():
            pass
        return bytes(self.buf[self.pos:min(self.filled, self.pos + nbytes)])


# ---------------------------------------------------------------- sniffing

_BLANKS = " \t\r\f\v"
_BLANK_RE = re.compile(r"[ \t\r\f\v]+")


def _split_fields(line, delim):
    if delim is None:
        line = line.strip(_BLANKS)
        return _BLANK_RE.split(line) if line else []
    return [t.strip(_BLANKS) for t in line.split(delim)]


def _number_re(decimal):
    d = re.escape(decimal)
    return re.compile(rf"^[+-]?(\d+({d}\d*)?|{d}\d+)([eEdD][+-]?\d+)?$")


def _numeric(fields, num_re):
    """All fields numbers or missing markers, at least one a number."""
    seen = False
    for t in fields:
        if len(t) >= 2 and t[0] == t[-1] == '"':
            t = t[1:-1].strip(_BLANKS)
        if t.lower() in _MISSING:
            continue
        if not num_re.match(t):
            return False
        seen = True
    return seen


def _decode(raw):
    """Header text: UTF-8, else Windows-1252 / Latin-1 (a Latin-1 µ stays µ)."""
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError:
        try:
            return raw.decode("cp1252")
        except UnicodeDecodeError:
            return raw.decode("latin-1")


def _head_lines(text, source):
    """The first lines of a file: [(lineno, start offset, raw bytes)], the line break, and
    whether the head holds the whole file."""
    head = text.head(_BLOCK)
    whole = text.eof and text.filled - text.pos == len(head)
    if head.startswith(b"\xff\xfe") or head.startswith(b"\xfe\xff"):
        _fail(f"{source}: UTF-16 text: save the file as UTF-8 or ASCII (CSV/TXT or ERD)")
    bom = 3 if head.startswith(b"\xef\xbb\xbf") else 0
    eol = b"\n" if b"\n" in head else (b"\r" if b"\r" in head else b"\n")
    nul = head.find(b"\0")
    if nul >= 0:
        _fail(f"{source}: binary file (a NUL byte on line {head[:nul].count(eol) + 1}), "
              f"expected text (CSV/TXT or ERD)")
    # split in C (bytes.split), not a find() a line in Python: this runs once a file, and a
    # survey reads thousands of small files
    parts = head[bom:].split(eol, _HEAD_LINES)
    rest = None
    if len(parts) > _HEAD_LINES:          # _HEAD_LINES complete lines; the rest unexamined
        parts = parts[:_HEAD_LINES]
    else:
        rest = parts.pop()                # after the last line break
    sizes = list(map(len, parts))
    if sizes and max(sizes) > MAX_LINE:
        lineno = next(i for i, n in enumerate(sizes, start=1) if n > MAX_LINE)
        _fail(f"{source}, line {lineno}: longer than {MAX_LINE // 1024} KiB; not a "
              f"profile file")
    starts = list(itertools.accumulate(map(operator.add, sizes, itertools.repeat(len(eol))),
                                       initial=bom))
    lines = list(zip(range(1, len(parts) + 1), starts, parts))
    if rest is not None:
        if whole and rest:
            lines.append((len(parts) + 1, starts[-1], rest))
        elif not whole and len(rest) > MAX_LINE:
            _fail(f"{source}, line {len(parts) + 1}: longer than {MAX_LINE // 1024} KiB; not a "
                  f"profile file")
    return lines, eol, whole, bom


def _strip_comment(line):
    i = line.find("#")
    return line[:i] if i >= 0 else line


class _CsvLayout:
    """What the head of a delimited file says: preamble, header, delimiter, columns."""

    def __init__(self, text, source, *, decimal, delimiter, skip):
        lines, eol, whole, bom = _head_lines(text, source)
        self.eol = eol
        self.names = None
        self.header_line = None
        self.dx_meta = None
        dec = decimal or "."
        first = 0
        if skip is not None:
            skip = integer(skip, "skip", lo=0)
            if skip >= len(lines):
                _fail(f"{source}: skip={_clip(str(skip), 40)} reaches beyond the "
                      f"{'file' if whole else 'first'} {len(lines)} lines")
            first = skip
        found = self._find_data(lines, first, dec, delimiter, strict=True)
        if found is None:
            found = self._find_data(lines, first, dec, delimiter, strict=False)
        if found is None:
            self._no_data(lines, first, source, decimal, delimiter)
        k, delim, fields = found
        self.delim = delim
        self.decimal = dec
        self.trailing = delim is not None and len(fields) > 1 and fields[-1] == ""
        self.ncols = len(fields) - self.trailing
        lineno, offset, _ = lines[k]
        if self.ncols > MAX_COLUMNS:
            _fail(f"{source}, line {lineno}: {self.ncols} fields, more than the {MAX_COLUMNS} "
                  f"a profile file may have")
        self.data_line = lineno
        self.data_offset = offset
        self.sample = [raw for _, _, raw in lines[k:k + 200]]
        # the header: the last non-blank, non-comment line before the data; failing that, a
        # comment line right above the data that fits it (np.savetxt's header="station_m z")
        above = None
        for j in range(k - 1, first - 1, -1):
            raw = _decode(lines[j][2])
            body = _strip_comment(raw).strip(_BLANKS)
            if not raw.strip(_BLANKS):
                continue
            if above is None:
                above = (j, raw)
            if not body:
                continue
            names = self._header_fields(body)
            if names is not None:
                self.names = names
                self.header_line = lines[j][0]
            break
        if self.names is None and above is not None and above[0] == k - 1:
            text_above = above[1].strip(_BLANKS)
            if text_above.startswith("#"):
                names = self._header_fields(text_above.lstrip("#").strip(_BLANKS))
                # only names without blanks: free text ("# measured 2019, in mm") is no header
                if names is not None and not any(_BLANK_RE.search(n) or not n for n in names):
                    self.names, self.header_line = names, lines[k - 1][0]
        for j in range(first, k):
            raw = _decode(lines[j][2]).strip(_BLANKS)
            m = re.match(r"^#\s*dynrough\b.*?\bdx_m\s*=\s*([^\s,;]+)", raw)
            if m:
                status, value = _core._tok_number(m.group(1).encode("latin-1", "replace"),
                                                  ord("."), 1, 0)
                if status == 0 and math.isfinite(value) and value > 0:
                    self.dx_meta = value
        if decimal is None and delimiter is None and delim == "," and \
                self._comma_decimal_likely():
            _fail(f"{source}, line {lineno}: the commas look like decimal commas "
                  f"({_clip(lines[k][2].decode('latin-1').strip(), 60)}): pass "
                  f"{_opt('decimal', chr(39) + ',' + chr(39))} if they are, or "
                  f"{_opt('delimiter', chr(39) + ',' + chr(39))} if they separate columns")

    @staticmethod
    def _candidates(line, decimal, delimiter):
        if delimiter is not None:
            return [None if delimiter in (" ", "whitespace") else delimiter]
        out = [d for d in ("\t", ";", ",", "|") if d in line and d != decimal]
        return out + [None]

    def _find_data(self, lines, first, decimal, delimiter, strict):
        num_re = _number_re(decimal)
        # lazily: the data usually start within the first lines of a head of 2000
        body = ((i, b) for i, b in ((i, _strip_comment(lines[i][2].decode("latin-1")))
                                    for i in range(first, len(lines))) if b.strip(_BLANKS))
        cur = next(body, None)
        while cur is not None:
            i, line = cur
            nxt_line = next(body, None)
            for delim in self._candidates(line, decimal, delimiter):
                fields = _split_fields(line, delim)
                if not _numeric(fields, num_re):
                    continue
                if strict:
                    if nxt_line is None:
                        break
                    nxt = _split_fields(nxt_line[1], delim)
                    if len(nxt) != len(fields) or not _numeric(nxt, num_re):
                        break
                return i, delim, fields
            cur = nxt_line
        return None

    def _no_data(self, lines, first, source, decimal, delimiter):
        if decimal is None and self._find_data(lines, first, ",", delimiter, strict=False):
            k = self._find_data(lines, first, ",", delimiter, strict=False)[0]
            _fail(f"{source}, line {lines[k][0]}: the numbers have a decimal comma "
                  f"({_clip(lines[k][2].decode('latin-1').strip(), 60)}): pass "
                  f"{_opt('decimal', chr(39) + ',' + chr(39))}")
        if not lines or all(not _strip_comment(r.decode("latin-1")).strip(_BLANKS)
                            for _, _, r in lines):
            _fail(f"{source}: no data lines (the file is empty or only has comments)")
        last = lines[-1][0]
        _fail(f"{source}: no data lines: none of lines {lines[0][0]}-{last} is a row of "
              f"numbers (the file has only a header and text, or a delimiter other than "
              f"tab, ';', ',', '|' or blanks: pass {_opt('delimiter', chr(39) + ';' + chr(39))})")

    def _header_fields(self, body):
        """The header names if `body` splits into the data's field count, else None."""
        num_re = _number_re(self.decimal)
        tries = [_split_fields(body, self.delim)]
        if self.delim is None:
            tries.append([t for t in re.split(r"\t|[ \f\v]{2,}", body.strip(_BLANKS)) if t])
        for fields in tries:
            if self.trailing and len(fields) == self.ncols + 1 and fields[-1] == "":
                fields = fields[:-1]
            if len(fields) == self.ncols and not _numeric(fields, num_re):
                return [f.strip().strip('"').strip("'").strip() for f in fields]
        return None

    def _comma_decimal_likely(self):
        """Comma-separated integers with a leading zero after a comma ('0,05'): a decimal
        comma read as a delimiter would silently split numbers."""
        txt = [_strip_comment(r.decode("latin-1")) for r in self.sample]
        if any(re.search(r"[.eE]", t) for t in txt):
            return False
        return any(re.search(r",\s*0\d", t) for t in txt)


# ---------------------------------------------------------------- the tokenizer

class _LineMap:
    """Line numbers of records: (record, line) at every break of the line sequence."""

    def __init__(self):
        self.rec = []
        self.line = []

    def add(self, rec, line):
        self.rec.append(np.asarray(rec, dtype=np.int64))
        self.line.append(np.asarray(line, dtype=np.int64))

    def lines(self, r):
        """Line numbers of records r (array of record indices)."""
        rec = np.concatenate(self.rec) if len(self.rec) != 1 else self.rec[0]
        line = np.concatenate(self.line) if len(self.line) != 1 else self.line[0]
        if len(self.rec) > 1:
            self.rec, self.line = [rec], [line]
        r = np.asarray(r, dtype=np.int64)
        k = np.searchsorted(rec, r, side="right") - 1
        return line[k] + (r - rec[k])

    def line_of(self, r):
        return int(self.lines([r])[0])

    def prune(self, r):
        """Forget the entries not needed for records >= r."""
        if not self.rec:
            return
        rec = np.concatenate(self.rec)
        line = np.concatenate(self.line)
        k = max(int(np.searchsorted(rec, r, side="right")) - 1, 0)
        self.rec, self.line = [rec[k:]], [line[k:]]


class _Tokenizer:
    """Records of numbers from a _Text, through the C tokenizer, with line numbers."""

    def __init__(self, text, source, *, delim, decimal, eol, free, trailing, ncols, mul,
                 exp10, first_line, offset, expect_line=None):
        self.text = text
        self.source = source
        self.args = (ord(delim) if delim else 0, ord(decimal), ord("#"), ord(eol),
                     int(free), int(trailing), MAX_LINE,
                     np.ascontiguousarray(mul, dtype=np.int64),
                     np.ascontiguousarray(exp10, dtype=np.intc))
        self.ncols = ncols
        self.decimal = decimal
        self.expect_line = expect_line
        self.state = np.array([first_line, 0, 0, 0, 0], dtype=np.int64)
        self.map_rec = np.zeros(1024, dtype=np.int64)
        self.map_line = np.zeros(1024, dtype=np.int64)
        text.pos = offset - text.offset

    @property
    def records(self):
        return int(self.state[1])

    @property
    def values(self):
        return int(self.state[1]) * self.ncols + int(self.state[2])

    def fill(self, cols, row0, max_record, linemap):
        """Parse records [self.records, max_record) into cols (record r at r - row0), adding
        their line numbers to linemap; stops early at the end of the file."""
        t = self.text
        while self.state[1] < max_record:
            if t.pos == t.filled and not t.more():
                break
            before = (t.pos, int(self.state[1]), int(self.state[2]))
            self.state[4] = 0
            used, err = _core._tok_parse(t.buf, t.pos, t.filled, int(t.eof), *self.args,
                                         self.state, cols, row0, max_record, self.map_rec,
                                         self.map_line)
            nmap = int(self.state[4])
            if nmap:
                linemap.add(self.map_rec[:nmap].copy(), self.map_line[:nmap].copy())
            t.pos = used
            if err is not None:
                self._raise(err)
            if nmap == len(self.map_rec):
                self.map_rec = np.zeros(2 * nmap, dtype=np.int64)
                self.map_line = np.zeros(2 * nmap, dtype=np.int64)
                continue
            if self.state[1] >= max_record:
                break
            if (t.pos, int(self.state[1]), int(self.state[2])) == before or t.pos == t.filled:
                if not t.more() and t.pos == t.filled:
                    break

    def last_line(self):
        """Number of the last line of the file (after the end was reached)."""
        line = int(self.state[0])
        return line - 1 if self.text.last_byte in (10, 13) else line

    def _raise(self, err):
        kind, line, field, offset, length, count = err
        raw = bytes(self.text.buf[offset:offset + min(length, 400)])
        tok = raw.decode("latin-1")
        src = self.source
        if kind == _TOK_FIELDS:
            where = (f"as on line {self.expect_line}" if self.expect_line else
                     "as on the first data line")
            _fail(f"{src}, line {line}: {count} column(s), expected {self.ncols} {where}")
        if kind == _TOK_LONG:
            _fail(f"{src}, line {line}: longer than {MAX_LINE // 1024} KiB; not a profile file")
        if kind == _TOK_BINARY:
            _fail(f"{src}, line {line}: binary content (control bytes in "
                  f"{_clip(tok, 30)}), expected text (CSV/TXT or ERD)")
        if kind == _TOK_RANGE:
            _fail(f"{src}, line {line}: column {field + 1} is {_clip(tok.strip(), 60)}, which "
                  f"is not a finite number (or is beyond the range of double precision)")
        if kind == _TOK_DIGITS:
            _fail(f"{src}, line {line}: column {field + 1} has more than 800 significant digits")
        hint = ""
        if self.decimal == "." and re.match(r"^\s*[+-]?\d*,\d+\s*$", tok):
            hint = f"; it looks like a decimal comma: pass {_opt('decimal', chr(39) + ',' + chr(39))}"
        _fail(f"{src}, line {line}: column {field + 1} is {_clip(tok.strip(), 60)}, expected "
              f"a number{hint}")


# ---------------------------------------------------------------- processing

def _gap_runs(bad):
    d = np.diff(np.concatenate(([0], bad.view(np.int8), [0])))
    return np.flatnonzero(d == 1), np.flatnonzero(d == -1)


def _fill_runs(z, starts, ends, left):
    """Fill z[s:e] linearly between z[s-1] (or `left` for s == 0) and z[e], all runs at
    once: z = zl + (zr - zl) (i - il) / (ir - il), the same formula whole or streamed."""
    bad = np.zeros(z.size, dtype=bool)
    for s, e in zip(starts, ends):
        bad[s:e] = True
    idx = np.flatnonzero(bad)
    good_before = np.maximum.accumulate(np.where(~bad, np.arange(z.size), -1))
    good_after = np.minimum.accumulate(np.where(~bad, np.arange(z.size), z.size)[::-1])[::-1]
    il = good_before[idx]
    ir = good_after[idx]
    zl = np.where(il >= 0, z[np.maximum(il, 0)], left)
    zr = z[ir]
    frac = (idx - il) / (ir - il)
    z[idx] = zl + (zr - zl) * frac


class _Pipeline:
    """Rows of a file -> Profiles: stations, gaps, resampling, chunks.  The same code runs
    once on the whole file or block by block when streaming, so the two agree exactly."""

    def __init__(self, source, labels, *, x_unitless, z_unitless, fill_gaps, resample, dx,
                 dx_meta, name_of, chunksize, station_guessed, lines_of, x0=0.0):
        self.source = source
        self.labels = labels            # one per z channel
        self.x_unitless = x_unitless
        self.z_unitless = z_unitless    # one flag per z channel
        self.fill_gaps = fill_gaps
        self.step = resample
        self.dx = dx                    # known (dx=, ERD) or None (from stations)
        self.dx_meta = dx_meta
        self.name_of = name_of
        self.chunksize = chunksize
        self.station_guessed = station_guessed
        self.lines_of = lines_of        # record index -> line number (this block)
        self.x0 = x0
        self.rows = 0                   # records seen (global index of the next block)
        self.prev_x = None              # last station of the previous block (m)
        self.prev_line = None
        self.left = None                # last valid value of each channel
        self.hold = None                # rows held back (a gap running into the next block)
        self.k = 0                      # resampling: next output index
        self.last = None                # resampling: last (x, z...) of the previous block
        self.out = []                   # output pieces awaiting chunking
        self.nout = 0
        self.emitted = 0                # output samples yielded
        self.checked = False
        self.x_factor = 1.0             # metres per station unit (print resolution)
        self.step_tol = None            # tolerated |spacing - dx| [m]

    # -- stations
    def _resolution(self, x):
        """The print resolution of the stations [m]: the largest 10^-k (in the file's
        station unit, k = 0..9) of which the first stations are all multiples; 0 if none."""
        f = self.x_factor
        xs = x[:_WINDOW]
        for k in range(0, 10):
            r = f * 10.0 ** -k
            t = xs / r
            if np.abs(t).max() < 1e12 and np.abs(t - np.round(t)).max() <= 1e-3:
                return r
        return 0.0

    def _grid_dx(self, x):
        n0 = min(x.size, _WINDOW)
        if self.dx_meta is not None:
            dx = self.dx_meta
            i = np.arange(n0)
            if np.all(np.abs(x[:n0] - (x[0] + dx * i)) <= 1e-3 * dx):
                return dx
        dx_est = (x[n0 - 1] - x[0]) / (n0 - 1)
        if not dx_est > 0:
            return dx_est
        res = np.max(np.abs(x[:n0] - (x[0] + dx_est * np.arange(n0))))
        delta = 2.0 * res / (n0 - 1) + 4.0 * math.ulp(dx_est)
        for p in range(1, 18):
            c = float(f"{dx_est:.{p}g}")
            if abs(c - dx_est) <= delta:
                return c
        return dx_est

    def _check_stations(self, x, r0):
        """Stations of records r0.. of this block: numbers, increasing, on the grid."""
        prev = np.nan if self.prev_x is None else self.prev_x
        if self.step is None and self.dx is None:
            nan, step = _core._tok_stations(x[:_WINDOW], prev, 0.0, 1.0, 0, 0)[:2]
            if nan == min(x.size, _WINDOW) and step == nan:
                self.dx = self._grid_dx(x)
                self.x0 = float(x[0])
                self.step_tol = min(max(1e-3 * self.dx, 1.01 * self._resolution(x)),
                                    0.5 * self.dx)
                if self.x_unitless and self.dx > 1.0:
                    _warn(f"{self.source}: the stations have no unit and are read as metres, "
                          f"giving a spacing of {self.dx:g} m, coarse for a road profile: if "
                          f"they are in mm, cm or ft pass {_opt('station_units', 'UNIT')}")
        grid = self.step is None and self.dx is not None
        nan, step, dmin, dmax, step_dev, step_at, drift, drift_at = _core._tok_stations(
            x, prev, self.x0 if grid else 0.0, self.dx if grid else 1.0, self.rows, int(grid))
        if nan < x.size:
            _fail(f"{self.source}, line {self.lines_of(r0 + nan)}: missing station value")
        if step < x.size:
            before = x[step - 1] if step else prev
            hint = (f"; if the file has no station column, give the sample interval with "
                    f"{_opt('dx', 'DX')}" if self.station_guessed else "")
            _fail(f"{self.source}, line {self.lines_of(r0 + step)}: station {x[step]:.10g} "
                  f"does not increase (previous {before:.10g}); stations must be strictly "
                  f"increasing{hint}")
        if not grid:
            return
        dx = self.dx
        if step_dev > self.step_tol:
            _fail(f"{self.source}: the station spacing is irregular: it ranges from "
                  f"{dmin:.6g} to {dmax:.6g} m (dx {dx:.6g} m; worst at line "
                  f"{self.lines_of(r0 + step_at)}); pass {_opt('resample', 'DX')} to "
                  f"interpolate linearly onto a uniform grid")
        if drift > 0.5 * dx:
            _fail(f"{self.source}, line {self.lines_of(r0 + drift_at)}: station "
                  f"{x[drift_at]:.10g} m is {drift:.3g} m from the uniform grid x0 + i dx (x0 "
                  f"{self.x0:.10g} m, dx {dx:.10g} m): the spacing varies along the file; pass "
                  f"{_opt('resample', 'DX')} to interpolate linearly onto a uniform grid")

    # -- plausibility of units (first block only)
    def _check_units(self, zs, dx):
        for z, unitless, label in zip(zs, self.z_unitless, self.labels):
            if not unitless:
                continue
            got = _slope_change(z[:_WINDOW], dx)
            if got is not None and got[0] > _PLAUSIBLE_SLOPE:
                _warn(f"{self.source}: {label} has no unit and is read in metres, but its "
                      f"slope changes by a median {got[0]:.3g} m/m over {got[1]:.3g} m, "
                      f"which no road has (at most {_PLAUSIBLE_SLOPE}): if the values are in "
                      f"millimetres pass {_opt('units', chr(39) + 'mm' + chr(39))} (or 'in' "
                      f"for inches)")

    # -- gaps
    def _gaps(self, zs, r0, final):
        """Check or fill missing values (in place); returns the number of leading rows
        ready: the rest, a gap that may continue in the next block, is held back."""
        n = zs[0].size
        runs = []
        for z in zs:
            bad = np.isnan(z)
            runs.append(_gap_runs(bad) if bad.any() else None)
        if all(r is None for r in runs):
            return n
        ready = n
        if not final and self.fill_gaps is not None:
            for r in runs:
                if r is not None and r[1][-1] == n:
                    ready = min(ready, int(r[0][-1]))
        for c, (z, r) in enumerate(zip(zs, runs)):
            if r is None:
                continue
            starts, ends = r
            if ready < n and ends[-1] == n:      # the held-back run waits
                starts, ends = starts[:-1], ends[:-1]
            if starts.size == 0:
                continue
            lengths = ends - starts
            lines = self.lines_of(r0 + starts)
            k = int(np.argmax(lengths))
            where = (f"{self.source}: {self.labels[c]} has {int(lengths.sum())} missing "
                     f"value(s) (NaN) in {starts.size} gap(s) from line {int(lines[0])}, the "
                     f"longest {int(lengths[k])} sample(s) from line {int(lines[k])}")
            if self.chunksize is not None:
                where += " (in this part of the file)"
            if self.fill_gaps is None:
                _fail(f"{where}; pass {_opt('fill_gaps')} to fill gaps of up to N samples "
                      f"by linear interpolation")
            if (self.rows == 0 and starts[0] == 0 and self.left is None) or \
                    (final and ends[-1] == n):
                _fail(f"{where}; gaps at the start or end of the record cannot be "
                      f"interpolated: trim the file")
            if lengths.max() > self.fill_gaps:
                _fail(f"{where}, longer than fill_gaps={self.fill_gaps}")
            _fill_runs(z, starts, ends, self.left[c] if self.left is not None else np.nan)
        if n - ready > self.fill_gaps:
            _fail(f"{self.source}, line {self.lines_of(r0 + ready)}: a gap of more than "
                  f"fill_gaps={self.fill_gaps} missing samples starts here")
        return ready

    # -- one block of records
    def feed(self, x, zs, r0, final):
        """Take the records r0.. of a block (x: stations [m] or None, zs: channels [m]);
        yields the chunks (lists of Profiles, one per channel) that become ready."""
        if self.hold is not None:
            hx, hzs, hr = self.hold
            x = None if x is None else np.concatenate((hx, x))
            zs = [np.concatenate((a, b)) for a, b in zip(hzs, zs)]
            r0 = hr
            self.hold = None
        n = zs[0].size
        if n:
            if x is not None:
                self._check_stations(x, r0)
            if not self.checked:
                m0 = min(n, _WINDOW)
                dxu = self.dx if self.dx is not None else (
                    (x[m0 - 1] - x[0]) / (m0 - 1) if x is not None and m0 > 1 else 0.0)
                self._check_units(zs, dxu)
                self.checked = True
            ready = self._gaps(zs, r0, final)
            if ready < n:
                self.hold = (None if x is None else x[ready:].copy(),
                             [z[ready:].copy() for z in zs], r0 + ready)
                x = None if x is None else x[:ready]
                zs = [z[:ready] for z in zs]
            m = zs[0].size
            if m:
                self.left = [float(z[-1]) for z in zs]
                if x is not None:
                    self.prev_x = float(x[-1])
        else:
            m = 0
        if self.step is None:
            self._emit(zs)
        elif m or final:
            dx_in = self.dx if self.last is None else self.dx_in
            xx = x if x is not None else self.x0 + dx_in * np.arange(self.rows, self.rows + m)
            yield from self._resample(xx, zs, final)
        self.rows += m
        yield from self.chunks(final)

    def keep_from(self, row0):
        """The first record whose line number is still needed."""
        return self.hold[2] if self.hold is not None else row0

    def _resample(self, x, zs, final):
        step = self.step
        if self.last is None:
            if x.size == 0:
                return
            self.x0 = float(x[0])
            self.dx_in = self.dx
            self.dx = step
        else:
            lx, lzs = self.last
            x = np.concatenate(([lx], x))
            zs = [np.concatenate(([a], b)) for a, b in zip(lzs, zs)]
        if x.size == 0:
            return
        xe = x[-1]
        if not (xe - self.x0) / step < 2 ** 52:
            _fail(f"{self.source}: resample = {step:g} m would give "
                  f"{(xe - self.x0) / step:.3g} samples over {xe - self.x0:g} m")
        if final:
            total = int(math.floor((xe - self.x0) / step * (1 + 1e-12))) + 1
            if total < 2:
                _fail(f"{self.source}: resample must be at most the profile length "
                      f"{xe - self.x0:g} m, got {step:g}")
        else:
            total = int(math.floor((xe - self.x0) / step)) + 1
        todo = max(total - self.k, 0)
        if self.chunksize is None:
            _limits.check(f"resampling {self.source} at {step:g} m ({total:.3g} samples)",
                          arg="resample", memory=8.0 * total * (len(zs) + 2),
                          seconds=_SECONDS_PER_RESAMPLED * total * len(zs), samples=total,
                          hint=f"a coarser {_opt('resample', 'DX')}")
            piece = total
        else:
            # streamed: memory stays bounded by the piece, but the time is committed too
            _limits.check(f"resampling {self.source} at {step:g} m ({todo:.3g} samples from "
                          f"this part of the file)", arg="resample",
                          seconds=todo * (_SECONDS_PER_RESAMPLED * len(zs) +
                                          _SECONDS_PER_CHUNK / self.chunksize),
                          hint=f"a coarser {_opt('resample', 'DX')}")
            piece = max(self.chunksize, _WINDOW)
        while self.k < total:
            kk = np.arange(self.k, min(total, self.k + piece))
            xi = self.x0 + step * kk
            self._emit([np.interp(xi, x, z) for z in zs])
            self.k = int(kk[-1]) + 1
            yield from self.chunks(False)
        self.last = (float(x[-1]), [float(z[-1]) for z in zs])

    def _emit(self, zs):
        if zs[0].size:
            self.out.append(zs)
            self.nout += zs[0].size

    def chunks(self, final):
        """Profiles (lists, one per channel) ready to yield: chunks of chunksize samples,
        the last between 2 and chunksize + 1; everything at the end when not streaming."""
        if self.chunksize is None:
            if not final:
                return []
            return [self._take(self.nout)] if self.nout else []
        res = []
        while self.nout >= self.chunksize + 2 or (final and self.nout > self.chunksize + 1):
            res.append(self._take(self.chunksize))
        if final and self.nout:
            res.append(self._take(self.nout))
        return res

    def _take(self, n):
        parts, got = [], 0
        while got < n:
            zs = self.out[0]
            m = zs[0].size
            if got + m <= n:
                parts.append(zs)
                self.out.pop(0)
                got += m
            else:
                cut = n - got
                parts.append([z[:cut] for z in zs])
                self.out[0] = [z[cut:] for z in zs]
                got = n
        self.nout -= n
        nch = len(parts[0])
        if len(parts) == 1 and self.chunksize is None:
            cols = [np.ascontiguousarray(parts[0][c]) for c in range(nch)]
        else:
            cols = [np.concatenate([p[c] for p in parts]) for c in range(nch)]
        if n < 2:
            _fail(f"{self.source}: only one sample; a profile needs at least 2")
        x0 = self.x0 + self.dx * self.emitted
        self.emitted += n
        return [Profile(z, self.dx, x0=x0, name=self.name_of(c)) for c, z in enumerate(cols)]


def _slope_change(z, dx):
    """(S, L): the median |z(x + L) - 2 z(x) + z(x - L)| / L over the samples, L the
    lag closest to 1 m (at least dx, at most a third of the record): a change of slope
    [m/m] that a road profile in metres keeps far below 1.  None if too short."""
    n = z.size
    if n < 3 or not dx > 0:
        return None
    k = max(1, min(int(round(1.0 / dx)), (n - 1) // 2))
    d2 = z[2 * k:] - 2.0 * z[k:-k] + z[:-2 * k]
    d2 = d2[~np.isnan(d2)]
    if d2.size == 0:
        return None
    return float(np.median(np.abs(d2))) / (k * dx), k * dx


# The median change of slope over 1 m a profile in metres can have: 0.5 m/m.  An ISO 8608
# road of class H (Gd(0.1) = 0.262 m^3, worse than any paved road) has 0.22 in metres;
# class A (16e-6 m^3) written in millimetres and read as metres has 1.7 (see
# docs/formats.md, "Units").
_PLAUSIBLE_SLOPE = 0.5


# ---------------------------------------------------------------- CSV

def _resolve(col, names, ncols, source, what, option):
    if isinstance(col, str):
        keys = [n.lower() for n in names] if names else []
        base = [_split_name_unit(n)[0].lower() for n in names] if names else []
        c = col.strip().lower()
        if c in keys:
            return keys.index(c)
        if c in base:
            return base.index(c)
        _fail(f"{source}: no {what} column named {_clip(col, 40)}; columns: "
              f"{_names_list(names) if names else '(no header line)'}")
    i = integer(col, option, lo=-ncols, hi=ncols - 1)
    return i % ncols


def _station_column(source, names, ncols, station, dx):
    """(index or None, guessed)."""
    if station is not None:
        if dx is not None:
            _fail("give the station column (station= / --station) or the sample interval "
                  "(dx= / --dx), not both")
        return _resolve(station, names, ncols, source, "station", "station"), False
    if dx is not None:
        return None, False
    if names:
        for i, n in enumerate(names):
            if _split_name_unit(n)[0].lower() in _STATION_NAMES:
                return i, False
    if ncols >= 2:
        return 0, True
    _fail(f"{source}: one column and no station column: give the sample interval with "
          f"{_opt('dx', 'DX')} [m]")


class _Csv:
    """A delimited file opened for reading: layout, columns, units."""

    def __init__(self, src, text, *, decimal, delimiter, skip, station, dx, units,
                 station_units):
        source = src.name
        if decimal is not None and not (isinstance(decimal, str) and decimal in (".", ",")):
            _fail(f"decimal must be '.' or ',' (--decimal), got {decimal!r}")
        if delimiter is not None:
            if not isinstance(delimiter, str) or delimiter not in (",", ";", "\t", "|", " ",
                                                                   "whitespace"):
                _fail(f"delimiter must be ',', ';', '\\t', '|' or ' ' (blanks) "
                      f"(--delimiter), got {delimiter!r}")
            if decimal == "," and delimiter == ",":
                _fail("decimal=',' needs a delimiter other than ',' (--decimal , --delimiter ';')")
        lay = _CsvLayout(text, source, decimal=decimal, delimiter=delimiter, skip=skip)
        self.layout = lay
        self.source = source
        names, ncols = lay.names, lay.ncols
        self.names = names
        self.ncols = ncols
        self.st_idx, self.guessed = _station_column(source, names, ncols, station, dx)
        self.elev = [i for i in range(ncols) if i != self.st_idx]
        if not self.elev:
            _fail(f"{source}: only a station column, no elevations")
        self.units = [None] * ncols
        self.unitless = [True] * ncols
        if units is not None:
            u = _canonical_unit(units, "elevation unit", source, "units")
            for i in self.elev:
                self.units[i] = u
                self.unitless[i] = False
        elif names:
            for i in self.elev:
                u = _column_unit(names[i], "elevation", source, "units")
                self.units[i] = u
                self.unitless[i] = u is None
        if self.st_idx is None and station_units is not None:
            _fail(f"{source}: station_units= (--station-units) given, but there is no station "
                  f"column (dx= / --dx gives the sample interval in metres)")
        if self.st_idx is not None:
            if station_units is not None:
                u = _canonical_unit(station_units, "station unit", source, "station_units")
            elif names:
                u = _column_unit(names[self.st_idx], "station", source, "station_units")
            else:
                u = None
            self.units[self.st_idx] = u
            self.unitless[self.st_idx] = u is None

    def label(self, i):
        return self.names[i] if self.names else f"column {i + 1}"

    def short(self, i):
        return _split_name_unit(self.names[i])[0] if self.names else f"column {i + 1}"

    def tokenizer(self, text):
        lay = self.layout
        mul = [_scale(u)[0] for u in self.units]
        e10 = [_scale(u)[1] for u in self.units]
        return _Tokenizer(text, self.source, delim=lay.delim, decimal=lay.decimal,
                          eol=lay.eol.decode(), free=False, trailing=lay.trailing,
                          ncols=self.ncols, mul=mul, exp10=e10, first_line=lay.data_line,
                          offset=lay.data_offset, expect_line=lay.header_line or lay.data_line)

    def estimate_rows(self, src, text):
        lay = self.layout
        rest = max(src.size - (text.offset + lay.data_offset), 0) if src.size else 0
        sample = [r for r in lay.sample if r.strip()]
        mean = (sum(len(r) + 1 for r in sample) / len(sample)) if sample else 16
        if rest == 0:   # unknown size (in-memory file): grow as needed
            return 1 << 16
        return int(rest / mean * 1.1) + 64


def _choose_csv(csv, column, channel):
    source = csv.source
    if column is not None and channel is not None:
        _fail("give column= or channel= (--column NAME|N), not both")
    if column is not None:
        z = _resolve(column, csv.names, csv.ncols, source, "column", "column")
        if z == csv.st_idx:
            _fail(f"{source}: column {column!r} is the station column")
        return z
    if channel is not None:
        return csv.elev[integer(channel, "channel", lo=0, hi=len(csv.elev) - 1)]
    if len(csv.elev) > 1:
        listed = _names_list([csv.label(i) for i in csv.elev])
        why = " (dx= is given, so no column is taken as the station)" \
            if csv.st_idx is None else ""
        _fail(f"{source}: {len(csv.elev)} elevation columns ({listed}){why}: choose one "
              f"with column=NAME or channel=N (--column NAME|N), or read them all with "
              f"read_profiles (--all-channels)")
    return csv.elev[0]


# ---------------------------------------------------------------- ERD

def _erd_fields(line, source, lineno):
    toks = [t for t in re.split(r"[,\s]+", line.strip()) if t]
    if len(toks) < 6:
        _fail(f"{source}, line {lineno}: ERD storage line has {len(toks)} field(s), "
              f"expected at least 6 (NCHAN, NPTS, ..., DX, ...)")
    try:
        nchan, npts = int(toks[0]), int(toks[1])
    except ValueError:
        _fail(f"{source}, line {lineno}: ERD storage line must start with the integer "
              f"channel and sample counts, got {_clip(toks[0], 20)}, {_clip(toks[1], 20)}")
    if nchan < 1 or npts < 2:
        _fail(f"{source}, line {lineno}: ERD needs at least 1 channel and 2 samples, got "
              f"NCHAN={nchan}, NPTS={npts}")
    if nchan > MAX_COLUMNS:
        _fail(f"{source}, line {lineno}: ERD NCHAN={nchan}, more than {MAX_COLUMNS}")
    return nchan, npts, toks[5]


def _erd_list(value, nchan):
    """Per-channel names: whitespace separated, else in 8-character fields."""
    parts = value.split()
    if len(parts) == nchan:
        return parts
    if nchan > 1 and len(value) > 8 * (nchan - 1):
        fields = [value[8 * i:8 * (i + 1)].strip() for i in range(nchan)]
        if all(fields):
            return fields
    if nchan == 1 and value.strip():
        return [value.strip()]
    return None


class _Erd:
    """An ERD file opened for reading: header, channels, units."""

    def __init__(self, src, text, *, units):
        source = src.name
        self.source = source
        lines, eol, whole, bom = _head_lines(text, source)
        if not lines or not _decode(lines[0][2]).strip().upper().startswith("ERDFILEV"):
            got = _decode(lines[0][2])[:20] if lines else ""
            _fail(f"{source}, line 1: expected 'ERDFILEV2.00' (ERD header), got {got!r}")
        if len(lines) < 3:
            _fail(f"{source}: ERD file ends after {len(lines)} line(s); expected the storage "
                  f"line, keyword lines and END")
        nchan, npts, dx_tok = _erd_fields(_decode(lines[1][2]), source, 2)
        keys, end = {}, None
        for i in range(2, len(lines)):
            raw = _decode(lines[i][2]).rstrip("\r")
            if raw.strip().upper() == "END":
                end = i
                break
            if raw.strip():
                keys[raw[:8].strip().upper()] = raw[8:].rstrip()
        if end is None:
            _fail(f"{source}: ERD header has no END line (expected after the keyword lines, "
                  f"before the data)")
        self.eol = eol
        self.nchan, self.npts = nchan, npts
        self.title = keys.get("TITLE", "").strip()
        xunit = _canonical_unit(keys.get("XUNITS", "").strip() or "m", "XUNITS", source)
        self.dx = _number(dx_tok, f"{source}, line 2", "ERD field 6 (sample interval)",
                          unit=xunit)
        if not self.dx > 0:
            _fail(f"{source}, line 2: ERD sample interval must be > 0, got {dx_tok}")
        self.x0 = 0.0
        if "XSTART" in keys:
            tok = (keys["XSTART"].split() or [""])[0]
            self.x0 = _number(tok, source, "XSTART", unit=xunit)
        unames = _erd_list(keys.get("UNITSNAM", ""), nchan)
        self.names = _erd_list(keys.get("SHORTNAM", ""), nchan) or [
            f"channel {c}" for c in range(nchan)]
        self.units = []
        for c in range(nchan):
            if units is not None:
                self.units.append(_canonical_unit(units, "elevation unit", source, "units"))
            elif unames:
                self.units.append(_canonical_unit(unames[c], "UNITSNAM unit", source))
            else:
                _fail(f"{source}: no elevation units (UNITSNAM line missing or not one per "
                      f"channel): state them with {_opt('units', chr(39) + 'mm' + chr(39))}")
        self.data_line = lines[end][0] + 1
        self.data_offset = lines[end][1] + len(lines[end][2]) + len(eol)
        rest = src.size - (text.offset + self.data_offset) if src.size else None
        need = nchan * npts
        if rest is not None and rest < 2 * need - 1:
            _fail(f"{source}, line 2: the header promises {nchan} channel(s) x {npts} samples "
                  f"= {need} values, more than the {max(rest, 0)} bytes of data can hold")

    def tokenizer(self, text):
        mul = [_scale(u)[0] for u in self.units]
        e10 = [_scale(u)[1] for u in self.units]
        return _Tokenizer(text, self.source, delim=None, decimal=".", eol=self.eol.decode(),
                          free=True, trailing=False, ncols=self.nchan, mul=mul, exp10=e10,
                          first_line=self.data_line, offset=self.data_offset)


# ---------------------------------------------------------------- the readers

def _check_format(fmt):
    if fmt is not None and (not isinstance(fmt, str) or fmt.lower() not in ("csv", "txt", "erd")):
        _fail(f"format must be 'csv', 'txt' or 'erd' (--format), got {fmt!r}")


def _is_erd(src, text, fmt):
    if fmt is not None:
        return fmt.lower() == "erd"
    head = text.head(64).lstrip(b"\xef\xbb\xbf \t\r\n")
    return head[:8].upper().startswith(b"ERDFILEV") or src.name.lower().endswith(".erd")


def _open(path, fmt, *, units, station_units, dx, decimal, delimiter, skip, station,
          column=None, want_erd_options=True):
    _check_format(fmt)
    src = _Source(path)
    try:
        text = _Text(src)
        if _is_erd(src, text, fmt):
            bad = [k for k, v in (("column", column), ("station", station), ("dx", dx),
                                  ("station_units", station_units), ("decimal", decimal),
                                  ("delimiter", delimiter), ("skip", skip)) if v is not None]
            if bad:
                _fail(f"{', '.join(b + '=' for b in bad)} are for CSV/TXT files; an ERD file "
                      f"states its channels, spacing and units")
            return src, text, _Erd(src, text, units=units)
        return src, text, _Csv(src, text, decimal=decimal, delimiter=delimiter, skip=skip,
                               station=station, dx=dx, units=units, station_units=station_units)
    except BaseException:
        src.close()
        raise


def _validate_common(dx, resample, fill_gaps, chunksize):
    dx = None if dx is None else positive(dx, "dx", "m")
    resample = None if resample is None else positive(resample, "resample", "m")
    fill_gaps = None if fill_gaps is None else integer(fill_gaps, "fill_gaps", lo=1)
    chunksize = None if chunksize is None else integer(chunksize, "chunksize", lo=2, hi=2 ** 40)
    return dx, resample, fill_gaps, chunksize


def _profiles(src, text, reader, zsel, *, dx, resample, fill_gaps, chunksize, name):
    """Generator of lists of Profiles (one per selected channel): the whole file as one
    list when chunksize is None, else consecutive chunks."""
    try:
        tok = reader.tokenizer(text)
        erd = isinstance(reader, _Erd)
        source = reader.source
        if erd:
            labels = [reader.names[c] for c in zsel]
            unitless = [False] * len(zsel)
            st = None
            names = [name if name is not None else f"{src.short}:{reader.names[c]}"
                     for c in zsel]
            known_dx, x0, dx_meta, guessed = reader.dx, reader.x0, None, False
            total = reader.npts
        else:
            labels = [reader.label(c) for c in zsel]
            unitless = [reader.unitless[c] for c in zsel]
            st = reader.st_idx
            names = [name if name is not None else f"{src.short}:{reader.short(c)}"
                     for c in zsel]
            known_dx, x0, dx_meta, guessed = dx, 0.0, reader.layout.dx_meta, reader.guessed
            total = None
        linemap = _LineMap()
        pipe = _Pipeline(source, labels, x_unitless=st is not None and reader.unitless[st],
                         z_unitless=unitless, fill_gaps=fill_gaps, resample=resample,
                         dx=known_dx, dx_meta=dx_meta, name_of=lambda c: names[c],
                         chunksize=chunksize, station_guessed=guessed,
                         lines_of=lambda r: (linemap.lines(r) if np.ndim(r) else
                                             linemap.line_of(r)), x0=x0)
        if st is not None:
            pipe.x_factor = UNITS[reader.units[st] or "m"]
        stored = ([st] if st is not None else []) + list(zsel)
        ncols = reader.nchan if erd else reader.ncols
        if chunksize is None:
            cap = total if erd else reader.estimate_rows(src, text)
        else:
            cap = max(chunksize, _WINDOW) if total is None else min(max(chunksize, _WINDOW),
                                                                      total)
        values = (total or cap) * ncols
        _limits.check(f"reading {source}", arg="path" if chunksize is None else "chunksize",
                      memory=8.0 * cap * (len(stored) + 1),
                      seconds=_SECONDS_PER_VALUE * values, samples=cap,
                      hint="read it in chunks with chunksize=N" if chunksize is None else "")
        row0 = 0
        while True:
            arrays = {c: np.empty(cap) for c in stored}
            cols = tuple(arrays.get(c) for c in range(ncols))
            linemap.prune(pipe.keep_from(row0))
            limit = row0 + cap if total is None else min(row0 + cap, total)
            while True:
                tok.fill(cols, row0, limit, linemap)
                got = tok.records - row0
                done = text.eof and text.pos == text.filled
                if erd and tok.records == total:
                    done = True
                if chunksize is not None or done or got < cap:
                    break
                # whole file, estimate too small: grow the arrays and go on
                new = int(cap * 1.5) + 1024
                _limits.check(f"reading {source}", arg="path", memory=8.0 * new *
                              (len(stored) + 1), samples=new,
                              hint="read it in chunks with chunksize=N")
                for c in stored:
                    arrays[c].resize(new, refcheck=False)
                cols = tuple(arrays.get(c) for c in range(ncols))
                cap = new
                limit = row0 + cap if total is None else min(row0 + cap, total)
            got = tok.records - row0
            final = (text.eof and text.pos == text.filled) or (erd and tok.records == total)
            if erd and final:
                _erd_finish(tok, reader, text)
            if not erd and final and tok.records < 2 and row0 == 0:
                if tok.records == 0:
                    _fail(f"{source}: no data lines (the file only has a header and comments)")
                _fail(f"{source}, line {linemap.line_of(0)}: only one data line; a profile "
                      f"needs at least 2 samples")
            if chunksize is None:
                for c in stored:
                    arrays[c].resize(got, refcheck=False)
                x = arrays[st] if st is not None else None
                zs = [arrays[c] for c in zsel]
            else:
                x = arrays[st][:got] if st is not None else None
                zs = [arrays[c][:got] for c in zsel]
            for chunk in pipe.feed(x, zs, row0, final):
                yield chunk
            del x, zs, arrays, cols
            row0 = tok.records
            if final:
                break
    finally:
        src.close()


def _erd_finish(tok, erd, text):
    """After NPTS scans: no more data may follow; fewer is an error."""
    need = erd.nchan * erd.npts
    if tok.records < erd.npts:
        while text.more():
            pass
        _fail(f"{erd.source}, line {tok.last_line()}: ERD data ends after {tok.values} "
              f"value(s); the header promises {erd.nchan} channel(s) x {erd.npts} samples "
              f"= {need}")
    scratch = tuple(np.empty(1) for _ in range(erd.nchan))
    lm = _LineMap()
    tok.fill(scratch, erd.npts, erd.npts + 1, lm)
    if tok.values > need:
        _fail(f"{erd.source}, line {int(tok.state[3])}: more ERD data than the header's "
              f"{erd.nchan} channel(s) x {erd.npts} samples")


class ProfileChunks:
    """The chunks of a profile file, read as they are consumed (``chunksize=``).

    An iterator of consecutive :class:`Profile` chunks (or, from
    :func:`read_profiles`, of lists of chunks, one per channel) that reads the file
    in bounded pieces: memory stays proportional to the chunk size (at least
    65 536 rows, the window the spacing is estimated from).  Each chunk has
    `chunksize` samples except the last, which has between 2 and ``chunksize + 1``;
    chunk ``x0`` values continue one another, so the iterator can be handed to
    any function that accepts consecutive chunks (``dr.iri``, ``dr.psd``,
    ``QuarterCar.simulate``, ``dr.dynamic_roughness``).  The file is closed at the
    end, on :meth:`close`, or on leaving a ``with`` block.

    Attributes
    ----------
    source : str
        The file, as named in messages.

    Examples
    --------
    >>> import dynrough as dr
    >>> with dr.read_profile(dr.datasets.czech_road_path(), chunksize=1000) as chunks:
    ...     [len(c) for c in chunks]
    [1000, 1000, 177]
    """

    def __init__(self, gen, src, single):
        self._gen = gen
        self._src = src
        self._single = single
        self.source = src.name

    def __iter__(self):
        return self

    def __next__(self):
        chunk = next(self._gen)
        return chunk[0] if self._single else chunk

    def close(self):
        """Stop reading and close the file (a caller's open file or descriptor stays open)."""
        self._gen.close()
        self._src.close()   # also when the generator never started

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def __repr__(self):
        return f"ProfileChunks({self.source!r})"


def read_profile(path, *, format=None, channel=None, column=None, station=None, units=None,
                 station_units=None, dx=None, resample=None, fill_gaps=None, name=None,
                 decimal=None, delimiter=None, skip=None, chunksize=None):
    """Read one measured road profile from a CSV/TXT or ERD file.

    Parameters
    ----------
    path : str, bytes, path-like, open file or file descriptor
        A regular file (FIFOs, devices and directories are refused).  An open file or
        descriptor is read from its position and left open.
    format : {'csv', 'txt', 'erd'}, optional
        Default: ERD if the file starts with ``ERDFILEV`` or ends in ``.erd``, else CSV/TXT.
    channel : int, optional
        Which elevation channel (wheel path), 0-based: ERD channels, or the CSV
        elevation columns other than the station column.  Needed when there are several.
    column : str or int, optional
        CSV only: the elevation column by header name (with or without its unit) or index.
    station : str or int, optional
        CSV only: the station column; default a column named station/chainage/distance/x,
        else the first column (none if `dx` is given).
    units : str, optional
        Elevation unit ('m', 'mm', 'um', 'in', 'ft', ...), overriding the file's.  Default:
        from the header (``z_mm``, ``z (inches)``, ERD ``UNITSNAM``); a column without a
        unit is read in metres, with a warning if its values only make sense in mm.
    station_units : str, optional
        CSV station unit, likewise; ERD uses ``XUNITS``.
    dx : float, optional
        CSV without a station column: the sample interval [m].
    resample : float, optional
        Interpolate linearly onto a uniform grid of this spacing [m], starting at the
        first station.  Needed for an irregular station column, otherwise an error.
    fill_gaps : int, optional
        Fill interior runs of missing values (NaN, empty fields, NA) of up to this many
        samples by linear interpolation.  Default: missing values are an error that
        reports them by line.
    name : str, optional
        Label of the returned profile; default ``file:column``.
    decimal : {'.', ','}, optional
        The decimal mark; default '.', with a hint when the file looks like it uses ','.
    delimiter : {',', ';', '\\t', '|', ' '}, optional
        CSV field separator (' ': runs of blanks); default detected.
    skip : int, optional
        CSV: lines to skip before looking for the header; default: a preamble of text
        lines before the first row of numbers is skipped by itself.
    chunksize : int, optional
        Stream: return a :class:`ProfileChunks` iterator of consecutive chunks of this
        many samples instead of one Profile, reading the file in bounded pieces.

    Returns
    -------
    Profile or ProfileChunks
        Elevations [m] on a uniform grid, ``x0`` the first station [m].

    Raises
    ------
    ValueError
        A malformed file (with the file name, line number and what was expected),
        missing values, irregular stations, an unknown unit, an ambiguous channel
        choice, or work beyond ``dr.limits``.

    Examples
    --------
    >>> import dynrough as dr
    >>> p = dr.read_profile(dr.datasets.czech_road_path())
    >>> p.dx, len(p), p.x0
    (0.25, 2177, 478.0)
    """
    dx, resample, fill_gaps, chunksize = _validate_common(dx, resample, fill_gaps, chunksize)
    src, text, reader = _open(path, format, units=units, station_units=station_units, dx=dx,
                              decimal=decimal, delimiter=delimiter, skip=skip, station=station,
                              column=column)
    try:
        if isinstance(reader, _Erd):
            if channel is None:
                if reader.nchan > 1:
                    _fail(f"{reader.source}: {reader.nchan} channels "
                          f"({_names_list(reader.names)}): choose one with channel=N "
                          f"(--column N, 0..{reader.nchan - 1}), or read them all with "
                          f"read_profiles (--all-channels)")
                zsel = [0]
            else:
                zsel = [integer(channel, "channel", lo=0, hi=reader.nchan - 1)]
        else:
            zsel = [_choose_csv(reader, column, channel)]
    except BaseException:
        src.close()
        raise
    gen = _profiles(src, text, reader, zsel, dx=dx, resample=resample, fill_gaps=fill_gaps,
                    chunksize=chunksize, name=name)
    if chunksize is not None:
        return ProfileChunks(gen, src, single=True)
    try:
        return next(gen)[0]
    finally:
        gen.close()


def read_profiles(path, *, format=None, units=None, station_units=None, dx=None,
                  resample=None, fill_gaps=None, decimal=None, delimiter=None, skip=None,
                  station=None, chunksize=None):
    """Read every elevation channel of a CSV/TXT or ERD file (e.g. left and right wheel paths).

    Same options as :func:`read_profile`; returns a list of :class:`Profile`, one per
    channel, or with `chunksize` a :class:`ProfileChunks` iterator of such lists.

    Examples
    --------
    >>> import dynrough as dr
    >>> [p.dx for p in dr.read_profiles(dr.datasets.czech_road_path())]
    [0.25]
    """
    dx, resample, fill_gaps, chunksize = _validate_common(dx, resample, fill_gaps, chunksize)
    src, text, reader = _open(path, format, units=units, station_units=station_units, dx=dx,
                              decimal=decimal, delimiter=delimiter, skip=skip, station=station)
    zsel = list(range(reader.nchan)) if isinstance(reader, _Erd) else reader.elev
    gen = _profiles(src, text, reader, zsel, dx=dx, resample=resample, fill_gaps=fill_gaps,
                    chunksize=chunksize, name=None)
    if chunksize is not None:
        return ProfileChunks(gen, src, single=False)
    try:
        return next(gen)
    finally:
        gen.close()


# ---------------------------------------------------------------- writing

def _safe_names(profiles, width):
    names = []
    for i, p in enumerate(profiles):
        n = re.sub(r"[^A-Za-z0-9]+", "_", (p.name or "").split(":")[-1]).strip("_")
        n = (n or f"z{i}")[:width]
        names.append(n)
    seen = {}
    for i, n in enumerate(names):
        if names.count(n) > 1 or n in seen:
            k = seen.get(n, 0) + 1
            seen[n] = k
            tag = str(k)
            names[i] = n[:max(1, width - len(tag))] + tag
    if len(set(names)) != len(names):   # a generated name met an existing one
        names = [f"z{i}" for i in range(len(names))]
    return names


def _check_title(title):
    if title is None:
        return None
    if not isinstance(title, str):
        _fail(f"title must be a string, got {type(title).__name__}")
    bad = [ch for ch in title if unicodedata.category(ch) in ("Cc", "Zl", "Zp")]
    if bad:
        _fail(f"title must be one line of text: it contains {bad[0]!r} (a line break or "
              f"control character)")
    if len(title) > 1000:
        _fail(f"title must be at most 1000 characters, got {len(title)}")
    return title


def _write_rows(f, cols, unit_scales, delim, what):
    mul = np.array([m for m, _ in unit_scales], dtype=np.int64)
    e10 = np.array([e for _, e in unit_scales], dtype=np.intc)
    n = cols[0].size
    step = 1 << 15
    for a in range(0, n, step):
        part = tuple(np.ascontiguousarray(c[a:a + step]) for c in cols)
        data, rows, status, bad = _core._tok_format_rows(part, mul, e10, ord(delim))
        if status != 0:
            _fail(f"{what[bad]} sample {a + rows} ({float(part[bad][rows])!r}) cannot be "
                  f"written so that it reads back exactly; nothing was written")
        f.write(data)


def write_profile(profiles, path, *, format=None, units="mm", title=None):
    """Write one or several profiles (same grid) to a CSV or ERD file, atomically.

    The file appears complete or not at all (:func:`dynrough._atomic.atomic_write`:
    0644 under umask 022, symbolic links written through, fsynced).  Every number is
    the shortest decimal that :func:`read_profile` reads back bit-identical (z in
    `units`, stations and dx in metres); what could not be read back exactly is
    refused before anything is written.

    Parameters
    ----------
    profiles : Profile or sequence of Profile
        Channels on one grid (same length, dx and x0).
    path : str or path-like
        Destination; ``.erd`` selects ERD unless `format` is given.
    format : {'csv', 'erd'}, optional
        Default ERD for ``.erd``, else CSV (``station_m,<name>_<units>`` header and a
        ``# dynrough ...: dx_m=`` comment carrying dx exactly).
    units : {'m', 'mm', 'um', 'cm', 'in', 'ft', ...}
        Elevation unit in the file. Default 'mm'.
    title : str, optional
        ERD TITLE line / CSV comment; one line of text.

    Examples
    --------
    >>> import os, tempfile, numpy as np, dynrough as dr
    >>> p = dr.Profile(np.array([0.0, 0.001, -0.002]), dx=0.25)
    >>> path = os.path.join(tempfile.mkdtemp(), "road.erd")
    >>> dr.write_profile(p, path)
    >>> q = dr.read_profile(path)
    >>> bool(np.array_equal(q.z, p.z)), q.dx == p.dx
    (True, True)
    """
    path = _path_arg(path, "path")
    if isinstance(profiles, Profile):
        profiles = [profiles]
    if isinstance(profiles, (str, bytes, np.ndarray)):
        _fail(f"profiles must be a Profile or a non-empty sequence of Profile, got "
              f"{type(profiles).__name__}")
    try:
        profiles = list(profiles)
    except TypeError:
        _fail("profiles must be a Profile or a non-empty sequence of Profile")
    if not profiles or not all(isinstance(p, Profile) for p in profiles):
        _fail("profiles must be a Profile or a non-empty sequence of Profile")
    if len(profiles) > MAX_COLUMNS - 1:
        _fail(f"at most {MAX_COLUMNS - 1} profiles fit in one file, got {len(profiles)}")
    first = profiles[0]
    for p in profiles[1:]:
        if len(p) != len(first) or p.dx != first.dx or p.x0 != first.x0:
            _fail("profiles must share one grid (length, dx and x0)")
    _check_format(format)
    unit = _canonical_unit(units, "elevation unit", "write_profile", "units")
    title = _check_title(title)
    fmt = (format or ("erd" if os.fsdecode(os.fspath(path)).lower().endswith(".erd")
                      else "csv")).lower()
    zcols = [p.z for p in profiles]
    if fmt == "erd":
        names = _safe_names(profiles, 7)   # 7 + a blank: 8-character fields stay apart
        head = ["ERDFILEV2.00",
                f"{len(zcols):5d},{first.z.size:8d},{-1:6d},{1:6d},{5:6d},"
                f"{_core._tok_format(first.dx, 1, 0):>14s},{-1:6d},",
                f"TITLE   {title if title is not None else 'dynrough profile'}",
                "SHORTNAM" + "".join(f"{n:<8s}" for n in names),
                "UNITSNAM" + "".join(f"{unit:<8s}" for _ in names),
                "XUNITS  m", f"XSTART  {_core._tok_format(first.x0, 1, 0)}", "END"]
        cols, scales, delim = zcols, [_EXACT[unit]] * len(zcols), " "
        what = [f"profile {i}" for i in range(len(zcols))]
    else:
        names = _safe_names(profiles, 64)
        x = first.x
        if not np.all(np.isfinite(x)) or x.size < 2 or not np.all(np.diff(x) > 0):
            _fail(f"the stations x0 + i dx (x0 = {first.x0:g} m, dx = {first.dx:g} m) are "
                  f"not finite and strictly increasing in double precision; write ERD "
                  f"(format='erd'), which stores x0 and dx instead of stations")
        d = np.diff(x)
        drift = np.abs(x - (first.x0 + first.dx * np.arange(x.size)))
        if np.abs(d - first.dx).max() > 1e-3 * first.dx or drift.max() > 0.5 * first.dx:
            _fail(f"the stations x0 + i dx (x0 = {first.x0:g} m, dx = {first.dx:g} m) cannot "
                  f"be written as a station column that reads back on a uniform grid (dx is "
                  f"too small for |x0| in double precision); write ERD (format='erd')")
        head = ([f"# {title}"] if title else []) + [
            f"# dynrough {_core.__version__}: dx_m={_core._tok_format(first.dx, 1, 0)}",
            ",".join(["station_m"] + [f"{n}_{unit}" for n in names])]
        cols, scales, delim = [x] + zcols, [(1, 0)] + [_EXACT[unit]] * len(zcols), ","
        what = ["station"] + [f"profile {i}" for i in range(len(zcols))]
    with atomic_write(path, "wb") as f:
        f.write(("\n".join(head) + "\n").encode("utf-8"))
        _write_rows(f, cols, scales, delim, what)

"""The ``dynrough`` command line (also ``python -m dynrough``).

    dynrough COMMAND [options]      commands: demo, analyze, grade, iri, synth, compare

``dynrough COMMAND --help`` lists every option. A typed value may carry its unit
(``--speed 45mph``, ``--segment 0.1mi``, ``--dx 25mm``); without one, speeds are in
km/h and lengths in m (mph and ft with ``--units us``). Results go to stdout; warnings
(once each, one line), progress and notes to stderr.

Exit status: 0 done; 1 error (a file that cannot be read or analysed, a missing
optional package); 2 usage (an option or a value that cannot be used, named in the
message); 130 interrupted (Ctrl-C). No traceback unless ``--verbose``.
"""
import argparse
import contextlib
import dataclasses
import inspect
import math
import os
import re
import stat
import sys
import threading
import time
import traceback
import warnings

EXIT_OK, EXIT_ERROR, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130

# ---------------------------------------------------------------- units

_LENGTH = {"m": 1.0, "mm": 1e-3, "cm": 1e-2, "km": 1e3, "in": 0.0254, "ft": 0.3048,
           "mi": 1609.344}
_SPEED = {"km/h": 1 / 3.6, "kmh": 1 / 3.6, "kph": 1 / 3.6, "mph": 0.44704, "m/s": 1.0}
_IMPERIAL = ("in", "ft", "mi")
LBF = 4.4482216152605          # N per pound-force
IN_PER_MI_PER_M_PER_KM = 63.36  # 1 m/km = 63.36 in/mi
#: the quarter-car and beam models are linear and valid at any speed, but these are
#: the speeds of road vehicles (the IRI is defined at 80 km/h)
SPEED_RANGE_KMH = (5.0, 200.0)
#: warn when the ISO 8608 grade is fitted over less than the ISO band by this factor
BAND_SLACK = 2.0


class UsageError(Exception):
    """An option or value that cannot be used: exit status 2, the option named."""

    def __init__(self, flag, message):
        super().__init__(f"argument {flag}: {message}" if flag else message)
        self.flag = flag


class CLIError(Exception):
    """A file that cannot be read or analysed, a missing package: exit status 1."""


@dataclasses.dataclass(frozen=True)
class Typed:
    """A number typed on the command line with its optional unit."""

    value: float
    unit: object
    text: str


def _typed(kind):
    units = _LENGTH if kind == "length" else _SPEED

    def parse(text):
        m = re.fullmatch(r"\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|[-+]?inf|nan)"
                         r"\s*([A-Za-z/]*)\s*", text, flags=re.IGNORECASE)
        if not m:
            raise argparse.ArgumentTypeError(
                f"expected a number with an optional unit ({', '.join(units)}), got {text!r}")
        v, u = float(m.group(1)), m.group(2).lower() or None
        if not math.isfinite(v):
            raise argparse.ArgumentTypeError(f"must be a finite number, got {text!r}")
        if u is not None and u not in units:
            raise argparse.ArgumentTypeError(f"unknown unit {m.group(2)!r} in {text!r}; "
                                             f"accepted: {', '.join(units)}")
        return Typed(v, u, text)
    parse.__name__ = kind
    return parse


def _int_at_least(lo):
    def parse(text):
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
        if v < lo:
            raise argparse.ArgumentTypeError(f"must be at least {lo}, got {v}")
        return v
    parse.__name__ = "integer"
    return parse


def _column(text):
    try:
        v = int(text)
    except ValueError:
        return text
    if v < 0:
        raise argparse.ArgumentTypeError(f"a channel number is 0-based, >= 0, got {v}")
    if v >= 2 ** 31:
        raise argparse.ArgumentTypeError(f"a channel number is below 2^31, got {len(text)} "
                                         f"digits")
    return v


def _named(what):
    """An argparse type for a file or folder name: not empty, no NUL character."""
    def parse(text):
        if not text.strip():
            raise argparse.ArgumentTypeError(f"expected a {what} name, got an empty one")
        if "\0" in text:
            raise argparse.ArgumentTypeError(f"a {what} name cannot hold a NUL character")
        return text
    parse.__name__ = f"{what} name"
    return parse


#: --out DIR: a folder name (it is created when missing)
_folder = _named("folder")
#: a profile file named on the command line
_input_file = _named("file")


def _file_name(text):
    """-o FILE: a file name."""
    if not text.strip() or text.endswith(("/", os.sep)):
        raise argparse.ArgumentTypeError(f"expected a file name, got {text!r}")
    return _input_file(text)


@dataclasses.dataclass(frozen=True)
class Units:
    """How results are printed and written: 'si' (m, mm, km/h, m/km, N) or 'us' (ft, in,
    mph, in/mi, lbf); stations in the input's unit when it belongs to the system."""

    system: str = "si"
    station: str = "m"

    @property
    def us(self):
        return self.system == "us"

    # factors from SI and labels
    def st(self, x_m):
        return x_m / _LENGTH[self.station]

    def el(self, z_m):
        return z_m / (0.0254 if self.us else 1e-3)

    def speed(self, v):
        return v / (0.44704 if self.us else 1 / 3.6)

    def iri(self, v):
        return None if v is None else v * (IN_PER_MI_PER_M_PER_KM if self.us else 1.0)

    def force(self, f):
        return f / (LBF if self.us else 1.0)

    @property
    def u_el(self):
        return "in" if self.us else "mm"

    @property
    def u_speed(self):
        return "mph" if self.us else "km/h"

    @property
    def u_iri(self):
        return "in/mi" if self.us else "m/km"

    @property
    def u_force(self):
        return "lbf" if self.us else "N"

    @staticmethod
    def key(unit):
        """A unit as a key suffix: 'km/h' -> 'km_per_h', 'm³' -> 'm3'."""
        return unit.replace("/", "_per_").replace("³", "3").replace(" ", "_")

    def typed(self, q, kind):
        """SI value of a Typed (m or m/s)."""
        if q is None:
            return None
        if q.unit is not None:
            return q.value * (_LENGTH if kind == "length" else _SPEED)[q.unit]
        if kind == "length":
            return q.value * (0.3048 if self.us else 1.0)
        return q.value * (0.44704 if self.us else 1 / 3.6)

    def describe(self):
        return {"system": self.system, "station": self.station, "length": self.station,
                "elevation": self.u_el, "speed": self.u_speed, "iri": self.u_iri,
                "force": self.u_force, "time": "s", "psd": "m³"}


def _decimals(*values, most=6):
    """Fewest decimals (<= most) that print every value exactly to 1e-6 of its size."""
    for d in range(most + 1):
        if all(abs(round(v * 10 ** d) - v * 10 ** d) <= 1e-6 * max(1.0, abs(v) * 10 ** d)
               for v in values):
            return d
    return most


# ---------------------------------------------------------------- console

class Console:
    """Messages of one run: warnings once each, one line on stderr; progress bars on a
    terminal (tqdm, else a one-line counter); notes unless quiet."""

    def __init__(self, quiet=0, verbose=False, progress=None, stream=None):
        self.stream = stream if stream is not None else sys.stderr
        self.quiet = quiet
        self.verbose = verbose
        tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.progress = (tty and not quiet) if progress is None else bool(progress)
        self.seen = set()
        self.log = []               # the warnings shown, in order
        self.suppress = []          # substrings of library warnings the CLI has restated
        self._bar = None

    def _print(self, text):
        self._clear_line()
        print(text, file=self.stream, flush=True)

    def note(self, text):
        if not self.quiet:
            self._print(text)

    def warn(self, text):
        text = " ".join(str(text).split())
        if text in self.seen:
            return
        self.seen.add(text)
        self.log.append(text)
        if self.quiet < 2:
            self._print(f"dynrough: warning: {text}")

    def showwarning(self, message, category, filename, lineno, file=None, line=None):
        """warnings.showwarning for the run: library warnings as one line, once."""
        text = str(message)
        if any(s in text for s in self.suppress):
            return
        mod = ""
        if self.verbose:
            mod = f" [{category.__name__} at {os.path.basename(filename)}:{lineno}]"
        ours = category.__module__.startswith("dynrough") or "dynrough" in filename
        if not ours and not self.verbose:
            return
        self.warn(text + mod)

    # progress: a bar over `total` steps of one job; with --verbose, each step's time
    @contextlib.contextmanager
    def steps(self, total, desc):
        bar = _Bar(self, total, desc) if self.progress else None
        self._bar = bar
        st = _Steps(bar)
        try:
            yield st
        finally:
            st.finish()
            if bar is not None:
                bar.close()
            self._bar = None
            if self.verbose and st.times:
                self._print(f"dynrough: {desc}: " + ", ".join(
                    f"{label} {t:.2f} s" for label, t in st.times))

    def _clear_line(self):
        if self._bar is not None:
            self._bar.clear()


class _Steps:
    """steps(label): the step `label` begins (the previous one is done)."""

    def __init__(self, bar):
        self.bar = bar
        self.times = []
        self._label, self._t0 = None, None

    def __call__(self, label, advance=1):
        self.finish()
        self._label, self._t0 = label, time.perf_counter()
        if self.bar is not None:
            self.bar.step(label, advance)

    def finish(self):
        if self._label is not None:
            self.times.append((self._label, time.perf_counter() - self._t0))
            self._label = None

    def set_total(self, total):
        if self.bar is not None:
            self.bar.set_total(total)

    def sub(self, total, label):
        """A callback(done) moving the bar through one step of `total` units."""
        if self.bar is None:
            return None
        return lambda done: self.bar.fraction(label, done / max(total, 1))


class _Bar:
    """tqdm when installed, else a one-line counter rewritten in place; redrawn twice a
    second by a helper thread, so that the elapsed time moves during a long single call
    (reading a file, a long C kernel)."""

    REDRAW = 0.5     # [s] between redraws

    def __init__(self, console, total, desc):
        self.console, self.total, self.desc = console, total, desc
        self.done, self.t0, self.label = 0.0, time.monotonic(), ""
        self.lock = threading.Lock()
        self.last = 0.0
        try:
            from tqdm import tqdm
        except ImportError:
            self.tqdm = None
        else:
            self.tqdm = tqdm(total=total, desc=desc, file=console.stream, leave=False,
                             bar_format="{desc}: {percentage:3.0f}%|{bar}| "
                                        "[{elapsed}<{remaining}]{postfix}")
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self._redraw_loop, daemon=True)
        self.thread.start()

    def _redraw_loop(self):
        while not self.stop.wait(self.REDRAW):
            self._show(self.label, force=True)

    def set_total(self, total):
        with self.lock:
            self.total = total
            if self.tqdm is not None:
                self.tqdm.total = total
        self._show(self.label, force=True)

    def step(self, label, advance=1):
        self.done = math.floor(self.done) + advance if advance else self.done
        self._show(label, force=True)

    def fraction(self, label, f):
        self.done = math.floor(self.done) + min(max(f, 0.0), 0.999)
        self._show(label)

    def _show(self, label, force=False):
        now = time.monotonic()
        with self.lock:
            self.label = label
            if self.stop.is_set() or (not force and now - self.last < 0.1):
                return
            self.last = now
            if self.tqdm is not None:
                self.tqdm.n = min(self.done, self.total)
                self.tqdm.set_postfix_str(label, refresh=False)
                self.tqdm.refresh()
            else:
                s = (f"\r{self.desc}: {min(self.done, self.total):.0f}/{self.total} {label} "
                     f"({now - self.t0:.0f} s)")
                self.console.stream.write(s[:200].ljust(80))
                self.console.stream.flush()

    def clear(self):
        with self.lock:
            if self.tqdm is not None:
                self.tqdm.clear()
            else:
                self.console.stream.write("\r" + " " * 80 + "\r")

    def close(self):
        self.stop.set()
        self.thread.join()
        with self.lock:
            if self.tqdm is not None:
                self.tqdm.close()
            else:
                self.console.stream.write("\r" + " " * 80 + "\r")


# ---------------------------------------------------------------- messages

_KEYWORD_FLAGS = {"fill_gaps": "--fill-gaps", "resample": "--resample", "column": "--column",
                  "channel": "--column", "station_units": "--station-units",
                  "station": "--station", "units": "--units", "dx": "--dx",
                  "decimal": "--decimal", "format": "--format", "span_start": "--span-start",
                  "span": "--span", "speed": "--speed", "segment": "--segment",
                  "nperseg": "--nperseg"}


def _flags_in(text):
    """A library message with its keyword arguments as command-line flags:
    'pass fill_gaps=N' -> 'pass --fill-gaps N', 'use read_profiles' -> '--all-channels'."""
    # "fill_gaps=N (--fill-gaps N)": the reader already gives the flag; keep only that
    text = re.sub(r"\b[a-z_]+=\S+ or [a-z_]+=\S+ \((--[a-z][a-z-]*(?: [^)]*)?)\)", r"\1", text)
    text = re.sub(r"\b(?:[a-z_]+=\S*?|read_profiles) \((--[a-z][a-z-]*(?: [^)]*)?)\)", r"\1",
                  text)
    text = re.sub(r"\b(" + "|".join(sorted(_KEYWORD_FLAGS, key=len, reverse=True))
                  + r")=(\w+)?", lambda m: _KEYWORD_FLAGS[m.group(1)]
                  + (f" {m.group(2).upper()}" if m.group(2) else ""), text)
    # "--column or --column" (column= and channel= are one flag here)
    text = re.sub(r"(--[a-z][a-z-]*)((?: [A-Z][A-Z|]*)?) or \1(?: [A-Z][A-Z|]*)?\b", r"\1\2", text)
    text = re.sub(r" \(dr\.set_limits\([a-z_]+=\.\.\.\) raises it\)", "", text)
    text = re.sub(r"\bor use read_profiles\b", "or use --all-channels", text)
    return re.sub(r"\bread_profiles\b", "--all-channels", text)


# ---------------------------------------------------------------- reading

def _reader_keywords(fn="read_profile"):
    from . import io
    return set(inspect.signature(getattr(io, fn)).parameters)


def _import_kwargs(args, units):
    kw = {}
    if getattr(args, "format", None):
        kw["format"] = args.format
    if getattr(args, "station", None) is not None:
        kw["station"] = args.station
    if args.elev_units:
        kw["units"] = args.elev_units
    if getattr(args, "station_units", None):
        kw["station_units"] = args.station_units
    for name in ("dx", "resample"):
        q = getattr(args, name, None)
        if q is not None:
            v = units.typed(q, "length")
            if v <= 0:
                raise UsageError(f"--{name}", f"must be > 0, got {q.text}")
            kw[name] = v
    if getattr(args, "fill_gaps", None) is not None:
        kw["fill_gaps"] = args.fill_gaps
    for name in ("decimal", "delimiter", "skip"):
        value = getattr(args, name, None)
        if value is not None:
            if name not in _reader_keywords():
                raise UsageError(f"--{name}", "this dynrough's reader has no such option")
            kw[name] = {"tab": "\t", "space": " "}.get(value, value)
    return kw


def _regular(path):
    """True for a regular file (a pipe, device or folder must never be opened here, for
    a peek: the reader refuses them with its own message)."""
    try:
        return stat.S_ISREG(os.stat(path).st_mode)
    except (OSError, ValueError, TypeError):
        return False


def _is_erd(path, args):
    if getattr(args, "format", None):
        return args.format == "erd"
    if not _regular(path):
        return False
    try:
        with open(path, "rb") as f:
            head = f.read(16)
    except OSError:
        return False
    return head.lstrip().upper().startswith(b"ERDFILEV") or str(path).lower().endswith(".erd")


def _read(path, args, units):
    """The profiles asked for from one file: a list of Profile. --column NAME is a column
    of a CSV file or a channel of an ERD file by name; --column N (or --channel N) the
    N-th elevation channel (0-based: the CSV columns other than the station column, the
    ERD channels)."""
    from .io import read_profile, read_profiles

    kw = _import_kwargs(args, units)
    cols = getattr(args, "column", None) or []
    every = getattr(args, "all_channels", False)
    if cols and every:
        raise UsageError("--all-channels", "give --column or --all-channels, not both")
    try:
        if any(isinstance(c, str) for c in cols) and _is_erd(path, args):
            every_p = read_profiles(path, **kw)
            short = [q.name.rsplit(":", 1)[-1] for q in every_p]
            out = []
            for c in cols:
                i = c if not isinstance(c, str) else next(
                    (k for k, nm in enumerate(short) if nm.lower() == c.lower()), None)
                if i is None or not 0 <= i < len(every_p):
                    raise UsageError("--column", f"{path} has no channel {c!r}; its "
                                                 f"channels: {', '.join(short)}")
                out.append(every_p[i])
            return out
        if every and "station" in kw and "station" not in _reader_keywords("read_profiles"):
            raise UsageError("--station", "cannot be combined with --all-channels by this "
                                          "reader; read the channels with --column")
        if every:
            return read_profiles(path, **kw)
        if cols:
            return [read_profile(path, **({"column": c} if isinstance(c, str) else
                                          {"channel": c}), **kw) for c in cols]
        return [read_profile(path, **kw)]
    except ValueError as exc:
        raise CLIError(_flags_in(str(exc))) from None


def _station_unit_hint(path, args):
    """The station unit of a file as its header states it ('m', 'ft', ...), for display."""
    if getattr(args, "station_units", None):
        return args.station_units.strip().lower()
    if not _regular(path):
        return None
    try:
        with open(path, "rb") as f:
            head = f.read(65536).decode("utf-8", errors="replace")
    except OSError:
        return None
    lines = head.splitlines()[:200]
    if lines and lines[0].strip().upper().startswith("ERDFILEV"):
        for ln in lines[1:]:
            if ln[:8].strip().upper() == "XUNITS":
                return ln[8:].strip().lower() or None
            if ln.strip().upper() == "END":
                break
        return "m"
    for ln in lines:
        s = ln.split("#")[0].strip()
        if not s or re.match(r"^[-+\d.,;\s\teE]+$", s):
            if s:
                break
            continue
        for delim in ("\t", ";", ","):
            if delim in s:
                toks = s.split(delim)
                break
        else:
            toks = s.split()
        name, unit = _name_unit(toks[0].strip().strip('"').strip("'"))
        if name.lower() in ("station", "stationing", "chainage", "distance", "dist", "x",
                            "pos", "position", "s", "sta") and unit:
            return unit
    return None


#: spellings of the length units a header may give a station column in (for display)
_LENGTH_WORDS = {"m": "m", "meter": "m", "meters": "m", "metre": "m", "metres": "m",
                 "km": "km", "kilometre": "km", "kilometres": "km", "kilometer": "km",
                 "kilometers": "km", "ft": "ft", "foot": "ft", "feet": "ft", "'": "ft",
                 "mi": "mi", "mile": "mi", "miles": "mi", "mm": "mm", "cm": "cm",
                 "in": "in", "inch": "in", "inches": "in"}


def _name_unit(token):
    """'Distance (ft)' -> ('Distance', 'ft'); 'station_m' -> ('station', 'm'); 'x' -> ('x',
    None): the unit of a header name, for the display of stations only (the reader
    decides the values' units)."""
    m = re.match(r"^(.*?)\s*[\(\[\{]\s*([^\)\]\}]*?)\s*[\)\]\}]\s*$", token)
    if m:
        return m.group(1).strip(), _LENGTH_WORDS.get(m.group(2).strip().lower())
    m = re.match(r"^(.*?)[_\s\-]+([A-Za-z']+)$", token)
    if m and m.group(2).lower() in _LENGTH_WORDS:
        return m.group(1).strip(), _LENGTH_WORDS[m.group(2).lower()]
    return token, None


def _units_for(args, hint=None):
    system = args.system
    if system is None:
        system = "us" if hint in _IMPERIAL else "si"
    ok = ("m", "km") if system == "si" else ("ft", "mi")
    station = hint if hint in ok else ("ft" if system == "us" else "m")
    return Units(system, station)


def _synthetic(letter, length, dx, seed, full_band=False):
    from .profile import Profile
    from .spectrum import ISO_RANGE, ISO8608, synthesize

    p = synthesize(ISO8608(letter), length=length, dx=dx, seed=seed,
                   n_range=None if full_band else ISO_RANGE)
    return Profile._trusted(p.z, p.dx, p.x0, name=f"ISO 8608 class {letter} (synthetic)")


# ---------------------------------------------------------------- checks

def _specs(args, many=False):
    from . import _config

    def one(text, kind):
        try:
            return (_config.vehicle if kind == "vehicle" else _config.pavement)(text)
        except _config.SpecError as exc:
            raise UsageError(f"--{kind}", str(exc)) from None

    vehicles = [one(t, "vehicle") for t in (args.vehicle if many else [args.vehicle])]
    return vehicles, one(args.pavement, "pavement")


def _speed(q, units, flag="--speed"):
    v = units.typed(q, "speed")
    if v <= 0:
        raise UsageError(flag, f"must be > 0, got {q.text} "
                               f"({'mph' if units.us else 'km/h'} unless a unit is given)")
    return v


def _check_speed(console, v, units, car_spec, pav_spec, dx):
    kmh = v * 3.6
    lo, hi = SPEED_RANGE_KMH
    shown = f"{units.speed(v):.4g} {units.u_speed}"
    if not lo <= kmh <= hi:
        console.warn(f"speed {shown} is outside the speeds of road vehicles "
                     f"({units.speed(lo / 3.6):.3g}-{units.speed(hi / 3.6):.3g} "
                     f"{units.u_speed}); the models are linear and still apply, but check "
                     f"--speed")
    vc = pav_spec.obj.critical_speed
    if pav_spec.obj.K > 0 and v >= vc:
        console.warn(f"speed {shown} is at or above the critical speed "
                     f"{units.speed(vc):.4g} {units.u_speed} of the pavement "
                     f"({pav_spec.label}): the response there is governed by the damping "
                     f"alone")
        console.suppress.append("at or above the critical speed")
    fh = max(car_spec.obj.natural_frequencies().damped)
    fmax = v / (2.0 * dx)
    if fmax < 1.5 * fh:
        console.warn(f"at {shown} the sample interval {units.st(dx):.4g} {units.station} "
                     f"resolves road frequencies up to {fmax:.3g} Hz only, below 1.5 times "
                     f"the wheel-hop mode ({fh:.3g} Hz) of {car_spec.label}: the wheel loads "
                     f"and DLC are underestimated (a finer --resample or a higher --speed)")


def _band_covered(spec):
    """(lowest, highest) band centre [cycles/m] the ISO 8608 fit uses."""
    from .spectrum import ISO_RANGE

    b = spec.bands(3)
    keep = (b.centre >= ISO_RANGE[0]) & (b.centre <= ISO_RANGE[1]) & (b.G > 0)
    if not keep.any():
        return None, None
    return float(b.centre[keep].min()), float(b.centre[keep].max())


def _check_band(console, p, spec, units):
    from .spectrum import ISO_RANGE

    lo, hi = _band_covered(spec)
    if lo is None:
        return lo, hi
    if lo > BAND_SLACK * ISO_RANGE[0] or hi < ISO_RANGE[1] / BAND_SLACK:
        need = []
        if lo > BAND_SLACK * ISO_RANGE[0]:
            # the fit's lowest band needs segments of >= 3 / n_lo metres, half the record
            need.append(f"a record of at least {units.st(2 * 3 / (BAND_SLACK * ISO_RANGE[0])):.0f}"
                        f" {units.station}")
        if hi < ISO_RANGE[1] / BAND_SLACK:
            need.append(f"a sample interval of at most {units.st(1 / (2 * ISO_RANGE[1])):.3g} "
                        f"{units.station}")
        console.warn(f"{p.name}: the ISO 8608 grade is fitted over {lo:.3g}-{hi:.3g} cycles/m "
                     f"only (the band is 0.011-2.83 cycles/m, wavelengths 0.35-91 m; this "
                     f"record is {units.st(p.length):.4g} {units.station} at dx = "
                     f"{units.st(p.dx):.4g} {units.station}): the class is an extrapolation; "
                     f"{' and '.join(need)} covers the band")
    return lo, hi


def _check_magnitude(console, p, iri_value, rms_band, args):
    """Implausible roughness for a road: the elevation unit is most likely wrong."""
    if iri_value is None:
        return
    given = f" (read with --units {args.elev_units})" if args.elev_units else ""
    if iri_value > 50.0:
        hint = ""
        for unit, f in (("mm", 1e-3), ("in", 0.0254), ("cm", 1e-2), ("ft", 0.3048)):
            if 0.3 <= iri_value * f <= 30.0:
                hint = (f"; if the elevations are in {unit} pass --units {unit} (IRI "
                        f"{iri_value * f:.3g} m/km)")
                break
        console.warn(f"{p.name}: IRI {iri_value:.4g} m/km and an RMS roughness of "
                     f"{rms_band * 1e3:.4g} mm are implausible for a road (IRI above 50 m/km)"
                     f"{given}: the elevations are probably not in metres{hint}")
    elif 0.0 < iri_value < 0.05:
        console.warn(f"{p.name}: IRI {iri_value:.3g} m/km is implausibly smooth for a "
                     f"measured road (below 0.05 m/km){given}: are the elevations in m "
                     f"labelled as mm? pass --units m")


INIT_LENGTH = 11.0   # ASTM E1926 initialisation length [m]
DEFAULT_SEGMENT = 100.0   # IRI segment of analyze and demo [m]


def _check_iri_length(p, units, source):
    if p.length < INIT_LENGTH:
        raise CLIError(f"{source}: the record ({p.name}) is {units.st(p.length):.4g} "
                       f"{units.station} long ({len(p)} samples); an IRI needs at least "
                       f"{units.st(INIT_LENGTH):.3g} {units.station} (the ASTM E1926 "
                       f"initialisation length), and the quarter car needs a few times that")


def _check_segment(q, units, p, flag="--segment"):
    if q is None:
        return None
    seg = units.typed(q, "length")
    if seg <= 0:
        raise UsageError(flag, f"must be > 0, got {q.text}")
    if seg > p.length * (1 + 1e-9):
        raise UsageError(flag, f"{q.text} is longer than the record {p.name} "
                               f"({units.st(p.length):.6g} {units.station})")
    if seg < p.dx * (1 - 1e-9):
        raise UsageError(flag, f"{q.text} is shorter than the sample interval "
                               f"({units.st(p.dx):.4g} {units.station})")
    return seg


def _check_span(args, units, p):
    """(span [m] or None, span start [m] or None: the library's default approach)."""
    if args.span is None:
        if getattr(args, "span_start", None) is not None:
            raise UsageError("--span-start", "needs --span (the infinite beam has no entrance)")
        return None, None
    span = units.typed(args.span, "length")
    if span <= 0:
        raise UsageError("--span", f"must be > 0, got {args.span.text}")
    start = None
    if getattr(args, "span_start", None) is not None:
        start = units.typed(args.span_start, "length")
        if start < 0:
            raise UsageError("--span-start", f"must be >= 0, got {args.span_start.text}")
    if (start or 0.0) + span > p.length * (1 + 1e-9):
        where = f" from --span-start {units.st(start):.6g} {units.station}" if start else ""
        raise UsageError("--span", f"the span ({args.span.text}{where}) does not fit in the "
                                   f"record {p.name} ({units.st(p.length):.6g} "
                                   f"{units.station}): the wheel must cross it")
    if span < p.dx:
        raise UsageError("--span", f"must be at least the sample interval "
                                   f"({units.st(p.dx):.4g} {units.station})")
    return span, start


def _need_matplotlib(flag):
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        raise CLIError(f"{flag} writes figures, which need matplotlib: pip install "
                       f"'dynrough[plot]' (or add --no-figures)") from None


# ---------------------------------------------------------------- the analysis

def _iri_segments(p, seg, zd_profiles):
    """Segments of `seg` [m] from the first sample, each the nearest whole number of
    samples (dr.iri's segments): (start [m], end [m], [IRI of p, then of each profile
    of zd_profiles] [m/km]) lists; a shorter last segment is included."""
    from .iri import iri

    tabs = [iri(q, segment=seg, partial=True) for q in [p] + zd_profiles]
    return tabs[0].start.tolist(), tabs[0].end.tolist(), [t.iri.tolist() for t in tabs]


def _rms_band(z, dx):
    """RMS [m] of z in the ISO 8608 band, from its Welch PSD (grading settings)."""
    import numpy as np

    from .spectrum import ISO_RANGE, auto_nperseg, psd

    spec = psd(z, dx=dx, nperseg=auto_nperseg(z.size), detrend="linear")
    band = (spec.n >= ISO_RANGE[0]) & (spec.n <= ISO_RANGE[1])
    return float(np.sqrt(np.sum(spec.G[band]) * spec.dn)), spec


def _both_couplings(p, car, pav, v, span, span_start):
    """(one-way, two-way) results, each solved once: the two-way result is the one-way
    result's comparison (as roughness.report builds it), each the other's."""
    from .roughness import dynamic_roughness

    one = dynamic_roughness(p, car, pav, speed=v, span=span, span_start=span_start,
                            coupling="one-way")
    zr2, f2, end2 = one._other_result()
    two = dataclasses.replace(one, coupling="two-way", zr=zr2, zd=one.z0 + zr2, force=f2,
                              end_samples=end2, _other=lambda: (one.zr, one.force,
                                                                one.end_samples), _cache={})
    return one, two


def _analyse(p, car, pav, v, span, span_start, seg, steps):
    """Every number of the main job on one profile (nothing computed twice)."""
    from .iri import iri
    from .spectrum import fit_psd, iso8608_class

    out = {"p": p}
    steps("spectrum and grade")
    rms0, spec = _rms_band(p.z, p.dx)
    out.update(spec=spec, rms_band_z0=rms0)
    try:
        out["grade"] = iso8608_class(spec)
    except ValueError:
        out["grade"] = None
    try:
        out["fit"] = fit_psd(spec, n0=1.0)
    except ValueError:
        out["fit"] = None
    steps("IRI")
    out["iri"] = iri(p) if p.length >= INIT_LENGTH else None
    steps("wheel load and pavement (one-way and two-way)")
    res1, res2 = _both_couplings(p, car.obj, pav.obj, v, span, span_start)
    out.update(res1=res1, res2=res2)
    steps("statistics")
    out["s1"], out["s2"] = res1.summary(), res2.summary()
    # the samples both summaries use (compared over the same samples)
    on, _ = res2.steady(out["s2"].settle, out["s2"].end_samples)
    out["steady"], out["settle"] = on, out["s2"].settle
    out["rms_band_zd1"] = _rms_band(res1.zd, p.dx)[0]
    out["rms_band_zd2"] = _rms_band(res2.zd, p.dx)[0]
    out["response"] = None
    try:
        out["response"] = car.obj.response_psd(spec, v)
    except ValueError:
        pass
    steps("IRI per segment")
    if seg is not None and out["iri"] is not None:
        st, en, vals = _iri_segments(p, seg, [res1.profile("zd"), res2.profile("zd")])
        x_on = res2.x[on]
        lo, hi = float(x_on[0]), float(x_on[-1])
        out["segments"] = [(a, b, v0, v1, v2, a >= lo - 1e-9 and b <= hi + 1e-9)
                           for a, b, v0, v1, v2 in zip(st, en, *vals)]
    else:
        out["segments"] = None
    return out


# ---------------------------------------------------------------- presenting

def _fmt(v, spec=".4g"):
    return "n/a" if v is None else format(v, spec)


def _table(rows, headers, numeric=None):
    """A plain text table: numbers right-aligned, cells already strings."""
    cells = [list(headers)] + rows
    widths = [max(len(r[i]) for r in cells) for i in range(len(headers))]
    numeric = numeric or [True] * len(headers)
    out = []
    for j, r in enumerate(cells):
        out.append("  ".join(c.rjust(w) if numeric[i] and j else c.ljust(w)
                             for i, (c, w) in enumerate(zip(r, widths))).rstrip())
        if j == 0:
            out.append("  ".join("-" * w for w in widths))
    return "\n".join(out)


def _num(v):
    """4 significant digits, exponents as 1.75e6 (not 1.75e+06)."""
    return re.sub(r"e([+-])0*(\d)", lambda m: "e" + ("-" if m.group(1) == "-" else "") +
                  m.group(2), f"{v:.4g}")


def _describe_car(spec):
    c = spec.obj
    m = c.natural_frequencies()
    return (f"{spec.label} (ms {_num(c.ms)} kg, mt {_num(c.mt)} kg, ks {_num(c.ks)} N/m, "
            f"cs {_num(c.cs)} N s/m, kt {_num(c.kt)} N/m, ct {_num(c.ct)} N s/m; body "
            f"{m.damped[0]:.3g} Hz, wheel hop {m.damped[1]:.3g} Hz)")


def _describe_pav(spec, units):
    q = spec.obj
    vc = f"; critical speed {units.speed(q.critical_speed):.4g} {units.u_speed}" if q.K > 0 else ""
    return (f"{spec.label} (EI {_num(q.EI)} N m², m {_num(q.m)} kg/m, K {_num(q.K)} N/m², "
            f"C {_num(q.C)} N s/m², damping ratio {q.damping_ratio:.3g}{vc})")


def _beam_words(span, span_start, units):
    if span is None:
        return "infinite beam"
    return (f"simply supported span of {units.st(span):.4g} {units.station} from "
            f"{units.st(span_start):.4g} {units.station} after the first sample")


def _title(p, car, pav, v, units, coupling, span=None):
    beam = "infinite beam" if span is None else f"{units.st(span):.4g} {units.station} span"
    return (f"{p.name} — {car.label} at {units.speed(v):.4g} {units.u_speed} on {pav.label} "
            f"({beam}), {coupling}")


def _print_analysis(a, car, pav, v, span, span_start, seg, units):
    p, s1, s2 = a["p"], a["s1"], a["s2"]
    sd = _station_decimals([p], units)
    out = [f"{p.name}: {len(p)} samples, stations {units.st(p.x0):.{sd}f}.."
           f"{units.st(p.x[-1]):.{sd}f} {units.station}, dx = {units.st(p.dx):.{sd}f} "
           f"{units.station}",
           f"vehicle: {_describe_car(car)}", f"pavement: {_describe_pav(pav, units)}",
           f"speed {units.speed(v):.4g} {units.u_speed}, "
           f"{_beam_words(span, a['res2'].span_start, units)}",
           ""]
    g, f = a["grade"], a["fit"]
    if g is not None:
        lo, hi = a["band"]
        out.append(f"road grade: ISO 8608 class {g.cls}, Gd(0.1) = {g.Gd_n0 * 1e6:.4g}e-6 m³ "
                   f"(w = 2 fit over {lo:.3g}-{hi:.3g} cycles/m, r² = {g.fit.r2:.3f}; free "
                   f"slope w = {g.free_fit.w1:.3g})")
    else:
        out.append("road grade: n/a (the record is too short for an ISO 8608 fit)")
    if f is not None:
        out.append(f"two-slope fit (paper eq. 1, n0 = 1 cycle/m): Gq(n0) = {f.Gq_n0:.4g} m³, "
                   f"w1 = {f.w1:.3g}, w2 = {f.w2:.3g}, r² = {f.r2:.3f}")
    out.append(f"RMS roughness in the ISO 8608 band (0.011-2.83 cycles/m): "
               f"{units.el(a['rms_band_z0']):.4g} {units.u_el}")
    if a["iri"] is not None:
        out.append(f"IRI of the whole record (ASTM E1926): {units.iri(a['iri']):.3f} "
                   f"{units.u_iri}")
    if a["segments"]:
        out.append("")
        out.append(_segment_text(a["segments"], seg, p, units, dynamic=True))
    on = a["steady"]
    x_on = a["res2"].x[on]
    left = []
    if a["settle"]:
        left.append(f"the first {a['settle']:.3g} s = {units.st(a['settle'] * v):.4g} "
                    f"{units.station} (the car's start-up transient)")
    if s2.end_samples:
        left.append(f"the last {s2.end_samples} sample{'s' if s2.end_samples > 1 else ''} "
                    f"(the road after the record is not known)")
    if span is not None:
        left.insert(0, "the rigid road off the span")
    trim = f"; left out: {', '.join(left)}" if left else ""
    out += ["", f"dynamic roughness, statistics over {units.st(x_on[0]):.{sd}f}.."
                f"{units.st(x_on[-1]):.{sd}f} {units.station} ({s2.samples} samples){trim}:"]
    el, ui, kn = units.u_el, units.u_iri, "klbf" if units.us else "kN"

    def load_range(r):
        return (f"{units.force(r.force[on].min()) / 1e3:.4g}.."
                f"{units.force(r.force[on].max()) / 1e3:.4g}")

    # (label, value of (summary, result, "1" one-way | "2" two-way))
    spec = [(f"RMS zr, varying part [{el}]", lambda s, r, c: _fmt(units.el(s.rms_zr))),
            (f"mean zr (static weight) [{el}]", lambda s, r, c: _fmt(units.el(s.mean_zr))),
            (f"max |zr| [{el}]", lambda s, r, c: _fmt(units.el(s.max_abs_zr))),
            (f"RMS zd in the ISO band [{el}]",
             lambda s, r, c: _fmt(units.el(a["rms_band_zd" + c]))),
            (f"IRI z0 [{ui}]", lambda s, r, c: _fmt(units.iri(s.iri_z0))),
            (f"IRI zd [{ui}]", lambda s, r, c: _fmt(units.iri(s.iri_zd))),
            (f"wheel load min..max [{kn}]", lambda s, r, c: load_range(r)),
            ("DLC (time domain)",
             lambda s, r, c: _fmt(s.dlc_one_way if c == "1" else s.dlc_two_way)),
            ("lift-off samples (whole record)", lambda s, r, c: str(s.n_lift_off))]
    both = ((s1, a["res1"], "1"), (s2, a["res2"], "2"))
    rows = [[label] + [fn(*x) for x in both] for label, fn in spec]
    out.append(_table(rows, ["", "one-way", "two-way"], [False, True, True]))
    for note in sorted(set(s1.notes) | set(s2.notes)):
        out.append(f"note: {note}")
    change = (s2.dlc_two_way / s2.dlc_one_way - 1) * 100 if s2.dlc_one_way else 0.0
    d_zr = (s2.rms_zr_two_way / s2.rms_zr_one_way - 1) * 100 if s2.rms_zr_one_way else 0.0
    if a["response"] is not None:
        r = a["response"].rms()
        fr = a["response"].f
        out.append(f"DLC from the road spectrum (rigid road, paper eq. 6-9, "
                   f"{fr[fr > 0][0]:.2g}-{fr[-1]:.3g} Hz): {r.dlc:.4g}; the time-domain "
                   f"one-way value {_fmt(s1.dlc_one_way)} is the same quantity over every "
                   f"frequency of the statistics' samples")
    share = s1.rms_zr / a["rms_band_z0"] * 100 if a["rms_band_z0"] > 0 else 0.0
    words = (f"in plain words: under this wheel the pavement moves by up to "
             f"{units.el(s1.max_abs_zr):.3g} {el}; its varying part (RMS "
             f"{units.el(s1.rms_zr):.3g} {el}) is {share:.2g} % of the road's roughness in "
             f"the ISO band. Riding on the deflecting road (two-way) changes the dynamic "
             f"wheel load by {change:+.2g} % and the pavement's motion by {d_zr:+.2g} %: "
             f"{_effect_words(max(abs(change), abs(d_zr)))} for this vehicle and pavement.")
    out += ["", words]
    print("\n".join(out))


def _effect_words(pct):
    return "negligible" if pct < 1.0 else "small" if pct < 5.0 else "significant"


def _segment_text(segs, seg, p, units, dynamic):
    sd = _station_decimals([p], units)
    rows = []
    for s in segs:
        r = [f"{units.st(s[0]):.{sd}f}", f"{units.st(s[1]):.{sd}f}"]
        r += [f"{units.iri(v):.3f}" for v in s[2:5 if dynamic else 3]]
        if dynamic:
            r.append("" if s[5] else "*")
        rows.append(r)
    u, i = units.station, units.u_iri
    head = [f"from [{u}]", f"to [{u}]", f"IRI z0 [{i}]" if dynamic else f"IRI [{i}]"]
    if dynamic:
        head += [f"zd one-way [{i}]", f"zd two-way [{i}]", ""]
    n = max(1, round(seg / p.dx))
    exact = abs(n * p.dx - seg) <= 1e-6 * seg
    text = (f"IRI per {units.st(seg):.6g} {u} segment"
            + ("" if exact else f" ({n} samples of {units.st(p.dx):.6g} {u}: "
                                f"{units.st(n * p.dx):.6g} {u} each)") + ":\n"
            + _table(rows, head))
    if dynamic and any(not s[5] for s in segs):
        text += "\n* overlaps samples left out of the dynamic statistics"
    return text


# ---------------------------------------------------------------- writing

def _key(units):
    k = Units.key
    return dict(st=k(units.station), el=k(units.u_el), sp=k(units.u_speed),
                iri=k(units.u_iri), f=k(units.u_force))


def _profile_block(p, units, source):
    k = _key(units)
    sd = _station_decimals([p], units)
    return {"name": p.name, "file": source, "samples": len(p),
            f"dx_{k['st']}": round(units.st(p.dx), 9),
            f"first_station_{k['st']}": round(units.st(p.x0), sd),
            f"last_station_{k['st']}": round(units.st(float(p.x[-1])), sd),
            f"length_{k['st']}": round(units.st(p.length), sd)}


def _grade_block(g, band):
    if g is None:
        return None
    return {"iso_class": g.cls, "gd_0p1_m3": g.Gd_n0, "r2": g.fit.r2,
            "free_slope_w": g.free_fit.w1, "free_gd_0p1_m3": g.free_fit.Gq_n0,
            "fitted_band_cycles_per_m": list(band) if band and band[0] is not None else None,
            "band_covered": bool(band and band[0] is not None and band[0] <= 0.022
                                 and band[1] >= 1.415)}


def _summary_block(s, res, on, units, rms_band):
    k = _key(units)
    return {"coupling": s.coupling,
            f"rms_zr_{k['el']}": units.el(s.rms_zr), f"mean_zr_{k['el']}": units.el(s.mean_zr),
            f"max_abs_zr_{k['el']}": units.el(s.max_abs_zr),
            f"rms_z0_about_trend_{k['el']}": units.el(s.rms_z0),
            f"rms_zd_about_trend_{k['el']}": units.el(s.rms_zd),
            f"rms_zd_iso_band_{k['el']}": units.el(rms_band),
            f"iri_z0_{k['iri']}": units.iri(s.iri_z0), f"iri_zd_{k['iri']}": units.iri(s.iri_zd),
            "dlc": s.dlc_two_way if s.coupling == "two-way" else s.dlc_one_way,
            f"min_force_{k['f']}": units.force(float(res.force[on].min())),
            f"max_force_{k['f']}": units.force(float(res.force[on].max())),
            "n_lift_off": s.n_lift_off}


def _vehicle_block(spec):
    c = spec.obj
    return {"label": spec.label, "preset": spec.preset, "given": spec.source,
            "ms_kg": c.ms, "mt_kg": c.mt, "ks_N_per_m": c.ks, "cs_N_s_per_m": c.cs,
            "kt_N_per_m": c.kt, "ct_N_s_per_m": c.ct,
            "body_mode_Hz": c.natural_frequencies().damped[0],
            "wheel_hop_mode_Hz": c.natural_frequencies().damped[1],
            "static_load_N": c.static_load}


def _pavement_block(spec):
    q = spec.obj
    block = {"label": spec.label, "preset": spec.preset, "given": spec.source,
             "EI_N_m2": q.EI, "m_kg_per_m": q.m, "K_N_per_m2": q.K, "C_N_s_per_m2": q.C,
             "damping_ratio": q.damping_ratio,
             "critical_speed_m_per_s": q.critical_speed if q.K > 0 else None}
    if spec.layer:
        L = spec.layer
        block["layer"] = {"E_Pa": L["E"], "h_m": L["h"], "width_m": L["width"],
                          "density_kg_per_m3": L["density"],
                          "subgrade_modulus_N_per_m3": L["k"], "damping_ratio": L["zeta"]}
    return block


def _header(command, units):
    from . import __version__
    return {"schema": "dynrough-output/1", "command": command, "dynrough_version": __version__,
            "units": units.describe()}


def _tag(p, i, many):
    if not many:
        return ""
    s = re.sub(r"[^A-Za-z0-9]+", "_", (p.name or f"profile{i}").split(":")[-1]).strip("_")
    return f"-{s or i}"


class _Writer:
    """Every file of one command: CSV and JSON, Parquet when pyarrow is there."""

    def __init__(self, outdir, console):
        from ._output import have_pyarrow

        self.dir = outdir
        self.console = console
        self.made = []
        self.parquet = have_pyarrow()

    def path(self, name):
        os.makedirs(self.dir, exist_ok=True)
        self.made.append(name)
        return os.path.join(self.dir, name)

    def json(self, name, obj):
        from ._output import write_json
        write_json(self.path(name), obj)

    def table(self, stem, table):
        from ._output import write_csv, write_parquet
        write_csv(self.path(stem + ".csv"), table)
        if self.parquet:
            write_parquet(self.path(stem + ".parquet"), table)

    def figure(self, name, ax):
        import matplotlib.pyplot as plt

        from ._atomic import atomic_path
        import numpy as np
        fig = np.ravel(ax)[0].figure
        with atomic_path(self.path(name)) as tmp:
            fig.savefig(tmp, dpi=110, format="png")
        plt.close(fig)

    def done(self):
        if self.made:
            self.console.note(f"wrote {len(self.made)} files to {os.path.abspath(self.dir)}: "
                              f"{', '.join(self.made)}")


def _segments_table(rows, units, dynamic, sd):
    """Segments [(profile name, start, end, IRI z0[, zd one-way, zd two-way, in the
    statistics])] as a Table; stations with `sd` decimals."""
    from ._output import Table
    k = _key(units)
    cols = [("profile", [r[0] for r in rows]),
            (f"start_{k['st']}", [units.st(r[1]) for r in rows], sd),
            (f"end_{k['st']}", [units.st(r[2]) for r in rows], sd),
            (f"iri_z0_{k['iri']}", [units.iri(r[3]) for r in rows], 5)]
    if dynamic:
        cols += [(f"iri_zd_one_way_{k['iri']}", [units.iri(r[4]) for r in rows], 5),
                 (f"iri_zd_two_way_{k['iri']}", [units.iri(r[5]) for r in rows], 5),
                 ("in_statistics", [r[6] for r in rows])]
    return Table(cols)


#: at most 4 decimals for stations (0.1 mm, 0.0001 ft): a dx that is not a round number in
#: the unit shown (0.25 m in ft) is printed to well within the readers' 0.1 % of dx
STATION_DECIMALS = 4


def _station_decimals(profiles, units):
    """Decimals that print the stations of these profiles exactly when dx and x0 are round
    in the unit shown (0.25 m: 2, 0.025 m: 3), else STATION_DECIMALS."""
    return max(_decimals(units.st(p.dx), units.st(p.x0), most=STATION_DECIMALS)
               for p in profiles)


def _write_analysis(w, analyses, car, pav, v, args, steps):
    """summary.json/.csv, segments.csv, timeseries.csv (+ .parquet), figures."""
    from ._output import write_series_csv, write_series_parquet

    units = analyses[0]["units"]
    span, span_start, seg = (analyses[0][k] for k in ("span", "span_start", "seg"))
    k = _key(units)
    many = len(analyses) > 1
    blocks, seg_rows = [], []
    for i, a in enumerate(analyses):
        p, source = a["p"], a["source"]
        tag = _tag(p, i, many)
        on = a["steady"]
        x_on = a["res2"].x[on]
        b = _profile_block(p, units, source)
        b["grade"] = _grade_block(a["grade"], a["band"])
        f = a["fit"]
        b["two_slope_fit"] = None if f is None else {
            "n0_cycles_per_m": f.n0, "gq_n0_m3": f.Gq_n0, "w1": f.w1, "w2": f.w2, "r2": f.r2,
            "n_range_cycles_per_m": list(f.n_range)}
        b[f"rms_z0_iso_band_{k['el']}"] = units.el(a["rms_band_z0"])
        b[f"iri_{k['iri']}"] = units.iri(a["iri"])
        b["dynamic_roughness"] = {
            f"statistics_from_{k['st']}": units.st(float(x_on[0])),
            f"statistics_to_{k['st']}": units.st(float(x_on[-1])),
            "left_out_at_start_s": a["settle"],
            "samples_left_out_at_end": a["s2"].end_samples,
            "samples_in_statistics": a["s2"].samples,
            "notes": sorted(set(a["s1"].notes) | set(a["s2"].notes)),
            "one_way": _summary_block(a["s1"], a["res1"], on, units, a["rms_band_zd1"]),
            "two_way": _summary_block(a["s2"], a["res2"], on, units, a["rms_band_zd2"]),
            "dlc_change_percent": ((a["s2"].dlc_two_way / a["s2"].dlc_one_way - 1) * 100
                                   if a["s2"].dlc_one_way else None)}
        if a["response"] is not None:
            r = a["response"]
            b["load_from_road_spectrum"] = {
                "dlc": r.rms().dlc, f"sigma_force_{k['f']}": units.force(r.rms().load),
                "f_range_Hz": [float(r.f[r.f > 0][0]), float(r.f[-1])],
                "coupling": "one-way (rigid road), paper eq. 6-9"}
        if a["segments"]:
            b[f"segment_{k['st']}"] = units.st(seg)
            b["segments"] = _segments_table(
                [(p.name, *s) for s in a["segments"]], units, True,
                _station_decimals([p], units)).records()
            seg_rows += [(p.name, *s) for s in a["segments"]]
        files = {}
        if not args.no_series:
            steps("time series")
            r1, r2 = a["res1"], a["res2"]
            names = [f"x_{k['st']}", "t_s", f"z0_{k['el']}", f"zr_one_way_{k['el']}",
                     f"zd_one_way_{k['el']}", f"force_one_way_{k['f']}",
                     f"zr_two_way_{k['el']}", f"zd_two_way_{k['el']}",
                     f"force_two_way_{k['f']}", "in_statistics"]
            cols = [units.st(r2.x), r2.t, units.el(r2.z0), units.el(r1.zr), units.el(r1.zd),
                    units.force(r1.force), units.el(r2.zr), units.el(r2.zd),
                    units.force(r2.force), on.astype(float)]
            dt = p.dx / v
            dec_el = 7 if units.us else 6
            decs = [_station_decimals([p], units),
                    _decimals(dt, most=9), dec_el, dec_el, dec_el, 3, dec_el, dec_el, 3, 0]
            name = f"timeseries{tag}.csv"
            write_series_csv(w.path(name), names, cols, decs,
                             progress=steps.sub(len(p), "time series"))
            files["timeseries_csv"] = name
            if w.parquet:
                write_series_parquet(w.path(f"timeseries{tag}.parquet"), names,
                                     cols[:-1] + [on])
                files["timeseries_parquet"] = f"timeseries{tag}.parquet"
        if not args.no_figures:
            files.update(_analysis_figures(w, a, car, pav, v, span, units, tag, steps))
        b["files"] = files
        blocks.append(b)
    steps("tables")
    doc = _header(args.command, units)
    doc.update(vehicle=_vehicle_block(car), pavement=_pavement_block(pav),
               **{f"speed_{k['sp']}": units.speed(v), "speed_m_per_s": v,
                  f"span_{k['st']}": None if span is None else units.st(span),
                  f"span_start_{k['st']}": units.st(analyses[0]["res2"].span_start)},
               profiles=blocks)
    w.json("summary.json", doc)
    w.table("summary", _summary_table(blocks))
    if seg_rows:
        w.table("segments", _segments_table(seg_rows, units, True, _station_decimals(
            [a["p"] for a in analyses], units)))


def _flatten(d, prefix=""):
    out = {}
    for key, v in d.items():
        name = f"{prefix}{key}"
        if isinstance(v, dict):
            out.update(_flatten(v, name + "."))
        elif isinstance(v, list):
            if key in ("segments",):
                continue
            if all(not isinstance(e, (dict, list)) for e in v):
                out[name] = " ".join(str(e) for e in v)
        else:
            out[name] = v
    return out


def _summary_table(blocks):
    from ._output import Table
    flat = [_flatten(b) for b in blocks]
    names = []
    for f in flat:
        names += [n for n in f if n not in names]
    return Table([(n, [f.get(n) for f in flat]) for n in names])


def _analysis_figures(w, a, car, pav, v, span, units, tag, steps):
    from . import plot

    p = a["p"]
    made = {}
    title = _title(p, car, pav, v, units, "two-way", span)
    steps("figure: road PSD")
    if a["grade"] is not None or a["fit"] is not None:
        w.figure(f"road_psd{tag}.png", plot.road_psd(a["spec"], fit=a["fit"], grade=a["grade"],
                                                      title=f"{p.name}: road PSD"))
        made["road_psd_png"] = f"road_psd{tag}.png"
    steps("figure: profile")
    hp = 30.0 if p.length >= 90.0 else None
    w.figure(f"profile{tag}.png", plot.profile(a["res2"], highpass=hp, title=title))
    made["profile_png"] = f"profile{tag}.png"
    steps("figure: load spectrum")
    w.figure(f"load_psd{tag}.png",
             plot.load_psd(a["response"], result=a["res1"],
                           title=_title(p, car, pav, v, units, "one-way (rigid road)", span)))
    made["load_psd_png"] = f"load_psd{tag}.png"
    if not tag or tag and not os.path.exists(os.path.join(w.dir, "frf.png")):
        w.figure("frf.png", plot.frf(car.obj, title=f"quarter car: {car.label}"))
        w.figure("deflection_bowl.png",
                 plot.deflection_bowl(pav.obj, car.obj.static_load, v,
                                      label=f"moving at {units.speed(v):.4g} {units.u_speed}",
                                      title=f"{pav.label} under the static load of "
                                            f"{car.label} ({car.obj.static_load / 1e3:.4g} kN) "
                                            f"at {units.speed(v):.4g} {units.u_speed}"))
    made["frf_png"], made["deflection_bowl_png"] = "frf.png", "deflection_bowl.png"
    return made


# ---------------------------------------------------------------- commands

def _files_and_profiles(args, console, units_fn):
    """[(profile, source, units, units_warned)] of every FILE argument (with the importer
    flags); units_warned: reading it already warned that the elevation unit looks wrong."""
    out = []
    for f in args.files:
        units = units_fn(_station_unit_hint(f, args))
        mark = len(console.log)
        profiles = _read(f, args, units)
        warned = any("--units" in w for w in console.log[mark:])
        for p in profiles:
            out.append((p, f, units, warned))
    return out


#: progress steps of one profile's analysis (_analyse) and of its files (_write_analysis)
_ANALYSIS_STEPS = 5


def _write_steps(args, n):
    return 1 + n * ((0 if args.no_series else 1) + (0 if args.no_figures else 3))


def _run_analysis(args, console, sources, car, pav, intro=None):
    """analyze and demo. sources: [(source, read)], read(units) -> [Profile]; units from
    the file's station unit. Prints each profile's results, then writes --out."""
    analyses = []
    v = None
    for source, hint, read in sources:
        units = _units_for(args, hint)
        if v is None:
            v = _speed(args.speed, units)
        with console.steps(1 + _ANALYSIS_STEPS, os.path.basename(source)) as steps:
            steps("reading", 0)
            mark = len(console.log)
            profiles = read(units)
            # the reader already said the elevations' unit looks wrong: not twice
            units_warned = any("--units" in w for w in console.log[mark:])
            steps.set_total(1 + _ANALYSIS_STEPS * len(profiles))
            done = []
            for p in profiles:
                _check_iri_length(p, units, source)
                span, span_start = _check_span(args, units, p)
                if args.segment is None:     # the default: 100 m, if the record holds one
                    seg = DEFAULT_SEGMENT if p.length >= DEFAULT_SEGMENT else None
                else:
                    seg = _check_segment(args.segment, units, p)
                _check_speed(console, v, units, car, pav, p.dx)
                a = _analyse(p, car, pav, v, span, span_start, seg, steps)
                a.update(band=_check_band(console, p, a["spec"], units), source=source,
                         units=units, span=span, span_start=span_start, seg=seg)
                if not units_warned:
                    _check_magnitude(console, p, a["iri"], a["rms_band_z0"], args)
                done.append(a)
        for a in done:
            if analyses or a is not done[0]:
                print()
            elif intro:
                print(intro)
            _print_analysis(a, car, pav, v, a["span"], a["span_start"], a["seg"], a["units"])
            analyses.append(a)
    if args.out is not None:
        w = _Writer(args.out, console)
        with console.steps(_write_steps(args, len(analyses)), f"writing {args.out}") as steps:
            _write_analysis(w, analyses, car, pav, v, args, steps)
        w.done()
    return EXIT_OK


def _prepare_out(args):
    if args.out is not None and not args.no_figures:
        _need_matplotlib("--out")


def _cmd_analyze(args, console):
    cars, pav = _specs(args)
    _prepare_out(args)
    sources = [(f, _station_unit_hint(f, args), (lambda f: lambda u: _read(f, args, u))(f))
               for f in args.files]
    return _run_analysis(args, console, sources, cars[0], pav)


def _cmd_demo(args, console):
    from . import datasets

    cars, pav = _specs(args)
    _prepare_out(args)
    intro = ("dynrough demo: the bundled measured profile (Šroubek, Šorel & Zak 2021, MIT "
             "licence)\n")
    return _run_analysis(args, console, [("bundled: czech-road/profile_1.txt", "m",
                                          lambda u: [datasets.czech_road()])], cars[0], pav,
                         intro=intro)


def _cmd_grade(args, console):
    from ._output import Table
    from .spectrum import auto_nperseg, iso8608_class, psd

    profiles = _files_and_profiles(args, console, lambda hint: _units_for(args, hint))
    rows, recs = [], []
    units = profiles[0][2]
    with console.steps(len(profiles), "grading") as steps:
        for p, source, u, _ in profiles:
            steps(p.name, 0)
            n = args.nperseg if args.nperseg is not None else auto_nperseg(len(p))
            if n > len(p):
                raise UsageError("--nperseg", f"{n} is more than the {len(p)} samples of "
                                              f"{p.name}")
            try:
                spec = psd(p, nperseg=n, detrend="linear")
                g = iso8608_class(spec)
            except ValueError as exc:
                raise CLIError(f"{source}: {p.name}: {_flags_in(str(exc))}") from None
            lo, hi = _check_band(console, p, spec, u)
            rows.append([p.name, g.cls, f"{g.Gd_n0 * 1e6:.4g}", f"{g.fit.r2:.3f}",
                         f"{g.free_fit.w1:.3g}", f"{g.free_fit.Gq_n0 * 1e6:.4g}",
                         f"{lo:.3g}-{hi:.3g}"])
            recs.append((p, source, u, g, (lo, hi), n))
            steps(p.name)
    print(_table(rows, ["profile", "class", "Gd(0.1) [1e-6 m³]", "r² (w=2)", "free w",
                        "free Gd(0.1) [1e-6 m³]", "fitted [cycles/m]"],
                 [False, False, True, True, True, True, True]))
    if args.out is not None:
        w = _Writer(args.out, console)
        blocks = []
        for p, source, u, g, band, n in recs:
            b = _profile_block(p, u, source)
            b["grade"] = _grade_block(g, band)
            b["nperseg"] = n
            blocks.append(b)
        doc = _header("grade", units)
        doc["profiles"] = blocks
        w.json("grade.json", doc)
        w.table("grade", Table([
            ("profile", [r[0].name for r in recs]), ("file", [r[1] for r in recs]),
            ("iso_class", [r[3].cls for r in recs]),
            ("gd_0p1_m3", [r[3].Gd_n0 for r in recs]), ("r2", [r[3].fit.r2 for r in recs]),
            ("free_slope_w", [r[3].free_fit.w1 for r in recs]),
            ("free_gd_0p1_m3", [r[3].free_fit.Gq_n0 for r in recs]),
            ("fitted_from_cycles_per_m", [r[4][0] for r in recs]),
            ("fitted_to_cycles_per_m", [r[4][1] for r in recs]),
            ("nperseg", [r[5] for r in recs])]))
        w.done()
    return EXIT_OK


def _cmd_iri(args, console):
    from ._output import Table
    from .iri import iri

    profiles = _files_and_profiles(args, console, lambda hint: _units_for(args, hint))
    units = profiles[0][2]
    results = []
    with console.steps(len(profiles), "IRI") as steps:
        for p, source, u, units_warned in profiles:
            steps(p.name, 0)
            _check_iri_length(p, u, source)
            seg = _check_segment(args.segment, u, p)
            total = iri(p)
            rms = _rms_band(p.z, p.dx)[0]
            if not units_warned:
                _check_magnitude(console, p, total, rms, args)
            if p.length < 30.0:
                console.warn(f"{p.name}: the record is {u.st(p.length):.3g} {u.station}; the "
                             f"IRI responds to wavelengths up to about 30 m: the value is "
                             f"indicative only")
            segs = None
            if seg is not None:
                st, en, vals = _iri_segments(p, seg, [])
                segs = list(zip(st, en, vals[0]))
            results.append((p, source, u, total, seg, segs))
            steps(p.name)
    for p, source, u, total, seg, segs in results:
        print(f"{p.name}: IRI {u.iri(total):.3f} {u.u_iri} over {u.st(p.length):.6g} "
              f"{u.station} (ASTM E1926, golden quarter car at 80 km/h)")
        if segs:
            print(_segment_text(segs, seg, p, u, dynamic=False))
    if args.out is not None:
        w = _Writer(args.out, console)
        k = _key(units)
        blocks = []
        for p, source, u, total, seg, segs in results:
            b = _profile_block(p, u, source)
            b[f"iri_{k['iri']}"] = u.iri(total)
            if segs:
                b[f"segment_{k['st']}"] = u.st(seg)
                b["segments"] = _segments_table([(p.name, *s) for s in segs], u, False,
                                                _station_decimals([p], u)).records()
            blocks.append(b)
        doc = _header("iri", units)
        doc["profiles"] = blocks
        w.json("iri.json", doc)
        w.table("iri", Table([("profile", [r[0].name for r in results]),
                              ("file", [r[1] for r in results]),
                              (f"length_{k['st']}", [units.st(r[0].length) for r in results],
                               _decimals(*[units.st(r[0].length) for r in results])),
                              (f"iri_{k['iri']}", [units.iri(r[3]) for r in results], 5)]))
        seg_rows = [(p.name, *s) for p, _, _, _, _, segs in results if segs for s in segs]
        if seg_rows:
            w.table("iri_segments", _segments_table(seg_rows, units, False, _station_decimals(
                [r[0] for r in results], units)))
        w.done()
    return EXIT_OK


def _cmd_synth(args, console):
    from . import io
    from ._limits import WorkLimitError, check
    from .iri import iri
    from .spectrum import auto_nperseg, iso8608_class, psd

    units = _units_for(args, None)
    length = units.typed(args.length, "length")
    dx = units.typed(args.dx, "length")
    if length <= 0:
        raise UsageError("--length", f"must be > 0, got {args.length.text}")
    if dx <= 0:
        raise UsageError("--dx", f"must be > 0, got {args.dx.text}")
    if dx * 2 > length:
        raise UsageError("--dx", f"must be at most half of --length ({args.length.text}), "
                                 f"got {args.dx.text}")
    n = int(length / dx) + 1
    # the file: about 12 bytes a sample in mm with 6 decimals and a station column
    try:
        # synthesis (z, spectrum, phases) and the text of each line: ~48 bytes a sample
        check(f"synthesising {n:.3g} samples", arg="--dx", memory=48.0 * n,
              seconds=2e-7 * n, samples=n, hint="a larger --dx or a shorter --length")
    except WorkLimitError as exc:
        raise UsageError("--dx", _flags_in(str(exc).split(": ", 1)[1])) from None
    elev = args.elev_units or "mm"
    from .io import UNITS
    if elev not in UNITS:
        raise UsageError("--units", f"unknown elevation unit {elev!r}; accepted: "
                                    f"{', '.join(UNITS)}")
    with console.steps(3, "synth") as steps:
        steps("synthesis", 0)
        p = _synthetic(args.cls, length, dx, args.seed, args.full_band)
        p = type(p)._trusted(p.z, p.dx, p.x0, name=f"ISO_{args.cls}")
        steps("writing")
        io.write_profile(p, args.output, units=elev,
                         title=f"ISO 8608 class {args.cls} synthetic road, seed {args.seed}")
        steps("checks")
        spec = psd(p, nperseg=auto_nperseg(len(p)), detrend="linear")
        grade = iso8608_class(spec)
        value = iri(p) if p.length >= INIT_LENGTH else None
    print(f"wrote {args.output}: {len(p)} samples, dx = {units.st(dx):.6g} {units.station}, "
          f"length {units.st(p.length):.6g} {units.station}, ISO 8608 class {args.cls} "
          f"(measured: {grade.cls}, Gd(0.1) = {grade.Gd_n0 * 1e6:.4g}e-6 m³), "
          + (f"IRI {units.iri(value):.3f} {units.u_iri}, " if value is not None else "")
          + f"seed {args.seed}")
    if grade.cls != args.cls:
        console.warn(f"the synthesised road grades as class {grade.cls}, not {args.cls}: a "
                     f"longer --length averages the random phases better")
    if args.out is not None:
        w = _Writer(args.out, console)
        k = _key(units)
        b = _profile_block(p, units, args.output)
        b.update(requested_class=args.cls, seed=args.seed, elevation_unit_in_file=elev,
                 grade=_grade_block(grade, _band_covered(spec)),
                 **{f"iri_{k['iri']}": units.iri(value)})
        doc = _header("synth", units)
        doc["profiles"] = [b]
        w.json("synth.json", doc)
        w.table("synth", _summary_table([b]))
        w.done()
    return EXIT_OK


def _cmd_compare(args, console):
    from ._output import Table
    from .iri import iri
    from .roughness import dynamic_roughness
    from .spectrum import ISO_CLASSES, iso8608_class

    vehicles, pav = _specs(args, many=True)
    if args.out is not None and not args.no_figures:
        _need_matplotlib("--out")
    units = _units_for(args, None)
    length = units.typed(args.length, "length")
    dx = units.typed(args.synth_dx, "length")
    if length <= 0:
        raise UsageError("--length", f"must be > 0, got {args.length.text}")
    if dx <= 0:
        raise UsageError("--dx", f"must be > 0, got {args.synth_dx.text}")
    if 2 * dx > length:
        raise UsageError("--dx", f"must be at most half of --length, got {args.synth_dx.text}")
    speeds = [_speed(q, units) for q in args.speed]
    roads = []
    for f in args.inputs:
        if len(f) == 1 and f.upper() in ISO_CLASSES and not os.path.exists(f):
            roads.append((_synthetic(f.upper(), length, dx, args.seed), f"ISO 8608 {f.upper()}"))
        else:
            for p in _read(f, args, units):
                roads.append((p, f))
    rows, recs = [], []
    k = _key(units)
    jobs = len(roads) * len(speeds) * len(vehicles)
    with console.steps(jobs, "comparing") as steps:
        for p, source in roads:
            _check_iri_length(p, units, source)
            grade = iso8608_class(p)
            iri0 = iri(p)
            for v in speeds:
                for car in vehicles:
                    steps(f"{p.name}, {car.label}, {units.speed(v):.4g} {units.u_speed}", 0)
                    _check_speed(console, v, units, car, pav, p.dx)
                    res = dynamic_roughness(p, car.obj, pav.obj, speed=v, coupling="two-way",
                                            compare=True)
                    s = res.summary()
                    change = (s.dlc_two_way / s.dlc_one_way - 1) * 100
                    rows.append([p.name, grade.cls, f"{units.iri(iri0):.3f}",
                                 f"{units.speed(v):.4g}", car.label, f"{s.dlc_one_way:.4f}",
                                 f"{s.dlc_two_way:.4f}", f"{change:+.3f}",
                                 f"{units.el(s.rms_zr_two_way):.4g}",
                                 f"{units.el(s.max_abs_zr):.4g}"])
                    recs.append({"profile": p.name, "input": source, "iso_class": grade.cls,
                                 f"iri_{k['iri']}": units.iri(iri0),
                                 f"speed_{k['sp']}": units.speed(v), "vehicle": car.label,
                                 "pavement": pav.label, "dlc_one_way": s.dlc_one_way,
                                 "dlc_two_way": s.dlc_two_way, "dlc_change_percent": change,
                                 f"rms_zr_one_way_{k['el']}": units.el(s.rms_zr_one_way),
                                 f"rms_zr_two_way_{k['el']}": units.el(s.rms_zr_two_way),
                                 f"max_abs_zr_two_way_{k['el']}": units.el(s.max_abs_zr),
                                 "n_lift_off": s.n_lift_off})
                    steps(p.name)
    print(_table(rows, ["profile", "class", f"IRI [{units.u_iri}]", f"speed [{units.u_speed}]",
                        "vehicle", "DLC one-way", "DLC two-way", "change [%]",
                        f"RMS zr [{units.u_el}]", f"max |zr| [{units.u_el}]"],
                 [False, False, True, True, False, True, True, True, True, True]))
    if args.out is not None:
        w = _Writer(args.out, console)
        doc = _header("compare", units)
        doc.update(pavement=_pavement_block(pav), vehicles=[_vehicle_block(c) for c in vehicles],
                   synthetic_roads={f"length_{k['st']}": units.st(length),
                                    f"dx_{k['st']}": units.st(dx), "seed": args.seed},
                   rows=recs)
        w.json("compare.json", doc)
        w.table("compare", Table([(n, [r[n] for r in recs]) for n in recs[0]]))
        if not args.no_figures:
            w.figure("compare.png", _compare_figure(recs, units, pav))
        w.done()
    return EXIT_OK


def _compare_figure(recs, units, pav):
    import matplotlib.pyplot as plt
    import numpy as np
    from matplotlib.ticker import ScalarFormatter

    k = _key(units)
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2), constrained_layout=True)
    keys = []
    for r in recs:
        if (r["vehicle"], r[f"speed_{k['sp']}"]) not in keys:
            keys.append((r["vehicle"], r[f"speed_{k['sp']}"]))
    markers = "osD^vP*X"
    for i, (veh, sp) in enumerate(keys):
        sel = [r for r in recs if r["vehicle"] == veh and r[f"speed_{k['sp']}"] == sp]
        x = [r[f"iri_{k['iri']}"] for r in sel]
        style = dict(marker=markers[i % len(markers)], ls="none", ms=6,
                     label=f"{veh}, {sp:.4g} {units.u_speed}")
        axes[0].plot(x, [r["dlc_two_way"] for r in sel], **style)
        axes[1].plot(x, [r["dlc_change_percent"] for r in sel], **style)
    for r in recs:
        axes[0].annotate(r["profile"].replace(" (synthetic)", ""), (r[f"iri_{k['iri']}"],
                                                                     r["dlc_two_way"]),
                         fontsize=6, color="0.4", xytext=(3, 3), textcoords="offset points")
    axes[0].set_xlabel(f"IRI [{units.u_iri}]")
    axes[0].set_ylabel("DLC, two-way [-]")
    axes[0].set_title("dynamic load coefficient (each point a road)", fontsize=9)
    axes[1].set_xlabel(f"IRI [{units.u_iri}]")
    axes[1].set_ylabel("two-way vs one-way DLC [%]")
    axes[1].set_title("change by the pavement's response", fontsize=9)
    ch = np.array([r["dlc_change_percent"] for r in recs])
    pad = max(0.5, 0.1 * float(ch.max() - ch.min()))
    axes[1].set_ylim(min(0.0, ch.min()) - pad, max(0.0, ch.max()) + pad)
    axes[1].yaxis.set_major_formatter(ScalarFormatter(useOffset=False))
    axes[1].axhline(0.0, color="0.7", lw=0.8)
    spread = {key: np.ptp([r["dlc_change_percent"] for r in recs
                           if (r["vehicle"], r[f"speed_{k['sp']}"]) == key]) for key in keys}
    if all(s < 1e-6 * max(1.0, abs(ch).max()) for s in spread.values()) and len(recs) > len(keys):
        axes[1].text(0.02, 0.02, "the same for every road of one vehicle and speed: the model "
                     "is linear,\nso the change depends on the spectrum's shape, not its level",
                     transform=axes[1].transAxes, fontsize=7, color="0.35", va="bottom")
    axes[0].legend(fontsize=7, loc="upper left")
    fig.suptitle(f"roads compared on {pav.label}", fontsize=10)
    return axes


# ---------------------------------------------------------------- parser

class _Parser(argparse.ArgumentParser):
    """Usage errors as one line naming the option, exit status 2."""

    def error(self, message):
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _units_arg(text):
    from .io import UNITS

    t = text.strip().lower()
    if t in ("si", "us", "metric", "imperial"):
        return ("system", "us" if t in ("us", "imperial") else "si")
    if t in UNITS or t in ("inch", "inches", "feet", "foot", "meter", "meters", "metre",
                           "metres", "millimeter", "millimeters", "millimetre", "millimetres"):
        return ("elevation", text.strip())
    raise argparse.ArgumentTypeError(
        f"expected si or us (the units of the results) or an elevation unit of the input "
        f"({', '.join(UNITS)}), got {text!r}")


def _message_options(p):
    g = p.add_argument_group("messages")
    g.add_argument("-q", "--quiet", action="count", default=0,
                   help="no progress and no notes (-qq: no warnings either)")
    g.add_argument("-v", "--verbose", action="store_true",
                   help="warnings with their origin, a traceback with an error")
    g.add_argument("--progress", dest="progress", action="store_true", default=None,
                   help="progress bars even when stderr is not a terminal")
    g.add_argument("--no-progress", dest="progress", action="store_false",
                   help="no progress bars")


def _units_option(p, file_unit_help):
    p.add_argument("--units", dest="units_raw", action="append", type=_units_arg, default=[],
                   metavar="UNIT",
                   help="si or us: the units of the results and of typed values without a "
                        "unit (si: m, mm, km/h, m/km, N; us: ft, in, mph, in/mi, lbf; default "
                        "si, or us for a file whose stations are in ft); or " + file_unit_help
                        + " (give --units twice for both)")


def _import_options(p, many_channels=True, dx=True):
    g = p.add_argument_group("reading the file (as read_profile; see docs/formats.md)")
    g.add_argument("--column", action="append", type=_column, metavar="NAME|N",
                   help="the elevation column (wheel path) by its header or ERD channel name, "
                        "or N, 0-based among the elevation columns or ERD channels (repeat "
                        "for several)")
    g.add_argument("--channel", dest="column", action="append", type=_int_at_least(0),
                   metavar="N", help="the same as --column N")
    if many_channels:
        g.add_argument("--all-channels", action="store_true",
                       help="every elevation channel of the file")
    g.add_argument("--station", type=_column, metavar="NAME|N",
                   help="the station column (default: one named station/chainage/distance/x, "
                        "else the first)")
    g.add_argument("--station-units", metavar="UNIT",
                   help="station unit (m, ft, km, mi, ...), overriding the header's")
    if dx:
        g.add_argument("--dx", type=_typed("length"), metavar="LENGTH",
                       help="sample interval of a file without a station column (e.g. 0.25, "
                            "25mm, 0.25ft)")
    g.add_argument("--resample", type=_typed("length"), metavar="LENGTH",
                   help="interpolate onto a uniform grid of this spacing (needed for irregular "
                        "stations)")
    g.add_argument("--fill-gaps", type=_int_at_least(1), metavar="N",
                   help="fill runs of up to N missing values by linear interpolation")
    g.add_argument("--decimal", choices=(".", ","), metavar="CHAR",
                   help="decimal mark of the file, '.' or ',' (for 1,25; the columns then "
                        "separated by ; or tabs)")
    g.add_argument("--delimiter", choices=(",", ";", "tab", "|", "space"), metavar="SEP",
                   help="field separator: , ; tab | space (default: detected)")
    g.add_argument("--skip", type=_int_at_least(0), metavar="N",
                   help="lines to skip before the header (default: a preamble of text lines "
                        "is skipped by itself)")
    g.add_argument("--format", choices=("csv", "txt", "erd"),
                   help="file format (default: ERD if the file starts ERDFILEV or ends .erd)")


def _job_options(p, many=False):
    g = p.add_argument_group("vehicle, pavement, speed")
    if many:
        g.add_argument("--speed", type=_typed("speed"), nargs="+",
                       default=[Typed(72.0, "km/h", "72km/h")], metavar="SPEED",
                       help="vehicle speed(s) (default 72 km/h; e.g. 50 90, 45mph)")
        g.add_argument("--vehicle", nargs="+", default=["truck"], metavar="VEHICLE",
                       help="quarter car(s), each a preset (golden, car, truck), parameters "
                            "(ms=..,mt=..,ks=..,cs=..,kt=..,ct=..; truck,cs=8000) or a TOML "
                            "file (default truck)")
    else:
        g.add_argument("--speed", type=_typed("speed"), default=Typed(72.0, "km/h", "72km/h"),
                       metavar="SPEED", help="vehicle speed (default 72 km/h; e.g. 60, 45mph, "
                                             "20m/s)")
        g.add_argument("--vehicle", default="truck", metavar="VEHICLE",
                       help="quarter car: a preset (golden: the IRI reference, car, truck), "
                            "parameters in SI units (ms=4500,mt=500,ks=4e5,cs=1e4,kt=1.75e6,"
                            "ct=2e3; or truck,cs=8000) or a TOML file (default truck)")
    g.add_argument("--pavement", default="asphalt", metavar="PAVEMENT",
                   help="a preset (concrete, asphalt), a layer (E=5e9,h=0.18,k=4e7,zeta=0.2"
                        "[,width=1,density=2400]), a beam (EI=..,m=..,K=..,C=..; or "
                        "asphalt,zeta=0.1) or a TOML file (default asphalt)")
    g.add_argument("--span", type=_typed("length"), metavar="LENGTH",
                   help="a simply supported span of this length (the paper's model), which "
                        "must fit in the record; default the infinite beam")
    if not many:
        g.add_argument("--span-start", type=_typed("length"), metavar="LENGTH",
                       help="distance from the first sample to the span (default 0)")


def _out_options(p, series=False, figures=True):
    g = p.add_argument_group("output files")
    g.add_argument("--out", metavar="DIR", type=_folder,
                   help="write the results to DIR: tables as CSV and JSON (and Parquet when "
                        "pyarrow is installed)" + (", the time series" if series else "")
                        + (", figures (PNG)" if figures else "")
                        + "; see docs/formats.md, Outputs")
    if figures:
        g.add_argument("--no-figures", action="store_true", help="no figures with --out")
    else:
        p.set_defaults(no_figures=True)
    if series:
        g.add_argument("--no-series", action="store_true",
                       help="no time-series files with --out")
    else:
        p.set_defaults(no_series=True)


EPILOG = ("exit status: 0 done, 1 error (file, data, missing package), 2 usage (an option "
          "or value), 130 interrupted. Values may carry units: 72, 45mph, 100, 0.1mi, 25mm.")


def build_parser():
    parser = _Parser(
        prog="dynrough",
        description="Dynamic road roughness from measured road profiles: road grade, IRI, "
                    "wheel loads and the pavement's dynamic response.",
        epilog=EPILOG)
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def command(name, help, description):
        p = sub.add_parser(name, help=help, description=description, epilog=EPILOG)
        _message_options(p)
        return p

    p = command("demo", "the main job on the bundled measured profile",
                "Run the main job (as `analyze`) on the bundled measured profile: a Czech "
                "road, 544 m at dx = 0.25 m.")
    p.add_argument("--segment", type=_typed("length"), default=None, metavar="LENGTH",
                   help="IRI segment length (default 100 m)")
    _units_option(p, "nothing else (the file is in m)")
    _job_options(p)
    _out_options(p, series=True)
    p.set_defaults(func=_cmd_demo)

    p = command("analyze", "the main job on measured profiles",
                "Road grade, PSD fit, IRI overall and per segment, wheel loads and the "
                "dynamic roughness (one-way and two-way) of each profile.")
    p.add_argument("files", nargs="+", metavar="FILE", type=_input_file,
                   help="CSV/TXT or ERD profile file(s)")
    p.add_argument("--segment", type=_typed("length"), default=None, metavar="LENGTH",
                   help="IRI segment length (default 100 m, if the record is that long; "
                        "e.g. 0.1mi, 528ft; a number alone is in m, or ft in US units)")
    _units_option(p, "the elevation unit of the file (mm, m, cm, in, ft, ...)")
    _import_options(p)
    _job_options(p)
    _out_options(p, series=True)
    p.set_defaults(func=_cmd_analyze)

    p = command("compare", "compare roads (files or ISO classes), speeds and vehicles",
                "One table (and with --out a figure) comparing roads, speeds and vehicles: "
                "grade, IRI, DLC one-way and two-way, pavement displacement. An input that is "
                "a letter A..H is a synthesised ISO 8608 road of that class.")
    p.add_argument("inputs", nargs="+", metavar="FILE|CLASS", type=_input_file,
                   help="profile files, or ISO 8608 class letters A..H")
    p.add_argument("--length", type=_typed("length"), default=Typed(1000.0, "m", "1000m"),
                   metavar="LENGTH", help="length of synthesised roads (default 1000 m)")
    p.add_argument("--dx", dest="synth_dx", type=_typed("length"),
                   default=Typed(0.05, "m", "0.05m"), metavar="LENGTH",
                   help="sample interval of synthesised roads (default 0.05 m)")
    p.add_argument("--seed", type=int, default=0, help="seed of synthesised roads (default 0)")
    _units_option(p, "the elevation unit of the files")
    _import_options(p, dx=False)
    _job_options(p, many=True)
    _out_options(p)
    p.set_defaults(func=_cmd_compare)

    p = command("grade", "ISO 8608 class of profiles",
                "ISO 8608 class A..H of each profile (w = 2 fit of Gd(0.1) over 0.011..2.83 "
                "cycles/m) and the free-slope fit.")
    p.add_argument("files", nargs="+", metavar="FILE", type=_input_file,
                   help="CSV/TXT or ERD profile files")
    p.add_argument("--nperseg", type=_int_at_least(16), default=None, metavar="N",
                   help="PSD segment length [samples], >= 16 (default: the largest power of "
                        "two <= half the profile, 256..4096)")
    _units_option(p, "the elevation unit of the files")
    _import_options(p)
    _out_options(p, figures=False)
    p.set_defaults(func=_cmd_grade)

    p = command("iri", "International Roughness Index of profiles",
                "IRI (ASTM E1926: golden quarter car at 80 km/h, 250 mm moving average, 11 m "
                "initialisation) overall and per segment.")
    p.add_argument("files", nargs="+", metavar="FILE", type=_input_file,
                   help="CSV/TXT or ERD profile files")
    p.add_argument("--segment", type=_typed("length"), default=None, metavar="LENGTH",
                   help="segment length for a per-segment table (e.g. 100, 0.1mi, 528ft; a "
                        "number alone is in m, or ft in US units)")
    _units_option(p, "the elevation unit of the files")
    _import_options(p)
    _out_options(p, figures=False)
    p.set_defaults(func=_cmd_iri)

    p = command("synth", "synthesise an ISO 8608 road profile to a file",
                "Random-phase synthesis of an ISO 8608 class road (w = 2, band 0.011..2.83 "
                "cycles/m), written as CSV or ERD.")
    p.add_argument("--class", dest="cls", required=True, choices=list("ABCDEFGH"),
                   help="ISO 8608 class")
    p.add_argument("--length", type=_typed("length"), required=True, metavar="LENGTH",
                   help="length (e.g. 1000, 1km, 0.5mi)")
    p.add_argument("--dx", type=_typed("length"), required=True, metavar="LENGTH",
                   help="sample interval (e.g. 0.05, 25mm, 0.25ft)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    _units_option(p, "the elevation unit written to the file (default mm)")
    p.add_argument("--full-band", action="store_true",
                   help="every harmonic down to 1/length, not only the ISO band")
    p.add_argument("-o", "--output", required=True, metavar="FILE", type=_file_name,
                   help="the profile file (.csv or .erd)")
    _out_options(p, figures=False)
    p.set_defaults(func=_cmd_synth)
    from .inertial import add_cli   # dynrough profile RUN.csv: raw profiler channels
    add_cli(sub)
    _message_options(sub.choices["profile"])
    from . import survey   # the survey batch owns its parser and command (dask imported lazily)
    survey.add_cli(sub)                 # (its own -q and --progress)
    return parser


def _split_units(args):
    system = elev = None
    for kind, value in getattr(args, "units_raw", []):
        if kind == "system":
            if system is not None and system != value:
                raise UsageError("--units", f"given as both {system} and {value}")
            system = value
        else:
            if elev is not None and elev != value:
                raise UsageError("--units", f"two elevation units, {elev} and {value}")
            elev = value
    args.system, args.elev_units = system, elev


def main(argv=None):
    """Run the command line; returns the exit status (0, 1, 2 or 130)."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:       # --help (0) or a usage error already printed (2)
        return exc.code if isinstance(exc.code, int) else EXIT_USAGE
    console = Console(quiet=int(getattr(args, "quiet", 0)),
                      verbose=getattr(args, "verbose", False),
                      progress=getattr(args, "progress", None))
    prog = f"dynrough {args.command}"
    with warnings.catch_warnings():
        # the command line is the application: every warning of this run is shown once,
        # as one line, by the console (restored when main returns)
        warnings.simplefilter("always")
        warnings.showwarning = console.showwarning
        try:
            _split_units(args)
            if len(inspect.signature(args.func).parameters) == 1:
                status = args.func(args)           # a command without the console
            else:
                status = args.func(args, console)
        except UsageError as exc:
            console._clear_line()
            print(f"{prog}: error: {exc} (see {prog} --help)", file=sys.stderr)
            status = EXIT_USAGE
        except KeyboardInterrupt:
            console._clear_line()
            print(f"{prog}: interrupted", file=sys.stderr)
            status = EXIT_INTERRUPTED
        except BrokenPipeError:
            status = EXIT_OK
        except (CLIError, ValueError, OSError, MemoryError) as exc:
            console._clear_line()
            if args.verbose:
                traceback.print_exc()
            msg = _flags_in(" ".join(str(exc).split())) if not isinstance(exc, OSError) \
                else _os_message(exc)
            if isinstance(exc, MemoryError):
                msg = "out of memory" + (f": {msg}" if msg else "")
            print(f"{prog}: error: {msg[:600]}", file=sys.stderr)
            status = EXIT_ERROR
        except Exception as exc:      # a bug: one line, the traceback with --verbose
            console._clear_line()
            if args.verbose:
                traceback.print_exc()
            print(f"{prog}: internal error: {type(exc).__name__}: {exc} (rerun with --verbose "
                  f"and report it)", file=sys.stderr)
            status = EXIT_ERROR
    return status


def _os_message(exc):
    where = f": {exc.filename}" if getattr(exc, "filename", None) else ""
    return f"{exc.strerror or exc}{where}"

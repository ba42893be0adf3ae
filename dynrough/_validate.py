"""Validation at the boundary: every public function checks its arguments here,
so that nothing reaches the C core unchecked and every error names the
argument and the accepted range."""
import math
import numbers

import numpy as np


#: arrays up to this many elements are converted without asking the limits (a copy of at
#: most 128 MiB; the check itself costs a context-variable lookup)
_UNCHECKED_SIZE = 2 ** 24


def show(x, width=60):
    """repr(x), shortened to about `width` characters (a 10**400 or a long string would
    otherwise fill the message)."""
    try:
        r = repr(x)
    except Exception:  # noqa: BLE001 -- a hostile __repr__ must not hide the real error
        r = f"<{type(x).__name__} object>"
    if len(r) > width:
        r = f"{r[:width - 25]}... ({len(r)} characters, {type(x).__name__})"
    return r


def as_array(x, name, *, ndim=1, min_size=1, finite=True, dtype=np.float64):
    """Return `x` as a C-contiguous float64 (or `dtype`) array of `ndim` dims.

    Raises ValueError naming `name` for wrong type, shape, size or non-finite values.
    """
    if isinstance(x, (str, bytes)):
        raise ValueError(f"{name} must be an array of numbers, not {type(x).__name__}")
    try:
        a = np.asarray(x)
    except Exception as exc:  # ragged lists and the like
        raise ValueError(f"{name} must be an array of numbers: {str(exc)[:200]}") from None
    if a.dtype == object or not (np.issubdtype(a.dtype, np.number) or a.dtype == bool):
        raise ValueError(f"{name} must be an array of numbers, got dtype {a.dtype}")
    if np.issubdtype(a.dtype, np.complexfloating) and not np.issubdtype(dtype, np.complexfloating):
        raise ValueError(f"{name} must be real, got complex values")
    if a.size > _UNCHECKED_SIZE and not (a.dtype == dtype and a.flags.c_contiguous):
        from . import _limits     # a copy of a broadcast view can be far larger than its memory

        _limits.check(f"a copy of the array of {a.size:.3g} elements", arg=name,
                      memory=a.size * np.dtype(dtype).itemsize, samples=a.size)
    a = np.ascontiguousarray(a, dtype=dtype)
    if ndim is not None and a.ndim != ndim:
        if ndim == 1 and a.ndim == 0:
            a = a.reshape(1)
        else:
            raise ValueError(f"{name} must be {ndim}-dimensional, got shape {a.shape}")
    if a.size < min_size:
        raise ValueError(f"{name} must have at least {min_size} element(s), got {a.size}")
    if finite and not np.all(np.isfinite(a)):
        bad = int(np.count_nonzero(~np.isfinite(a)))
        raise ValueError(f"{name} contains {bad} NaN or Inf value(s); all values must be finite")
    return a


def scalar(x, name, *, lo=None, hi=None, lo_open=False, hi_open=False, unit=""):
    """Return `x` as a finite float within [lo, hi] (open ends as flagged)."""
    if isinstance(x, bool) or not isinstance(x, (numbers.Real, np.floating, np.integer)):
        raise ValueError(f"{name} must be a real number{_unit(unit)}, got {show(x)}")
    try:
        v = float(x)
    except OverflowError:     # an int or Fraction beyond double range
        raise ValueError(f"{name} must be finite{_unit(unit)}, got {show(x)}, beyond the "
                         f"range of double precision") from None
    if not math.isfinite(v):
        if isinstance(x, (float, np.float64, np.float32, np.float16)):
            raise ValueError(f"{name} must be finite, got {v}")
        raise ValueError(f"{name} must be finite{_unit(unit)}, got {show(x)}, beyond the "
                         f"range of double precision")
    bad = ((lo is not None and (v <= lo if lo_open else v < lo)) or
           (hi is not None and (v >= hi if hi_open else v > hi)))
    if bad:
        raise ValueError(f"{name} must be in {_range(lo, hi, lo_open, hi_open)}{_unit(unit)}, got {v:g}")
    return v


def positive(x, name, unit=""):
    if type(x) is float and 0.0 < x < math.inf:   # the common case, at the cost of a compare
        return x
    return scalar(x, name, lo=0.0, lo_open=True, unit=unit)


def nonnegative(x, name, unit=""):
    if type(x) is float and 0.0 <= x < math.inf:
        return x
    return scalar(x, name, lo=0.0, unit=unit)


def integer(x, name, *, lo=None, hi=None):
    """Return `x` as an int within [lo, hi]."""
    if isinstance(x, bool) or not isinstance(x, (numbers.Integral, np.integer)):
        raise ValueError(f"{name} must be an integer, got {show(x)}")
    v = int(x)
    if (lo is not None and v < lo) or (hi is not None and v > hi):
        raise ValueError(f"{name} must be an integer in {_range(lo, hi, False, False)}, "
                         f"got {show(v)}")
    return v


def path(x, name):
    """Return `x` as a str path (``os.fspath``; bytes decoded), refused naming `name`."""
    import os

    try:
        p = os.fspath(x)
    except TypeError:
        raise TypeError(f"{name} must be a path (str, bytes or os.PathLike), got "
                        f"{show(x)}") from None
    if isinstance(p, bytes):
        p = os.fsdecode(p)
    if "\0" in p:
        raise ValueError(f"{name} contains a NUL character: {show(p)}")
    if not p:
        raise ValueError(f"{name} is empty: give a file or folder")
    return p


def flag(x, name):
    """Return `x` as a bool: True/False (NumPy's too) or the integers 0 and 1."""
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (numbers.Integral, np.integer)) and x in (0, 1):
        return bool(x)
    raise TypeError(f"{name} must be True or False, got {show(x)}")


def choice(x, name, options):
    """Return `x` (a string, compared case-insensitively) if it is one of `options`."""
    key = x.lower() if isinstance(x, str) else None    # never compare an array with `in`
    if key not in options:
        raise ValueError(f"{name} must be one of {', '.join(repr(o) for o in options)}, "
                         f"got {show(x)}")
    return key


def _range(lo, hi, lo_open, hi_open):
    left = "(" if lo_open or lo is None else "["
    right = ")" if hi_open or hi is None else "]"
    return f"{left}{'-inf' if lo is None else f'{lo:g}'}, {'inf' if hi is None else f'{hi:g}'}{right}"


def _unit(unit):
    return f" [{unit}]" if unit else ""

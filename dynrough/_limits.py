"""Bounded work: every entry point estimates, from its arguments, the memory and the
time it is about to commit, and refuses before allocating when either exceeds a limit.

The limits are process-wide defaults (:func:`set_limits`) that a ``with``
block can tighten or relax for the current thread or task (:func:`limits`, a
context variable, so Dask threads do not see each other's settings).

``max_memory``
    bytes that one call may allocate (outputs and scratch); default half of the
    physical memory (4 GiB if it cannot be read).
``max_seconds``
    estimated CPU time [s] of one call, from operation counts and per-operation
    costs measured on a 2-core x86-64 machine (an estimate to within a factor of a
    few, meant to stop runaway requests, not to time work); default 300 s.
``max_samples``
    elements in any one array a call creates; default 2**32.

A refusal is a :class:`WorkLimitError` (a ``ValueError``) that names the argument
responsible, the estimate and the limit, and says how to raise it.
"""
import contextlib
import contextvars
import math
import os
from dataclasses import dataclass, replace

from ._validate import show

__all__ = ["Limits", "WorkLimitError", "get_limits", "set_limits", "limits", "check"]


class WorkLimitError(ValueError):
    """A call would need more memory, time or samples than the current limits allow."""


def _physical_memory():
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        return 8 * 2 ** 30


@dataclass(frozen=True)
class Limits:
    """Limits of one call (see :mod:`dynrough._limits`).

    Attributes
    ----------
    max_memory : float
        Bytes one call may allocate.
    max_seconds : float
        Estimated CPU seconds of one call.
    max_samples : int
        Elements in any one array a call creates.
    """

    max_memory: float
    max_seconds: float
    max_samples: int


_default = Limits(max_memory=float(_physical_memory() // 2), max_seconds=300.0,
                  max_samples=2 ** 32)
_current = contextvars.ContextVar("dynrough_limits", default=None)


def get_limits():
    """The limits in force in this thread or task (a :class:`Limits`)."""
    lim = _current.get()
    return _default if lim is None else lim


def _validated(base, kw):
    out = {}
    for key, value in kw.items():
        if key not in ("max_memory", "max_seconds", "max_samples"):
            raise TypeError(f"unknown limit {key!r}; the limits are max_memory [bytes], "
                            f"max_seconds [s] and max_samples")
        if value is None:
            continue
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ValueError(f"{key} must be a positive number, got {show(value)}")
        try:
            v = float(value)
        except OverflowError:          # an int beyond double range: no limit
            v = math.inf if value > 0 else -math.inf
        if not (v > 0) or math.isnan(v):
            raise ValueError(f"{key} must be > 0, got {value!r}")
        out[key] = int(min(v, 2 ** 62)) if key == "max_samples" else v
    return replace(base, **out)


def set_limits(**kw):
    """Set the process-wide default limits; returns the previous :class:`Limits`.

    Parameters
    ----------
    max_memory : float, optional
        Bytes one call may allocate, > 0 (``math.inf``: no limit).
    max_seconds : float, optional
        Estimated CPU seconds of one call, > 0.
    max_samples : int, optional
        Elements in any one array a call creates, > 0.

    Examples
    --------
    >>> import dynrough as dr
    >>> old = dr.set_limits(max_memory=2 ** 30)
    >>> dr.get_limits().max_memory
    1073741824.0
    >>> _ = dr.set_limits(**vars(old))
    """
    global _default
    old = _default
    _default = _validated(_default, kw)
    return old


@contextlib.contextmanager
def limits(**kw):
    """Limits for the calls inside a ``with`` block, in this thread or task only.

    Takes the keywords of :func:`set_limits`; yields the :class:`Limits` in force.

    Examples
    --------
    >>> import numpy as np, dynrough as dr
    >>> with dr.limits(max_memory=1e6):
    ...     dr.get_limits().max_memory
    1000000.0
    """
    token = _current.set(_validated(get_limits(), kw))
    try:
        yield _current.get()
    finally:
        _current.reset(token)


def _bytes(b):
    for unit, size in (("GiB", 2 ** 30), ("MiB", 2 ** 20), ("KiB", 2 ** 10)):
        if b >= size:
            return f"{b / size:.3g} {unit}"
    return f"{b:.0f} B"


def _seconds(s):
    if s >= 86400:
        return f"{s / 86400:.3g} days"
    if s >= 3600:
        return f"{s / 3600:.3g} h"
    if s >= 60:
        return f"{s / 60:.3g} min"
    return f"{s:.3g} s"


def check(what, *, arg, memory=0.0, seconds=0.0, samples=0, hint=""):
    """Refuse `what` before it allocates, if it would exceed the current limits.

    Parameters
    ----------
    what : str
        The work, in words ("the FFT of 1.2e9 samples").
    arg : str
        The argument(s) that set its size, named in the message.
    memory : float
        Bytes it will allocate.
    seconds : float
        Its estimated CPU time [s].
    samples : float
        Elements of its largest array.
    hint : str
        What the user can change instead (appended to the message).

    Raises
    ------
    WorkLimitError
    """
    lim = get_limits()
    tail = f"; {hint}" if hint else ""
    if samples > lim.max_samples:
        raise WorkLimitError(f"{arg}: {what} needs an array of {samples:.3g} elements, more "
                             f"than max_samples = {lim.max_samples:.3g} "
                             f"(dr.set_limits(max_samples=...) raises it){tail}")
    if memory > lim.max_memory:
        raise WorkLimitError(f"{arg}: {what} needs about {_bytes(memory)} of memory, more than "
                             f"max_memory = {_bytes(lim.max_memory)} "
                             f"(dr.set_limits(max_memory=...) raises it){tail}")
    if seconds > lim.max_seconds:
        raise WorkLimitError(f"{arg}: {what} would take about {_seconds(seconds)}, more than "
                             f"max_seconds = {_seconds(lim.max_seconds)} "
                             f"(dr.set_limits(max_seconds=...) raises it){tail}")

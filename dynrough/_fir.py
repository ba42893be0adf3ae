"""Causal filters of the infinite beam and the dynamic road, shared by
:mod:`dynrough.pavement` and :mod:`dynrough.roughness` (physics.md sections 5 and 9).

The vehicle and the beam are causal systems. With the road linear between samples and the
load linear between samples (first-order hold), each is, at the samples, an exact causal
convolution whose kernel the C core builds from its discrete-time transfer function on a
P-point grid (``dr_road_kernels``, ``dr_beam_foh_kernel``): P covers the memory of car, beam
and their coupling, checked on the kernel's own tail. The kernels are applied by overlap-save
(``dr_fir_run``), which streams: the state is the last L - 1 inputs.

Kernels and FFT plans are cached per parameter set, as FFTW plans are: repeated calls on
short records (survey segments) pay the filtering only.
"""
import functools
import math
import threading

import numpy as np

from . import _core
from . import _limits

#: Relative size below which a kernel's taps are dropped (its memory is truncated there),
#: and above which the two-way loop's acausal taps are kept.
MEMORY_TOL = 1e-10
#: Longest FFT: one transform of 2^20 points takes ~35 ms on a loaded 2-core machine, and
#: FFTW cannot be interrupted inside one, so Ctrl-C is honoured within 0.2 s; a kernel
#: needing more taps is refused (its system remembers too long for the sample interval).
MAX_FFT = 1 << 20
#: Largest relative tap allowed in the last eighth of the P-point period: above it the
#: memory is longer than P (P is doubled). The sampled receptance's alias sum leaves a
#: floor near 1e-8 there, so the check sits above it.
TAIL_OK = 1e-6

# measured on the 2-core development machine (C core, -O3): one exact moving receptance
# ~0.3 us; a real FFT of length B ~ 2.5 B log2(B) ns; the kernel recursion ~10 ns a tap
_NS_EXACT_H = 300.0
_NS_FFT_PER_POINT_LOG = 2.5
_NS_TAP = 10.0

_ONE, _TWO = 1, 0  # DR_COUPLING_ONE_WAY, DR_COUPLING_TWO_WAY


def decay_rate(omega, zeta):
    """Slowest decay rate [1/s] of a mode of natural frequency omega [rad/s] and damping
    ratio zeta: zeta omega, or omega (zeta - sqrt(zeta^2 - 1)) when overdamped."""
    if zeta > 1.0:
        return omega / (zeta + math.sqrt(zeta * zeta - 1.0))
    return zeta * omega


def car_decay(car6):
    """Slowest decay rate [1/s] of the quarter car's free modes (0 if a mode is undamped)."""
    ms, mt, ks, cs, kt, ct = car6
    fu, fd, zeta = _core._qc_modes(ms, mt, ks, cs, kt, ct)
    rates = [decay_rate(2 * math.pi * f, z) for f, z in zip(fu, zeta)]
    return min(rates) if rates else 0.0


def _fft_seconds(B):
    # out of cache (beyond ~2^20 points) FFTW runs at about 2.5x the in-cache cost per point
    per = _NS_FFT_PER_POINT_LOG * (1.0 if B <= (1 << 20) else 2.5)
    return per * B * math.log2(max(B, 2)) * 1e-9


def kernel_length(sigma, dt, what, tol=MEMORY_TOL):
    """Taps covering a memory of decay rate `sigma` [1/s] down to `tol`, at step dt."""
    if not sigma > 0.0:
        raise ValueError(f"{what} has an undamped mode: its memory is unbounded, so its "
                         f"response to a record is not defined; give it some damping")
    n = math.log(1.0 / tol) / (sigma * dt) + 16
    if n > 2 ** 40:
        raise _limits.WorkLimitError(
            f"{what} remembers its past for {n * dt:.3g} s, {n:.3g} samples at a step dt "
            f"(dt, or the profile's dx / speed) of {dt:.3g} s, far beyond any record; give it "
            f"more damping or a coarser step")
    return int(math.ceil(n))


def _check_kernel_work(P, nexact, what, arg):
    if P > MAX_FFT:
        raise _limits.WorkLimitError(
            f"{arg}: {what} needs a kernel of {P:.3g} taps at this sample interval (its memory "
            f"in samples), more than the {MAX_FFT} dynrough computes in one piece; give it "
            f"more damping, or use a coarser sample interval (resample the profile)")
    mem = 8.0 * P * 8            # kernels, spectra and scratch, ~8 arrays of P doubles
    sec = (nexact * _NS_EXACT_H + P * _NS_TAP) * 1e-9 + 6 * _fft_seconds(P)
    _limits.check(f"the kernel of {P:.3g} taps of {what} (its memory at this sample "
                  f"interval)", arg=arg, memory=mem, seconds=sec, samples=P,
                  hint="more damping, or a coarser sample interval, shortens it")


def _slowest(car6, beam4):
    """(decay rate [1/s], words naming the slower of car and pavement with its parameters)."""
    sc = car_decay(car6)
    sb = _core._beam_decay_rate(beam4[1], beam4[2], beam4[3])
    if sc <= sb:
        return sc, (f"the car (its slowest mode decays at {sc:.3g} 1/s: cs = {car6[3]:g} "
                    f"N s/m, ct = {car6[5]:g} N s/m)")
    return sb, beam_words(beam4, sb)


def beam_words(beam4, sigma):
    return (f"the pavement (its free waves decay at {sigma:.3g} 1/s: K = {beam4[2]:g} N/m^2, "
            f"C = {beam4[3]:g} N s/m^2)")


def _foh_size(beam4, v, dt, what):
    """Exact receptance evaluations of the beam's FOH kernel; a step too coarse for the
    beam (its features aliased beyond count) refused naming the step."""
    try:
        return _core._beam_foh_size(*beam4, v, dt)
    except _core.DynroughError as exc:
        if exc.status != -3:
            raise
        raise ValueError(f"dt: the time step (dt, or the profile's dx / speed) = {dt:.3g} s is "
                         f"far too coarse for {what}: its response would alias more than "
                         f"65536 times within one step; sample the profile more finely") from None


@functools.lru_cache(maxsize=32)
def road_kernels(car6, beam4, v, dt, order):
    """(kernels (2, L): F_dyn and w_dyn per metre of road residual, delay 1 + lead,
    h0 = H(0; v) [m/N], lead) for the quarter car on the infinite beam, cached.

    car6, beam4: tuples; order: 1 one-way, 0 two-way."""
    sigma, what = _slowest(car6, beam4)
    P = _core._fft_good_size(max(256, int(1.15 * kernel_length(sigma, dt, what))))
    nexact = _foh_size(beam4, v, dt, what)
    for _ in range(6):
        _check_kernel_work(P, nexact, what + " coupled to the other", "car, pav, dx")
        kF, kw, h0, lead, L, tail = _core._road_kernels(np.array(car6), np.array(beam4), v,
                                                        dt, order, P, MEMORY_TOL)
        if tail <= TAIL_OK:
            k = np.ascontiguousarray(np.vstack([kF[:L], kw[:L]]))
            k.setflags(write=False)
            return k, h0, int(lead)
        P = _core._fft_good_size(2 * P)   # the coupled system remembers longer than its parts
    raise ValueError(f"the coupled car and pavement do not settle within {P * dt:.3g} s "
                     f"(a nearly undamped coupled mode); give the car or the pavement more "
                     f"damping")


@functools.lru_cache(maxsize=32)
def beam_kernel(beam4, v, dt, tol=MEMORY_TOL):
    """(kernel (1, L) [m/N], h0 = H(0; v) [m/N]) of the infinite beam under a load linear
    between samples, truncated below `tol` of its largest tap; cached."""
    sigma = _core._beam_decay_rate(beam4[1], beam4[2], beam4[3])
    what = beam_words(beam4, sigma)
    P = _core._fft_good_size(max(64, int(1.15 * kernel_length(sigma, dt, what, tol))))
    nexact = _foh_size(beam4, v, dt, what)
    for _ in range(6):
        _check_kernel_work(P, nexact, what, "pav, dt")
        c, tail = _core._beam_foh_kernel(*beam4, v, dt, P)
        if tail <= TAIL_OK:
            h0 = float(np.sum(c))   # the kernel's sum is Hd(0) = H(0; v)
            mx = np.abs(c).max()
            big = np.nonzero(np.abs(c) > tol * mx)[0]
            L = int(big[-1]) + 1 if big.size else 1
            k = np.ascontiguousarray(c[None, :L])
            k.setflags(write=False)
            return k, h0
        P = _core._fft_good_size(2 * P)
    raise ValueError("the pavement's response does not settle; give it more damping")


def block_length(L, n):
    """FFT length for overlap-save with a kernel of L taps on n samples: one block when
    the record is short, else about 4 L (at least 2^15, at most MAX_FFT) so that 3/4 of each
    is output."""
    one = _core._fft_good_size(n + L - 1)
    many = min(_core._fft_good_size(max(4 * L, 1 << 15)), MAX_FFT)
    return one if one <= many else max(many, _core._fft_good_size(L + max(L, 1024)))


_PLANS = {}
_PLANS_MAX = 64
_plans_lock = threading.Lock()


def plan(key, kernels, B, lines):
    """The overlap-save plan (a capsule) of `kernels`, identified by the hashable `key` of
    the parameters that made them, for FFT length B (lines: the kernels annihilate straight
    lines, see dr_fir_plan_create); the 64 most recent are kept."""
    k = (key, B, lines)
    with _plans_lock:
        p = _PLANS.pop(k, None)
        if p is not None:
            _PLANS[k] = p   # most recent last
            return p
    p = _core._fir_plan(kernels, B, int(lines))
    with _plans_lock:
        _PLANS[k] = p
        while len(_PLANS) > _PLANS_MAX:
            _PLANS.pop(next(iter(_PLANS)))
    return p


def threads_for(n, threads):
    """Worker threads for n samples: the given count, or both cores above 2^18 samples
    (below it the blocks are too few to share)."""
    if threads is not None:
        return threads
    import os
    return max(1, min(2, os.cpu_count() or 1)) if n >= (1 << 18) else 1


class Stream:
    """Overlap-save filtering of consecutive chunks by cached kernels: `run(x)` returns the
    outputs for the inputs so far (rows = kernels), the state being the last L - 1 inputs."""

    def __init__(self, key, kernels, n_hint, threads=None, lines=False):
        self.kernels = kernels
        L = kernels.shape[1]
        self.B = block_length(L, n_hint)
        nk = kernels.shape[0]
        blocks = max(1.0, n_hint / (self.B - L + 1))
        _limits.check(f"filtering {n_hint:.3g} samples by {nk} kernel(s) of {L} taps in blocks "
                      f"of {self.B}", arg="profile", memory=8.0 * 6 * self.B, samples=self.B,
                      seconds=blocks * (1 + nk) * _fft_seconds(self.B),
                      hint="more damping, or a coarser sample interval, shortens the kernels")
        self.plan = plan(key, kernels, self.B, lines)
        self.hist = np.zeros(L - 1)
        self.threads = threads

    def run(self, x):
        x = np.ascontiguousarray(x, dtype=float)
        return _core._fir_run(self.plan, self.hist, x, threads_for(x.size, self.threads))

    def getstate(self):
        return self.hist.copy()

    def setstate(self, hist):
        self.hist = np.array(hist, dtype=float)

"""Side-by-side timing for the benchmarks: dynrough against the NumPy/SciPy way and
against the strongest peer a demanding user would write (a numba loop, a batched
pyFFTW call).

`race(name, {"dynrough": f, "numba loop": g, "scipy": h}, ...)` times every
contender on the same data in the same run: one warm-up each (JIT compilation,
plans, page faults), then `repeat` rounds in which every contender runs once, in
a rotating order (interleaved, so that a burst of load from elsewhere hits all of
them alike); it reports the median of each, the ratio of every peer's median to
the first contender's, and the peak resident memory each adds (Linux: VmHWM after
resetting it), and appends one JSON line per peer to
benchmarks/results/<script>.jsonl.  `compare(name, ours, theirs)` is the
two-contender form.  Peers that are not installed (numba, pyFFTW: see
requirements-bench.txt) are skipped with a printed note.
Benchmarks are not tests: nothing here asserts a timing.
"""
import json
import os
import pathlib
import statistics
import sys
import time

RESULTS = pathlib.Path(__file__).resolve().parent / "results"


def _rss_kib(field):
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith(field + ":"):
                    return int(line.split()[1])
    except OSError:
        pass
    return None


def _reset_peak():
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")
        return True
    except OSError:
        return False


def peak_extra_mib(fn):
    """Run fn once; return (result, extra peak RSS in MiB over the RSS before), or None."""
    ok = _reset_peak()
    before = _rss_kib("VmRSS")
    out = fn()
    peak = _rss_kib("VmHWM")
    if not ok or before is None or peak is None:
        return out, None
    return out, max(0.0, (peak - before) / 1024.0)


def best_time(fn, repeat=5, min_time=0.0):
    fn()  # warm-up (plans, caches, page faults)
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def interleaved_medians(fns, repeat=7):
    """Median wall time [s] of each zero-argument callable in `fns` (a list), after one
    warm-up each, over `repeat` rounds that run every callable once in rotating order."""
    for fn in fns:
        fn()
    times = [[] for _ in fns]
    k = len(fns)
    for r in range(repeat):
        for j in range(k):
            i = (j + r) % k
            t0 = time.perf_counter()
            fns[i]()
            times[i].append(time.perf_counter() - t0)
    return [statistics.median(t) for t in times]


def race(name, contenders, *, repeat=7, targets=None, work=None, unit=None, memory=True):
    """Time several implementations of one computation side by side (see the module doc).

    contenders: dict label -> zero-argument callable (or None: not installed, skipped);
                the first is dynrough, the others its peers.
    targets:    dict peer label -> the ratio the issue asks for (peer time / dynrough time
                at least this), printed beside the measured ratio, never asserted.
    work:       amount of work per call (e.g. samples), to print a throughput in `unit`/s.
    Returns a dict label -> median time [s].
    """
    labels = [k for k, f in contenders.items() if f is not None]
    missing = [k for k, f in contenders.items() if f is None]
    fns = [contenders[k] for k in labels]
    med = dict(zip(labels, interleaved_medians(fns, repeat)))
    mem = {}
    if memory:
        for k in labels:
            mem[k] = peak_extra_mib(contenders[k])[1]
    ours = labels[0]
    for peer in labels[1:]:
        report(name, med[ours], med[peer], label_ours=ours, label_theirs=peer,
               target=(targets or {}).get(peer), work=work, unit=unit,
               m_ours=mem.get(ours), m_theirs=mem.get(peer), stat="median", repeat=repeat)
    if len(labels) == 1:
        print(f"{name}: {ours} {med[ours] * 1e3:.3f} ms (median of {repeat})", flush=True)
    for k in missing:
        print(f"{name}: {k} not installed, skipped (pip install -r requirements-bench.txt)",
              flush=True)
    return med


def compare(name, ours, theirs, *, label_ours="dynrough", label_theirs="numpy/scipy",
            repeat=5, repeat_theirs=None, target=None, work=None, unit=None):
    """Time `ours` and `theirs` (zero-argument callables on the same data), print and record:
    the two-contender :func:`race` (medians of interleaved repeats).

    target: the ratio the issue asks for (theirs/ours at least this), printed, not asserted.
    work:   amount of work per call (e.g. mode*steps) to print a throughput in `unit`/s.
    repeat_theirs: kept for old callers; the rounds are interleaved, so both run `repeat`
    times unless `repeat_theirs` is smaller (a slow reference), which then sets the rounds.
    """
    rounds = repeat if repeat_theirs is None else min(repeat, repeat_theirs)
    med = race(name, {label_ours: ours, label_theirs: theirs}, repeat=max(1, rounds),
               targets={label_theirs: target}, work=work, unit=unit)
    return dict(ratio=med[label_theirs] / med[label_ours], t_ours_s=med[label_ours],
                t_theirs_s=med[label_theirs])


def report(name, t_ours, t_theirs, *, label_ours="dynrough", label_theirs="numpy/scipy",
           target=None, work=None, unit=None, m_ours=None, m_theirs=None, stat="best",
           repeat=None):
    """Print and record one side-by-side result whose times [s] were measured elsewhere
    (e.g. by a C program that times itself)."""
    ratio = t_theirs / t_ours
    shown = f"{ratio:.2f}" if ratio < 10 else f"{ratio:.1f}"   # 0.65 must not read as 0.7
    line = (f"{name}: {label_ours} {t_ours * 1e3:.4g} ms, {label_theirs} {t_theirs * 1e3:.4g} ms, "
            f"ratio {shown}x")
    if target is not None:
        line += f" (asked: >= {target:.3g}x: {'met' if ratio >= target else 'NOT met'})"
    if m_ours is not None and m_theirs is not None:
        line += f"; peak extra memory {m_ours:.1f} MiB vs {m_theirs:.1f} MiB"
    if work:
        line += f"; {work / t_ours:.3g} vs {work / t_theirs:.3g} {unit or 'items'}/s"
    print(line, flush=True)
    rec = dict(name=name, ours=label_ours, theirs=label_theirs, t_ours_s=t_ours,
               t_theirs_s=t_theirs, ratio=ratio, target=target, peak_mib_ours=m_ours,
               peak_mib_theirs=m_theirs, stat=stat, repeat=repeat,
               python=sys.version.split()[0])
    RESULTS.mkdir(exist_ok=True)
    script = pathlib.Path(sys.argv[0]).stem or "interactive"
    with open(RESULTS / f"{script}.jsonl", "a") as f:
        f.write(json.dumps(rec) + "\n")
    return rec


def single_thread_env():
    """Pin BLAS/OpenMP pools to one thread for fair one-thread comparisons (call before numpy import)."""
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")

"""Side-by-side timing for the benchmarks: dynrough against the NumPy/SciPy way.

Each benchmark calls `compare(name, ours, theirs, ...)`, which times both on the
same data in the same run (best of `repeat`, after one warm-up), measures the
peak resident memory each adds (Linux: VmHWM after resetting it), prints the
ratio and appends one JSON line to benchmarks/results/<script>.jsonl.
Benchmarks are not tests: nothing here asserts a timing.
"""
import json
import os
import pathlib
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


def compare(name, ours, theirs, *, label_ours="dynrough", label_theirs="numpy/scipy",
            repeat=5, repeat_theirs=None, target=None, work=None, unit=None):
    """Time `ours` and `theirs` (zero-argument callables on the same data), print and record.

    target: the ratio the issue asks for (theirs/ours at least this), printed, not asserted.
    work:   amount of work per call (e.g. mode*steps) to print a throughput in `unit`/s.
    """
    t_ours = best_time(ours, repeat)
    t_theirs = best_time(theirs, repeat if repeat_theirs is None else repeat_theirs)
    _, m_ours = peak_extra_mib(ours)
    _, m_theirs = peak_extra_mib(theirs)
    return report(name, t_ours, t_theirs, label_ours=label_ours, label_theirs=label_theirs,
                  target=target, work=work, unit=unit, m_ours=m_ours, m_theirs=m_theirs)


def report(name, t_ours, t_theirs, *, label_ours="dynrough", label_theirs="numpy/scipy",
           target=None, work=None, unit=None, m_ours=None, m_theirs=None):
    """Print and record one side-by-side result whose times [s] were measured elsewhere
    (e.g. by a C program that times itself)."""
    ratio = t_theirs / t_ours
    line = (f"{name}: {label_ours} {t_ours * 1e3:.3f} ms, {label_theirs} {t_theirs * 1e3:.3f} ms, "
            f"ratio {ratio:.1f}x")
    if target is not None:
        line += f" (asked: >= {target:g}x)"
    if m_ours is not None and m_theirs is not None:
        line += f"; peak extra memory {m_ours:.1f} MiB vs {m_theirs:.1f} MiB"
    if work:
        line += f"; {work / t_ours:.3g} vs {work / t_theirs:.3g} {unit or 'items'}/s"
    print(line, flush=True)
    rec = dict(name=name, ours=label_ours, theirs=label_theirs, t_ours_s=t_ours,
               t_theirs_s=t_theirs, ratio=ratio, target=target, peak_mib_ours=m_ours,
               peak_mib_theirs=m_theirs, python=sys.version.split()[0])
    RESULTS.mkdir(exist_ok=True)
    script = pathlib.Path(sys.argv[0]).stem or "interactive"
    with open(RESULTS / f"{script}.jsonl", "a") as f:
        f.write(json.dumps(rec) + "\n")
    return rec


def single_thread_env():
    """Pin BLAS/OpenMP pools to one thread for fair one-thread comparisons (call before numpy import)."""
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")

"""IRI: dr.iri side by side with the two ways a NumPy/SciPy user would compute it.

- scipy.signal.lfilter running the same 4th-order recurrence (golden car, slope input,
  output zs - zt), after np.diff for the slope, then abs and mean: 10^7 samples;
- the per-sample NumPy loop of the textbook algorithm (ASTM E1926 / Sayers): timed on
  10^5 samples, with dynrough on the same 10^5, and scaled per sample to 10^7 as printed.
"""
import pathlib
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from _harness import best_time, compare  # noqa: E402

import numpy as np  # noqa: E402
import scipy.linalg  # noqa: E402
import scipy.signal  # noqa: E402

import dynrough as dr  # noqa: E402

V = 80 / 3.6
dx = 0.25
N = 10**7
rng = np.random.default_rng(2)
y = np.cumsum(rng.standard_normal(N)) * 2e-4
prof = dr.Profile(y, dx=dx)

d = dr.QuarterCar.golden(ms=1.0).discretize(dx / V)
c = np.array([1.0, -1.0, 0.0, 0.0])
num, den = scipy.signal.ss2tf(d.phi, d.g1[:, :1], c[None, :] @ d.phi, c @ d.g1[:, :1])
num = num[0]
zi_unit = scipy.signal.lfilter_zi(num, den)


def theirs_lfilter(y=y):
    s = np.diff(y) / dx
    s0 = (y[44] - y[0]) / 11.0
    r = scipy.signal.lfilter(num, den, s, zi=zi_unit * s0)[0]
    return 1000 * np.abs(r).mean()


print(f"iri vs lfilter: relative difference {dr.iri(prof) / theirs_lfilter() - 1:.2e}")
compare("iri, 1e7 samples", lambda: dr.iri(prof), theirs_lfilter,
        label_theirs="scipy.signal.lfilter", repeat=3, target=2, work=N, unit="samples")

# textbook per-sample loop (slope input, ASTM state order)
a = np.array([[0, 1, 0, 0], [-63.3, -6, 63.3, 6], [0, 0, 0, 1],
              [63.3 / .15, 6 / .15, -(653 + 63.3) / .15, -6 / .15]])
bvec = np.array([0, 0, 0, 653 / .15])
st = scipy.linalg.expm(a * dx / V)
pr = np.linalg.solve(a, (st - np.eye(4)) @ bvec)
NS = 10**5
ys = y[:NS]
ps = dr.Profile(ys, dx=dx)


def textbook(y=ys):
    s0 = (y[44] - y[0]) / 11.0
    zst = np.array([s0, 0, s0, 0])
    acc = 0.0
    for i in range(y.size - 1):
        zst = st @ zst + pr * ((y[i + 1] - y[i]) / dx)
        acc += abs(zst[0] - zst[2])
    return 1000 * acc / (y.size - 1)


print(f"iri vs textbook loop (1e5 samples): relative difference {dr.iri(ps) / textbook() - 1:.2e}")
rec = compare("iri vs per-sample NumPy loop, both on 1e5 samples", lambda: dr.iri(ps), textbook,
              label_theirs="numpy loop", repeat=5, repeat_theirs=1, target=100, work=NS,
              unit="samples")
t_big = best_time(lambda: dr.iri(prof), repeat=3)
t0 = time.perf_counter()
textbook()
t_loop = time.perf_counter() - t0
print(f"per sample: dynrough {t_big / N * 1e9:.2f} ns (timed on 1e7), numpy loop "
      f"{t_loop / NS * 1e9:.0f} ns (timed on 1e5, scaled per sample): ratio "
      f"{(t_loop / NS) / (t_big / N):.0f}x (asked: >= 100x)")

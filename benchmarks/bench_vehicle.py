"""Quarter car: dynrough's C kernels side by side with the NumPy/SciPy way.

- car.simulate on 10^6 samples vs scipy.signal.lsim on the same state-space system,
  the same input (z and its rate, linearly interpolated) and the same 7 outputs;
- car.frf and car.response_psd on 10^6 frequencies vs the vectorised NumPy expression
  (dynrough uses two threads for these, NumPy one); both start from the same road
  (n, G_d) and speed and produce the same nine PSDs. With ~1e6 points the nine fresh
  8 MB output arrays dominate dynrough's time (first-touch page faults).
"""
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from _harness import compare  # noqa: E402

import numpy as np  # noqa: E402
import scipy.signal  # noqa: E402

import dynrough as dr  # noqa: E402

car = dr.QuarterCar.passenger_car()
ms, mt, ks, cs, kt, ct = car.ms, car.mt, car.ks, car.cs, car.kt, car.ct

# -- simulate ---------------------------------------------------------------
N = 10**6
v, dx = 20.0, 0.01
rng = np.random.default_rng(1)
z = np.cumsum(rng.standard_normal(N)) * 1e-4
prof = dr.Profile(z, dx=dx)
dt = dx / v
t = dt * np.arange(N)
zdot = np.gradient(z, dt)
a, b = car.state_space()
# outputs: the 4 states, the 2 accelerations and F_dyn, as y = C x + D u
c = np.vstack([np.eye(4), a[2:], [[0, -kt, 0, -ct]]])
d = np.vstack([np.zeros((4, 2)), b[2:], [[kt, ct]]])
sys_ss = scipy.signal.StateSpace(a, b, c, d)
u = np.column_stack([z, zdot])


def ours_sim():
    return car.simulate(prof, speed=v)


def theirs_sim():
    return scipy.signal.lsim(sys_ss, u, t, X0=[z[0], z[0], 0, 0])


# same system and input: check the answers agree before timing
s = ours_sim()
_, y, _ = theirs_sim()
print(f"simulate vs lsim: max |zs difference| / max |zs| = "
      f"{np.abs(s.zs - y[:, 0]).max() / np.abs(y[:, 0]).max():.2e}")
compare("simulate, 1e6 samples", ours_sim, theirs_sim, label_theirs="scipy.signal.lsim",
        repeat=3, repeat_theirs=1, target=100, work=N, unit="samples")

# -- frf and response_psd ---------------------------------------------------
M = 10**6
f = np.linspace(0.0, 100.0, M)
w = 2 * np.pi * f
G = 1e-6 / (1 + f**2)


def numpy_frf(w):
    d1 = -ms * w**2 + ks + 1j * w * cs
    d2 = ks + 1j * w * cs
    d3 = -mt * w**2 + kt + ks + 1j * w * (cs + ct)
    d4 = kt + 1j * w * ct
    den = d1 * d3 - d2**2
    return d2 * d4 / den, d1 * d4 / den


def numpy_psd(n, gd):
    # the same input as dynrough's: a spatial PSD G_d(n) and the speed (eq. 2)
    f, g = n * v, gd / v
    w = 2 * np.pi * f
    hs, ht = numpy_frf(w)
    tf = (kt + 1j * w * ct) * (1 - ht)
    a2s, a2t = np.abs(hs)**2, np.abs(ht)**2
    w2 = w**2
    return [a2s * g, w2 * a2s * g, w2**2 * a2s * g, a2t * g, w2 * a2t * g, w2**2 * a2t * g,
            np.abs(hs - ht)**2 * g, np.abs(ht - 1)**2 * g, np.abs(tf)**2 * g]


hs, _ = car.frf(w)
print(f"frf vs numpy: max relative difference {np.max(np.abs(hs - numpy_frf(w)[0]) / np.abs(hs)):.2e}")
compare("frf, 1e6 frequencies", lambda: car.frf(w), lambda: numpy_frf(w),
        label_theirs="numpy expression", target=5, work=M, unit="frequencies")
nsp, gsp = f / v, G * v   # the road as a spatial PSD (n [cycles/m], G_d [m^3])
compare("response_psd, 1e6 frequencies", lambda: car.response_psd((nsp, gsp), speed=v),
        lambda: numpy_psd(nsp, gsp), label_theirs="numpy expression", target=5, work=M,
        unit="frequencies")

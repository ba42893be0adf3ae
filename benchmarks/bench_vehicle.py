"""Quarter car: dynrough's C kernels side by side with the way a demanding user would do it.

- car.simulate on 10^6 samples against a numba loop with the same outputs (the exact
  discretisation from car.discretize, the same z' convention, outputs into arrays made by
  np.empty outside the jitted loop: numpy's allocations get huge pages, numba's own do
  not), all 7 outputs and the 3 of outputs=("zs", "zt", "f_dyn"); on two threads, on one,
  and with the default (the idle CPUs); and against scipy.signal.lsim on the same system;
- a 400-sample call (a 100 m segment at 0.25 m), building the Profile included, against the
  same numba loop;
- streaming 10^6 samples in chunks of 10^5 against the whole-array call (the price of the
  generator);
- car.frf and car.response_psd on 10^6 frequencies vs the vectorised NumPy expression.
"""
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from _harness import compare, race  # noqa: E402

import numpy as np  # noqa: E402
import scipy.signal  # noqa: E402

import dynrough as dr  # noqa: E402

try:
    import numba
except ImportError:   # a peer, not a dependency (requirements-bench.txt)
    numba = None

car = dr.QuarterCar.passenger_car()
ms, mt, ks, cs, kt, ct = car.ms, car.mt, car.ks, car.cs, car.kt, car.ct

# -- the numba peer -----------------------------------------------------------------
if numba is not None:
    @numba.njit(cache=True)
    def _nb_sim(z, dt, phi, pz, pd, ms, mt, ks, cs, kt, ct, x0, out, full):
        """The one-step recurrence, state in scalars, z' central (one-sided at the ends)."""
        n = z.size
        x1, x2, x3, x4 = x0[0], x0[1], x0[2], x0[3]
        inv = 1.0 / dt
        p00, p01, p02, p03 = phi[0, 0], phi[0, 1], phi[0, 2], phi[0, 3]
        p10, p11, p12, p13 = phi[1, 0], phi[1, 1], phi[1, 2], phi[1, 3]
        p20, p21, p22, p23 = phi[2, 0], phi[2, 1], phi[2, 2], phi[2, 3]
        p30, p31, p32, p33 = phi[3, 0], phi[3, 1], phi[3, 2], phi[3, 3]
        for k in range(n):
            if k == 0:
                zd = (z[1] - z[0]) * inv
            elif k == n - 1:
                zd = (z[k] - z[k - 1]) * inv
            else:
                zd = 0.5 * (z[k + 1] - z[k - 1]) * inv
            fd = kt * (z[k] - x2) + ct * (zd - x4)
            if full:
                fs = ks * (x1 - x2) + cs * (x3 - x4)
                out[0, k] = x1
                out[1, k] = x2
                out[2, k] = x3
                out[3, k] = x4
                out[4, k] = -fs / ms
                out[5, k] = (fd + fs) / mt
                out[6, k] = fd
            else:
                out[0, k] = x1
                out[1, k] = x2
                out[2, k] = fd
            if k + 1 < n:
                zk = z[k]
                dz = z[k + 1] - zk
                y1 = p00 * x1 + p01 * x2 + p02 * x3 + p03 * x4 + pz[0] * zk + pd[0] * dz
                y2 = p10 * x1 + p11 * x2 + p12 * x3 + p13 * x4 + pz[1] * zk + pd[1] * dz
                y3 = p20 * x1 + p21 * x2 + p22 * x3 + p23 * x4 + pz[2] * zk + pd[2] * dz
                y4 = p30 * x1 + p31 * x2 + p32 * x3 + p33 * x4 + pz[3] * zk + pd[3] * dz
                x1 = y1
                x2 = y2
                x3 = y3
                x4 = y4

    def numba_sim(z, dx, v, full=True, into=False):
        """The numba run; into=True: into one array made once (no fresh memory a call)."""
        dt = dx / v
        d = car.discretize(dt)
        pz, pd = d.g1[:, 0].copy(), d.g2[:, 0] + d.g1[:, 1] / dt
        r0 = (z[1] - z[0]) / dt
        x0 = np.array([z[0], z[0], r0, r0])   # the ramp start, as dynrough's default
        phi = d.phi.copy()

        given = np.empty((7 if full else 3, z.size)) if into else None

        def run():
            out = given if into else np.empty((7 if full else 3, z.size))
            _nb_sim(z, dt, phi, pz, pd, ms, mt, ks, cs, kt, ct, x0, out, full)
            return out
        return run
else:
    def numba_sim(z, dx, v, full=True, into=False):
        return None

# -- simulate, 10^6 samples -------------------------------------------------------------
N = 10**6
v, dx = 20.0, 0.01
rng = np.random.default_rng(1)
z = np.cumsum(rng.standard_normal(N)) * 1e-4
prof = dr.Profile(z, dx=dx)

if numba is not None:
    s = car.simulate(prof, v)
    o = numba_sim(z, dx, v)()
    errs = [np.abs(getattr(s, k) - o[i]).max() / np.ptp(o[i]) for i, k in
            enumerate(("zs", "zt", "zs_vel", "zt_vel", "zs_acc", "zt_acc", "f_dyn"))]
    print(f"simulate vs the numba loop: max difference / range = {max(errs):.1e}")
race("simulate, 1e6 samples, 7 outputs, threads=2",
     {"dynrough": lambda: car.simulate(prof, v, threads=2), "numba loop": numba_sim(z, dx, v)},
     targets={"numba loop": 1.5}, work=N, unit="samples")
race("simulate, 1e6 samples, 7 outputs, threads=None (the idle CPUs)",
     {"dynrough": lambda: car.simulate(prof, v), "numba loop": numba_sim(z, dx, v)},
     work=N, unit="samples")
race("simulate, 1e6 samples, 7 outputs, threads=1",
     {"dynrough": lambda: car.simulate(prof, v, threads=1), "numba loop": numba_sim(z, dx, v)},
     work=N, unit="samples")
race("simulate, 1e6 samples, outputs=(zs, zt, f_dyn), threads=2",
     {"dynrough": lambda: car.simulate(prof, v, outputs=("zs", "zt", "f_dyn"), threads=2),
      "numba loop": numba_sim(z, dx, v, full=False)},
     targets={"numba loop": 1.5}, work=N, unit="samples")

# into arrays made once (simulate(out=)): without the first touch of 56 MB of fresh output
# pages a call, which both ways pay above and which costs more than the recurrence
_given = car.simulate(prof, v)
race("simulate, 1e6 samples, 7 outputs into given arrays (out=), threads=2",
     {"dynrough": lambda: car.simulate(prof, v, threads=2, out=_given),
      "numba loop": numba_sim(z, dx, v, into=True)},
     targets={"numba loop": 1.5}, work=N, unit="samples")
race("simulate, 1e6 samples, 7 outputs into given arrays (out=), threads=1",
     {"dynrough": lambda: car.simulate(prof, v, threads=1, out=_given),
      "numba loop": numba_sim(z, dx, v, into=True)},
     work=N, unit="samples")

# the SciPy way: lsim on the same state-space system and input (z and its rate)
dt = dx / v
t = dt * np.arange(N)
zdot = np.gradient(z, dt)
a, b = car.state_space()
c = np.vstack([np.eye(4), a[2:], [[0, -kt, 0, -ct]]])
d = np.vstack([np.zeros((4, 2)), b[2:], [[kt, ct]]])
sys_ss = scipy.signal.StateSpace(a, b, c, d)
u = np.column_stack([z, zdot])
compare("simulate, 1e6 samples", lambda: car.simulate(prof, v, x0="rest"),
        lambda: scipy.signal.lsim(sys_ss, u, t, X0=[z[0], z[0], 0, 0]),
        label_theirs="scipy.signal.lsim", repeat=9, repeat_theirs=1, target=100, work=N,
        unit="samples")

# -- short calls: a 100 m segment at 0.25 m, the Profile built in the call ----------------
zs = z[:400].copy()
race("simulate, n = 400 (with Profile)",
     {"dynrough": lambda: car.simulate(dr.Profile(zs, 0.25), v),
      "numba loop": numba_sim(zs, 0.25, v)},
     targets={"numba loop": 1 / 1.5}, repeat=201, work=400, unit="samples", memory=False)

# -- streaming: 10 chunks of 10^5 against one call --------------------------------------
chunks = [dr.Profile(z[i:i + 10**5], dx, x0=i * dx) for i in range(0, N, 10**5)]
race("simulate, 1e6 samples: whole vs 10 streamed chunks",
     {"dynrough (whole)": lambda: car.simulate(prof, v),
      "dynrough (chunks of 1e5)": lambda: list(car.simulate(chunks, v))}, repeat=5,
     work=N, unit="samples")

# -- frf and response_psd ---------------------------------------------------------------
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

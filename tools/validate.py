"""Print the validation table of the README: dynrough against the reference numbers of
docs/physics.md section 6-7 and the bundled data, with the measured relative difference.

    .venv/bin/python tools/validate.py      (after make install; run from anywhere)
"""
import math
import warnings

import numpy as np

import dynrough as dr

rows = []


def row(what, ref, got):
    rows.append((what, ref, got, abs(got - ref) / abs(ref)))


# road
p = dr.synthesize(dr.ISO8608("C"), length=2000.0, dx=0.05, seed=1, n_range=(0.011, 2.83))
spec = dr.psd(p, nperseg=4096, window="hann")
from scipy import signal  # noqa: E402

f, G = signal.welch(p.z, fs=1 / 0.05, nperseg=4096, window="hann", detrend="linear")  # dr.psd default
band = (f >= 0.011) & (f <= 2.83)   # outside it the synthesised road holds only rounding noise
rows.append(("PSD vs scipy.signal.welch, 2 km ISO C road, bins in 0.011-2.83 cycles/m (max)",
             "-", "-", float(np.max(np.abs(spec.G[band] - G[band]) / G[band]))))
row("ISO 8608 C synthesised 2 km: fitted Gd(0.1) [1e-6 m^3]", 256.0,
    dr.iso8608_class(p).Gd_n0 * 1e6)
# vehicle
modes = dr.QuarterCar.golden().natural_frequencies().undamped
row("golden car body mode [Hz]", 1.2083, modes[0])
row("golden car wheel-hop mode [Hz]", 11.0047, modes[1])
L, ref_tp, bump = dr.datasets.tp46()
cum = dr.iri_cumulative(bump)
got = np.interp(L, cum.x, cum.iri)
nz = ref_tp > 0
rows.append(("TP46 cumulative IRI, 120 rows (max rel. diff)", "-", "-",
             float(np.max(np.abs(got[nz] - ref_tp[nz]) / ref_tp[nz]))))
czech = dr.datasets.czech_road()
ref = [3.2985, 2.4421, 3.5551, 4.0855, 2.7079]
seg = dr.iri(czech, segment=100.0).iri
rows.append(("Czech road IRI per 100 m vs the study's code, 5 sections (max rel. diff)", "-", "-",
             float(np.max(np.abs(seg - ref) / ref))))
# pavement
pav = dr.Pavement(4e7, 600.0, 5e7, 0.05 * 2 * math.sqrt(5e7 * 600.0))
vcr, w0 = pav.critical_speed, pav.cutoff_frequency
H = pav.receptance(0.5 * w0, 0.5 * vcr)
row("moving receptance Re H(0.5 w0; 0.5 v_cr) [1e-8 m/N]", 1.386831, H.real * 1e8)
row("moving receptance Im H(0.5 w0; 0.5 v_cr) [1e-9 m/N]", -2.429589, H.imag * 1e9)
H = pav.receptance(1.5 * w0, 0.3 * vcr)
row("moving receptance Re H(1.5 w0; 0.3 v_cr) [1e-9 m/N]", -3.262664, H.real * 1e9)
row("moving receptance Im H(1.5 w0; 0.3 v_cr) [1e-9 m/N]", -5.172334, H.imag * 1e9)
for al, zeta, daf in [(0.5, 0.1, 1.1503), (0.8, 0.3, 1.3550), (1.0, 0.1, 2.6466), (2.0, 0.1, 0.8805)]:
    b = dr.Pavement(3.90625e7, 600.0, 5e7, zeta * 2 * math.sqrt(5e7 * 600.0))
    xi = np.linspace(-30, 30, 60001) / b.beta
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", dr.DynroughWarning)
        u = np.abs(b.deflection_bowl(1.0, al * b.critical_speed, xi)).max()
    row(f"moving-load DAF, alpha {al}, zeta {zeta}", daf, u / b.static_deflection(1.0))
EI, M, L, P = 3.90625e7, 600.0, 20.0, 5e4
for alpha, ref in [(0.1, 1.1125), (0.5, 1.7305), (1.0, 1.5708)]:
    v = alpha * np.pi * math.sqrt(EI / M) / L
    nt = 20001
    W = dr.Pavement(EI, M, 0.0).deflection_field(np.full(nt, P), L / v / (nt - 1), v, span=L,
                                                 x=[L / 2], modes=60)
    row(f"Fryba max midspan deflection / v0, alpha {alpha}", ref,
        W[0].max() / (2 * P * L ** 3 / (np.pi ** 4 * EI)))
conc = dr.Pavement.concrete()
for N, ref in [(100, 0.372827), (800, 0.377177)]:
    nh = 500
    dt = 100.0 / 60.0 / nh
    w = conc.deflection_under_load(np.full(2 * nh + 1, 5e4), dt, 30.0, span=100.0, modes=N)
    row(f"100 m concrete span, under-load midspan deflection, {N} modes [mm]", ref, w[nh] * 1e3)
row("infinite concrete beam, 50 kN at 30 m/s [mm]", 0.377185,
    conc.deflection_bowl(5e4, 30.0, 0.0) * 1e3)
row("static Winkler deflection P beta / 2K, 50 kN [mm]", 0.376060, conc.static_deflection(5e4) * 1e3)
# real records (physics.md section 9): the closed forms of a grade and a vertical curve, and
# causality (a record cut at 400 m of 600 m, crest R = 5000 m, two-way: the largest change
# before the last sample, relative to sigma(F_dyn))
truck, asph = dr.QuarterCar.truck(), dr.Pavement.asphalt()
xs = np.arange(20001) * 0.05
W = (truck.ms + truck.mt) * 9.80665
curve = dr.dynamic_roughness(dr.Profile(xs ** 2 / (2 * -5000.0), 0.05), truck, asph, speed=20.0,
                             coupling="two-way")
steady = (curve.t > 2 * curve.settle_time) & (np.arange(xs.size) < xs.size - curve.end_samples)
row("crest R = 5000 m, two-way: steady F_dyn [N] = (Ms + Mt) v^2 / R", 5000 * 400 / -5000.0,
    float(np.median(curve.f_dyn[steady])))
road = dr.synthesize(dr.ISO8608("C"), length=600.0, dx=0.05, seed=9)
crest = dr.Profile(road.z - road.x ** 2 / (2 * 5000.0), 0.05)
full = dr.dynamic_roughness(crest, truck, asph, speed=20.0, coupling="two-way")
cut = dr.dynamic_roughness(dr.Profile(crest.z[:8001], 0.05), truck, asph, speed=20.0,
                           coupling="two-way")
rows.append(("record cut at 400 m of 600 m (crest, two-way): max change of F before the last "
             "sample / sigma(F_dyn)", "0", "-",
             float(np.max(np.abs(cut.force - full.force[:8001])[:-1]) / np.std(full.f_dyn))))
rigid = dr.Pavement(3.9e13, 432.0, 5e13, 2 * 0.2 * math.sqrt(5e13 * 432.0))
eff = dr.dynamic_roughness(road, truck, rigid, speed=25.0).summary().coupling_effect
rows.append(("near-rigid pavement (EI 3.9e13, K 5e13): coupling effect on the DLC", "0", "-",
             abs(eff)))

print("| check | reference | dynrough | relative difference |")
print("|---|---|---|---|")
for what, ref, got, err in rows:
    fmt = (lambda v: v if isinstance(v, str) else f"{v:.7g}")
    print(f"| {what} | {fmt(ref)} | {fmt(got)} | {err:.1e} |")

"""Build the notebooks of notebooks/ from the cells written below (nbformat, no outputs).

    python tools/make_notebooks.py           write notebooks/*.ipynb
    python tools/make_notebooks.py --check   exit 1 if a committed notebook differs

The .ipynb files are this script's output, unexecuted; tests/test_notebooks.py checks that
the committed files equal it (so they cannot drift) and executes each one.
"""
import argparse
import sys
import textwrap
from pathlib import Path

import nbformat
from nbformat import v4

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "notebooks"


def md(text):
    return ("markdown", textwrap.dedent(text).strip("\n"))


def code(text):
    return ("code", textwrap.dedent(text).strip("\n"))


# ---------------------------------------------------------------------------
# 01 survey analysis
# ---------------------------------------------------------------------------
SURVEY = [
    md("""
    # Survey analysis: a measured road from import to dynamic roughness

    This notebook takes the measured longitudinal profile bundled with dynrough (a Czech road
    surveyed for the *Precise IRI* study, Šroubek, Šorel & Zak 2021; MIT licence, see
    `dynrough/data/czech-road/LICENSE.txt`) through every step of the method:

    1. import the survey and look at it;
    2. its roughness spectrum, ISO 8608 grade and two-slope fit;
    3. the IRI per 100 m;
    4. a heavy-truck wheel on it: transfer functions and the spectrum of the wheel load;
    5. the pavement (an asphalt strip on a subgrade) and its deflection bowl;
    6. the *dynamic roughness* z_d = z0 + z_r: the road the wheel really rides on, once the
       pavement deflects under the wheel, one-way (the paper) and two-way, on an infinite
       beam and on a 50 m span;
    7. a plain conclusion, computed from the numbers above.

    Everything is SI; elevations are plotted in mm. Sign conventions: z up, the deflection w
    down, z_r = -w (docs/physics.md section 1).
    """),
    code("""
    import numpy as np
    import pandas as pd
    import matplotlib.pyplot as plt
    import dynrough as dr

    print("dynrough", dr.__version__, "with", dr.fftw_version())
    """),
    md("""
    ## 1. Import and inspect

    The survey file has two columns, station [m] and absolute elevation [m]. `dr.read_profile`
    reads it (any of the supported text formats); the bundled copy is `dr.datasets.czech_road()`.
    """),
    code("""
    path = dr.datasets.czech_road_path()
    print("file:", path.name)
    print("licence:", (path.parent / "LICENSE.txt").read_text().splitlines()[0])
    road = dr.read_profile(str(path), name="czech road")
    assert np.array_equal(road.z, dr.datasets.czech_road().z)   # the same as the shortcut
    print(road)
    print(f"stations {road.x[0]:.2f} .. {road.x[-1]:.2f} m, dx = {road.dx} m, "
          f"elevation {road.z.min():.3f} .. {road.z.max():.3f} m")
    """),
    md("""
    The elevation is absolute (above sea level) and carries the road's grade and vertical
    curves. A constant grade is not roughness (a vehicle on a uniform slope feels no dynamic
    load), so we work with the profile about its least-squares line.
    """),
    code("""
    z0 = road.detrend("linear")
    fig, axes = plt.subplots(2, 1, figsize=(8, 5), sharex=True, constrained_layout=True)
    axes[0].plot(road.x, road.z, lw=0.8)
    axes[0].set_ylabel("elevation [m]")
    axes[0].set_title("measured profile")
    dr.plot.profile(z0, ax=axes[1])
    axes[1].set_title("about its least-squares line")
    print(f"RMS about the line: {np.std(z0.z) * 1e3:.1f} mm")
    """),
    md("""
    ## 2. Roughness spectrum and ISO 8608 grade

    The one-sided spatial PSD G_d(n) [m³] by Welch's method (Hann window, linear detrend per
    segment). ISO 8608 grades a road by G_d(0.1 cycle/m) fitted with the slope w = 2 on
    third-octave band averages over 0.011-2.83 cycles/m (here up to the Nyquist frequency
    1/(2 dx) = 2 cycles/m). The paper's two-slope law (eq. 1) is fitted with n0 = 1 cycle/m.
    """),
    code("""
    spec = dr.psd(z0, nperseg=1024, detrend="linear")
    grade = dr.iso8608_class(z0)
    fit = dr.fit_psd(spec, n0=1.0, n_range=(0.02, 2.0))
    print(grade)
    print("two-slope fit:", fit)
    ax = dr.plot.road_psd(spec, fit=fit, grade=grade)
    for t in ax.texts:          # class letters beyond the y range would print outside the axes
        t.set_clip_on(True)
    ax.set_title("czech road: PSD, ISO 8608 classes and fits");
    """),
    md("""
    ## 3. IRI per 100 m

    The International Roughness Index (ASTM E1926): the golden quarter car at 80 km/h,
    accumulated suspension stroke per km. One continuous run, averaged per 100 m section.
    (Notebook 03 compares these numbers with the study's own published code.)
    """),
    code("""
    tab = dr.iri(z0, segment=100.0)
    iri_df = pd.DataFrame({"from [m]": tab.start, "to [m]": tab.end, "IRI [m/km]": tab.iri})
    print(iri_df.to_string(index=False, float_format=lambda v: f"{v:.3f}"))
    print(f"whole section: IRI = {dr.iri(z0):.3f} m/km")
    fig, ax = plt.subplots(figsize=(7, 3), constrained_layout=True)
    ax.bar(0.5 * (tab.start + tab.end), tab.iri, width=90, color="C0")
    ax.set_xlabel("station [m]")
    ax.set_ylabel("IRI [m/km]")
    ax.set_title("IRI per 100 m");
    """),
    md("""
    ## 4. The vehicle: a heavy-truck wheel

    The preset `QuarterCar.truck()` is one wheel of a steer axle (physics.md section 7). Its
    receptances Hs, Ht and the tyre-force transfer function T = F_dyn / Z (the corrected
    eq. 8-9: T -> 0 for slow undulations) show the body mode and the axle hop. Driving at
    72 km/h over the road's spectrum gives the load PSD and the dynamic load coefficient
    DLC = sigma(F_dyn) / static load.
    """),
    code("""
    car = dr.QuarterCar.truck()
    speed = 72 / 3.6
    modes = car.natural_frequencies()
    print(f"static wheel load {car.static_load / 1e3:.2f} kN; "
          f"body mode {modes.damped[0]:.2f} Hz (zeta {modes.damping_ratio[0]:.2f}), "
          f"axle hop {modes.damped[1]:.2f} Hz (zeta {modes.damping_ratio[1]:.2f})")
    fig, axes = plt.subplots(1, 2, figsize=(11, 4), constrained_layout=True)
    dr.plot.frf(car, ax=axes[0])
    resp = car.response_psd(spec, speed)
    rms = resp.rms()
    dr.plot.load_psd(resp, ax=axes[1])
    axes[1].set_title(f"wheel load at {speed * 3.6:.0f} km/h")
    print(f"spectral estimate at {speed * 3.6:.0f} km/h: sigma(F_dyn) = {rms.load:.0f} N, "
          f"DLC = {rms.dlc:.3f}, body acceleration {rms.body_acc:.2f} m/s^2 RMS")
    """),
    md("""
    ## 5. The pavement: asphalt on a subgrade

    The preset `Pavement.asphalt()` is a 1 m strip of a 0.18 m, 5 GPa asphalt-equivalent layer
    on a 40 MN/m³ subgrade with foundation damping ratio 0.2, modelled as an Euler-Bernoulli
    beam on a Kelvin foundation. The deflection bowl of the static wheel load moving at 72 km/h
    is almost the static one: the speed is far below the beam's critical speed.
    """),
    code("""
    pav = dr.Pavement.asphalt()
    print(f"EI = {pav.EI:.4g} N m^2, m = {pav.m:.4g} kg/m, K = {pav.K:.4g} N/m^2, "
          f"zeta0 = {pav.damping_ratio:.2f}")
    print(f"beta = {pav.beta:.3f} 1/m, critical speed {pav.critical_speed:.1f} m/s "
          f"({pav.critical_speed * 3.6:.0f} km/h), static deflection under the wheel "
          f"{pav.static_deflection(car.static_load) * 1e3:.3f} mm")
    ax = dr.plot.deflection_bowl(pav, car.static_load, speed)
    ax.set_title("deflection bowl of the static wheel load");
    """),
    md("""
    ## 6. Dynamic roughness

    The wheel load deflects the pavement; the road under the wheel is z_d = z0 + z_r with
    z_r = -w. **One-way** (the paper): the load computed on the rigid road deflects the
    pavement, the vehicle does not feel it. **Two-way**: the vehicle rides on z_d. Each result
    also carries the other coupling, so its `.summary()` compares both.

    ### 6a. Infinite beam
    """),
    code("""
    one = dr.dynamic_roughness(z0, car, pav, speed=speed, coupling="one-way")
    two = dr.dynamic_roughness(z0, car, pav, speed=speed, coupling="two-way")
    print(one.summary())
    print()
    print(two.summary())
    fig, axes = plt.subplots(2, 2, figsize=(11, 5), sharex="col", constrained_layout=True)
    dr.plot.profile(two, ax=axes[:, 0])
    dr.plot.profile(two, ax=axes[:, 1])
    axes[0, 0].set_title("two-way, infinite beam: the whole record")
    axes[0, 1].set_title("a 60 m window near the sag")
    axes[0, 1].set_xlim(700, 760)
    win = (two.x >= 700) & (two.x <= 760)
    axes[0, 1].set_ylim(1e3 * two.zd[win].min() - 5, 1e3 * two.z0[win].max() + 5);
    """),
    md("""
    The mean of z_r is the static weight's deflection (a constant on the infinite beam); its
    varying part comes from the dynamic wheel load. Within about two seconds of the record's
    ends z_r carries transients: the truck starts from rest on the first sample (the road
    there is sloping), and the frequency-domain two-way solution rings at the end. The
    interior of the record is the steady answer; the conclusion below quotes both.

    The spectra show where the pavement changes the road:
    """),
    code("""
    rp = two.psd(nperseg=1024, detrend="linear")
    keep = rp.n > 0
    fig, ax = plt.subplots(figsize=(7, 4), constrained_layout=True)
    ax.loglog(rp.n[keep], rp.z0[keep], lw=0.8, label="z0 measured")
    ax.loglog(rp.n[keep], rp.zr[keep], lw=0.8, label="z_r pavement")
    ax.set_xlabel("spatial frequency n [cycles/m]")
    ax.set_ylabel("G_d(n) [m³]")
    ax.legend()
    ax2 = ax.twinx()
    ax2.semilogx(rp.n[keep], rp.ratio[keep], color="C3", lw=0.8)
    ax2.set_ylabel("G(z_d) / G(z0) [-]", color="C3")
    f_hop = modes.damped[1] / speed
    print(f"the axle hop ({modes.damped[1]:.1f} Hz) falls at n = {f_hop:.2f} cycles/m; "
          f"largest PSD ratio zd/z0 = {np.nanmax(rp.ratio[keep]):.3f} at "
          f"n = {rp.n[keep][np.nanargmax(rp.ratio[keep])]:.2f} cycles/m")
    """),
    md("""
    ### 6b. A 50 m simply supported span (the paper's model)

    The span starts 100 m into the record: the truck settles on the rigid approach, crosses the
    span, and leaves onto rigid road again. On a span the static weight's deflection depends on
    the position, so it excites the vehicle too.
    """),
    code("""
    L, start = 50.0, 100.0
    s_one = dr.dynamic_roughness(z0, car, pav, speed=speed, span=L, span_start=start)
    s_two = dr.dynamic_roughness(z0, car, pav, speed=speed, span=L, span_start=start,
                                 coupling="two-way")
    print(s_one.summary())
    print()
    print(s_two.summary())
    axes = dr.plot.profile(s_two)
    x_in = road.x[0] + s_two.span_start
    for a in axes:
        a.set_xlim(x_in - 20, x_in + L + 20)
        a.axvspan(x_in, x_in + L, color="0.92", zorder=0)
    axes[0].set_title(f"two-way, {L:g} m span (shaded)");
    """),
    md("""
    The deflection of the whole span while the wheel crosses it, w(x, t), from the wheel load of
    the one-way solution:
    """),
    code("""
    on = s_one.on_span
    i0, i1 = np.flatnonzero(on)[[0, -1]]
    sel = slice(i0, i1 + 1)
    xs = np.linspace(0.0, L, 101)
    W = pav.deflection_field(s_one.force[sel], road.dx / speed, speed, span=L, x=xs)
    ax = dr.plot.span_field(W, xs, s_one.t[sel] - s_one.t[i0], speed=speed)
    ax.set_title("w(x, t) on the span");
    """),
    md("""
    ## 7. Conclusion

    `.summary()` covers the whole record, including the first seconds in which the truck,
    starting from rest on a sloping road, settles. Beside it, the same statistics over the
    steady interior (3 s from either end of the record on the infinite beam; the span lies
    100 m = 5 s into the record, so its numbers are steady already). The spectral estimate of
    section 4 is a check on the steady DLC: the two are independent computations (frequency
    domain from the PSD, time domain along the profile).
    """),
    code("""
    def steady_stats(r, mask):
        W = r.static_load
        one_way = r.coupling == "one-way"
        f1, f2 = (r.force, r.force_other) if one_way else (r.force_other, r.force)
        z1, z2 = (r.zr, r.zr_other) if one_way else (r.zr_other, r.zr)
        return {"DLC one-way": np.std(f1[mask] - W) / W, "DLC two-way": np.std(f2[mask] - W) / W,
                "RMS z_r one-way [mm]": np.std(z1[mask]) * 1e3,
                "RMS z_r two-way [mm]": np.std(z2[mask]) * 1e3,
                "max |z_r| [mm]": np.abs(r.zr[mask]).max() * 1e3}

    def summary_stats(s):
        return {"DLC one-way": s.dlc_one_way, "DLC two-way": s.dlc_two_way,
                "RMS z_r one-way [mm]": s.rms_zr_one_way * 1e3,
                "RMS z_r two-way [mm]": s.rms_zr_two_way * 1e3,
                "max |z_r| [mm]": s.max_abs_zr * 1e3}

    steady = (two.t > 3.0) & (two.t < two.t[-1] - 3.0)
    cols = {"infinite, whole record": summary_stats(two.summary()),
            "infinite, steady interior": steady_stats(two, steady),
            f"{L:g} m span": summary_stats(s_two.summary())}
    table = pd.DataFrame(cols)
    table.loc["DLC change [%]"] = (table.loc["DLC two-way"] / table.loc["DLC one-way"] - 1) * 100
    table.loc["RMS z_r change [%]"] = (table.loc["RMS z_r two-way [mm]"]
                                       / table.loc["RMS z_r one-way [mm]"] - 1) * 100
    print(table.to_string(float_format=lambda v: f"{v:.4g}"))
    print(f"spectral estimate (section 4): DLC = {rms.dlc:.4g}")
    """),
    code("""
    st = cols["infinite, steady interior"]
    si, ss = two.summary(), s_two.summary()
    d_iri = (si.iri_zd / si.iri_z0 - 1) * 100
    d_dlc = (st["DLC two-way"] / st["DLC one-way"] - 1) * 100
    d_zr = (st["RMS z_r two-way [mm]"] / st["RMS z_r one-way [mm]"] - 1) * 100
    d_dlc_span = (ss.dlc_two_way / ss.dlc_one_way - 1) * 100
    band = (rp.n >= 0.02) & (rp.n <= 2.0)       # wavelengths 0.5-50 m, where roughness acts
    dn = rp.n[1] - rp.n[0]
    rms_band_z0, rms_band_zr = (np.sqrt(np.sum(g[band]) * dn) for g in (rp.z0, rp.zr))
    print(f"The road is ISO 8608 class {grade.cls} (G_d(0.1) = {grade.Gd_n0 * 1e6:.1f}e-6 m^3) "
          f"with an IRI of {dr.iri(z0):.2f} m/km.")
    print(f"At {speed * 3.6:.0f} km/h the truck wheel's dynamic load coefficient is "
          f"{st['DLC one-way']:.3f} on the rigid road (steady; {rms.dlc:.3f} from the spectrum).")
    print(f"Under the wheel the asphalt moves by up to {st['max |z_r| [mm]']:.2f} mm, mostly the "
          f"static weight's {-si.mean_zr * 1e3:.2f} mm; the varying part has an RMS of "
          f"{st['RMS z_r two-way [mm]']:.3f} mm. In the wavebands of roughness (0.5-50 m) that "
          f"is {rms_band_zr * 1e3:.3f} mm against {rms_band_z0 * 1e3:.2f} mm of the road "
          f"({rms_band_zr / rms_band_z0 * 100:.2g} %), and the IRI of the road the wheel rides "
          f"on differs from the surveyed IRI by {d_iri:+.2g} %.")
    print(f"Letting the truck ride on the deflecting road (two-way) changes its steady DLC by "
          f"{d_dlc:+.2g} % and the pavement's motion by {d_zr:+.2g} % on the infinite beam, "
          f"and the DLC by {d_dlc_span:+.2g} % on the {L:g} m span.")
    """),
]


# ---------------------------------------------------------------------------
# 02 road-grade comparison
# ---------------------------------------------------------------------------
GRADES = [
    md("""
    # Road-grade comparison: how DLC and the coupling effect grow with roughness

    The paper compares highway levels one to four; lacking their profiles, we use the ISO 8608
    classes A-E, synthesised, as stand-ins (A is a very good road, E a very poor one). For each
    class, three speeds and two vehicles (a passenger car and a heavy-truck wheel) on the
    asphalt pavement (infinite beam) we compute

    * the dynamic load coefficient DLC = sigma(F_dyn) / static load, on the rigid road
      (one-way) and on the deflecting road (two-way);
    * the coupling effect: the change of DLC and of the RMS of the pavement displacement z_r
      when the vehicle rides on the deflecting road instead of the rigid one.

    Every class uses the same random phases (seed), so the roads differ only in amplitude and
    the comparison isolates the roughness.
    """),
    code("""
    import time
    import warnings

    import numpy as np
    import pandas as pd
    import matplotlib.pyplot as plt
    import dynrough as dr

    CLASSES = "ABCDE"
    SPEEDS_KMH = (40, 72, 100)
    VEHICLES = {"passenger car": dr.QuarterCar.passenger_car(), "truck": dr.QuarterCar.truck()}
    pav = dr.Pavement.asphalt()
    LENGTH, DX, SEED = 1000.0, 0.05, 2024
    """),
    md("""
    ## The roads

    1 km at 5 cm, random-phase synthesis of each class's PSD (G_d(0.1) = 16, 64, 256, 1024,
    4096 x 1e-6 m³, w = 2). Each synthesised road is graded back and its IRI computed.
    """),
    code("""
    roads = {c: dr.synthesize(dr.ISO8608(c), length=LENGTH, dx=DX, seed=SEED) for c in CLASSES}
    fig, ax = plt.subplots(figsize=(8, 3.5), constrained_layout=True)
    for c, p in roads.items():
        g = dr.iso8608_class(p)
        print(f"class {c}: graded {g.cls}, G_d(0.1) = {g.Gd_n0 * 1e6:7.1f}e-6 m^3, "
              f"IRI {dr.iri(p):5.2f} m/km, RMS {np.std(p.z) * 1e3:5.1f} mm")
        first = p.x <= 100.0
        ax.plot(p.x[first], p.z[first] * 1e3, lw=0.7, label=c)
    ax.set_xlabel("distance x [m]")
    ax.set_ylabel("elevation [mm]")
    ax.set_title("the first 100 m of each class")
    ax.legend(ncol=5, fontsize=8);
    """),
    md("""
    ## The grid of cases

    Each `dr.dynamic_roughness` call computes one coupling and, for the summary, the other.
    """),
    code("""
    t0 = time.perf_counter()
    rows = []
    with warnings.catch_warnings(record=True) as caught:   # lift-off: counted in the table
        warnings.simplefilter("always", dr.DynroughWarning)
        for c, p in roads.items():
            for vname, car in VEHICLES.items():
                for kmh in SPEEDS_KMH:
                    s = dr.dynamic_roughness(p, car, pav, speed=kmh / 3.6).summary()
                    rows.append({"class": c, "vehicle": vname, "speed [km/h]": kmh,
                                 "IRI z0 [m/km]": s.iri_z0, "IRI z_d [m/km]": s.iri_zd,
                                 "DLC one-way": s.dlc_one_way, "DLC two-way": s.dlc_two_way,
                                 "dDLC [%]": (s.dlc_two_way / s.dlc_one_way - 1) * 100,
                                 "RMS z_r one-way [mm]": s.rms_zr_one_way * 1e3,
                                 "RMS z_r two-way [mm]": s.rms_zr_two_way * 1e3,
                                 "dRMS z_r [%]": (s.rms_zr_two_way / s.rms_zr_one_way - 1) * 100,
                                 "lift-off samples": s.n_lift_off})
    df = pd.DataFrame(rows)
    print(f"{len(df)} cases in {time.perf_counter() - t0:.1f} s; "
          f"{len(caught)} lift-off warning(s), see the column 'lift-off samples'")
    pd.set_option("display.width", 200)
    df.round(4)
    """),
    md("""
    ## DLC against road class
    """),
    code("""
    gd = np.array([dr.ISO8608(c).Gd_n0 for c in CLASSES])
    fig, axes = plt.subplots(1, 2, figsize=(11, 4), constrained_layout=True, sharey=True)
    for ax, vname in zip(axes, VEHICLES):
        for kmh in SPEEDS_KMH:
            d = df[(df["vehicle"] == vname) & (df["speed [km/h]"] == kmh)]
            ax.loglog(gd, d["DLC one-way"], "o-", label=f"{kmh} km/h one-way")
            ax.loglog(gd, d["DLC two-way"], "x--", color=ax.lines[-1].get_color(),
                      label=f"{kmh} km/h two-way")
        ax.set_xticks(gd, [f"{c}\\n{g * 1e6:g}" for c, g in zip(CLASSES, gd)])
        ax.set_xlabel("ISO 8608 class, G_d(0.1) [1e-6 m³]")
        ax.set_title(vname)
        ax.axhline(1.0, color="0.6", lw=0.8)
    axes[0].set_ylabel("DLC [-]")
    axes[0].legend(fontsize=8);
    """),
    md("""
    ## The coupling effect

    Left: the absolute change of DLC (two-way minus one-way); right: the relative changes of
    DLC and of the RMS of z_r.
    """),
    code("""
    fig, axes = plt.subplots(1, 2, figsize=(11, 4), constrained_layout=True)
    for vname, mk in zip(VEHICLES, "os"):
        for kmh in SPEEDS_KMH:
            d = df[(df["vehicle"] == vname) & (df["speed [km/h]"] == kmh)]
            lab = f"{vname}, {kmh} km/h"
            axes[0].loglog(gd, np.abs(d["DLC two-way"] - d["DLC one-way"]), mk + "-", label=lab)
            col = axes[0].lines[-1].get_color()
            axes[1].semilogx(gd, d["dDLC [%]"], mk + "-", color=col, label=f"DLC, {lab}")
            axes[1].semilogx(gd, d["dRMS z_r [%]"], mk + ":", color=col)
    for ax in axes:
        ax.set_xticks(gd, list(CLASSES))
        ax.set_xlabel("ISO 8608 class")
    axes[0].set_ylabel("|DLC two-way - DLC one-way| [-]")
    axes[1].set_ylabel("two-way vs one-way [%]  (solid DLC, dotted RMS z_r)")
    axes[0].legend(fontsize=7);
    """),
    md("""
    ## What the numbers say
    """),
    code("""
    spread = df.groupby(["vehicle", "speed [km/h]"])["dDLC [%]"].agg(["min", "max"])
    growth = df.groupby(["vehicle", "speed [km/h]"])["DLC one-way"].agg(
        lambda s: s.iloc[-1] / s.iloc[0])
    worst = df.loc[df["dDLC [%]"].abs().idxmax()]
    print(f"From class A to class E the DLC grows by a factor "
          f"{growth.min():.3g}..{growth.max():.3g} (the road's amplitude grows by "
          f"{np.sqrt(gd[-1] / gd[0]):.3g}).")
    print(f"The absolute coupling effect |DLC two-way - one-way| grows with it, up to "
          f"{np.abs(df['DLC two-way'] - df['DLC one-way']).max():.3g} for class E.")
    print(f"The relative coupling effect depends on vehicle and speed, from "
          f"{df['dDLC [%]'].min():+.3g} % to {df['dDLC [%]'].max():+.3g} % of the DLC "
          f"(largest: {worst['vehicle']} at {worst['speed [km/h]']} km/h), but within one "
          f"vehicle and speed it varies across the classes by at most "
          f"{(spread['max'] - spread['min']).max():.2g} percentage points: the model is linear "
          f"and the roads share their phases, so the relative effect does not grow with "
          f"roughness; only its size in newtons (and in DLC) does.")
    lift = df[df["lift-off samples"] > 0]
    if len(lift):
        print(f"The wheel leaves the road (the linear model no longer holds) in {len(lift)} "
              f"case(s): " + ", ".join(f"{r['vehicle']} {r['speed [km/h]']} km/h class "
                                       f"{r['class']}" for _, r in lift.iterrows()) + ".")
    else:
        print("The wheel never leaves the road in these cases.")
    """),
]


# ---------------------------------------------------------------------------
# 03 validation
# ---------------------------------------------------------------------------
VALIDATION = [
    md("""
    # Validation: dynrough against its oracles

    Each reference of `docs/physics.md` (section 6, and the IRI references of section 3) is
    computed with dynrough and set beside the published or closed-form value, with the relative
    error printed. The summary at the end collects every error in one figure.

    The reference values are typed in from physics.md and the cited sources; the TP46 table
    ships with dynrough (`dr.datasets.tp46()`).
    """),
    code("""
    import math
    import warnings
    from pathlib import Path

    import numpy as np
    import pandas as pd
    import matplotlib.pyplot as plt
    from scipy import optimize
    import dynrough as dr

    ERRORS = {}          # oracle -> (largest relative error, allowance, within)

    def report(name, ours, ref, *, allow, half_unit=None):
        # Print and record the largest relative error of `ours` against `ref`.
        # allow: the relative difference the reference itself leaves open (its printed
        # precision, or the accuracy of an approximation), argued where it is called; with
        # half_unit (half a unit of the last printed digit, absolute) it is
        # half_unit / min |ref| instead.
        ours = np.atleast_1d(np.asarray(ours, dtype=complex))
        ref = np.atleast_1d(np.asarray(ref, dtype=complex))
        err = np.abs(ours - ref) / np.abs(ref)
        if half_unit is not None:     # checked value by value, in absolute terms
            allow = half_unit / np.abs(ref).min()
            ok = bool(np.all(np.abs(ours - ref) <= half_unit))
        else:
            ok = bool(err.max() <= allow)
        ERRORS[name] = (float(err.max()), float(allow), ok)
        verdict = "within" if ok else "OUTSIDE"
        print(f"{name}: largest relative error {err.max():.2e} "
              f"({verdict} the allowance {allow:.1e})")
        return err
    """),
    md("""
    ## 1. Static infinite Winkler beam

    w(x) = (P beta / 2K) e^{-beta|x|} (cos beta x + sin beta|x|), concrete preset, P = 50 kN.
    """),
    code("""
    pav = dr.Pavement.concrete()
    P = 50e3
    x = np.linspace(-8, 8, 321)
    w = pav.static_deflection(P, x=x)
    b = pav.beta
    ref = P * b / (2 * pav.K) * np.exp(-b * np.abs(x)) * (np.cos(b * x) + np.sin(b * np.abs(x)))
    print(f"w(0) = {pav.static_deflection(P) * 1e3:.6f} mm, "
          f"P beta / 2K = {P * b / (2 * pav.K) * 1e3:.6f} mm")
    # closed form evaluated two ways: rounding only (1e-13 relative to w(0))
    err = np.abs(w - ref) / np.abs(ref).max()
    ERRORS["static Winkler beam"] = (float(err.max()), 1e-13, bool(err.max() <= 1e-13))
    print(f"largest error relative to w(0): {err.max():.2e} (allowance 1e-13: rounding)")
    fig, ax = plt.subplots(figsize=(7, 3.5), constrained_layout=True)
    ax.plot(x, -ref * 1e3, lw=3, color="0.8", label="closed form")
    ax.plot(x, -w * 1e3, "--", label="dynrough")
    ax.set_xlabel("x [m]"); ax.set_ylabel("-w [mm]"); ax.legend();
    """),
    md("""
    ## 2. Moving constant load on the infinite beam: dynamic amplification

    Undamped, alpha = v/v_cr < 1: u(0) = (P beta/2K)/sqrt(1 - alpha²). Damped: the peak of
    |u| / (P beta/2K) from the table of physics.md section 6. The beam: EI 3.90625e7 N m²,
    m 600 kg/m, K 5e7 N/m².
    """),
    code("""
    def kelvin(zeta, EI=3.90625e7, m=600.0, K=5e7):
        return dr.Pavement(EI=EI, m=m, K=K, C=2 * zeta * math.sqrt(K * m))

    und = kelvin(0.0)
    al = np.array([0.1, 0.3, 0.5, 0.7, 0.9])
    u0 = np.array([und.deflection_bowl(1.0, a * und.critical_speed, 0.0) for a in al])
    report("moving load, undamped u(0)", u0 / und.static_deflection(1.0), 1 / np.sqrt(1 - al ** 2),
           allow=1e-13)   # closed form: rounding

    DAF = [(0.5, 0.01, 1.1547), (0.5, 0.1, 1.1503), (0.8, 0.1, 1.6150), (0.8, 0.3, 1.3550),
           (1.0, 0.1, 2.6466), (1.0, 0.3, 1.4485), (2.0, 0.1, 0.8805)]

    def peak(pv, v):
        s = pv.static_deflection(1.0)
        xi = np.linspace(-30, 30, 30001) / pv.beta
        u = np.abs(pv.deflection_bowl(1.0, v, xi)) / s
        i = int(np.argmax(u))
        r = optimize.minimize_scalar(lambda q: -abs(pv.deflection_bowl(1.0, v, q)) / s,
                                     bracket=(xi[i - 1], xi[i], xi[i + 1]), tol=1e-10)
        return -r.fun

    rows = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", dr.DynroughWarning)   # at/above the critical speed
        for a, z, ref in DAF:
            pv = kelvin(z)
            rows.append({"alpha": a, "zeta0": z, "published": ref,
                         "dynrough": peak(pv, a * pv.critical_speed)})
        daf = pd.DataFrame(rows)
        daf["rel. error"] = daf["dynrough"] / daf["published"] - 1
        print(daf.to_string(index=False))
        # the table has 4 decimals: half a unit is 5e-5
        report("moving load, peak DAF table", daf["dynrough"], daf["published"], allow=None,
               half_unit=5e-5)

        fig, ax = plt.subplots(figsize=(7, 4), constrained_layout=True)
        aa = np.linspace(0.05, 2.2, 80)
        for z in (0.1, 0.3):
            pv = kelvin(z)
            ax.plot(aa, [peak(pv, a * pv.critical_speed) for a in aa],
                    label=f"dynrough, zeta0 = {z}")
        ax.plot(daf["alpha"], daf["published"], "ko", mfc="none", label="physics.md table")
        ax.set_xlabel("alpha = v / v_cr"); ax.set_ylabel("peak |u| / (P beta / 2K)"); ax.legend();
    """),
    md("""
    ## 3. Moving receptance, spot values

    EI 4e7 N m², K 5e7 N/m², m 600 kg/m, zeta0 = 0.05. Published values and an independent
    computation: the residues at the roots of the dispersion quartic found by `numpy.roots`.
    """),
    code("""
    pr = kelvin(0.05, EI=4e7)
    w0, vcr = pr.cutoff_frequency, pr.critical_speed
    print(f"v_cr = {vcr:.2f} m/s, omega0 = {w0:.3f} rad/s")
    cases = [(0.5, 0.5, 1.386831e-8 - 2.429589e-9j), (0.3, 1.5, -3.262664e-9 - 5.172334e-9j)]

    def residues(pv, om, v):
        c = [pv.EI, 0.0, -pv.m * v * v, 2 * pv.m * om * v - 1j * pv.C * v,
             pv.K - pv.m * om * om + 1j * pv.C * om]
        k = np.roots(c)
        dD = np.polyval(np.polyder(c), k)
        return 1j * np.sum(1 / dD[k.imag > 0])

    for a, f, ref in cases:
        H = pr.receptance(f * w0, a * vcr)
        print(f"alpha {a}, Omega {f} omega0: dynrough {H:.6e}, published {ref:.6e}, "
              f"numpy roots {residues(pr, f * w0, a * vcr):.6e}")
    # 7 significant digits: half a unit is 5e-7 relative of each part
    report("moving receptance spot values", [pr.receptance(f * w0, a * vcr) for a, f, _ in cases],
           [ref for *_, ref in cases], allow=5e-7)
    # the same residue sum by an independent root finder: rounding of the quartic's roots
    report("receptance vs numpy.roots residues",
           pr.receptance(np.linspace(-3, 3, 61) * w0, 0.5 * vcr),
           [residues(pr, o, 0.5 * vcr) for o in np.linspace(-3, 3, 61) * w0], allow=1e-10)
    om = np.linspace(-3, 3, 601) * w0
    H = pr.receptance(om, 0.5 * vcr)
    fig, ax = plt.subplots(figsize=(7, 3.5), constrained_layout=True)
    ax.plot(om / w0, np.abs(H), label="|H(Omega; 0.5 v_cr)| dynrough")
    ax.plot([0.5], [abs(cases[0][2])], "ko", mfc="none", label="published spot value")
    ax.set_xlabel("Omega / omega0"); ax.set_ylabel("|H| [m/N]"); ax.legend();
    """),
    md("""
    ## 4. Simply supported beam without foundation: Frýba's table

    Maximum midspan deflection during the crossing of a constant load, over
    v0 = 2 P L³ / (pi⁴ EI), against alpha = v L / (pi sqrt(EI/m)); 60 modes.
    """),
    code("""
    EI, M, L, P = 3.90625e7, 600.0, 20.0, 5e4
    bare = dr.Pavement(EI, M, 0.0)
    v0 = 2 * P * L ** 3 / (np.pi ** 4 * EI)
    FRYBA = [(0.1, 1.1125), (0.25, 1.2761), (0.5, 1.7305), (0.617, 1.7571), (0.75, 1.7266),
             (1.0, 1.5708)]
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11, 4), constrained_layout=True)
    rows = []
    for a, ref in FRYBA:
        v = a * np.pi * math.sqrt(EI / M) / L
        nt = 20001
        W = bare.deflection_field(np.full(nt, P), L / v / (nt - 1), v, span=L, x=[L / 2], modes=60)
        rows.append({"alpha": a, "published": ref, "dynrough": W[0].max() / v0})
        ax.plot(np.linspace(0, 1, nt), W[0] / v0, lw=0.9, label=f"alpha = {a}")
    fry = pd.DataFrame(rows)
    fry["rel. error"] = fry["dynrough"] / fry["published"] - 1
    print(fry.to_string(index=False))
    # 4 decimals: half a unit is 5e-5 (the sampled maximum of 20000 steps and 60 modes are
    # good to ~1e-7)
    report("Fryba table", fry["dynrough"], fry["published"], allow=None, half_unit=5e-5)
    ax.set_xlabel("load position vt / L"); ax.set_ylabel("midspan deflection / v0")
    ax.legend(fontsize=8)
    ax2.plot(fry["alpha"], fry["published"], "ko", mfc="none", ms=8, label="Fryba (physics.md)")
    ax2.plot(fry["alpha"], fry["dynrough"], "x", color="C3", label="dynrough maximum")
    ax2.set_xlabel("alpha"); ax2.set_ylabel("max midspan deflection / v0"); ax2.legend();
    """),
    md("""
    ## 5. Finite span converging to the infinite beam

    Concrete, L = 100 m, v = 30 m/s, P = 50 kN: the deflection under the load at midspan by the
    number of modes, against the published values, the infinite-beam steady state and the
    static value. The series converges like N⁻³.
    """),
    code("""
    pc = dr.Pavement.concrete()
    L, v, P, nh = 100.0, 30.0, 5e4, 500
    dt = L / (2 * v) / nh
    REF = {100: 0.372827, 200: 0.376638, 400: 0.377117, 800: 0.377177}
    got = {N: pc.deflection_under_load(np.full(2 * nh + 1, P), dt, v, span=L, modes=N)[nh] * 1e3
           for N in REF}
    inf = pc.deflection_bowl(P, v, 0.0) * 1e3
    conv = pd.DataFrame({"modes": list(REF), "published [mm]": list(REF.values()),
                         "dynrough [mm]": list(got.values())})
    conv["rel. error"] = conv["dynrough [mm]"] / conv["published [mm]"] - 1
    print(conv.to_string(index=False))
    print(f"infinite beam: dynrough {inf:.6f} mm, published 0.377185 mm; "
          f"static P beta/2K: dynrough {pc.static_deflection(P) * 1e3:.6f} mm, "
          f"published 0.376060 mm")
    # 6 decimals in mm: half a unit is 5e-7 mm
    report("finite vs infinite span (modes)", conv["dynrough [mm]"], conv["published [mm]"],
           allow=None, half_unit=5e-7)
    report("infinite beam, moving load", [inf, pc.static_deflection(P) * 1e3], [0.377185, 0.376060],
           allow=None, half_unit=5e-7)
    N = np.array(list(REF))
    fig, ax = plt.subplots(figsize=(6, 4), constrained_layout=True)
    ax.loglog(N, np.abs(conv["dynrough [mm]"] - inf), "o-", label="dynrough |w_N - w_inf|")
    ax.loglog(N, np.abs(conv["published [mm]"] - 0.377185), "kx", ms=9, label="published")
    ax.loglog(N, abs(got[100] - inf) * (N / 100.0) ** -3, ":", color="0.5", label="N^-3")
    ax.set_xlabel("modes N"); ax.set_ylabel("distance to the infinite beam [mm]"); ax.legend();
    """),
    md("""
    ## 6. The golden car: modes and the published state-transition matrix

    The ASTM E1926 reference car has undamped modes 1.2083 Hz and 11.0047 Hz. For dx = 0.25 m
    at 80 km/h, e^{A dt} must reproduce Sayers' published matrix ST and input vector PR
    (ASTM state order [zs, zs', zt, zt']).
    """),
    code("""
    gold = dr.QuarterCar.golden(ms=1.0)
    fu = gold.natural_frequencies().undamped
    K = np.array([[63.3, -63.3], [-63.3, 63.3 + 653.0]])
    Mm = np.diag([1.0, 0.15])
    fe = np.sort(np.sqrt(np.linalg.eigvals(np.linalg.solve(Mm, K)).real)) / (2 * np.pi)
    print(f"dynrough {fu[0]:.5f}, {fu[1]:.5f} Hz; numpy eigenvalues {fe[0]:.5f}, {fe[1]:.5f} Hz; "
          f"published 1.2083, 11.0047 Hz")
    # 4 decimals in Hz: half a unit is 5e-5 Hz
    report("golden-car modes", fu, [1.2083, 11.0047], allow=None, half_unit=5e-5)

    ST = np.array([[0.9966071, 0.01091514, -0.002083274, 0.0003190145],
                   [-0.5563044, 0.9438768, -0.8324718, 0.05064701],
                   [0.02153176, 0.002126763, 0.7508714, 0.008221888],
                   [3.335013, 0.3376467, -39.12762, 0.4347564]])
    PR = np.array([0.005476107, 1.388776, 0.2275968, 35.79262])
    order = [0, 2, 1, 3]            # dynrough's state is [zs, zt, zs', zt']
    d = gold.discretize(0.25 / (80 / 3.6))
    st, pr_ = d.phi[np.ix_(order, order)], d.g1[order, 0]
    # 7 significant digits: half a unit is 5e-7 relative
    e_st = report("IRI state-transition matrix ST", st, ST, allow=5e-7)
    # PR[0] was computed in single precision as A^-1 (ST - I) b, where ST[0,0] - 1 = -0.0034
    # loses 2.5 of its 7 digits: it is good to ~3e-5 only (the others to 5e-7)
    e_pr = report("IRI input vector PR", pr_, PR, allow=3e-5)
    print("PR relative errors:", np.array2string(e_pr, precision=2))
    fig, ax = plt.subplots(figsize=(7, 3), constrained_layout=True)
    ax.semilogy(np.arange(16), np.maximum(e_st.ravel(), 1e-17), "o", label="ST entries")
    ax.semilogy(16 + np.arange(4), np.maximum(e_pr, 1e-17), "s", label="PR entries")
    ax.axhline(5e-7, color="0.5", ls=":", label="7-digit rounding")
    ax.set_xlabel("entry"); ax.set_ylabel("relative error"); ax.legend(fontsize=8);
    """),
    md("""
    ## 7. TP46: cumulative IRI of the triangular bump

    World Bank Technical Paper 46 tabulates the cumulative IRI of a 20 mm triangular bump
    (1-5 m) against section length; a correct implementation reproduces every row to 5
    significant digits. The table ships with dynrough (`dr.datasets.tp46()`).
    """),
    code("""
    L, ref, bump = dr.datasets.tp46()
    cum = dr.iri_cumulative(bump)
    ours = np.interp(L, cum.x, cum.iri)
    nz = ref > 0
    print(f"{len(L)} rows; where the table is 0 dynrough's largest value is "
          f"{np.abs(ours[~nz]).max():.1e} m/km")
    # the file: "a correct ASTM E1926 implementation reproduces every row to within
    # 5e-6 relative"
    report("TP46 cumulative IRI", ours[nz], ref[nz], allow=5e-6)
    fig, ax = plt.subplots(figsize=(7, 3.5), constrained_layout=True)
    ax.plot(cum.x, cum.iri, label="dynrough")
    ax.plot(L, ref, "ko", mfc="none", ms=4, label="TP46 table")
    ax.set_xlabel("section length L [m]"); ax.set_ylabel("cumulative IRI [m/km]"); ax.legend();
    """),
    md("""
    ## 8. The Czech road against the study's own code

    IRI of 100 m sections of the bundled profile from station 478 m, computed by the Precise
    IRI study's published code (its Sayers and semi-analytical methods agree to 1e-8):
    3.2985, 2.4421, 3.5551, 4.0855, 2.7079 m/km (dynrough/data/czech-road/README.md). That code starts
    from the slope over the first 0.5 s (11.1 m) and applies no 250 mm filter at dx = 0.25 m;
    dynrough's strict ASTM run (11 m) differs only in the first section's start.
    """),
    code("""
    REF_CZ = np.array([3.2985, 2.4421, 3.5551, 4.0855, 2.7079])
    p = dr.datasets.czech_road()
    astm = dr.iri(p, segment=100.0)
    theirs = dr.iri(p, segment=100.0, init_length=0.5 * 80 / 3.6)
    cz = pd.DataFrame({"from [m]": astm.start, "published": REF_CZ, "dynrough ASTM": astm.iri,
                       "dynrough, their start": theirs.iri})
    cz["rel. error"] = cz["dynrough ASTM"] / cz["published"] - 1
    print(cz.to_string(index=False, float_format=lambda v: f"{v:.6g}"))
    # 4 decimals in m/km: half a unit is 5e-5 m/km
    report("Czech road IRI per 100 m", astm.iri, REF_CZ, allow=None, half_unit=5e-5)
    fig, ax = plt.subplots(figsize=(7, 3), constrained_layout=True)
    ax.bar(astm.start + 50 - 15, REF_CZ, width=30, label="published")
    ax.bar(astm.start + 50 + 15, astm.iri, width=30, label="dynrough")
    ax.set_xlabel("station [m]"); ax.set_ylabel("IRI [m/km]"); ax.legend();
    """),
    md("""
    ## 9. Statistical IRI of ISO roads (Kropáč & Múčka 2004)

    For ISO 8608 roads (w = 2) IRI ≈ 0.5525 sqrt(G_d(0.1)/1e-6) m/km. Synthesised roads of
    1.6 km at 5 cm; the relation is an approximation (a few per cent) and one random road
    scatters by about half a per cent at this length.
    """),
    code("""
    rows = []
    for c in "ABCDE":
        g0 = dr.ISO8608(c).Gd_n0
        vals = [dr.iri(dr.synthesize(dr.ISO8608(c), length=1600.0, dx=0.05, seed=s))
                for s in range(4)]
        rows.append({"class": c, "Kropac-Mucka": 0.5525 * math.sqrt(g0 / 1e-6),
                     "dynrough mean of 4": np.mean(vals), "std": np.std(vals)})
    km = pd.DataFrame(rows)
    km["rel. error"] = km["dynrough mean of 4"] / km["Kropac-Mucka"] - 1
    print(km.to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    # an approximation: a few per cent (the synthesised roads stop at 10 cycles/m and 1/L)
    report("Kropac-Mucka statistical IRI", km["dynrough mean of 4"], km["Kropac-Mucka"],
           allow=0.05)
    gd = np.array([dr.ISO8608(c).Gd_n0 for c in "ABCDE"])
    fig, ax = plt.subplots(figsize=(6, 4), constrained_layout=True)
    ax.loglog(gd * 1e6, km["Kropac-Mucka"], "-", color="0.6", label="0.5525 sqrt(G_d(0.1)/1e-6)")
    ax.errorbar(gd * 1e6, km["dynrough mean of 4"], yerr=km["std"], fmt="o", label="dynrough")
    ax.set_xlabel("G_d(0.1) [1e-6 m³]"); ax.set_ylabel("IRI [m/km]"); ax.legend();
    """),
    md("""
    ## Summary

    The largest relative error of each comparison beside its allowance: what the reference
    itself leaves open (half a unit of its last printed digit, rounding for closed forms, a
    few per cent for the statistical IRI relation).
    """),
    code("""
    summary = pd.DataFrame.from_dict(ERRORS, orient="index",
                                     columns=["largest relative error", "allowance", "within"])
    print(summary.to_string(float_format=lambda v: f"{v:.2e}"))
    print(f"{int(summary['within'].sum())} of {len(summary)} comparisons within their allowance")
    fig, ax = plt.subplots(figsize=(8, 4.5), constrained_layout=True)
    y = np.arange(len(summary))
    ax.barh(y, np.maximum(summary["largest relative error"], 1e-17), label="dynrough")
    ax.plot(summary["allowance"], y, "k|", ms=14, mew=2, label="allowance of the reference")
    ax.set_yticks(y, summary.index)
    ax.set_xscale("log")
    ax.invert_yaxis()
    ax.set_xlabel("largest relative error")
    ax.legend(fontsize=8);
    """),
]

# ---------------------------------------------------------------------------
# 04 inertial profiler: raw channels to road profiles
# ---------------------------------------------------------------------------
INERTIAL = [
    md("""
    # The inertial profiler: from raw channels to the road, its grade, IRI and dynamic roughness

    The seed paper measures its roads with an inertial profiler: laser height sensors and
    accelerometers on a beam across the front of a car, sampled in time, with an odometer.
    This notebook walks the first step of the paper's method on a *synthetic rig* whose road
    is known, so that every number can be checked against the truth:

    1. drive two known wheel-path roads with the project's quarter car, the beam riding on
       the body; record what the rig would record (lasers at 0.01 mm resolution, 200 mm range;
       accelerometers with gravity, bias and noise), through a stop;
    2. reconstruct the road profiles (`dr.inertial_profile`): double integration of the
       beam's acceleration minus the laser heights, time to distance, the box average onto
       dx = 0.05 m, the zero-phase 91.44 m high-pass; the stop is flagged and splits the profile;
    3. compare with the truth: IRI and the cross-correlation agreement (`dr.profile_agreement`);
    4. the reconstructed road's ISO 8608 grade, IRI and dynamic roughness under a truck.

    The algorithm, its filters and defaults: `docs/inertial.md`.
    """),
    code("""
    import numpy as np
    import matplotlib.pyplot as plt
    import dynrough as dr

    roads = [dr.synthesize(dr.ISO8608("C"), length=2300.0, dx=0.01, seed=s, n_range=(0.005, 20.0))
             for s in (21, 22)]
    # accelerate, cruise at 90 km/h, brake to a stop, stand 5 s, pull away, cruise at 79 km/h
    run = ([0, 10, 40, 50, 55, 65, 100], [5, 25, 25, 0, 0, 22, 22])
    rec, truth = dr.simulate_rig(roads, car=dr.QuarterCar.passenger_car(), speed=run,
                                 duration=100.0, fs=4000.0, sensor_y=[-0.85, 0.0, 0.85],
                                 accel_y=[-0.85, 0.85], seed=1)
    print(f"{rec.n} time samples at {1 / rec.dt:g} Hz: {rec.height.shape[0]} lasers "
          f"{rec.names} at y = {rec.sensor_y.tolist()} m, {rec.accel.shape[0]} accelerometers")
    """),
    md("""
    ## 1. The raw channels

    Heights are the laser-to-road distances (down positive); accelerations include gravity and
    a bias of 0.02 m/s². Around the stop the speed falls below 15 km/h.
    """),
    code("""
    speed = np.gradient(rec.distance, rec.dt)
    i = slice(0, rec.n, 40)
    fig, ax = plt.subplots(3, 1, figsize=(8, 6), sharex=True, constrained_layout=True)
    ax[0].plot(rec.t[i], speed[i] * 3.6)
    ax[0].axhline(15, color="k", lw=0.8, ls="--")
    ax[0].set_ylabel("speed [km/h]")
    ax[1].plot(rec.t[i], rec.height[0, i] * 1e3, lw=0.5, label=rec.names[0])
    ax[1].set_ylabel("laser height [mm]")
    ax[2].plot(rec.t[i], rec.accel[0, i], lw=0.5)
    ax[2].set_ylabel("acceleration [m/s²]")
    ax[2].set_xlabel("t [s]");
    """),
    md("""
    ## 2. Reconstruction

    Each track is a profile on one grid; samples driven slower than 15 km/h are flagged and
    split the profile (never interpolated). `tracks.segments(name)` gives the valid stretches.
    """),
    code("""
    tracks = dr.inertial_profile(rec, dx=0.05)
    print(f"{tracks.n} samples per track from {tracks.x0:g} m; low speed over "
          f"{tracks.low_speed.sum() * tracks.dx:.1f} m")
    segs = {name: tracks.segments(name, min_length=300.0) for name in tracks.names}
    for name, ss in segs.items():
        print(name, [f"{s.x0:.0f}..{s.x[-1]:.0f} m" for s in ss])
    """),
    md("""
    ## 3. Against the truth

    The truth an ideal profiler reports is the road under each laser averaged over each
    interval; after the same high-pass (ASTM E950: the profile agrees with elevations
    "subjected to the same filtering") the difference is the reconstruction error.
    """),
    code("""
    sos = dr._core._butter_sos(2, 0.05 / 91.44, True)
    band = [dr._core._butter_sos(4, 0.05 / 50.0, True), dr._core._butter_sos(4, 0.05 / 0.5, False)]

    def in_band(z):          # the 0.5-50 m waveband, zero phase
        return dr._core._sos_filtfilt(band[1], dr._core._sos_filtfilt(band[0], z, 1000), 30)

    rows = []
    for k, name in enumerate(tracks.names):
        for s in segs[name]:
            ref = truth.profile(k, s.x, 0.05)
            refh = dr._core._sos_filtfilt(sos, ref, min(ref.size - 1, 1829))
            refp = dr.Profile(ref, 0.05, x0=s.x0)
            e, rb = in_band(s.z - refh)[1829:-1829], in_band(refh)[1829:-1829]
            rows.append((name, s.x0, s.length, dr.iri(s), dr.iri(refp),
                         dr.profile_agreement(refp, s).rating, 100 * e.std() / rb.std(),
                         np.abs(s.z - refh).max() * 1e3))
    print(f"{'track':7s} {'from [m]':>8s} {'length':>7s} {'IRI':>6s} {'IRI true':>8s} "
          f"{'agreement':>9s} {'0.5-50 m error':>14s} {'max |error|':>11s}")
    for r in rows:
        print(f"{r[0]:7s} {r[1]:8.1f} {r[2]:7.1f} {r[3]:6.3f} {r[4]:8.3f} {r[5]:9.5f} "
              f"{r[6]:12.2f} % {r[7]:8.2f} mm")
    s = segs["left"][0]
    ref = dr._core._sos_filtfilt(sos, truth.profile(0, s.x, 0.05), min(s.z.size - 1, 1829))
    fig, ax = plt.subplots(figsize=(8, 3), constrained_layout=True)
    w = (s.x > 300) & (s.x < 340)
    ax.plot(s.x[w], ref[w] * 1e3, lw=2, label="truth, high-passed")
    ax.plot(s.x[w], s.z[w] * 1e3, lw=1, label="reconstructed")
    ax.set_xlabel("station [m]")
    ax.set_ylabel("elevation [mm]")
    ax.legend();
    """),
    md("""
    In the 0.5-50 m waveband the error is a fraction of a percent of the road. The largest
    elevation error sits at long wavelengths within about 100 m of the stop: the double
    integral's slow velocity drift becomes a slope error δv / v in distance, which grows as
    the speed falls and is not a straight line the high-pass can remove. That is why samples
    below the minimum speed are flagged, and why IRI and the agreement rating (both blind to
    such long waves) are unaffected.
    """),
    md("""
    ## 4. The reconstructed road: grade, IRI, dynamic roughness

    The left wheel path before the stop is an ordinary `dr.Profile`: everything else in
    dynrough applies to it.
    """),
    code("""
    road = segs["left"][0]
    grade = dr.iso8608_class(road)
    print(grade)
    print(f"IRI {dr.iri(road):.2f} m/km")
    r = dr.dynamic_roughness(road, dr.QuarterCar.truck(), dr.Pavement.asphalt(), speed=20.0)
    print(r.summary())
    dr.plot.road_psd(dr.psd(road, nperseg=4096), grade=grade);
    """),
    md("""
    The reconstruction recovers the road to a fraction of a percent in IRI with agreement
    ratings near 1 (the issue asks for 1 % and 0.95), and the stop is flagged rather than
    bridged. `tests/test_inertial.py` holds the same checks on other roads, cars, speeds,
    noise levels and sensor layouts.
    """),
]


NOTEBOOKS = {
    "01-survey-analysis.ipynb": SURVEY,
    "02-road-grade-comparison.ipynb": GRADES,
    "03-validation.ipynb": VALIDATION,
    "04-inertial-profiler.ipynb": INERTIAL,
}


def build_one(stem, cells):
    nb = v4.new_notebook()
    nb.metadata = {
        "kernelspec": {"display_name": "Python 3", "language": "python", "name": "python3"},
        "language_info": {"name": "python"},
    }
    for i, (kind, src) in enumerate(cells):
        cell = v4.new_markdown_cell(src) if kind == "markdown" else v4.new_code_cell(src)
        cell.id = f"{stem[:2]}-{i:02d}"      # deterministic ids: the output must not drift
        nb.cells.append(cell)
    nbformat.validate(nb)
    return nbformat.writes(nb) + "\n"


def build():
    """{file name: notebook JSON text} for every notebook."""
    return {name: build_one(name, cells) for name, cells in NOTEBOOKS.items()}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="compare instead of writing")
    args = ap.parse_args(argv)
    bad = 0
    for name, text in build().items():
        path = OUT / name
        if args.check:
            if not path.exists() or path.read_text(encoding="utf-8") != text:
                print(f"{path} differs from tools/make_notebooks.py's output")
                bad += 1
        else:
            OUT.mkdir(exist_ok=True)
            path.write_text(text, encoding="utf-8")
            print(f"wrote {path}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())

"""The ``dynrough`` command line (also ``python -m dynrough``).

Subcommands: ``demo``, ``analyze``, ``grade``, ``iri``, ``synth``, ``compare``.
Speeds on the command line are in km/h; everything else is SI.
Every error is one line on stderr (file, line number, what was wrong) and exit
status 2; ``--help`` on every command lists all options.
"""
import argparse
import csv
import dataclasses
import json
import os
import sys
import tempfile

KMH = 1.0 / 3.6
VEHICLES = ("golden", "car", "truck")
PAVEMENTS = ("concrete", "asphalt")


def _vehicle(name):
    from .vehicle import QuarterCar

    return {"golden": QuarterCar.golden, "car": QuarterCar.passenger_car,
            "truck": QuarterCar.truck}[name]()


def _pavement(name):
    from .pavement import Pavement

    return {"concrete": Pavement.concrete, "asphalt": Pavement.asphalt}[name]()


def _jsonable(obj):
    if dataclasses.is_dataclass(obj):
        return {f.name: _jsonable(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, dict):
        return {k: _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if hasattr(obj, "tolist"):
        return obj.tolist()
    return obj


def _atomic_write(path, write):
    """Write a file through a temporary beside it, renamed when complete."""
    d = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix=".dynrough-", suffix=".tmp", dir=d)
    try:
        with os.fdopen(fd, "w", newline="") as fh:
            write(fh)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def _profile_from(arg, channel, *, length=None, dx=None, seed=0):
    """A file path, or an ISO 8608 class letter (A..H) for a synthesised road."""
    from . import io, spectrum

    if len(arg) == 1 and arg.upper() in spectrum.ISO_CLASSES and not os.path.exists(arg):
        p = spectrum.synthesize(spectrum.ISO8608(arg.upper()), length=length or 1000.0,
                                dx=dx or 0.05, seed=seed, n_range=spectrum.ISO_RANGE)
        return type(p)._trusted(p.z, p.dx, p.x0, name=f"ISO 8608 class {arg.upper()} (synthetic)")
    return io.read_profile(arg, channel=channel)


def _table(rows, headers):
    """A plain text table: numbers right-aligned."""
    cells = [[str(h) for h in headers]] + [[_fmt(v) for v in r] for r in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(headers))]
    out = []
    for j, r in enumerate(cells):
        out.append("  ".join(c.rjust(w) if j and _isnum(rows[j - 1][i]) else c.ljust(w)
                             for i, (c, w) in enumerate(zip(r, widths))))
        if j == 0:
            out.append("  ".join("-" * w for w in widths))
    return "\n".join(out)


def _isnum(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _fmt(v):
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


# ---------------------------------------------------------------- commands

def _cmd_grade(args):
    from .spectrum import iso8608_class

    rows = []
    for f in _progress(args.files, "grading"):
        p = _profile_from(f, args.channel)
        g = iso8608_class(p, **({"nperseg": args.nperseg} if args.nperseg else {}))
        rows.append([p.name, g.cls, g.Gd_n0 * 1e6, g.fit.r2, g.free_fit.w1, g.free_fit.Gq_n0 * 1e6])
    print(_table(rows, ["profile", "class", "Gd(0.1) [1e-6 m³]", "r² (w=2)", "free w",
                        "free Gd(0.1) [1e-6 m³]"]))
    return 0


def _cmd_iri(args):
    from .iri import iri

    p = _profile_from(args.file, args.channel)
    total = iri(p)
    print(f"{p.name}: IRI {total:.3f} m/km over {p.length:.1f} m (ASTM E1926, golden car at 80 km/h)")
    if args.segment:
        t = iri(p, segment=args.segment, partial=True)
        print(_table([[float(a), float(b), float(v)] for a, b, v in zip(t.start, t.end, t.iri)],
                     ["from [m]", "to [m]", "IRI [m/km]"]))
    return 0


def _cmd_synth(args):
    from . import io, spectrum

    model = spectrum.ISO8608(args.cls)
    p = spectrum.synthesize(model, length=args.length, dx=args.dx, seed=args.seed,
                            n_range=spectrum.ISO_RANGE if not args.full_band else None)
    p = type(p)._trusted(p.z, p.dx, p.x0, name=f"ISO_{args.cls}")
    io.write_profile(p, args.output, units=args.units,
                     title=f"ISO 8608 class {args.cls} synthetic road, seed {args.seed}")
    print(f"wrote {args.output}: {len(p)} samples, dx = {p.dx:g} m, class {args.cls}, "
          f"seed {args.seed}")
    return 0


def _analysis(p, *, speed_kmh, vehicle, pavement, span, span_start, segment):
    """Every number of the main job on one profile, as a dict, and the report text."""
    from .iri import iri
    from .roughness import dynamic_roughness, report
    from .spectrum import auto_nperseg, fit_psd, iso8608_class, psd

    v = speed_kmh * KMH
    car, pav = _vehicle(vehicle), _pavement(pavement)
    spec = psd(p, nperseg=auto_nperseg(len(p)), detrend="linear")
    grade = iso8608_class(spec)
    fit = fit_psd(spec, n0=1.0)
    kw = dict(speed=v, span=span, span_start=span_start)
    res = {c: dynamic_roughness(p, car, pav, coupling=c, **kw) for c in ("one-way", "two-way")}
    seg = None
    if segment and p.length >= segment:
        t0 = iri(p, segment=segment, partial=True)
        td = iri(res["two-way"].profile("zd"), segment=segment, partial=True)
        seg = [dict(start_m=float(a), end_m=float(b), iri_z0=float(i0), iri_zd=float(i1))
               for a, b, i0, i1 in zip(t0.start, t0.end, t0.iri, td.iri)]
    out = {
        "profile": {"name": p.name, "samples": len(p), "dx_m": p.dx, "x0_m": p.x0,
                    "length_m": p.length},
        "grade": {"class": grade.cls, "Gd_0.1_m3": grade.Gd_n0, "r2": grade.fit.r2,
                  "free_w": grade.free_fit.w1, "free_Gd_0.1_m3": grade.free_fit.Gq_n0},
        "two_slope_fit": {"n0": fit.n0, "Gq_n0_m3": fit.Gq_n0, "w1": fit.w1, "w2": fit.w2,
                          "r2": fit.r2, "n_range": list(fit.n_range)},
        "iri_m_per_km": iri(p) if p.length >= 11.25 else None,
        "segments": seg,
        "vehicle": {"preset": vehicle, **_jsonable(car)},
        "pavement": {"preset": pavement, **_jsonable(pav)},
        "speed_m_per_s": v,
        "span_m": span,
        "dynamic_roughness": {c: _jsonable(r.summary()) for c, r in res.items()},
    }
    text = report(p, car, pav, **kw)
    return out, text, dict(spec=spec, grade=grade, fit=fit, car=car, pav=pav, res=res, v=v)


def _print_analysis(p, out, text, segment):
    print(f"{p.name}: {len(p)} samples, stations {p.x[0]:.2f}..{p.x[-1]:.2f} m, dx = {p.dx:g} m")
    g, f = out["grade"], out["two_slope_fit"]
    print(f"road grade: ISO 8608 class {g['class']}, Gd(0.1) = {g['Gd_0.1_m3'] * 1e6:.4g}e-6 m³ "
          f"(free slope w = {g['free_w']:.3g})")
    print(f"two-slope fit (paper eq. 1, n0 = 1 cycle/m): Gq(n0) = {f['Gq_n0_m3']:.4g} m³, "
          f"w1 = {f['w1']:.3g}, w2 = {f['w2']:.3g}, r² = {f['r2']:.3f}")
    if out["iri_m_per_km"] is not None:
        print(f"IRI: {out['iri_m_per_km']:.3f} m/km (ASTM E1926)")
    if out["segments"]:
        rows = [[s["start_m"], s["end_m"], s["iri_z0"], s["iri_zd"]] for s in out["segments"]]
        print(f"IRI per {segment:g} m, of the measured road z0 and of the dynamic road zd (two-way):")
        print(_table(rows, ["from [m]", "to [m]", "IRI z0 [m/km]", "IRI zd [m/km]"]))
    print(text)


def _write_outputs(outdir, out, parts, segment):
    os.makedirs(outdir, exist_ok=True)
    _atomic_write(os.path.join(outdir, "summary.json"),
                  lambda fh: json.dump(out, fh, indent=2, allow_nan=False))
    if out["segments"]:
        def write_csv(fh):
            w = csv.writer(fh)
            w.writerow(["start_m", "end_m", "iri_z0_m_per_km", "iri_zd_m_per_km"])
            for s in out["segments"]:
                w.writerow([f"{s['start_m']:.3f}", f"{s['end_m']:.3f}", f"{s['iri_z0']:.5f}",
                            f"{s['iri_zd']:.5f}"])
        _atomic_write(os.path.join(outdir, "segments.csv"), write_csv)
    figures = _figures(outdir, parts)
    return ["summary.json"] + (["segments.csv"] if out["segments"] else []) + figures


def _figures(outdir, parts):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from . import plot

    made = []

    def save(name, ax):
        fig = (ax[0] if hasattr(ax, "__len__") else ax).figure
        path = os.path.join(outdir, name)
        tmp = path + ".tmp.png"
        fig.savefig(tmp, dpi=110)
        os.replace(tmp, path)
        plt.close(fig)
        made.append(name)

    save("road_psd.png", plot.road_psd(parts["spec"], fit=parts["fit"], grade=parts["grade"]))
    save("profile.png", plot.profile(parts["res"]["two-way"]))
    save("frf.png", plot.frf(parts["car"]))
    r = parts["car"].response_psd(parts["spec"], parts["v"])
    save("load_psd.png", plot.load_psd(r))
    save("deflection_bowl.png", plot.deflection_bowl(parts["pav"], parts["car"].static_load,
                                                     parts["v"]))
    return made


def _cmd_analyze(args):
    p = _profile_from(args.file, args.channel)
    out, text, parts = _analysis(p, speed_kmh=args.speed, vehicle=args.vehicle,
                                 pavement=args.pavement, span=args.span,
                                 span_start=args.span_start, segment=args.segment)
    _print_analysis(p, out, text, args.segment)
    if args.out:
        made = _write_outputs(args.out, out, parts, args.segment)
        print(f"wrote {', '.join(made)} to {args.out}")
    return 0


def _cmd_demo(args):
    from . import datasets

    p = datasets.czech_road()
    print("dynrough demo: the bundled measured profile (Šroubek, Šorel & Zak 2021, MIT licence), "
          f"a {args.vehicle} on {args.pavement} at {args.speed:g} km/h\n")
    out, text, parts = _analysis(p, speed_kmh=args.speed, vehicle=args.vehicle,
                                 pavement=args.pavement, span=args.span,
                                 span_start=args.span_start, segment=100.0)
    _print_analysis(p, out, text, 100.0)
    if args.out:
        made = _write_outputs(args.out, out, parts, 100.0)
        print(f"wrote {', '.join(made)} to {args.out}")
    return 0


def _cmd_compare(args):
    from .iri import iri
    from .roughness import dynamic_roughness
    from .spectrum import iso8608_class

    rows, records = [], []
    pav = _pavement(args.pavement)
    jobs = [(f, kmh) for f in args.inputs for kmh in args.speed]
    cache = {}
    for f, kmh in _progress(jobs, "comparing"):
        if f not in cache:
            p = _profile_from(f, args.channel, length=args.length, dx=args.dx, seed=args.seed)
            cache[f] = (p, iso8608_class(p), iri(p))
        p, grade, iri0 = cache[f]
        for vname in args.vehicle:
            car = _vehicle(vname)
            one = dynamic_roughness(p, car, pav, speed=kmh * KMH, span=args.span).summary()
            two = dynamic_roughness(p, car, pav, speed=kmh * KMH, span=args.span,
                                    coupling="two-way").summary()
            change = (two.dlc_two_way / two.dlc_one_way - 1) * 100
            rows.append([p.name, grade.cls, iri0, kmh, vname, one.dlc_one_way, two.dlc_two_way,
                         change, two.rms_zr * 1e3, two.max_abs_zr * 1e3])
            records.append(dict(profile=p.name, iso_class=grade.cls, iri_m_per_km=iri0,
                                speed_kmh=kmh, vehicle=vname, dlc_one_way=one.dlc_one_way,
                                dlc_two_way=two.dlc_two_way, dlc_change_percent=change,
                                rms_zr_mm=two.rms_zr * 1e3, max_abs_zr_mm=two.max_abs_zr * 1e3,
                                n_lift_off=two.n_lift_off))
    print(_table(rows, ["profile", "class", "IRI [m/km]", "speed [km/h]", "vehicle",
                        "DLC one-way", "DLC two-way", "change [%]", "RMS zr [mm]",
                        "max |zr| [mm]"]))
    if args.out:
        os.makedirs(args.out, exist_ok=True)

        def write_csv(fh):
            w = csv.DictWriter(fh, fieldnames=list(records[0]))
            w.writeheader()
            w.writerows(records)
        _atomic_write(os.path.join(args.out, "compare.csv"), write_csv)
        made = ["compare.csv", _compare_figure(args.out, records)]
        print(f"wrote {', '.join(made)} to {args.out}")
    return 0


def _compare_figure(outdir, records):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
    keys = sorted({(r["vehicle"], r["speed_kmh"]) for r in records})
    for veh, kmh in keys:
        sel = [r for r in records if r["vehicle"] == veh and r["speed_kmh"] == kmh]
        x = [r["iri_m_per_km"] for r in sel]
        axes[0].plot(x, [r["dlc_two_way"] for r in sel], "o-", label=f"{veh}, {kmh:g} km/h")
        axes[1].plot(x, [r["dlc_change_percent"] for r in sel], "o-", label=f"{veh}, {kmh:g} km/h")
    axes[0].set_xlabel("IRI [m/km]")
    axes[0].set_ylabel("DLC (two-way) [-]")
    axes[1].set_xlabel("IRI [m/km]")
    axes[1].set_ylabel("two-way vs one-way DLC [%]")
    axes[0].legend(fontsize=8)
    path = os.path.join(outdir, "compare.png")
    fig.savefig(path + ".tmp.png", dpi=110)
    os.replace(path + ".tmp.png", path)
    plt.close(fig)
    return "compare.png"


def _progress(items, desc):
    items = list(items)
    if len(items) < 3 or not sys.stderr.isatty():
        return items
    try:
        from tqdm import tqdm
    except ImportError:
        return items
    return tqdm(items, desc=desc, unit="file")


# ---------------------------------------------------------------- parser

def build_parser():
    parser = argparse.ArgumentParser(
        prog="dynrough",
        description="Dynamic road roughness from measured road profiles: road grade, IRI, "
                    "wheel loads and the pavement's dynamic response (SI units; speeds in km/h).")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def job_options(p, many=False):
        if many:
            p.add_argument("--speed", type=float, nargs="+", default=[72.0],
                           help="vehicle speed(s) [km/h] (default 72)")
            p.add_argument("--vehicle", nargs="+", choices=VEHICLES, default=["truck"],
                           help="quarter-car preset(s) (default truck)")
        else:
            p.add_argument("--speed", type=float, default=72.0,
                           help="vehicle speed [km/h] (default 72)")
            p.add_argument("--vehicle", choices=VEHICLES, default="truck",
                           help="quarter-car preset: golden (IRI reference), car, truck "
                                "(default truck)")
        p.add_argument("--pavement", choices=PAVEMENTS, default="asphalt",
                       help="pavement preset (default asphalt)")
        p.add_argument("--span", type=float, default=None,
                       help="simply supported span length [m] (the paper's model); "
                            "default the infinite beam")
        if not many:
            p.add_argument("--span-start", type=float, default=0.0,
                           help="distance from the profile start to the span [m] (default 0)")
        p.add_argument("--out", default=None, metavar="DIR",
                       help="also write tables (JSON/CSV) and figures (PNG) to DIR")

    p = sub.add_parser("demo", help="analyse the bundled measured profile",
                       description="Run the main job (as `analyze`) on the bundled measured "
                                   "profile: Czech road, 544 m at dx = 0.25 m.")
    job_options(p)
    p.set_defaults(func=_cmd_demo)

    p = sub.add_parser("analyze", help="the main job on a measured profile",
                       description="Road grade, PSD fit, IRI per segment, wheel-load statistics "
                                   "and the dynamic roughness (one-way and two-way) of a "
                                   "measured profile.")
    p.add_argument("file", metavar="FILE", help="CSV/TXT or ERD profile file")
    p.add_argument("--channel", type=int, default=None, help="channel (wheel path), 0-based")
    p.add_argument("--segment", type=float, default=100.0,
                   help="IRI segment length [m] (default 100)")
    job_options(p)
    p.set_defaults(func=_cmd_analyze)

    p = sub.add_parser("compare", help="compare road grades: files or ISO classes",
                       description="One table (and with --out a figure) comparing roads, "
                                   "speeds and vehicles: grade, IRI, DLC one-way and two-way, "
                                   "pavement displacement. An input that is a letter A..H is "
                                   "a synthesised ISO 8608 road of that class.")
    p.add_argument("inputs", nargs="+", metavar="FILE|CLASS",
                   help="profile files, or ISO 8608 class letters A..H")
    p.add_argument("--channel", type=int, default=None, help="channel for files, 0-based")
    p.add_argument("--length", type=float, default=1000.0,
                   help="length of synthesised roads [m] (default 1000)")
    p.add_argument("--dx", type=float, default=0.05,
                   help="sample interval of synthesised roads [m] (default 0.05)")
    p.add_argument("--seed", type=int, default=0, help="seed of synthesised roads (default 0)")
    job_options(p, many=True)
    p.set_defaults(func=_cmd_compare)

    p = sub.add_parser("grade", help="ISO 8608 class of one or more profiles",
                       description="ISO 8608 class A..H of each profile (w = 2 fit of Gd(0.1) "
                                   "over 0.011..2.83 cycles/m) and the free-slope fit.")
    p.add_argument("files", nargs="+", metavar="FILE", help="CSV/TXT or ERD profile files")
    p.add_argument("--channel", type=int, default=None, help="channel (wheel path), 0-based")
    p.add_argument("--nperseg", type=int, default=None,
                   help="PSD segment length [samples] (default: the largest power of two "
                        "<= half the profile, 256..4096)")
    p.set_defaults(func=_cmd_grade)

    p = sub.add_parser("iri", help="International Roughness Index of a profile",
                       description="IRI (ASTM E1926: golden quarter car at 80 km/h, 250 mm "
                                   "moving average, 11 m initialisation) overall and per segment.")
    p.add_argument("file", metavar="FILE", help="CSV/TXT or ERD profile file")
    p.add_argument("--channel", type=int, default=None, help="channel (wheel path), 0-based")
    p.add_argument("--segment", type=float, default=None,
                   help="segment length [m] for a per-segment table (e.g. 100)")
    p.set_defaults(func=_cmd_iri)

    p = sub.add_parser("synth", help="synthesise an ISO 8608 road profile to a file",
                       description="Random-phase synthesis of an ISO 8608 class road "
                                   "(w = 2, band 0.011..2.83 cycles/m), written as CSV or ERD.")
    p.add_argument("--class", dest="cls", required=True, choices=list("ABCDEFGH"),
                   help="ISO 8608 class")
    p.add_argument("--length", type=float, required=True, help="length [m]")
    p.add_argument("--dx", type=float, required=True, help="sample interval [m]")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--units", default="mm", help="elevation unit in the file (default mm)")
    p.add_argument("--full-band", action="store_true",
                   help="use every harmonic down to 1/length, not only the ISO band")
    p.add_argument("-o", "--output", required=True, help="output file (.csv or .erd)")
    p.set_defaults(func=_cmd_synth)
    from .inertial import add_cli   # dynrough profile RUN.csv: raw profiler channels
    add_cli(sub)
    from . import survey   # the survey batch owns its parser and command (dask imported lazily)
    survey.add_cli(sub)
    return parser


def main(argv=None):
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except ValueError as exc:
        print(f"dynrough: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"dynrough: error: {exc}", file=sys.stderr)
        return 2

"""The ``dynrough`` command line (also ``python -m dynrough``).

Subcommands: ``demo``, ``analyze``, ``grade``, ``iri``, ``synth``, ``compare``.
Every error is one line on stderr (file, line number, what was wrong) and exit
status 2; ``--help`` on every command lists all options.
"""
import argparse
import json
import os
import sys

KMH = 1.0 / 3.6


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


def _cmd_demo(args):
    from . import datasets

    p = datasets.czech_road()
    print(f"dynrough demo: {p.name}")
    print(f"  {len(p)} samples, stations {p.x[0]:.2f}-{p.x[-1]:.2f} m, dx = {p.dx:g} m")
    from .spectrum import fit_psd, iso8608_class, psd

    nperseg = _auto_nperseg(len(p))
    grade = iso8608_class(p, nperseg=nperseg, detrend="linear")
    print(f"  road grade: {grade}")
    fit = fit_psd(psd(p, nperseg=nperseg, detrend="linear"), n0=1.0)
    print(f"  two-slope fit (paper eq. 1): {fit}")
    return 0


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

    p = sub.add_parser("demo", help="analyse the bundled measured profile",
                       description="Run the main analysis on the bundled measured profile "
                                   "(Czech road, 544 m at dx = 0.25 m).")
    p.set_defaults(func=_cmd_demo)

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

"""The ``dynrough`` command line."""
import argparse
import sys


def _demo(args):
    from . import datasets

    p = datasets.czech_road()
    print(f"dynrough demo: {p.name}")
    print(f"  {len(p)} samples, stations {p.x[0]:.2f}-{p.x[-1]:.2f} m, dx = {p.dx:g} m")
    from .spectrum import fit_psd, iso8608_class, psd

    grade = iso8608_class(p, nperseg=1024)
    print(f"  road grade: {grade}")
    fit = fit_psd(psd(p, nperseg=1024, detrend="linear"), n0=1.0)
    print(f"  two-slope fit (paper eq. 1): {fit}")
    return 0


def main(argv=None):
    parser = argparse.ArgumentParser(prog="dynrough", description="Dynamic road roughness.")
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("demo", help="analyse the bundled measured profile").set_defaults(func=_demo)
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except ValueError as exc:
        print(f"dynrough: error: {exc}", file=sys.stderr)
        return 2

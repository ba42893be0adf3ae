"""The ``dynrough`` command line."""
import argparse
import sys

import numpy as np


def _demo(args):
    from . import datasets

    p = datasets.czech_road()
    print(f"dynrough demo: {p.name}")
    print(f"  {len(p)} samples, stations {p.x[0]:.2f}-{p.x[-1]:.2f} m, dx = {p.dx:g} m")
    zd = p.detrend("linear").z
    print(f"  elevation after linear detrend: RMS {1e3 * np.sqrt(np.mean(zd**2)):.2f} mm")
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

"""Grade a measured profile: ISO 8608 class, two-slope fit and IRI.

    python examples/grade_file.py [FILE] [--channel N]

Without FILE it grades the profile bundled with dynrough.
"""
import argparse

import dynrough as dr


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("file", nargs="?", help="CSV/TXT or ERD file (default: bundled profile)")
    ap.add_argument("--channel", type=int, default=None)
    args = ap.parse_args(argv)
    p = dr.read_profile(args.file, channel=args.channel) if args.file else dr.datasets.czech_road()
    spec = dr.psd(p, nperseg=1024, detrend="linear")
    print(p)
    print(dr.iso8608_class(spec))
    print("paper eq. 1 fit:", dr.fit_psd(spec, n0=1.0))
    print(f"IRI: {dr.iri(p):.2f} m/km")


if __name__ == "__main__":
    main()

"""Synthesise a road profile for a driving simulator: ISO 8608 class, length, spacing, seed.

    python examples/synth_road.py --class C --length 2000 --dx 0.05 --seed 1 -o road_C.csv

The profile's measured class is checked before it is written.
"""
import argparse

import dynrough as dr


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--class", dest="cls", default="C", choices=list("ABCDEFGH"))
    ap.add_argument("--length", type=float, default=2000.0, help="[m]")
    ap.add_argument("--dx", type=float, default=0.05, help="[m]")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("-o", "--out", default="road.csv")
    args = ap.parse_args(argv)
    p = dr.synthesize(dr.ISO8608(args.cls), length=args.length, dx=args.dx, seed=args.seed,
                      n_range=(0.011, 2.83))
    grade = dr.iso8608_class(p)
    print(grade)
    if grade.cls != args.cls:
        raise SystemExit(f"synthesised road graded {grade.cls}, not {args.cls}: use a longer road")
    dr.write_profile(p, args.out, units="mm", title=f"ISO 8608 class {args.cls}, seed {args.seed}")
    print(f"wrote {args.out}: {len(p)} samples at dx = {p.dx} m, IRI {dr.iri(p):.2f} m/km")


if __name__ == "__main__":
    main()

"""IRI per 100 m segment for every profile file in a folder, written to one CSV table.

    python examples/batch_iri.py FOLDER [--segment 100] [--out iri.csv]
"""
import argparse
import csv
import pathlib

import dynrough as dr


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folder", type=pathlib.Path)
    ap.add_argument("--segment", type=float, default=100.0, help="segment length [m]")
    ap.add_argument("--out", type=pathlib.Path, default=pathlib.Path("iri.csv"))
    args = ap.parse_args(argv)
    files = sorted(f for f in args.folder.iterdir() if f.suffix.lower() in (".csv", ".txt", ".erd"))
    rows = []
    for f in files:
        for p in dr.read_profiles(f):
            t = dr.iri(p, segment=args.segment, partial=True)
            rows += [(p.name, a, b, v) for a, b, v in zip(t.start, t.end, t.iri)]
            print(f"{p.name}: {len(t)} segments, mean IRI {t.iri.mean():.2f} m/km")
    with open(args.out, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["profile", "start_m", "end_m", "iri_m_per_km"])
        w.writerows((n, f"{a:.3f}", f"{b:.3f}", f"{v:.4f}") for n, a, b, v in rows)
    print(f"wrote {args.out} ({len(rows)} rows)")


if __name__ == "__main__":
    main()

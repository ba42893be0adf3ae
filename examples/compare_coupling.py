"""Coupled vs uncoupled wheel loads: how much does the pavement's deflection change them?

    python examples/compare_coupling.py [--vehicle truck] [--pavement asphalt] [--speed 72]

For ISO 8608 classes A..E (synthesised, 1 km at 0.05 m) it prints the dynamic load coefficient
with the vehicle on the rigid road (one-way, the paper) and on the deflecting road (two-way),
on the infinite beam and on a 50 m simply supported span.
"""
import argparse

import dynrough as dr


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--vehicle", choices=("car", "truck"), default="truck")
    ap.add_argument("--pavement", choices=("concrete", "asphalt"), default="asphalt")
    ap.add_argument("--speed", type=float, default=72.0, help="[km/h]")
    ap.add_argument("--length", type=float, default=1000.0, help="[m]")
    args = ap.parse_args(argv)
    car = dr.QuarterCar.truck() if args.vehicle == "truck" else dr.QuarterCar.passenger_car()
    pav = dr.Pavement.asphalt() if args.pavement == "asphalt" else dr.Pavement.concrete()
    v = args.speed / 3.6
    print(f"{args.vehicle} on {args.pavement} at {args.speed:g} km/h")
    print(f"{'class':>5} {'beam':>8} {'DLC one-way':>12} {'DLC two-way':>12} {'change':>8}")
    for cls in "ABCDE":
        road = dr.synthesize(dr.ISO8608(cls), length=args.length, dx=0.05, seed=11,
                             n_range=(0.011, 2.83))
        for span, label in ((None, "infinite"), (50.0, "50 m")):
            s = dr.dynamic_roughness(road, car, pav, speed=v, span=span, span_start=100.0 if span
                                     else 0.0, coupling="two-way").summary()
            change = (s.dlc_two_way / s.dlc_one_way - 1) * 100
            print(f"{cls:>5} {label:>8} {s.dlc_one_way:12.4f} {s.dlc_two_way:12.4f} {change:+7.2f}%")


if __name__ == "__main__":
    main()

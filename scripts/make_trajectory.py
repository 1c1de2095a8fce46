#!/usr/bin/python3
"""Writes a trajectory CSV (t,z1,...,zN in s and mm) of a wave that never repeats: per HCS a sum of sines of
incommensurate frequencies (ratios of square roots of primes), within [low_mm, high_mm] of the stroke.

    scripts/make_trajectory.py OUT.csv --hours 4 [--rate-hz 50] [--hcs 5]

Used for the long-run figures of README (a 4 h file at 50 Hz is about 35 MB: generated, never committed).
"""
import argparse
import math


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("out")
    parser.add_argument("--hours", type=float, default=4.0)
    parser.add_argument("--rate-hz", type=float, default=50.0)
    parser.add_argument("--hcs", type=int, default=5)
    parser.add_argument("--low-mm", type=float, default=2.0)
    parser.add_argument("--high-mm", type=float, default=14.0)
    args = parser.parse_args()
    # Slow drift, the gastric rhythm (about 3 per minute) and a faster ripple: periods 3 min, 20 s, 4 s scaled by
    # irrational factors so that no combination repeats.
    freqs_hz = [math.sqrt(2) / 255.0, math.sqrt(3) / 34.6, math.sqrt(5) / 8.94]
    weights = [0.45, 0.4, 0.15]
    middle = 0.5 * (args.low_mm + args.high_mm)
    half = 0.5 * (args.high_mm - args.low_mm)
    rows = int(round(args.hours * 3600.0 * args.rate_hz))
    with open(args.out, "w") as out:
        out.write("t," + ",".join(f"z{i + 1}" for i in range(args.hcs)) + "\n")
        for k in range(rows + 1):
            t = k / args.rate_hz
            values = []
            for i in range(args.hcs):
                phase = 2.0 * math.pi * i / args.hcs
                wave = sum(w * math.sin(2.0 * math.pi * f * t + (j + 1) * phase)
                           for j, (w, f) in enumerate(zip(weights, freqs_hz)))
                values.append(f"{middle + half * wave:.3f}")
            out.write(f"{t:.2f}," + ",".join(values) + "\n")


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Prints calibration_mm / calibration_counts lines for a [[sensor]] table, sampled from the plant's
sensor curve (model/include/rispa/model/sensor_curve.hpp): counts(r) = a / (rest + r + d0)^2 + b.
test_sim_calibration.cpp checks config/sim.toml against the same curve, so edit both together.
Usage: calibration_table.py [step_mm] [max_mm]"""
import sys

A, D0, B, REST = 1.6, 0.0012, 500.0, 0.004
step = float(sys.argv[1]) if len(sys.argv) > 1 else 0.5
top = float(sys.argv[2]) if len(sys.argv) > 2 else 25.0
points = [i * step for i in range(int(round(top / step)) + 1)]
counts = [A / (REST + r * 1e-3 + D0) ** 2 + B for r in points]
print("calibration_mm = [" + ", ".join(f"{r:g}" for r in points) + "]")
print("calibration_counts = [" + ", ".join(f"{c:.1f}" for c in counts) + "]")

#!/usr/bin/python3
"""Per-HCS Bode plots of a model identification: measured vs identified vs previous model (PNG).

    identification_bode.py --report REPORT.json --telemetry RUN.csv [--out-dir DIR]

REPORT.json is `rispa-design identify --json` (or `rispactl identify --json`) of RUN.csv. For each HCS the
report names the record's span (from_s..to_s); the measured frequency response is the cross-spectral estimate
H = sum(Y U*) / sum(U U*) of position (meas, mm) over command (cmd, kPa) in bands of 1/12 decade from 0.05 to
2 Hz, over the bands the excitation fills. The models are the radial model of README.md "Identifying the model",
H(s) = A_b 1e6 / (m s^2 + c s + k) / (tau s + 1) in mm/kPa, times the zero-order hold's half-period delay.
Writes DIR/bode_hcs<N>.png (DIR: beside the report).
"""
import argparse
import json
import os
import sys

import numpy as np

import rispa_metrics

BAND_EDGES_HZ = np.logspace(np.log10(0.05), np.log10(2.0), 20)


def model_response(parameters, area_m2, frequency_hz, period_s, key):
    """The radial model's frequency response (complex, mm/kPa) with the parameters' `key` values."""
    value = {name: entry[key] for name, entry in parameters.items()}
    s = 2j * np.pi * frequency_hz
    mechanics = value["mass_kg"] * s**2 + value["damping_n_s_per_m"] * s + value["stiffness_n_per_m"]
    return area_m2 * 1e6 / mechanics / (value["regulator_lag_s"] * s + 1.0) * np.exp(-s * period_s / 2.0)


def measured_response(t, command, position):
    """Band-averaged cross-spectral estimate (frequencies, complex response) of position over command."""
    period_s = float(np.median(np.diff(t)))
    u = np.fft.rfft(command - command.mean())
    y = np.fft.rfft(position - position.mean())
    f = np.fft.rfftfreq(len(t), period_s)
    centres, response = [], []
    floor = 1e-3 * np.max(np.abs(u[1:]) ** 2)
    for low, high in zip(BAND_EDGES_HZ[:-1], BAND_EDGES_HZ[1:]):
        band = (f >= low) & (f < high) & (np.abs(u) ** 2 > floor)
        if band.any():
            centres.append(np.sqrt(low * high))
            response.append(np.sum(y[band] * np.conj(u[band])) / np.sum(np.abs(u[band]) ** 2))
    return np.array(centres), np.array(response), period_s


def plot(hcs, columns, out_path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = columns["t"]
    rows = (t >= hcs["from_s"]) & (t <= hcs["to_s"])
    index = hcs["index"]
    f_measured, measured, period_s = measured_response(
        t[rows], columns[f"cmd{index}"][rows], columns[f"meas{index}"][rows]
    )
    f = np.logspace(np.log10(0.03), np.log10(3.0), 200)
    curves = [("identified", "value", "-"), ("previous model", "previous", "--")]
    figure, (magnitude, phase) = plt.subplots(2, 1, sharex=True, figsize=(6.4, 5.6))
    magnitude.loglog(f_measured, np.abs(measured), "o", label="measured")
    phase.semilogx(f_measured, np.degrees(np.angle(measured)), "o")
    for label, key, style in curves:
        h = model_response(hcs["parameters"], hcs["bellows_area_m2"], f, period_s, key)
        magnitude.loglog(f, np.abs(h), style, label=label)
        phase.semilogx(f, np.degrees(np.unwrap(np.angle(h))), style)
    magnitude.set_ylabel("|position / command| (mm/kPa)")
    phase.set_ylabel("phase (deg)")
    phase.set_xlabel("frequency (Hz)")
    magnitude.set_title(f"HCS {index}: R² {hcs['r_squared']:.6f}, residual RMS {hcs['residual_rms_mm']:.4f} mm")
    magnitude.legend()
    for axes in (magnitude, phase):
        axes.grid(True, which="both", alpha=0.3)
    figure.tight_layout()
    figure.savefig(out_path, dpi=100)
    plt.close(figure)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--report", required=True)
    parser.add_argument("--telemetry", required=True)
    parser.add_argument("--out-dir")
    args = parser.parse_args(argv)
    try:
        with open(args.report, encoding="utf-8") as handle:
            report = json.load(handle)
        columns = rispa_metrics.load(args.telemetry)
    except (OSError, ValueError, rispa_metrics.TelemetryError) as error:
        print(f"identification_bode: {error}", file=sys.stderr)
        return 1
    out_dir = args.out_dir or os.path.dirname(os.path.abspath(args.report))
    for hcs in report["hcs"]:
        out_path = os.path.join(out_dir, f"bode_hcs{hcs['index']}.png")
        plot(hcs, columns, out_path)
        print(f"wrote {out_path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

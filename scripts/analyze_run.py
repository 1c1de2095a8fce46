#!/usr/bin/python3
"""Summary figures and PNG plots of one rispad telemetry CSV (see firmware/rispad/README.md for the columns).

Usage: analyze_run.py TELEMETRY.csv OUT_DIR --label NAME [--from S] [--to S] [--skip-s S]
                      [--target-mm Z] [--terminal-at S] [--wall-s W] [--json FILE]

Figures are computed on the window [from, to] of the run (seconds of telemetry time):
  rmse_mm[i]       RMSE of the true (or, on hardware, measured) position against the reference, after --skip-s
  terminal_mm[i]   |position - reference| at the end of the window
  terminal_to_target_mm[i]  |position - target| at --terminal-at (default: the end of the window)
  rise_s[i]        10-90 % rise time of the position towards --target-mm (regulation windows)
  within_0p3_s[i]  first time after which the position stays within 0.3 mm of --target-mm
  control_norm     Euclidean norm of the command sequence (kPa), as the paper reports it
"""
import argparse
import json
import math
import os
import sys

import numpy as np


def load(path):
    with open(path, encoding="utf-8") as handle:
        header = handle.readline().strip().split(",")
    if "t" not in header:
        sys.exit(f"{path}: no 't' column in the header")
    text_columns = ("state", "faults", "marker")
    data = np.genfromtxt(path, delimiter=",", names=True, dtype=None, encoding="utf-8", autostrip=True)
    if data.size == 0:
        sys.exit(f"{path}: no telemetry rows")
    columns = {name: np.asarray(data[name], dtype=float) for name in data.dtype.names if name not in text_columns}
    if "faults" in data.dtype.names:
        # Fault flags are text ("" when healthy): 1 where any flag is set.
        columns["faults"] = np.array([1.0 if str(v) not in ("", "False", "0", "nan") else 0.0 for v in data["faults"]])
    states = np.asarray(data["state"]).astype(str) if "state" in data.dtype.names else None
    return columns, states


def series(columns, prefix):
    found = []
    index = 1
    while f"{prefix}{index}" in columns:
        found.append(columns[f"{prefix}{index}"])
        index += 1
    return np.array(found)


def rise_time(t, y, start, target):
    span = target - start
    if abs(span) < 1e-9:
        return float("nan")
    progress = (y - start) / span
    t10 = t[np.argmax(progress >= 0.1)] if np.any(progress >= 0.1) else float("nan")
    t90 = t[np.argmax(progress >= 0.9)] if np.any(progress >= 0.9) else float("nan")
    return float(t90 - t10)


def time_within(t, y, target, band_mm):
    outside = np.abs(y - target) > band_mm
    if not np.any(~outside):
        return float("nan")
    if not outside[-1]:
        last_outside = np.where(outside)[0]
        first_inside = last_outside[-1] + 1 if last_outside.size else 0
        return float(t[first_inside] - t[0])
    return float("nan")


def summarise(columns, states, args):
    t_all = columns["t"]
    window = (t_all >= args.start) & (t_all <= (args.end if args.end is not None else np.inf))
    t = t_all[window]
    ref = series(columns, "ref")[:, window]
    position = series(columns, "true")
    position_kind = "true"
    if position.size == 0:
        position, position_kind = series(columns, "meas"), "meas"
    position = position[:, window]
    command = series(columns, "cmd")[:, window]
    scored = t >= t[0] + args.skip_s
    error = position - ref
    summary = {
        "label": args.label,
        "window_s": [float(t[0]), float(t[-1])],
        "position_source": position_kind,
        "rmse_mm": [float(np.sqrt(np.mean(e[scored] ** 2))) for e in error],
        "terminal_mm": [float(abs(e[-1])) for e in error],
        "control_norm": float(np.linalg.norm(command)),
    }
    summary["rmse_mean_mm"] = float(np.mean(summary["rmse_mm"]))
    if args.target_mm is not None:
        at = int(np.searchsorted(t, args.terminal_at - 1e-9)) if args.terminal_at is not None else len(t) - 1
        at = min(at, len(t) - 1)
        summary["terminal_at_s"] = float(t[at])
        summary["rise_s"] = [rise_time(t, p, p[0], args.target_mm) for p in position]
        summary["within_0p3_s"] = [time_within(t, p, args.target_mm, 0.3) for p in position]
        summary["terminal_to_target_mm"] = [float(abs(p[at] - args.target_mm)) for p in position]
        if "truev1" in columns:
            summary["terminal_speed_mm_s"] = [float(abs(columns[f"truev{i + 1}"][window][at]))
                                              for i in range(len(position))]
    if "latency_us" in columns and "exec_us" in columns and len(t_all) > 1:
        period_us = float(np.median(np.diff(t_all))) * 1e6
        busy_us = columns["latency_us"][window] + columns["exec_us"][window]
        summary["overruns"] = int(np.count_nonzero(busy_us > period_us))
    if "missed" in columns:
        summary["missed_periods"] = int(np.nansum(columns["missed"][window]))
    if "faults" in columns:
        summary["faults"] = int(np.count_nonzero(columns["faults"][window]))
    if states is not None:
        summary["final_state"] = str(states[window][-1])
    if args.wall_s:
        summary["faster_than_real_time"] = float(t_all[-1] / args.wall_s)
    return summary, t, ref, position, command


def plot(out_dir, label, t, ref, position, command, columns):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    count = ref.shape[0]
    fig, axes = plt.subplots(count, 1, figsize=(10, 1.6 * count + 1), sharex=True, squeeze=False)
    for i in range(count):
        ax = axes[i][0]
        ax.plot(t, ref[i], "k--", lw=1, label="reference")
        ax.plot(t, position[i], lw=1.2, label="position")
        ax.set_ylabel(f"HCS {i + 1}\nr (mm)")
        ax.grid(alpha=0.3)
    axes[0][0].legend(loc="upper right", fontsize=8)
    axes[-1][0].set_xlabel("t (s)")
    fig.suptitle(f"{label}: reference and position")
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, f"{label}_position.png"), dpi=110)
    plt.close(fig)

    fig, axes = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    for i in range(count):
        axes[0].plot(t, command[i], lw=1, label=f"cmd {i + 1}")
        axes[1].plot(t, position[i] - ref[i], lw=1, label=f"HCS {i + 1}")
    axes[0].set_ylabel("pressure command (kPa)")
    axes[1].set_ylabel("tracking error (mm)")
    axes[1].set_xlabel("t (s)")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(loc="upper right", fontsize=7, ncol=count)
    fig.suptitle(f"{label}: commands and tracking error")
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, f"{label}_commands_error.png"), dpi=110)
    plt.close(fig)

    # The ring seen from above: the inner surface of each sector moves inwards by r.
    inner_radius_mm, outer_radius_mm = 26.0, 41.0
    snapshots = np.linspace(0, len(t) - 1, 6).astype(int)
    fig, axes = plt.subplots(1, len(snapshots), figsize=(3 * len(snapshots), 3.3))
    sector = 2 * math.pi / count
    for ax, k in zip(axes, snapshots):
        for i in range(count):
            angles = np.linspace(i * sector + 0.03, (i + 1) * sector - 0.03, 20)
            inner = inner_radius_mm - position[i, k]
            xs = np.concatenate([inner * np.cos(angles), outer_radius_mm * np.cos(angles[::-1])])
            ys = np.concatenate([inner * np.sin(angles), outer_radius_mm * np.sin(angles[::-1])])
            ax.fill(xs, ys, alpha=0.6)
            ref_inner = inner_radius_mm - ref[i, k]
            ax.plot(ref_inner * np.cos(angles), ref_inner * np.sin(angles), "k--", lw=0.8)
        ax.set_aspect("equal")
        ax.set_xlim(-45, 45)
        ax.set_ylim(-45, 45)
        ax.set_title(f"t = {t[k]:.1f} s", fontsize=9)
        ax.axis("off")
    fig.suptitle(f"{label}: ring contraction seen from above (dashed: reference)")
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, f"{label}_ring.png"), dpi=110)
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("telemetry")
    parser.add_argument("out_dir")
    parser.add_argument("--label", required=True)
    parser.add_argument("--from", dest="start", type=float, default=0.0)
    parser.add_argument("--to", dest="end", type=float, default=None)
    parser.add_argument("--skip-s", type=float, default=0.0)
    parser.add_argument("--target-mm", type=float, default=None)
    parser.add_argument("--terminal-at", type=float, default=None)
    parser.add_argument("--wall-s", type=float, default=None)
    parser.add_argument("--json", default=None)
    parser.add_argument("--no-plots", action="store_true")
    args = parser.parse_args()

    columns, states = load(args.telemetry)
    summary, t, ref, position, command = summarise(columns, states, args)
    if not args.no_plots:
        plot(args.out_dir, args.label, t, ref, position, command, columns)
    text = json.dumps(summary, indent=2)
    if args.json:
        with open(args.json, "w", encoding="utf-8") as handle:
            handle.write(text + "\n")
    print(text)


if __name__ == "__main__":
    main()

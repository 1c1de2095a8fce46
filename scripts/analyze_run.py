#!/usr/bin/python3
"""Summary figures and PNG plots of one rispad telemetry CSV (see firmware/rispad/README.md for the columns).

Usage: analyze_run.py TELEMETRY.csv OUT_DIR --label NAME [--from S] [--to S] [--skip-s S]
                      [--target-mm Z] [--terminal-at S] [--wall-s W] [--json FILE]

Figures are computed on the window [from, to] of the run (seconds of telemetry time), as defined in
rispa_metrics.py (RMSE and maximum error after --skip-s, control norm, rise time and time within 0.3 mm of
--target-mm, the error to the target at --terminal-at).
"""
import argparse
import json
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import rispa_metrics  # noqa: E402


def shade_phases(ax, phases, names):
    """Protocol phases as alternating shaded spans, named at the top when `names`."""
    for k, (name, start, end) in enumerate(phases):
        ax.axvspan(start, end, color=f"C{k % 10}", alpha=0.08, lw=0)
        if names:
            ax.text((start + end) / 2, 1.02, name, transform=ax.get_xaxis_transform(), ha="center", va="bottom",
                    fontsize=8)


def plot(out_dir, label, t, ref, position, command, columns, phases=()):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    count = ref.shape[0]
    # The requested reference is drawn where it is not what the controller tracks (a regulation in T).
    requested = rispa_metrics.requested_series(columns, np.isin(columns["t"], t))
    fig, axes = plt.subplots(count, 1, figsize=(10, 1.6 * count + 1), sharex=True, squeeze=False)
    for i in range(count):
        ax = axes[i][0]
        ax.plot(t, ref[i], "k--", lw=1, label="reference (tracked)")
        if not np.allclose(requested[i], ref[i]):
            ax.plot(t, requested[i], ":", color="grey", lw=1, label="requested")
        ax.plot(t, position[i], lw=1.2, label="position")
        ax.set_ylabel(f"HCS {i + 1}\nr (mm)")
        ax.grid(alpha=0.3)
        shade_phases(ax, phases, names=i == 0)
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
    for k, ax in enumerate(axes):
        ax.grid(alpha=0.3)
        ax.legend(loc="upper right", fontsize=7, ncol=count)
        shade_phases(ax, phases, names=k == 0)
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

    try:
        columns = rispa_metrics.load(args.telemetry)
        summary, t, ref, position, command = rispa_metrics.summarise(
            columns, args.label, start=args.start, end=args.end, skip_s=args.skip_s, target_mm=args.target_mm,
            terminal_at=args.terminal_at, wall_s=args.wall_s)
    except rispa_metrics.TelemetryError as error:
        sys.exit(f"analyze_run: {error}")
    if not args.no_plots:
        plot(args.out_dir, args.label, t, ref, position, command, columns)
    text = json.dumps(summary, indent=2)
    if args.json:
        with open(args.json, "w", encoding="utf-8") as handle:
            handle.write(text + "\n")
    print(text)


if __name__ == "__main__":
    main()

"""The figures of a rispad telemetry CSV, defined once (run-sim, bench, analyze_run and readme_results use them).

Definitions, over a window [start, end] of telemetry time t, for each HCS i (ref_i: the `ref` columns, the
reference the controller tracks; the program's requested reference, where it differs, is `ref_requested`):
  rmse_mm[i]           sqrt(mean((position_i - ref_i)^2)) over the window's rows with t >= start + skip_s;
                       position is the plant's true position (`true` columns, simulation) or else the measured one
  max_error_mm[i]      max |position_i - ref_i| over the same rows
  terminal_mm[i]       |position_i - ref_i| on the window's last row
  control_norm_kpa[i]  sqrt(sum over the window's rows of cmd_i^2), kPa: the Euclidean norm of HCS i's command
                       sequence, as the paper reports it for one bellows (Fig. 10B)
  control_norm         the mean of control_norm_kpa over the HCS (for one HCS, the paper's figure); the C++
                       closed-loop harness (control/src/closed_loop.cpp, ClosedLoopMetrics) uses the same two
  command_variation_kpa[i]  sum |cmd_i[k] - cmd_i[k-1]| over the scored rows (total variation of the command, kPa;
                       ClosedLoopMetrics::command_variation_kpa is the same)
  rise_s[i]            10-90 % rise time of the position from its first value towards target_mm
  within_0p3_s[i]      time from the window's start after which the position stays within 0.3 mm of target_mm
  overruns             rows whose latency_us + exec_us exceeds the period (the median step of t)
The pins: tests/python/test_rispa_metrics.py and tests/firmware/daemon/test_metrics_fixture.cpp compute these
on tests/data/telemetry_regulation.csv and compare with tests/data/telemetry_regulation.metrics.json.
"""
import csv
import io
import os
import subprocess

import numpy as np

TEXT_COLUMNS = ("state", "faults", "phase", "marker", "can_state")


class TelemetryError(Exception):
    """A telemetry file that cannot be read: names the file and what is wrong."""


def _open_text(path):
    if not path.endswith(".zst"):
        return open(path, encoding="utf-8", newline="")
    result = subprocess.run(["zstd", "-q", "-d", "-c", path], capture_output=True, check=False)
    if result.returncode != 0:
        raise TelemetryError(f"{path}: zstd cannot decompress it (exit {result.returncode})")
    return io.StringIO(result.stdout.decode("utf-8"), newline="")


def header(path):
    """The self-describing header's `# key = value` entries of a telemetry file (TOML strings unquoted)."""
    entries = {}
    with _open_text(path) as handle:
        for line in handle:
            if not line.startswith("#"):
                break
            key, equals, value = line[1:].strip().partition(" = ")
            if equals:
                entries[key] = value[1:-1] if value.startswith('"') and value.endswith('"') else value
    return entries


def last_row(path):
    """The last complete row of a telemetry file being written (None before the first)."""
    try:
        with open(path, "rb") as handle:
            handle.seek(0, os.SEEK_END)
            handle.seek(max(0, handle.tell() - 4096))
            lines = handle.read().decode("utf-8", "replace").split("\n")[:-1]  # the part after the last \n
    except OSError:
        return None
    rows = [line for line in lines[1:] if line and not line.startswith("#") and not line.startswith("t,")]
    return next(csv.reader([rows[-1]])) if rows else None


def phase_spans(columns):
    """The protocol phases in the rows: (phase number, first t, last t) per run of one nonzero `phase` value."""
    spans = []
    for t, phase in zip(columns["t"], columns["phase"]):
        number = int(phase)
        if number == 0:
            continue
        if spans and spans[-1][0] == number:
            spans[-1][2] = float(t)
        else:
            spans.append([number, float(t), float(t)])
    return [tuple(span) for span in spans]


def load(path):
    """Columns of a telemetry CSV as float arrays (text columns: `state` as strings, `faults` as 0/1).

    Lines starting with '#' (a self-describing header) are skipped. A `.zst` file ([telemetry] compress = "zstd")
    is read through the zstd CLI.
    """
    with _open_text(path) as handle:
        records = list(csv.reader(line for line in handle if not line.startswith("#")))
    if not records:
        raise TelemetryError(f"{path}: no header line")
    header, rows = records[0], [row for row in records[1:] if row]
    if "t" not in header:
        raise TelemetryError(f"{path}: no 't' column in the header")
    if not rows:
        raise TelemetryError(f"{path}: no telemetry rows")
    for number, row in enumerate(rows, start=1):
        if len(row) != len(header):
            raise TelemetryError(f"{path}: data row {number} has {len(row)} fields, the header {len(header)}")
    columns = {}
    for index, name in enumerate(header):
        values = [row[index] for row in rows]
        if name == "faults":
            columns[name] = np.array([0.0 if v.strip() in ("", "0") else 1.0 for v in values])
        elif name in TEXT_COLUMNS:
            columns[name] = np.array(values, dtype=str)
        else:
            try:
                columns[name] = np.array([float(v) for v in values])
            except ValueError as error:
                raise TelemetryError(f"{path}: column '{name}': {error}") from None
    return columns


def requested_series(columns, window):
    """The program's requested reference (HCS x rows) in the window; the tracked `ref` for an older file."""
    requested = series(columns, "ref_requested")
    return (requested if requested.size else series(columns, "ref"))[:, window]


def series(columns, prefix):
    """The per-HCS columns prefix1, prefix2, ... as one array (HCS x rows)."""
    found = []
    while f"{prefix}{len(found) + 1}" in columns:
        found.append(columns[f"{prefix}{len(found) + 1}"])
    return np.array(found)


def rmse(error):
    return float(np.sqrt(np.mean(error ** 2))) if error.size else float("nan")


def control_norm_kpa(command):
    """Per HCS: the Euclidean norm of its command sequence (kPa)."""
    return [float(np.linalg.norm(c)) for c in command]


def rise_time(t, y, start, target):
    span = target - start
    if abs(span) < 1e-9:
        return float("nan")
    progress = (y - start) / span
    if not np.any(progress >= 0.1) or not np.any(progress >= 0.9):
        return float("nan")
    return float(t[np.argmax(progress >= 0.9)] - t[np.argmax(progress >= 0.1)])


def time_within(t, y, target, band_mm):
    outside = np.abs(y - target) > band_mm
    if outside[-1]:
        return float("nan")
    last_outside = np.where(outside)[0]
    first_inside = last_outside[-1] + 1 if last_outside.size else 0
    return float(t[first_inside] - t[0])


def summarise(columns, label, start=0.0, end=None, skip_s=0.0, target_mm=None, terminal_at=None, wall_s=None):
    """The figures of the module docstring for one window; also returns its t, ref, position and command."""
    t_all = columns["t"]
    window = (t_all >= start) & (t_all <= (end if end is not None else np.inf))
    if not np.any(window):
        raise TelemetryError(f"window [{start}, {end}] s of '{label}' holds no telemetry rows")
    t = t_all[window]
    ref = series(columns, "ref")[:, window]
    position = series(columns, "true")
    position_kind = "true"
    if position.size == 0:
        position, position_kind = series(columns, "meas"), "meas"
    position = position[:, window]
    command = series(columns, "cmd")[:, window]
    scored = t >= t[0] + skip_s
    error = position - ref
    norms = control_norm_kpa(command)
    summary = {
        "label": label,
        "window_s": [float(t[0]), float(t[-1])],
        "position_source": position_kind,
        "rmse_mm": [rmse(e[scored]) for e in error],
        "max_error_mm": [float(np.max(np.abs(e[scored]))) if np.any(scored) else float("nan") for e in error],
        "terminal_mm": [float(abs(e[-1])) for e in error],
        "control_norm_kpa": norms,
        "command_variation_kpa": [float(np.sum(np.abs(np.diff(c[scored])))) for c in command],
        "control_norm": float(np.mean(norms)),
    }
    summary["rmse_mean_mm"] = float(np.mean(summary["rmse_mm"]))
    if target_mm is not None:
        at = int(np.searchsorted(t, terminal_at - 1e-9)) if terminal_at is not None else len(t) - 1
        at = min(at, len(t) - 1)
        summary["terminal_at_s"] = float(t[at])
        summary["rise_s"] = [rise_time(t, p, p[0], target_mm) for p in position]
        summary["within_0p3_s"] = [time_within(t, p, target_mm, 0.3) for p in position]
        summary["terminal_to_target_mm"] = [float(abs(p[at] - target_mm)) for p in position]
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
    if "state" in columns:
        summary["final_state"] = str(columns["state"][window][-1])
    if wall_s:
        summary["faster_than_real_time"] = float(t_all[-1] / wall_s)
    return summary, t, ref, position, command

#!/usr/bin/python3
"""Robustness table: the 15 mm travelling wave at 0.05 / 0.5 / 1 Hz on rigs whose stiffness, damping and mass are
each 20 % off the model (the 8 corners of the cube and its centre), rispad's RMSE next to the best RMSE any
input sequence could reach on that rig.

rispad runs in virtual time against the simulated plant of the base configuration, its [plant] scales replaced by
the rig's. Its RMSE is the mean over the HCS of true - ref (rispa_metrics) after the first period.

The optimum, per rig and frequency: the r-subsystem of the rig, m r'' + c r' + k r = A_b p (its parameters from
the configuration's [model] times the rig's scales; the lateral angle acts on r only through I'(r) theta'^2 / 2,
below 1e-6 of k r here), behind the regulator's first-order lag (`[plant] regulator_time_constant_s`), sampled
with the loop's zero-order hold (`[loop] period_ms`: a command written at row k acts from row k to row k + 1, as
rispad writes it), limited to [0, p_max] (`[limits] p_max_kpa`). Exact discretisation (matrix exponential). In
the periodic steady state the positions of one period are r = G u with G circulant (the sampled impulse response
folded onto the period), and the optimum is
    min over u in [0, p_max]^P of sum over the period of (G u - ref)^2,
a convex bounded linear least-squares problem over the whole (periodic) input sequence, for the last period of
the telemetry's own `ref` samples. Every HCS of a rig has the same problem (the wave's phase shifts are whole
samples at these frequencies, and G is shift-invariant), so it is solved once. Solved exactly (see
bounded_optimum) and certified: for a convex f over a box, f* >= f(u) + min over the box of grad f(u) . (v - u)
(the Frank-Wolfe bound); the script fails when that bound and f(u) differ by more than 1 % of the RMSE. The
optimum is the infimum of the time-averaged error of any input sequence on that rig (a finite run's optimum
differs from it by the start-up, O(1/periods)); it knows the rig exactly and sees no sensor noise or DAC steps:
no controller can beat it. rispad's RMSE is taken after the first period, over 1 (0.05 Hz), 4 (0.5 Hz) and 9
(1 Hz) periods.

Usage (through run_sim.py): scripts/run-sim robustness [--config FILE] [--results DIR]
"""
import json
import os
import subprocess
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import rispa_metrics  # noqa: E402

FREQUENCIES_HZ = (0.05, 0.5, 1.0)
PERIODS = {0.05: 2, 0.5: 5, 1.0: 10}  # periods run; the first is not scored
SCALES = (0.8, 1.2)
# The model's r-subsystem defaults (model/README.md, model/include/rispa/model/hcs_parameters.hpp).
MODEL_DEFAULTS = {"mass_kg": 0.025, "stiffness_n_per_m": 300.0, "damping_n_s_per_m": 150.0,
                  "bellows_area_m2": 1.2e-4}
PLANT_KEYS = ("stiffness_n_per_m_scale", "damping_n_s_per_m_scale", "mass_kg_scale")
ACCEPT_RATIO_AT_0P5_HZ = 1.3


def rigs():
    """(stiffness, damping, mass) scales: the centre, then the 8 corners."""
    corners = [(k, c, m) for k in SCALES for c in SCALES for m in SCALES]
    return [(1.0, 1.0, 1.0)] + corners


def read_config(path):
    import tomllib

    with open(path, "rb") as handle:
        return tomllib.load(handle)


def rig_parameters(config, scales):
    model = config.get("model", {})
    for key in ("hcs",):
        if key in model:
            sys.exit(f"robustness: {key} overrides in [model] are not supported (one parameter set for every HCS)")
    p = {key: float(model.get(key, value)) for key, value in MODEL_DEFAULTS.items()}
    p["stiffness_n_per_m"] *= scales[0]
    p["damping_n_s_per_m"] *= scales[1]
    p["mass_kg"] *= scales[2]
    return p


def write_rig_config(base_path, scales, path):
    with open(base_path, encoding="utf-8") as handle:
        lines = handle.read().splitlines()
    found = set()
    for n, line in enumerate(lines):
        key = line.split("=")[0].strip()
        if key in PLANT_KEYS:
            lines[n] = f"{key} = {scales[PLANT_KEYS.index(key)]}"
            found.add(key)
    if found != set(PLANT_KEYS):
        sys.exit(f"robustness: {base_path}: [plant] needs the lines {', '.join(sorted(set(PLANT_KEYS) - found))}")
    with open(path, "w", encoding="utf-8") as handle:
        handle.write("\n".join(lines) + "\n")


def impulse_response(p, lag_s, period_s, samples):
    """h[j]: the position (mm) j + 1 rows after one row of 1 kPa, for the rig behind the lag, zero-order hold."""
    from scipy.linalg import expm

    m, c, k, area = p["mass_kg"], p["damping_n_s_per_m"], p["stiffness_n_per_m"], p["bellows_area_m2"]
    # x = [r (m), r' (m/s), p (Pa)], input u (kPa).
    a = np.array([[0.0, 1.0, 0.0], [-k / m, -c / m, area / m], [0.0, 0.0, -1.0 / lag_s]])
    b = np.array([0.0, 0.0, 1e3 / lag_s])
    augmented = np.zeros((4, 4))
    augmented[:3, :3], augmented[:3, 3] = a * period_s, b * period_s
    e = expm(augmented)
    ad, bd = e[:3, :3], e[:3, 3]
    h = np.empty(samples)
    x = bd.copy()
    for j in range(samples):
        h[j] = x[0] * 1e3
        x = ad @ x
    return h


def circulant_response(p, lag_s, period_s, samples):
    """G (samples x samples): the periodic steady state's positions (mm) from one period of commands (kPa).

    The position at row k from the command at row j, (k - j) mod samples rows earlier plus any number of periods
    (the impulse response folded onto one period, until it has decayed below 1e-12 mm/kPa)."""
    decay_s = 40.0 * p["damping_n_s_per_m"] / p["stiffness_n_per_m"] + 40.0 * lag_s  # 40 slow time constants
    periods = int(np.ceil(decay_s / (samples * period_s))) + 1
    h = impulse_response(p, lag_s, period_s, periods * samples)
    kernel = np.zeros(samples)
    for delay in range(1, periods * samples + 1):  # a command acts from the next row on
        kernel[delay % samples] += h[delay - 1]
    rows = np.arange(samples)
    return kernel[(rows[:, None] - rows[None, :]) % samples]


def bounded_optimum(g, z, p_max_kpa):
    """min |G u - z|^2 over 0 <= u <= p_max: (f(u), the certified lower bound of f*), f = 0.5 |G u - z|^2.

    Exact methods, the fastest that applies: the unconstrained least-squares solution when it is within the limits;
    else the non-negative least-squares solution (Lawson-Hanson, scipy's nnls) when it stays below p_max (only
    the lower limit acts: a slow wave's troughs); else the bounded-variable least squares of scipy's lsq_linear
    ('bvls', an active-set method that ends at the optimum)."""
    from scipy.optimize import lsq_linear, nnls

    u = np.linalg.solve(g.T @ g, g.T @ z)
    if np.min(u) < 0.0 or np.max(u) > p_max_kpa:
        u = nnls(g, z, maxiter=50 * g.shape[1])[0]
    if np.max(u) > p_max_kpa:
        u = lsq_linear(g, z, bounds=(0.0, p_max_kpa), method="bvls", tol=1e-12).x
    residual = g @ u - z
    value, grad = 0.5 * residual @ residual, g.T @ residual
    # Convex f over a box: f* >= f(u) + min over the box of grad . (v - u) (the Frank-Wolfe bound).
    corner = np.where(grad > 0.0, 0.0, p_max_kpa)
    return value, max(value + grad @ (corner - u), 0.0)


def optimum_rmse(columns, frequency_hz, p, lag_s, period_s, p_max_kpa):
    """(RMSE of the optimum, its certified lower bound) in the periodic steady state, for the wave's last period."""
    samples = int(round(1.0 / (frequency_hz * period_s)))
    if abs(samples * frequency_hz * period_s - 1.0) > 1e-9:
        sys.exit(f"robustness: {frequency_hz:g} Hz is not a whole number of {period_s * 1e3:g} ms periods")
    z = rispa_metrics.series(columns, "ref")[0][-samples:]
    value, lower = bounded_optimum(circulant_response(p, lag_s, period_s, samples), z, p_max_kpa)
    return np.sqrt(2.0 * value / samples), np.sqrt(2.0 * lower / samples)


def run(args):
    config = read_config(args.config)
    period_s = float(config.get("loop", {}).get("period_ms", 20.0)) * 1e-3
    lag_s = float(config.get("plant", {}).get("regulator_time_constant_s", 0.05))
    p_max = config["limits"]["p_max_kpa"]
    p_max_kpa = float(min(p_max) if isinstance(p_max, list) else p_max)
    out_dir = os.path.join(args.results, "robustness")
    os.makedirs(out_dir, exist_ok=True)
    print("run-sim: scenario 'robustness': the 15 mm travelling wave at 0.05 / 0.5 / 1 Hz on rigs 20 % off the "
          "model, against the bounded least-squares optimum of each rig")
    rows = []
    for scales in rigs():
        name = "rig_k{:g}_c{:g}_m{:g}".format(*scales).replace(".", "p")
        rig_config = os.path.join(out_dir, f"{name}.toml")
        write_rig_config(args.config, scales, rig_config)
        parameters = rig_parameters(config, scales)
        for frequency in FREQUENCIES_HZ:
            program = {"type": "peristalsis", "amplitude_mm": 15.0, "pattern": "travelling",
                       "frequency_hz": frequency}
            duration_s = PERIODS[frequency] / frequency + 0.2
            telemetry = os.path.join(out_dir, f"{name}_{frequency:g}Hz.csv".replace(".", "p", 1))
            command = [args.rispad, "--config", rig_config, "--virtual-time", "--duration", f"{duration_s:g}",
                       "--telemetry", telemetry, "--socket", os.path.join(out_dir, "rispad.sock"),
                       "--program", json.dumps(program)]
            started = time.monotonic()
            done = subprocess.run(command, capture_output=True, text=True, check=False)
            if done.returncode != 0:
                sys.stderr.write(done.stderr)
                sys.exit(f"robustness: rispad exited with {done.returncode} on {name} at {frequency:g} Hz")
            columns = rispa_metrics.load(telemetry)
            start_s = float(columns["t"][np.nonzero(columns["state"] == "running")[0][0]])
            summary, *_ = rispa_metrics.summarise(columns, name, start=start_s, skip_s=1.0 / frequency)
            best, bound = (float(x) for x in optimum_rmse(columns, frequency, parameters, lag_s, period_s, p_max_kpa))
            if best - bound > 0.01 * max(best, 1e-3):
                sys.exit(f"robustness: {name} at {frequency:g} Hz: the optimum is not certified "
                         f"({bound:.4f} .. {best:.4f} mm)")
            rows.append({"rig": scales, "frequency_hz": frequency, "rmse_mm": summary["rmse_mean_mm"],
                         "optimum_rmse_mm": best, "optimum_lower_bound_mm": bound,
                         "ratio": summary["rmse_mean_mm"] / best if best > 0 else float("inf"),
                         "wall_s": time.monotonic() - started})
            print(f"  k {scales[0]:g} c {scales[1]:g} m {scales[2]:g}, {frequency:g} Hz: RMSE "
                  f"{summary['rmse_mean_mm']:.3f} mm, optimum {best:.3f} mm", flush=True)
    table = format_table(rows)
    print(table)
    with open(os.path.join(out_dir, "summary.md"), "w", encoding="utf-8") as handle:
        handle.write(table + "\n")
    with open(os.path.join(out_dir, "summary.json"), "w", encoding="utf-8") as handle:
        json.dump({"scenario": "robustness", "rows": rows}, handle, indent=2)
    worst = max((r for r in rows if r["frequency_hz"] == 0.5), key=lambda r: r["ratio"])
    if worst["ratio"] > ACCEPT_RATIO_AT_0P5_HZ:
        print(f"robustness: the worst ratio at 0.5 Hz, {worst['ratio']:.2f}, is above {ACCEPT_RATIO_AT_0P5_HZ}")
    print(f"run-sim: results in {out_dir}/ (CSV, summary.md, summary.json)")


def format_table(rows):
    lines = ["| stiffness, damping, mass (x model) | " + " | ".join(
        f"{f:g} Hz RMSE / optimum (mm), ratio" for f in FREQUENCIES_HZ) + " |",
             "|---|" + "---|" * len(FREQUENCIES_HZ)]
    for scales in rigs():
        cells = []
        for frequency in FREQUENCIES_HZ:
            r = next(r for r in rows if tuple(r["rig"]) == scales and r["frequency_hz"] == frequency)
            cells.append(f"{r['rmse_mm']:.3f} / {r['optimum_rmse_mm']:.3f}, {r['ratio']:.2f}")
        lines.append("| {:g}, {:g}, {:g} | ".format(*scales) + " | ".join(cells) + " |")
    summary = []
    for frequency in FREQUENCIES_HZ:
        worst = max((r for r in rows if r["frequency_hz"] == frequency), key=lambda r: r["ratio"])
        summary.append(f"{frequency:g} Hz {worst['ratio']:.2f} (rig {worst['rig'][0]:g}, {worst['rig'][1]:g}, "
                       f"{worst['rig'][2]:g})")
    lines += ["", "Worst ratio: " + "; ".join(summary) + "."]
    return "\n".join(lines)

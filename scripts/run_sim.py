#!/usr/bin/python3
"""Runs rispad against the simulated plant (mock drivers, plant 10 % off the model) for one scenario,
then writes telemetry CSVs, PNG plots and a summary table into the results folder.

Called by scripts/run-sim, which builds rispad first. See scripts/run-sim --help for the scenarios.
"""
import argparse
import json
import os
import subprocess
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import analyze_run  # noqa: E402
import rispa_metrics  # noqa: E402
import robustness  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TRAVELLING_15MM = {"type": "peristalsis", "amplitude_mm": 15.0, "pattern": "travelling"}
REGULATION_15MM = {"type": "regulation", "target_mm": [15.0]}
ARM_AT = 0.2  # the self-test ends and the program starts here (s)
END_ROW_S = 0.02  # one period more than a window: the run's last row (vented, idle) stays out of it


def peristalsis(frequency_hz):
    return dict(TRAVELLING_15MM, frequency_hz=frequency_hz)


def regulation(time_s, shape="finite_time"):
    return dict(REGULATION_15MM, time_s=time_s, shape=shape)


RATE_WEIGHTS = (0.0, 0.1, 0.2, 0.3, 0.5, 0.7, 1.0, 3.0)  # [controller] r_rate, 1/kPa^2
FH_VS_SDRE_TIMES_S = (1.0, 1.5)  # both shorter than the conventional law's 2.1 s: the FH law arrives by T


# Each run: name, program(s), duration, optional controller mode, and the windows to score.
# A window: label, from/to (s of telemetry time), skip_s (a first period not scored), target_mm.
SCENARIOS = {
    "default": {
        "about": "one protocol in one rispad run (config/protocols/healthy_then_pathological.toml): healthy "
                 "3 cpm peristalsis, gastroparesis, a regulation to 15 mm in 3 s, rest; one row per phase",
        "runs": [{"name": "default", "protocol": os.path.join(ROOT, "config", "protocols",
                                                              "healthy_then_pathological.toml"),
                  "duration_s": 170.0, "windows": "phases"}],
    },
    "dumping": {"about": "dumping syndrome preset (accelerated motility)",
                "runs": [{"name": "dumping", "programs": [{"type": "preset", "name": "dumping"}],
                          "duration_s": 30.0, "windows": [{"label": "dumping", "from": ARM_AT, "skip_s": 2.0}]}]},
    "gastroparesis": {"about": "gastroparesis preset (delayed and weaker)",
                      "runs": [{"name": "gastroparesis", "programs": [{"type": "preset", "name": "gastroparesis"}],
                                "duration_s": 120.0,
                                "windows": [{"label": "gastroparesis", "from": ARM_AT, "skip_s": 60.0}]}]},
    "dyspepsia": {"about": "functional dyspepsia preset (irregular timing and depth, seeded)",
                  "runs": [{"name": "dyspepsia", "programs": [{"type": "preset", "name": "dyspepsia"}],
                            "duration_s": 120.0,
                            "windows": [{"label": "dyspepsia", "from": ARM_AT, "skip_s": 20.0}]}]},
    "regulation": {
        "about": "contractive regulation 0 -> 15 mm in a prescribed time T = 1.5, 3 and 6 s (there by T), "
                 "and paced over T = 3 and 6 s (the contraction takes T)",
        "runs": [{"name": f"regulation_T{t:g}s", "programs": [regulation(t)], "duration_s": ARM_AT + t + 2.0,
                  "windows": [{"label": f"regulation T={t:g} s", "from": ARM_AT, "to": ARM_AT + t,
                               "target_mm": 15.0, "terminal_at": ARM_AT + t}]} for t in (1.5, 3.0, 6.0)]
        + [{"name": f"paced_T{t:g}s", "programs": [regulation(t, "paced")], "duration_s": ARM_AT + t + 2.0,
            "windows": [{"label": f"paced T={t:g} s", "from": ARM_AT, "to": ARM_AT + t,
                         "target_mm": 15.0, "terminal_at": ARM_AT + t}]} for t in (3.0, 6.0)],
    },
    "frequencies": {
        "about": "the paper's Fig. 7: a 15 mm travelling wave at 0.05, 0.5 and 1 Hz over 100 s",
        "runs": [{"name": f"peristalsis_{f:g}Hz", "programs": [peristalsis(f)], "duration_s": 100.0 + ARM_AT,
                  "windows": [{"label": f"peristalsis {f:g} Hz", "from": ARM_AT, "skip_s": 1.0 / f}]}
                 for f in (0.05, 0.5, 1.0)],
    },
    "fh-vs-sdre": {
        "about": "the paper's Fig. 10: regulation 0 -> 15 mm, FH-SDRE (T = 1 s) against conventional SDRE, same Q and R "
                 "(config/fh_vs_sdre.toml); then T = 1.5 s: the FH law arrives by T, whatever T",
        "config": "fh_vs_sdre.toml",
        "runs": [{"name": f"regulation_{mode}_T{t:g}s", "programs": [regulation(t)],
                  "set": [f"controller.mode={mode}"], "duration_s": ARM_AT + 4.0 + END_ROW_S,
                  "windows": [{"label": f"{mode} T={t:g} s", "from": ARM_AT, "to": ARM_AT + 4.0, "target_mm": 15.0,
                               "terminal_at": ARM_AT + t}]}
                 for t in FH_VS_SDRE_TIMES_S for mode in ("fh_sdre", "sdre")],
        "gains": {"target_mm": 15.0, "times_s": FH_VS_SDRE_TIMES_S},
    },
    "rate-weight": {
        "about": "the command-rate weight's trade-off: 0.5 Hz travelling wave on sim.toml's rig, 6 periods, "
                 "RMSE against the command's variation for several [controller] r_rate",
        "runs": [{"name": f"rate_{weight:g}", "programs": [peristalsis(0.5)], "duration_s": ARM_AT + 12.0 + END_ROW_S,
                  # the controller's own commands: the output shaper's rate limit opened to the full swing
                  "set": [f"controller.r_rate={weight:g}", "limits.rate_limit_kpa_per_s=2500"],
                  "windows": [{"label": f"r_rate={weight:g}", "from": ARM_AT, "to": ARM_AT + 12.0, "skip_s": 2.0}]}
                 for weight in RATE_WEIGHTS],
        "tradeoff": {"period_s": 2.0, "weights": RATE_WEIGHTS},
    },
}


def run_rispad(args, config, run, out_dir):
    telemetry = os.path.join(out_dir, f"{run['name']}.csv")
    command = [args.rispad, "--config", config, "--duration", str(run["duration_s"]), "--telemetry", telemetry,
               "--socket", os.path.join(out_dir, "rispad.sock")]
    for assignment in run.get("set", []):
        command += ["--set", assignment]
    for program in run.get("programs", []):
        command += ["--program", json.dumps(program)]
    if "protocol" in run:
        command += ["--protocol", run["protocol"]]
    if not args.real_time:
        command.append("--virtual-time")
    log_path = os.path.join(out_dir, f"{run['name']}.log")
    print(f"run-sim: {run['name']}: {run['duration_s']:g} s {'real' if args.real_time else 'virtual'} time ...",
          flush=True)
    start = time.monotonic()
    with open(log_path, "w", encoding="utf-8") as log:
        process = subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT)
        shown = False
        while process.poll() is None:
            time.sleep(0.5)
            shown = show_progress(telemetry, run["duration_s"], time.monotonic() - start) or shown
    wall_s = time.monotonic() - start
    if shown:
        print()
    if process.returncode != 0:
        with open(log_path, encoding="utf-8") as log:
            sys.stderr.write(log.read())
        sys.exit(f"run-sim: rispad exited with {process.returncode} in run {run['name']} (log: {log_path})")
    return telemetry, wall_s


def show_progress(telemetry, duration_s, wall_s):
    """One progress line, rewritten in place: simulated time, protocol phase, speed. False before any row."""
    row = rispa_metrics.last_row(telemetry)
    if row is None or wall_s <= 0:
        return False
    t_s, phase = float(row[0]), row[-2]
    if phase != "0":
        phase = rispa_metrics.header(telemetry).get(f"protocol.phase{phase}.name", phase)
    else:
        phase = "-"
    print(f"\r  t = {t_s:7.1f} / {duration_s:g} s   phase {phase:<16.16}   {t_s / wall_s:6.1f} x real time ",
          end="", flush=True)
    return True


def phase_windows(telemetry, columns):
    """One window per protocol phase in the rows, named and scored as the header says its program is."""
    entries = rispa_metrics.header(telemetry)
    windows = []
    for number, start, end in rispa_metrics.phase_spans(columns):
        prefix = f"protocol.phase{number}."
        window = {"label": f"{number} {entries.get(prefix + 'name', '?')}", "from": start, "to": end}
        if entries.get(prefix + "program.type") == "regulation":
            window["target_mm"] = float(entries[prefix + "program.target_mm1"])
            window["terminal_at"] = start + float(entries[prefix + "program.time_s"])
        windows.append(window)
    return windows


def plot_protocol_run(telemetry, out_dir, name, columns, windows):
    """The whole run in one set of plots, each phase shaded and named."""
    _, t, ref, position, command = rispa_metrics.summarise(columns, name)
    analyze_run.plot(out_dir, name, t, ref, position, command, columns,
                     phases=[(w["label"], w["from"], w["to"]) for w in windows])


def score(telemetry, out_dir, window, wall_s, plots):
    columns = rispa_metrics.load(telemetry)
    label = window["label"].replace(" ", "_").replace("=", "").replace(".", "p")
    summary, t, ref, position, command = rispa_metrics.summarise(
        columns, label, start=window["from"], end=window.get("to"), skip_s=window.get("skip_s", 0.0),
        target_mm=window.get("target_mm"), terminal_at=window.get("terminal_at"), wall_s=wall_s)
    if plots:
        analyze_run.plot(out_dir, label, t, ref, position, command, columns)
    summary["label"] = window["label"]
    return summary


def fmt(values, digits=3):
    if isinstance(values, list):
        return " ".join(f"{v:.{digits}f}" for v in values)
    return f"{values:.{digits}f}"


def print_table(rows, path):
    lines = ["| window | RMSE per HCS (mm) | mean RMSE (mm) | terminal error (mm) | rise 10-90 % (s) "
             "| within 0.3 mm after (s) | control norm | overruns | faults | x real time |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for s in rows:
        terminal = s.get("terminal_to_target_mm", s["terminal_mm"])
        rise = fmt(s["rise_s"], 2) if "rise_s" in s else "-"
        within = fmt(s["within_0p3_s"], 2) if "within_0p3_s" in s else "-"
        speed = f"{s['faster_than_real_time']:.0f}" if "faster_than_real_time" in s else "-"
        # A regulation is scored against its target, not against the reference's transition path.
        rmse, rmse_mean = ("-", "-") if "rise_s" in s else (fmt(s["rmse_mm"]), f"{s['rmse_mean_mm']:.3f}")
        lines.append(f"| {s['label']} | {rmse} | {rmse_mean} | {fmt(terminal)} | {rise} "
                     f"| {within} | {s['control_norm']:.1f} | {s.get('overruns', 0)} | {s.get('faults', 0)} "
                     f"| {speed} |")
    table = "\n".join(lines)
    print(table)
    with open(path, "w", encoding="utf-8") as handle:
        handle.write(table + "\n")


def law_rows(rows, time_s):
    by_label = {row["label"]: row for row in rows}
    return by_label[f"fh_sdre T={time_s:g} s"], by_label[f"sdre T={time_s:g} s"]


def plot_laws(out_dir, time_s, fh, sdre, gains_csv):
    """Position, command (HCS 1) and the position gain over time, both laws; t from the program's start."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    gains = rispa_metrics.load(gains_csv)
    fig, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
    for row, name, style in ((fh, "FH-SDRE", "-"), (sdre, "conventional SDRE", "--")):
        columns = rispa_metrics.load(os.path.join(ROOT, row["telemetry"]))
        window = (columns["t"] >= row["window_s"][0]) & (columns["t"] <= row["window_s"][1])
        t = columns["t"][window] - row["window_s"][0]
        position = columns["true1"] if "true1" in columns else columns["meas1"]
        axes[0].plot(t, position[window], style, label=name)
        axes[1].plot(t, columns["cmd1"][window], style, label=name)
    axes[0].axhspan(15.0 - 0.3, 15.0 + 0.3, color="0.85", label="target +/- 0.3 mm")
    axes[0].axvline(time_s, color="k", lw=0.8)
    axes[0].set_ylabel("HCS 1 position (mm)")
    axes[1].set_ylabel("HCS 1 command (kPa)")
    axes[2].plot(gains["t"], gains["k_r_fh"], "-", label="FH-SDRE")
    axes[2].plot(gains["t"], gains["k_r_sdre"], "--", label="conventional SDRE")
    axes[2].set_ylabel("position gain K_r (kPa/mm)")
    axes[2].set_yscale("log")
    axes[2].set_xlabel("t since the program's start (s)")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(loc="best", fontsize=8)
    fig.suptitle(f"regulation 0 -> 15 mm, T = {time_s:g} s: FH-SDRE against conventional SDRE (same Q, R)")
    fig.tight_layout()
    path = os.path.join(out_dir, f"fh_vs_sdre_T{time_s:g}s.png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def compare_laws(args, config, spec, rows, out_dir):
    """The FH-SDRE / conventional SDRE comparison: time-to-band ratio, control norms, gains plotted."""
    lines = ["", "| T (s) | FH within 0.3 mm (s) | SDRE within 0.3 mm (s) | ratio FH/SDRE | FH at T (mm off) "
             "| SDRE at T (mm off) | control norm FH | control norm SDRE |", "|---|---|---|---|---|---|---|---|"]
    comparison = []
    for time_s in spec["times_s"]:
        fh, sdre = law_rows(rows, time_s)
        fh_s, sdre_s = max(fh["within_0p3_s"]), max(sdre["within_0p3_s"])
        ratio = fh_s / sdre_s
        comparison.append({"time_s": time_s, "fh_within_0p3_s": fh_s, "sdre_within_0p3_s": sdre_s, "ratio": ratio,
                           "fh_control_norm": fh["control_norm"], "sdre_control_norm": sdre["control_norm"]})
        lines.append(f"| {time_s:g} | {fh_s:.2f} | {sdre_s:.2f} | {ratio:.2f} | "
                     f"{max(fh['terminal_to_target_mm']):.2f} | {max(sdre['terminal_to_target_mm']):.2f} | "
                     f"{fh['control_norm']:.1f} | {sdre['control_norm']:.1f} |")
        if args.rispa_design and not args.no_plots:
            gains_csv = os.path.join(out_dir, f"gains_T{time_s:g}s.csv")
            subprocess.run([args.rispa_design, "gains", "--config", config, "--target-mm", str(spec["target_mm"]),
                            "--time-s", str(time_s), "--duration", "4", "--out", gains_csv], check=True)
            plot_laws(out_dir, time_s, fh, sdre, gains_csv)
    lines.append("control norm: rispa_metrics.py (per HCS the Euclidean norm of its command sequence in kPa, "
                 "mean over the HCS); ratio: the worst HCS's time to stay within 0.3 mm of 15 mm, FH over SDRE")
    text = "\n".join(lines)
    print(text)
    with open(os.path.join(out_dir, "summary.md"), "a", encoding="utf-8") as handle:
        handle.write(text + "\n")
    with open(os.path.join(out_dir, "comparison.json"), "w", encoding="utf-8") as handle:
        json.dump(comparison, handle, indent=2)


def rate_tradeoff(spec, rows, out_dir):
    """RMSE against the command's total variation per wave period (rispa_metrics), per r_rate."""
    lines = ["", "| r_rate (1/kPa²) | mean RMSE (mm) | RMSE vs r_rate = 0 | command variation per period (kPa) "
             "| vs r_rate = 0 | largest step (kPa / period) | saturation transitions per period |",
             "|---|---|---|---|---|---|---|"]
    base = None
    for weight, row in zip(spec["weights"], rows):
        columns = rispa_metrics.load(os.path.join(ROOT, row["telemetry"]))
        t = columns["t"]
        scored = (t >= row["window_s"][0] + 2.0) & (t <= row["window_s"][1])
        command = rispa_metrics.series(columns, "cmd")[:, scored]
        periods = (t[scored][-1] - t[scored][0]) / spec["period_s"]
        variation = float(np.mean(row["command_variation_kpa"])) / periods
        step = float(np.max(np.abs(np.diff(command, axis=1))))
        saturated = (command <= 0.05) | (command >= 49.95)
        transitions = float(np.mean(np.count_nonzero(np.diff(saturated.astype(int), axis=1), axis=1))) / periods
        if base is None:
            base = (row["rmse_mean_mm"], variation)
        lines.append(f"| {weight:g} | {row['rmse_mean_mm']:.3f} | {row['rmse_mean_mm'] / base[0]:.3f} | "
                     f"{variation:.1f} | {variation / base[1]:.2f} | {step:.1f} | {transitions:.1f} |")
    text = "\n".join(lines)
    print(text)
    with open(os.path.join(out_dir, "summary.md"), "a", encoding="utf-8") as handle:
        handle.write(text + "\n")


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("scenario", nargs="?", default="default", choices=sorted(SCENARIOS) + ["robustness"])
    parser.add_argument("--rispad", required=True)
    parser.add_argument("--rispa-design", default=None, help="rispa-design, for the gains of fh-vs-sdre")
    parser.add_argument("--config", default=None,
                        help="configuration (default: the scenario's own, else config/sim.toml)")
    parser.add_argument("--results", default=os.path.join(ROOT, "results"))
    parser.add_argument("--real-time", action="store_true")
    parser.add_argument("--no-plots", action="store_true")
    args = parser.parse_args()
    if args.scenario == "robustness":  # its own module: many rigs, and the optimum of each
        args.config = args.config or os.path.join(ROOT, "config", "sim.toml")
        robustness.run(args)
        return

    scenario = SCENARIOS[args.scenario]
    out_dir = os.path.join(args.results, args.scenario)
    os.makedirs(out_dir, exist_ok=True)
    print(f"run-sim: scenario '{args.scenario}': {scenario['about']}")
    config = args.config or os.path.join(ROOT, "config", scenario.get("config", "sim.toml"))
    rows = []
    for run in scenario["runs"]:
        telemetry, wall_s = run_rispad(args, config, run, out_dir)
        windows, plots = run["windows"], not args.no_plots
        if windows == "phases":
            columns = rispa_metrics.load(telemetry)
            windows = phase_windows(telemetry, columns)
            if plots:
                plot_protocol_run(telemetry, out_dir, run["name"], columns, windows)
            plots = False
        for window in windows:
            summary = score(telemetry, out_dir, window, wall_s, plots)
            summary["telemetry"] = os.path.relpath(telemetry, ROOT)
            summary["wall_s"] = wall_s
            rows.append(summary)
    with open(os.path.join(out_dir, "summary.json"), "w", encoding="utf-8") as handle:
        json.dump({"scenario": args.scenario, "about": scenario["about"], "windows": rows}, handle, indent=2)
    print_table(rows, os.path.join(out_dir, "summary.md"))
    if "tradeoff" in scenario:
        rate_tradeoff(scenario["tradeoff"], rows, out_dir)
    if "gains" in scenario:
        compare_laws(args, config, scenario["gains"], rows, out_dir)
    print(f"run-sim: results in {os.path.relpath(out_dir, ROOT)}/ (CSV, PNG, summary.md, summary.json)")


if __name__ == "__main__":
    main()

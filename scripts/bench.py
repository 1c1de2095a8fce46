#!/usr/bin/python3
"""Runs the benchmarks of a Release build and prints a table; writes every figure to a JSON file.

  (a) per-period control compute (table mode and the online closed form), 5 and 50 HCS
  (b) Riccati table build time for the default horizon
  (c) plant simulation speed, in multiples of real time
  (d) wake-up latency of rispad's real-time loop and of cyclictest, same priority and interval, run side by side
  (e) heap allocations per period after arming (the whole loop, mock drivers and plant)
  (f) peak resident memory of rispad
  (g) counts -> mm calibration lookup against the table's size
  (h) soak: 24 h of simulated time (config/protocols/soak_hour.toml repeated) in virtual time, telemetry on with
      [telemetry] every = 50: speed, peak RSS, RSS growth after the first simulated hour (a later hour's peak above
      the second hour's), RMSE per simulated hour
      (from the per-phase summary, which sums every period), overruns
  (i) live view: rispad's wake-up latency p99 with rispa-web's page open in headless chromium and 5 more
      subscribers at 50 Hz against without them, in interleaved blocks of one rispad run under the service's
      real-time settings (scripts/live_view_bench.py), and rispa-web's peak RSS and CPU share at 50 Hz
The benchmark executables print one JSON object each; this script runs them and collects their figures.
Called by scripts/bench, which builds the binaries first.
"""
import argparse
import concurrent.futures
import json
import os
import platform
import re  # cyclictest prints text, not JSON
import subprocess
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import live_view_bench  # noqa: E402
import rispa_metrics  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PRIORITY = 80
PERIOD_US = 20000


def run(command, **kwargs):
    result = subprocess.run(command, capture_output=True, text=True, **kwargs)
    if result.returncode != 0:
        sys.exit(f"bench: {' '.join(command)} failed ({result.returncode}):\n{result.stdout}{result.stderr}")
    return result.stdout


def bench_json(command):
    text = run(command)
    try:
        return json.loads(text)
    except json.JSONDecodeError as error:
        sys.exit(f"bench: {' '.join(command)} printed no JSON object ({error}):\n{text}")


def control_compute(build, hcs):
    report = bench_json([f"{build}/tests/bench/bench_control", "--hcs", str(hcs)])
    return {key: report[key] for key in ("table_tick_us", "online_tick_us", "table_build_ms")}


def plant_speed(build):
    return bench_json([f"{build}/tests/bench/bench_plant", "--hcs", "5"])


def calibration_lookup(build):
    return bench_json([f"{build}/tests/bench/bench_calibration"])["tables"]


def percentiles(samples_us):
    samples = np.asarray(samples_us, dtype=float)
    return {"min": float(samples.min()), "median": float(np.median(samples)),
            "p99": float(np.percentile(samples, 99)), "max": float(samples.max()), "count": int(samples.size)}


def sim_config_checked():
    """config/sim.toml, once it is known to set the priority cyclictest runs at."""
    config = os.path.join(ROOT, "config", "sim.toml")
    with open(config, encoding="utf-8") as source:
        if f"priority = {PRIORITY}" not in source.read():
            sys.exit(f"bench: config/sim.toml no longer sets [rt] priority = {PRIORITY}")
    return config


def rispad_real_time(build, duration_s, out_dir):
    telemetry = os.path.join(out_dir, "rispad_rt.csv")
    socket_path = private_socket_path("bench")
    # refuse, not sim.toml's degrade: a loop that did not get SCHED_FIFO and locked memory measures nothing
    command = [f"{build}/firmware/rispad/rispad", "--config", sim_config_checked(), "--duration", str(duration_s),
               "--telemetry", telemetry, "--socket", socket_path, "--set", "rt.on_failure=refuse"]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    peak_kib = 0
    while process.poll() is None:  # VmHWM: the process's own peak resident set, read while it runs
        peak_kib = max(peak_kib, live_view_bench.proc_status_kib(process.pid, "VmHWM:"))
        time.sleep(0.2)
    log = process.stdout.read()
    if process.returncode != 0:
        sys.exit(f"bench: rispad failed ({process.returncode}):\n{log}")
    columns = rispa_metrics.load(telemetry)
    running = columns["t"] > 0.5  # after self-test and arming
    latency = percentiles(columns["latency_us"][running])
    rt_line = next((line for line in log.splitlines() if "real-time set-up" in line), "")
    return latency, {"peak_rss_mib": peak_kib / 1024.0}, rt_line


def live_view(build, pairs, block_s, out_dir):
    return live_view_bench.run(build, sim_config_checked(), out_dir, pairs=pairs, block_s=block_s)


SOAK_EVERY = 50  # one telemetry row per second of simulated time


def soak_hourly_rmse(summary):
    """RMSE per simulated hour from the summary's phases (soak_hour.toml: four phases an hour)."""
    hours = {}
    for phase in summary["phases"]:
        if phase["rmse_mm"] is None:
            continue
        sums = hours.setdefault(int(phase["start_t_s"] // 3600.0), [0.0, 0])
        sums[0] += phase["rmse_mm"] ** 2 * phase["actuated_records"]
        sums[1] += phase["actuated_records"]
    return [float(np.sqrt(total / count)) for _, (total, count) in sorted(hours.items())]


def build_type(build):
    """CMAKE_BUILD_TYPE of the build measured (scripts/bench builds Release; bench.py --build may name another)."""
    try:
        with open(os.path.join(build, "CMakeCache.txt"), encoding="utf-8") as handle:
            for line in handle:
                if line.startswith("CMAKE_BUILD_TYPE:"):
                    return line.split("=", 1)[1].strip() or "unspecified"
    except OSError:
        pass
    return "unknown"


def private_socket_path(name):
    """A socket path in a fresh 0700 directory: rispad refuses a socket directory others can write (like /tmp)."""
    return os.path.join(tempfile.mkdtemp(prefix=f"rispa-{name}-"), f"{name}.sock")


def soak(build, hours, out_dir):
    """rispad in virtual time over `hours` simulated hours; RSS sampled against the simulated time."""
    with open(os.path.join(ROOT, "config", "protocols", "soak_hour.toml"), encoding="utf-8") as source:
        hour = source.read()
    protocol = os.path.join(out_dir, "soak.toml")
    with open(protocol, "w", encoding="utf-8") as handle:
        handle.write(hour * hours)
    with open(os.path.join(ROOT, "config", "sim.toml"), encoding="utf-8") as source:
        text = source.read()
    if "[telemetry]\n" not in text:
        sys.exit("bench: config/sim.toml has no [telemetry] section")
    config = os.path.join(out_dir, "soak_sim.toml")
    with open(config, "w", encoding="utf-8") as handle:
        handle.write(text.replace("[telemetry]\n", f"[telemetry]\nevery = {SOAK_EVERY}\n", 1))
    telemetry = os.path.join(out_dir, "soak.csv")
    duration_s = hours * 3600.0 + 1.0
    command = [f"{build}/firmware/rispad/rispad", "--config", config, "--virtual-time", "--duration", str(duration_s),
               "--telemetry", telemetry, "--protocol", protocol, "--socket", private_socket_path("soak")]
    start = time.monotonic()
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    samples = []  # (simulated s, VmRSS KiB)
    peak_kib = 0
    shown = 0.0
    while process.poll() is None:
        time.sleep(0.1)
        row = rispa_metrics.last_row(telemetry)
        rss_kib = live_view_bench.proc_status_kib(process.pid, "VmRSS:")
        peak_kib = max(peak_kib, live_view_bench.proc_status_kib(process.pid, "VmHWM:"))
        if row is not None and rss_kib > 0:
            samples.append((float(row[0]), rss_kib))
        if samples and time.monotonic() - shown >= 1.0:
            shown = time.monotonic()
            print(f"\r  t = {samples[-1][0] / 3600.0:5.2f} / {hours} h simulated, RSS {rss_kib / 1024.0:.1f} MiB, "
                  f"{samples[-1][0] / (time.monotonic() - start):.0f} x real time ", end="", flush=True)
    wall_s = time.monotonic() - start
    print()
    log = process.stdout.read()
    if process.returncode != 0:
        sys.exit(f"bench: soak rispad failed ({process.returncode}):\n{log[-4000:]}")
    with open(telemetry + ".summary.json", encoding="utf-8") as handle:
        summary = json.load(handle)
    # Resident memory follows the plan of the phase running (and, while the next phase's plan is built ahead,
    # of both), so hours are compared at their peaks. The second hour is the first whose plans are all built by
    # the runner thread (the first phase's is built before the start): growth is how far a later hour's peak
    # rises above the second hour's.
    peaks = {}
    for t, rss in samples:
        if t < hours * 3600.0:  # not the exit
            peaks[int(t // 3600.0)] = max(peaks.get(int(t // 3600.0), 0), rss)
    hourly_peaks = [peaks[h] for h in sorted(peaks)]
    hourly = soak_hourly_rmse(summary)
    return {"simulated_h": hours, "wall_s": wall_s, "times_real_time": duration_s / wall_s,
            "telemetry_every": SOAK_EVERY, "peak_rss_mib": peak_kib / 1024.0,
            "hourly_peak_rss_kib": hourly_peaks,
            "rss_growth_after_first_hour_mib": (max(hourly_peaks[1:]) - hourly_peaks[1]) / 1024.0
            if len(hourly_peaks) > 2 else None,
            "rss_samples_kib": samples[::max(1, len(samples) // 200)],
            "hourly_rmse_mm": hourly, "hourly_rmse_spread_percent": (max(hourly) / min(hourly) - 1.0) * 100.0,
            "overruns": summary["run"]["overruns"], "missed_periods": summary["run"]["missed_periods"],
            "faults": summary["run"]["faults"]}


def cyclictest(duration_s):
    loops = int(duration_s * 1e6 / PERIOD_US)
    text = run(["cyclictest", "-m", "-p", str(PRIORITY), "-i", str(PERIOD_US), "-l", str(loops), "-t", "1",
                "-q", "-h", "20000"])
    samples = []
    for line in text.splitlines():
        parts = line.split()
        if len(parts) == 2 and parts[0].isdigit():
            samples += [int(parts[0])] * int(parts[1])
    overflows = int(re.search(r"Histogram Overflows: (\d+)", text).group(1))
    maximum = int(re.search(r"Max Latencies: (\d+)", text).group(1))
    stats = percentiles(samples)
    stats["max"] = float(maximum)  # the histogram stops at 20 ms; the summary line holds the true maximum
    stats["overflows"] = overflows
    return stats


def loop_allocations(build):
    return bench_json([f"{build}/tests/bench/bench_loop"])


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--build", required=True)
    parser.add_argument("--json", default=os.path.join(ROOT, "results", "bench", "bench.json"))
    parser.add_argument("--latency-s", type=float, default=30.0)
    parser.add_argument("--soak-h", type=int, default=24, help="simulated hours of the soak (h); 0: none")
    parser.add_argument("--live-view-pairs", type=int, default=16,
                        help="(i): blocks with the live-view load and as many without; 0: none")
    parser.add_argument("--live-view-block-s", type=float, default=8.0, help="(i): seconds of each block")
    parser.add_argument("--live-view-only", action="store_true", help="(i) alone, into results/bench/live_view.json")
    parser.add_argument("--soak-only", action="store_true", help="only the soak (h), into SOAK.json beside --json")
    args = parser.parse_args()
    out_dir = os.path.dirname(args.json)
    os.makedirs(out_dir, exist_ok=True)
    if args.soak_only:
        report = {"soak": run_soak(args)}
        with open(os.path.join(out_dir, "soak.json"), "w", encoding="utf-8") as handle:
            json.dump(report, handle, indent=2)
        print_soak(report["soak"])
        return

    if args.live_view_only:
        report = {"machine": machine(args.build), "live_view": run_live_view(args, out_dir)}
        with open(os.path.join(out_dir, "live_view.json"), "w", encoding="utf-8") as handle:
            json.dump(report, handle, indent=2)
        print_live_view(report["live_view"])
        return

    report = {"machine": machine(args.build)}
    # Side by side, not one after the other: a shared machine's noise changes from minute to minute, and both
    # sleep more than 99.9 % of each 20 ms period, so neither disturbs the other measurably.
    print(f"bench: (d, f) rispad real-time loop and cyclictest side by side, {args.latency_s:g} s ...", flush=True)
    with concurrent.futures.ThreadPoolExecutor(max_workers=1) as pool:
        reference_future = pool.submit(cyclictest, args.latency_s)
        latency, memory, rt_line = rispad_real_time(args.build, args.latency_s, out_dir)
        reference = reference_future.result()
    report["latency_us"] = {"rispad": latency, "cyclictest": reference, "rispad_rt_setup": rt_line,
                            "ratio_p99": latency["p99"] / max(reference["p99"], 1.0),
                            "ratio_max": latency["max"] / max(reference["max"], 1.0)}
    report["memory"] = memory
    print("bench: (a, b) control compute ...", flush=True)
    report["control_5_hcs"] = control_compute(args.build, 5)
    report["control_50_hcs"] = control_compute(args.build, 50)
    report["control_50_hcs"]["core_share_at_500_hz_percent"] = (
        report["control_50_hcs"]["table_tick_us"]["median"] * 500 / 1e6 * 100)
    print("bench: (c) plant simulation ...", flush=True)
    report["plant"] = plant_speed(args.build)
    print("bench: (e) allocations per period ...", flush=True)
    report["loop"] = loop_allocations(args.build)
    print("bench: (g) calibration lookup ...", flush=True)
    report["calibration"] = calibration_lookup(args.build)
    if args.live_view_pairs > 0:
        report["live_view"] = run_live_view(args, out_dir)
    if args.soak_h > 0:
        report["soak"] = run_soak(args)
    with open(args.json, "w", encoding="utf-8") as handle:
        json.dump(report, handle, indent=2)
    print_table(report)
    if "live_view" in report:
        print_live_view(report["live_view"])
    if "soak" in report:
        print_soak(report["soak"])
    print(f"bench: figures in {os.path.relpath(args.json, ROOT)}")


def machine(build):
    return {"host": platform.node(), "cpu": cpu_model(), "cores": os.cpu_count(), "kernel": platform.release(),
            "load_average_1_5_15": list(os.getloadavg()), "build_type": build_type(build)}


def run_live_view(args, out_dir):
    print(f"bench: (i) live view, {args.live_view_pairs} pairs of {args.live_view_block_s:g} s blocks ...", flush=True)
    try:
        return live_view(args.build, args.live_view_pairs, args.live_view_block_s, out_dir)
    except (RuntimeError, ValueError) as error:
        sys.exit(f"bench: (i) live view: {error}")


def run_soak(args):
    print(f"bench: (h) soak, {args.soak_h} h simulated in virtual time ...", flush=True)
    return soak(args.build, args.soak_h, os.path.dirname(args.json))


def print_soak(k):
    growth = k["rss_growth_after_first_hour_mib"]
    rows = [("(h) soak speed", f"{k['times_real_time']:.0f} x real time ({k['simulated_h']} h in {k['wall_s']:.0f} s)",
             ">= 500 x"),
            ("(h) soak peak resident memory", f"{k['peak_rss_mib']:.1f} MiB", ""),
            ("(h) soak RSS growth after the first hour (peaks)", "-" if growth is None else f"{growth * 1024:.0f} KiB", "< 1 MB"),
            ("(h) soak hourly RMSE (mm) min/max, spread",
             f"{min(k['hourly_rmse_mm']):.4f} / {max(k['hourly_rmse_mm']):.4f}, "
             f"{k['hourly_rmse_spread_percent']:.2f} %", "within 5 %"),
            ("(h) soak overruns, missed periods, faults", f"{k['overruns']}, {k['missed_periods']}, {k['faults']}",
             "0")]
    width = max(len(name) for name, _, _ in rows)
    for name, value, target in rows:
        print(f"{name:<{width}}  {value:<40} {target}")


def print_live_view(v):
    o, w, paired = v["without"]["block_p99_us"], v["with_page_and_5_subscribers_at_50_hz"]["block_p99_us"], \
        v["paired_p99_ratio"]
    low, high = paired["median_95_percent_interval"]
    rates = v["subscriber_rate_hz"]["min_per_subscriber"]
    rows = [("(i) real-time set-up of the loop", f"{v['rispad_rt_thread']['policy']} priority "
             f"{v['rispad_rt_thread']['priority']}, CPU {v['rispad_rt_thread']['cpus']}, "
             f"{v['rispad_rt_thread']['rispad_vm_locked_kib'] / 1024:.0f} MiB locked", ""),
            (f"(i) block p99 wake-up latency (us), median [IQR] of {v['pairs']} blocks: without",
             f"{o['median']:.0f} [{o['q25']:.0f}, {o['q75']:.0f}]", ""),
            ("(i)   with the page and 5 subscribers at 50 Hz", f"{w['median']:.0f} [{w['q25']:.0f}, {w['q75']:.0f}]", ""),
            ("(i) ratio of the medians", f"{v['ratio_p99']:.2f}", "<= 1.10"),
            ("(i) paired: median of per-pair ratios [IQR], 95 % interval",
             f"{paired['median']:.2f} [{paired['q25']:.2f}, {paired['q75']:.2f}], [{low:.2f}, {high:.2f}]", "<= 1.10"),
            ("(i) Wilcoxon signed-rank p; pairs with above without",
             f"{paired['wilcoxon_signed_rank_p']:.2f}; {paired['pairs_with_above_without']} of {v['pairs']}", ""),
            ("(i) verdict", v["verdict"], ""),
            ("(i) rispa-web at 50 Hz: peak RSS, CPU share of one core",
             f"{v['rispa_web_peak_rss_mib']:.1f} MiB, {v['rispa_web_cpu_percent_of_one_core']:.1f} %", ""),
            ("(i) headless chromium with the page: CPU share of one core", f"{v['browser_cpu_percent_of_one_core']:.1f} %",
             ""),
            ("(i) delivered: each subscriber's lowest block rate (Hz); the page's median",
             " ".join(f"{rate:.1f}" for rate in rates) + f"; {v['page_rate_hz']['median']:.1f}", "50"),
            ("(i) machine load average (1 min) over the blocks: median [min, max]",
             f"{v['machine_load_average_1']['median']:.1f} [{v['machine_load_average_1']['min']:.1f}, "
             f"{v['machine_load_average_1']['max']:.1f}]", "")]
    width = max(len(name) for name, _, _ in rows)
    for name, value, target in rows:
        print(f"{name:<{width}}  {value:<40} {target}")
    if not v["load_verified"]:
        print("(i) WARNING: the load was not delivered at 50 Hz (see subscriber_rate_hz, page_rate_hz)")


def cpu_model():
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as handle:
            for line in handle:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor()


def print_table(r):
    c5, c50, lat = r["control_5_hcs"], r["control_50_hcs"], r["latency_us"]
    rows = [
        ("(a) table tick, 5 HCS (us) median/p99/max", "{median:.2f} / {p99:.2f} / {max:.2f}".format(**c5["table_tick_us"]),
         "median < 5"),
        ("(a) online closed form, 5 HCS (us)", "{median:.1f} / {p99:.1f} / {max:.1f}".format(**c5["online_tick_us"]), ""),
        ("(a) table tick, 50 HCS (us)", "{median:.2f} / {p99:.2f} / {max:.2f}".format(**c50["table_tick_us"]), ""),
        ("(a) online closed form, 50 HCS (us)", "{median:.1f} / {p99:.1f} / {max:.1f}".format(**c50["online_tick_us"]), ""),
        ("(a) 50 HCS at 500 Hz, share of one core", f"{c50['core_share_at_500_hz_percent']:.2f} %", "< 5 %"),
        ("(b) table build, 3 s horizon, 5 HCS (ms) median/p99", "{median:.2f} / {p99:.2f}".format(**c5["table_build_ms"]),
         "< 20"),
        ("(c) plant simulation, 5 HCS", f"{r['plant']['times_real_time']:.0f} x real time", "> 1000 x"),
        ("(d) rispad wake-up latency (us) min/median/p99/max",
         "{min:.0f} / {median:.0f} / {p99:.0f} / {max:.0f}".format(**lat["rispad"]), ""),
        ("(d) cyclictest wake-up latency (us) min/median/p99/max",
         "{min:.0f} / {median:.0f} / {p99:.0f} / {max:.0f}".format(**lat["cyclictest"]), ""),
        ("(d) rispad / cyclictest, p99 and max", f"{lat['ratio_p99']:.2f} / {lat['ratio_max']:.2f}", "<= 1.5"),
        ("(e) heap allocations per period after arming", f"{r['loop']['per_period']:g} "
         f"({r['loop']['allocations']:.0f} in {r['loop']['periods']:.0f})", "0"),
        ("(f) rispad peak resident memory", f"{r['memory']['peak_rss_mib']:.1f} MiB", "< 20 MB"),
    ] + [(f"(g) calibration lookup, {row['points']} points (ns)", f"{row['ns_per_lookup']:.0f}", "")
         for row in r.get("calibration", [])]
    width = max(len(name) for name, _, _ in rows)
    print(f"{'figure':<{width}}  {'measured':<28} target")
    for name, value, target in rows:
        print(f"{name:<{width}}  {value:<28} {target}")
    m = r["machine"]
    print(f"machine: {m['cpu']}, {m['cores']} cores, Linux {m['kernel']}, load average at start {m['load_average_1_5_15']}")


if __name__ == "__main__":
    main()

#!/usr/bin/python3
"""Writes the README's Results section from what scripts/run-sim and scripts/bench left in results/.

Copies the plots it shows into tests/results/ (committed evidence) and replaces the text between
<!-- results:begin --> and <!-- results:end --> in README.md. Nothing in the section is typed by hand.
Usage: scripts/readme_results.py   (after scripts/run-sim for each scenario and scripts/bench)
"""
import json
import os
import shutil
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RESULTS = os.path.join(ROOT, "results")
EVIDENCE = os.path.join(ROOT, "tests", "results")
BEGIN, END = "<!-- results:begin -->", "<!-- results:end -->"

SCENARIOS = [
    ("default", "Default: one protocol in one rispad run (healthy 3 cpm, gastroparesis, regulation to 15 mm in "
     "3 s, rest), one row per phase", ["default_position.png", "default_commands_error.png"]),
    ("frequencies", "Frequency comparison (the paper's Fig. 7; paper: 1.05 / 1.66 / 3.63 mm)",
     ["peristalsis_1_Hz_position.png"]),
    ("regulation", "Regulation in a prescribed time T: there by T, or paced over T",
     ["regulation_T1p5_s_commands_error.png", "paced_T6_s_position.png"]),
    ("fh-vs-sdre", "FH-SDRE against conventional SDRE (the paper's Fig. 10: rise 1 s vs about 2 s; "
     "control norm 669.96 vs 519.69), config/fh_vs_sdre.toml", ["fh_vs_sdre_T1s.png"]),
    ("rate-weight", "The command-rate weight at 0.5 Hz: RMSE against the command's variation", []),
    ("dumping", "Dumping syndrome preset", []),
    ("gastroparesis", "Gastroparesis preset", []),
    ("dyspepsia", "Functional dyspepsia preset", ["dyspepsia_position.png"]),
]


def bench_section(path):
    with open(path, encoding="utf-8") as handle:
        r = json.load(handle)
    c5, c50, lat, m = r["control_5_hcs"], r["control_50_hcs"], r["latency_us"], r["machine"]
    rows = [
        ("(a) control tick, table mode, 5 HCS: median / p99 / max", "{median:.2f} / {p99:.2f} / {max:.2f} µs"
         .format(**c5["table_tick_us"]), "median < 5 µs"),
        ("(a) online closed-form solve, 5 HCS", "{median:.1f} / {p99:.1f} / {max:.1f} µs"
         .format(**c5["online_tick_us"]), "(reference)"),
        ("(a) control tick, table mode, 50 HCS", "{median:.2f} / {p99:.2f} / {max:.2f} µs"
         .format(**c50["table_tick_us"]), ""),
        ("(a) online closed-form solve, 50 HCS", "{median:.1f} / {p99:.1f} / {max:.1f} µs"
         .format(**c50["online_tick_us"]), ""),
        ("(a) 50 HCS at 500 Hz", f"{c50['core_share_at_500_hz_percent']:.2f} % of one core", "< 5 %"),
        ("(b) table build, 3 s horizon, 5 HCS: median / p99", "{median:.2f} / {p99:.2f} ms"
         .format(**c5["table_build_ms"]), "< 20 ms"),
        ("(c) plant simulation, 5 HCS", f"{r['plant']['times_real_time']:.0f} × real time", "> 1000 ×"),
        ("(d) rispad wake-up latency: min / median / p99 / max", "{min:.0f} / {median:.0f} / {p99:.0f} / {max:.0f} µs"
         .format(**lat["rispad"]), ""),
        ("(d) cyclictest, same priority and interval", "{min:.0f} / {median:.0f} / {p99:.0f} / {max:.0f} µs"
         .format(**lat["cyclictest"]), ""),
        ("(d) ratio rispad / cyclictest: p99, max", f"{lat['ratio_p99']:.2f}, {lat['ratio_max']:.2f}", "≤ 1.5"),
        ("(e) heap allocations per period after arming", f"{r['loop']['per_period']:g} "
         f"({r['loop']['allocations']:.0f} in {r['loop']['periods']:.0f} periods)", "0"),
        ("(e) whole loop compute per period (mock drivers and plant included): median / p99",
         f"{r['loop']['loop_median_us']:.2f} / {r['loop']['loop_p99_us']:.2f} µs", ""),
        ("(f) rispad peak resident memory", f"{r['memory']['peak_rss_mib']:.1f} MiB", "< 20 MB"),
    ]
    if "live_view" in r:
        v = r["live_view"]
        w, o = v["with_page_and_5_subscribers_at_50_hz"], v["without"]
        rows += [("(i) wake-up latency, median of block p99s, without / with rispa-web's page open and 5 subscribers "
                  "at 50 Hz", f"{o['p99']:.0f} / {w['p99']:.0f} µs, ratio {v['ratio_p99']:.2f}, paired "
                  f"{v['paired_p99_ratio']['median']:.2f} (median {o['median']:.0f} / {w['median']:.0f} µs)",
                  "ratio ≤ 1.10"),
                 ("(i) rispa-web subscribed at 50 Hz: peak RSS, CPU share of one core",
                  f"{v['rispa_web_peak_rss_mib']:.1f} MiB, {v['rispa_web_cpu_percent_of_one_core']:.1f} %", "")]
    lines = [f"Benchmarks (`scripts/bench`, {m.get('build_type', 'Release')} build, on {m['cpu']}, {m['cores']} cores, Linux {m['kernel']}; "
             f"{lat.get('rispad_rt_setup', '').strip().removeprefix('rispad: ') or 'real-time set-up n/a'}):", "",
             "| figure | measured | target |", "|---|---|---|"]
    lines += [f"| {name} | {value} | {target} |" for name, value, target in rows]
    lines += ["", "(d) runs rispad and cyclictest side by side for the same time "
              f"(load average {m['load_average_1_5_15'][0]:.2f} at the start). A maximum is one sample: on a shared "
              "virtual machine it is set by whichever program a host preemption happens to hit, so the max ratio "
              "changes from run to run while the p99 ratio is stable; judge the loop on a board by its p99 and "
              "by `rispactl stats` over hours."]
    return lines


def previous_bench_section(readme_text):
    """The README's current Benchmarks subsection (up to the end marker), or nothing."""
    start = readme_text.find("### Benchmarks")
    end = readme_text.find(END)
    if start < 0 or end < start:
        return []
    return readme_text[start:end].rstrip().splitlines() + [""]


def main():
    os.makedirs(EVIDENCE, exist_ok=True)
    lines = [BEGIN, "", "_Written by `scripts/readme_results.py` from `results/`; plots copied to `tests/results/`._", ""]
    found = False
    for scenario, title, plots in SCENARIOS:
        summary = os.path.join(RESULTS, scenario, "summary.md")
        if not os.path.exists(summary):
            continue
        found = True
        with open(os.path.join(RESULTS, scenario, "summary.json"), encoding="utf-8") as handle:
            windows = json.load(handle)["windows"]
        wall = sum({w["telemetry"]: w["wall_s"] for w in windows}.values())
        lines += [f"### {title}", "", f"`scripts/run-sim {scenario}` (virtual time, wall {wall:.1f} s):", ""]
        with open(summary, encoding="utf-8") as handle:
            lines += handle.read().rstrip().splitlines()
        lines.append("")
        for plot in plots:
            source = os.path.join(RESULTS, scenario, plot)
            if os.path.exists(source):
                target = f"{scenario}_{plot}"
                shutil.copyfile(source, os.path.join(EVIDENCE, target))
                lines.append(f"![{scenario} {plot}](tests/results/{target})")
        lines.append("")
    readme = os.path.join(ROOT, "README.md")
    with open(readme, encoding="utf-8") as handle:
        text = handle.read()
    bench = os.path.join(RESULTS, "bench", "bench.json")
    if os.path.exists(bench):
        found = True
        lines += ["### Benchmarks", ""] + bench_section(bench) + [""]
    else:  # not measured again: the section as the last scripts/bench left it
        lines += previous_bench_section(text)
    if not found:
        sys.exit("readme_results: nothing in results/: run scripts/run-sim and scripts/bench first")
    lines.append(END)
    if BEGIN not in text or END not in text:
        sys.exit(f"readme_results: README.md has no {BEGIN} ... {END} markers")
    head, rest = text.split(BEGIN, 1)
    tail = rest.split(END, 1)[1]
    with open(readme, "w", encoding="utf-8") as handle:
        handle.write(head + "\n".join(lines) + tail)
    print("readme_results: README.md Results section updated")


if __name__ == "__main__":
    main()

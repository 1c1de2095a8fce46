"""(i) of scripts/bench: does the live view (rispa-web with its page open in a browser, and 5 more subscribers
on rispad's socket, all at 50 Hz) disturb rispad's real-time loop?

One rispad run on the simulated rig, under the service's real-time settings (control thread SCHED_FIFO at
[rt] priority, memory locked, pinned to the last core as config/rispa.toml pins it; `on_failure = "refuse"`,
so a degraded set-up ends the bench instead of measuring a loop that is not real-time). The run is cut into
blocks of `block_s` seconds, `pairs` blocks with the load and as many without, in pairs whose order is drawn
at random (seeded); each block's start and end are a `mark` in rispad's telemetry. The load is started before
its block and stopped after it, so a block without it has none of its processes, and the start-up and
teardown (a browser's start costs seconds of CPU) fall between blocks, in `settle_s` not measured.

Each block's p99 wake-up latency comes from the loop's own per-period telemetry (`latency_us`, one row a
period). A shared 2-core machine's noise changes from minute to minute, so the conditions are compared by
the median of block p99s (and its interquartile range) and by the paired statistic, the median over pairs of
p99 with / p99 without, with a bootstrap 95 % interval over the pairs and a Wilcoxon signed-rank p value.

The load is verified, not assumed: each subscriber's records are counted, and the page's own sample count
(window.rispa.samples in headless chromium), both as a rate over each block with the load.
"""
import json
import os
import random
import signal
import socket
import subprocess
import tempfile
import time
import multiprocessing

import numpy as np
from scipy import stats as scipy_stats

import rispa_metrics

RATE_HZ = 50.0
SUBSCRIBERS = 5
WEB_NICE = 10  # rispa-web.service: Nice=10, IOSchedulingClass=idle
OPERATOR_NICE = 0  # the browser and the other subscribers: an operator's programs at the default priority
TOKEN = "bench-token-0123456789abcdef"
CONDITIONS = ("without", "with")
MIN_PAIRS = 6  # fewer, and the bootstrap interval of a median over the pairs means little


# ---- statistics (pure; tests/python/test_live_view_bench.py) ----

def spread(values):
    """Median and interquartile range of a list of figures."""
    values = np.asarray(values, dtype=float)
    q25, median, q75 = np.percentile(values, [25, 50, 75])
    return {"median": float(median), "q25": float(q25), "q75": float(q75), "iqr": float(q75 - q25),
            "min": float(values.min()), "max": float(values.max()), "count": int(values.size)}


def bootstrap_median_interval(values, seed, resamples=4000):
    """95 % percentile-bootstrap interval of the median of `values` (resampled with replacement)."""
    values = np.asarray(values, dtype=float)
    rng = np.random.default_rng(seed)
    medians = np.median(rng.choice(values, size=(resamples, values.size), replace=True), axis=1)
    low, high = np.percentile(medians, [2.5, 97.5])
    return [float(low), float(high)]


def compare_blocks(blocks, limit=1.10, seed=0):
    """Conditions compared from per-block figures: blocks are dicts with pair, condition ('with'/'without'),
    p99_us and median_us; every pair has one block of each condition."""
    by_pair = {}
    for block in blocks:
        by_pair.setdefault(block["pair"], {})[block["condition"]] = block
    pairs = [by_pair[k] for k in sorted(by_pair)]
    if not pairs or any(set(pair) != set(CONDITIONS) for pair in pairs):
        raise ValueError("every pair needs one block with the load and one without")
    result = {}
    for condition in CONDITIONS:
        result[condition] = {"block_p99_us": spread([pair[condition]["p99_us"] for pair in pairs]),
                             "block_median_us": spread([pair[condition]["median_us"] for pair in pairs])}
    with_p99 = np.array([pair["with"]["p99_us"] for pair in pairs])
    without_p99 = np.array([pair["without"]["p99_us"] for pair in pairs])
    ratios = with_p99 / np.maximum(without_p99, 1.0)
    ratio_of_medians = result["with"]["block_p99_us"]["median"] / max(result["without"]["block_p99_us"]["median"], 1.0)
    interval = bootstrap_median_interval(ratios, seed)
    differences = np.log(ratios)
    wilcoxon_p = (float(scipy_stats.wilcoxon(differences).pvalue)
                  if np.count_nonzero(differences) > 0 else 1.0)
    if len(pairs) < MIN_PAIRS:
        verdict = f"too few pairs ({len(pairs)} < {MIN_PAIRS}) for a verdict"
    elif interval[1] <= limit:
        verdict = f"within {limit:.2f}: the 95 % interval of the paired ratio lies below it"
    elif interval[0] > limit:
        verdict = f"above {limit:.2f}: the 95 % interval of the paired ratio lies above it"
    else:
        verdict = f"inconclusive: the 95 % interval of the paired ratio contains {limit:.2f}"
    result["ratio_of_median_block_p99"] = float(ratio_of_medians)
    result["paired_p99_ratio"] = {**spread(ratios), "median_95_percent_interval": interval,
                                  "pairs_with_above_without": int(np.sum(ratios > 1.0)),
                                  "wilcoxon_signed_rank_p": wilcoxon_p, "ratios": [float(r) for r in ratios]}
    result["limit"] = limit
    result["verdict"] = verdict
    return result


def block_latency(columns, start_t, end_t):
    """The loop's wake-up latency over telemetry rows start_t <= t < end_t."""
    rows = (columns["t"] >= start_t) & (columns["t"] < end_t)
    latency = columns["latency_us"][rows]
    if latency.size == 0:
        raise ValueError(f"no telemetry rows between t = {start_t} and {end_t} s")
    return {"p99_us": float(np.percentile(latency, 99)), "median_us": float(np.median(latency)),
            "max_us": float(latency.max()), "periods": int(latency.size)}


# ---- /proc ----

def proc_status_kib(pid, field):
    try:
        with open(f"/proc/{pid}/status", encoding="utf-8") as handle:
            for line in handle:
                if line.startswith(field):
                    return int(line.split()[1])
    except OSError:
        pass
    return 0


def stat_fields(path):
    """Fields of a /proc stat file after the command name (fields[0] is the state, field 3 in proc(5))."""
    with open(path, encoding="utf-8") as handle:
        return handle.read().rsplit(")", 1)[1].split()


def cpu_seconds(pids):
    """utime + stime of the processes (those gone count 0)."""
    total = 0
    for pid in pids:
        try:
            fields = stat_fields(f"/proc/{pid}/stat")
        except OSError:
            continue
        total += int(fields[11]) + int(fields[12])
    return total / os.sysconf("SC_CLK_TCK")


def descendants(root_pid):
    """root_pid and every process below it."""
    children = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                children.setdefault(int(stat_fields(f"/proc/{entry}/stat")[1]), []).append(int(entry))
            except OSError:
                pass
    found, todo = [], [root_pid]
    while todo:
        pid = todo.pop()
        found.append(pid)
        todo += children.get(pid, [])
    return found


def machine_busy_jiffies():
    """(busy, total) jiffies of all CPUs from /proc/stat."""
    with open("/proc/stat", encoding="utf-8") as handle:
        values = [int(v) for v in handle.readline().split()[1:]]
    idle = values[3] + values[4]  # idle + iowait
    total = sum(values[:8])
    return total - idle, total


def realtime_thread(pid):
    """The SCHED_FIFO thread of a process: name, policy, priority, allowed CPUs (None if it has none)."""
    for tid in os.listdir(f"/proc/{pid}/task"):
        try:
            fields = stat_fields(f"/proc/{pid}/task/{tid}/stat")
            with open(f"/proc/{pid}/task/{tid}/comm", encoding="utf-8") as handle:
                name = handle.read().strip()
        except OSError:
            continue
        if int(fields[38]) == 1:  # proc(5) field 41, policy: SCHED_FIFO
            cpus = ""
            with open(f"/proc/{pid}/task/{tid}/status", encoding="utf-8") as handle:
                for line in handle:
                    if line.startswith("Cpus_allowed_list:"):
                        cpus = line.split()[1]
            return {"thread": name, "policy": "SCHED_FIFO", "priority": int(fields[37]), "cpus": cpus,
                    "rispad_vm_locked_kib": proc_status_kib(pid, "VmLck:")}
    return None


# ---- rispad ----

def command(socket_path, request):
    with socket.socket(socket.AF_UNIX, socket.SOCK_STREAM) as s:
        s.settimeout(10)
        s.connect(socket_path)
        s.sendall(json.dumps(request).encode() + b"\n")
        return json.loads(s.makefile("r").readline())


def mark(socket_path, text):
    """A marker in rispad's telemetry; returns the loop time it was taken at."""
    reply = command(socket_path, {"cmd": "mark", "text": text})
    if not reply.get("ok"):
        raise RuntimeError(f"rispad refused the mark: {reply}")
    return float(reply["t_s"])


# ---- the load ----

def set_nice(value):
    """For preexec_fn: an absolute nice value for the child (the bench itself may run under nice -n 19)."""
    return lambda: os.setpriority(os.PRIO_PROCESS, 0, value)


def subscriber_process(socket_path, received, skipped, ready):
    """One subscriber at 50 Hz: counts the sample records it reads (received) and the last 'skipped'."""
    os.setpriority(os.PRIO_PROCESS, 0, OPERATOR_NICE)
    signal.signal(signal.SIGTERM, lambda *_: os._exit(0))
    with socket.socket(socket.AF_UNIX, socket.SOCK_STREAM) as s:
        s.connect(socket_path)
        s.sendall(json.dumps({"cmd": "subscribe", "rate_hz": RATE_HZ}).encode() + b"\n")
        lines = s.makefile("r")
        if not json.loads(lines.readline()).get("ok"):
            os._exit(1)
        ready.set()
        for line in lines:
            record = json.loads(line)
            if record.get("type") == "sample":
                received.value += 1
                skipped.value = record["skipped"]


class LiveViewLoad:
    """rispa-web subscribed at 50 Hz (as rispa-web.service runs it) with its page open in headless chromium,
    and 5 subscribers at 50 Hz. Started by the constructor; counters read by snapshot()."""

    def __init__(self, build, socket_path, scratch):
        from selenium import webdriver  # imported here: only (i) needs it, scripts/setup installs it
        from selenium.webdriver.chrome.service import Service
        token = os.path.join(scratch, "web.token")
        with open(token, "w", encoding="utf-8") as handle:
            handle.write(TOKEN + "\n")
        with socket.socket() as probe:
            probe.bind(("127.0.0.1", 0))
            port = probe.getsockname()[1]
        self.web = subprocess.Popen(["ionice", "-c", "3", f"{build}/firmware/web/rispa-web", "--socket",
                                     socket_path, "--listen", f"127.0.0.1:{port}", "--token-file", token,
                                     "--rate", f"{RATE_HZ:g}"],
                                    stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                    preexec_fn=set_nice(WEB_NICE))
        context = multiprocessing.get_context("fork")
        self.counters = []
        self.subscribers = []
        for _ in range(SUBSCRIBERS):
            received, skipped, ready = context.Value("q", 0, lock=False), context.Value("q", 0, lock=False), \
                context.Event()
            process = context.Process(target=subscriber_process, args=(socket_path, received, skipped, ready))
            process.start()
            self.counters.append((received, skipped, ready))
            self.subscribers.append(process)
        options = webdriver.ChromeOptions()
        options.binary_location = "/usr/bin/chromium"
        for argument in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--window-size=1280,1000"):
            options.add_argument(argument)
        self.driver = webdriver.Chrome(service=Service("/usr/bin/chromedriver",
                                                       popen_kw={"preexec_fn": set_nice(OPERATOR_NICE)}),
                                       options=options)
        self.browser_pid = self.driver.service.process.pid
        self.driver.get(f"http://127.0.0.1:{port}/")
        self._wait("the page's samples and every subscriber",
                   lambda: self.page_samples() > 20 and all(ready.is_set() for _, _, ready in self.counters))

    def _wait(self, what, predicate, timeout_s=90.0):
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            if predicate():
                return
            time.sleep(0.2)
        raise RuntimeError(f"live-view load: timed out waiting for {what}")

    def page_samples(self):
        return int(self.driver.execute_script("return window.rispa ? window.rispa.samples.length : 0"))

    def snapshot(self):
        return {"wall_s": time.monotonic(), "page_samples": self.page_samples(),
                "received": [received.value for received, _, _ in self.counters],
                "skipped": [skipped.value for _, skipped, _ in self.counters],
                "web_cpu_s": cpu_seconds([self.web.pid]),
                "browser_cpu_s": cpu_seconds(descendants(self.browser_pid)),
                "web_peak_kib": proc_status_kib(self.web.pid, "VmHWM:")}

    def close(self):
        self.driver.quit()
        for process in self.subscribers:
            process.terminate()
            process.join(timeout=10)
        self.web.terminate()
        self.web.wait(timeout=10)


def load_figures(before, after):
    """What the load did over one block, from the snapshots taken just before and after it."""
    wall_s = after["wall_s"] - before["wall_s"]
    return {"wall_s": wall_s,
            "page_rate_hz": (after["page_samples"] - before["page_samples"]) / wall_s,
            "subscriber_rates_hz": [(a - b) / wall_s for a, b in zip(after["received"], before["received"])],
            "subscriber_skipped": [a - b for a, b in zip(after["skipped"], before["skipped"])],
            "web_cpu_percent": (after["web_cpu_s"] - before["web_cpu_s"]) / wall_s * 100.0,
            "browser_cpu_percent": (after["browser_cpu_s"] - before["browser_cpu_s"]) / wall_s * 100.0,
            "web_peak_rss_kib": after["web_peak_kib"]}


# ---- the run ----

def bench_command(build, config, telemetry, socket_path, cpu):
    return [f"{build}/firmware/rispad/rispad", "--config", config, "--telemetry", telemetry, "--socket", socket_path,
            "--duration", "86400", "--set", "rt.on_failure=refuse", "--set", f"rt.cpu={cpu}"]


def measure_block(build, socket_path, scratch, pair, condition, block_s, settle_s):
    """One block, its start and end marked in the telemetry; with the load, started before and stopped after."""
    load = LiveViewLoad(build, socket_path, scratch) if condition == "with" else None
    try:
        time.sleep(settle_s)
        before = load.snapshot() if load else None
        busy_before = machine_busy_jiffies()
        start_t = mark(socket_path, f"block {pair} {condition} start")
        time.sleep(block_s)
        end_t = mark(socket_path, f"block {pair} {condition} end")
        busy_after = machine_busy_jiffies()
        block = {"pair": pair, "condition": condition, "start_t_s": start_t, "end_t_s": end_t,
                 "machine_busy_percent": (busy_after[0] - busy_before[0]) /
                 max(busy_after[1] - busy_before[1], 1) * 100.0, "load_average_1": os.getloadavg()[0]}
        if load:
            block["load"] = load_figures(before, load.snapshot())
    finally:
        if load:
            load.close()
    if load:
        time.sleep(settle_s)  # the teardown is not the next block's
    return block


def run(build, config, out_dir, pairs=16, block_s=8.0, settle_s=2.0, seed=1):
    """The interleaved comparison; returns the figures (a dict for JSON)."""
    scratch = tempfile.mkdtemp(prefix="rispa-live-view-")  # 0700: rispad refuses a socket dir others can write
    socket_path = os.path.join(scratch, "rispad.sock")
    telemetry = os.path.join(out_dir, "live_view.csv")
    cpu = os.cpu_count() - 1  # the board pins the loop to its last core (config/rispa.toml, cpu = 3 of 4)
    rispad = subprocess.Popen(bench_command(build, config, telemetry, socket_path, cpu),
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    order_rng = random.Random(seed)
    started = time.monotonic()
    blocks, loads, load_average = [], [], []
    try:
        for _ in range(200):
            if os.path.exists(socket_path) or rispad.poll() is not None:
                break
            time.sleep(0.05)
        if rispad.poll() is not None:
            raise RuntimeError("rispad ended before its socket appeared")
        time.sleep(1.0)  # self-test and arming
        rt_thread = realtime_thread(rispad.pid)
        if rt_thread is None:
            raise RuntimeError("rispad has no SCHED_FIFO thread: the comparison needs its real-time settings")
        for pair in range(pairs):
            for condition in order_rng.sample(CONDITIONS, 2):
                blocks.append(measure_block(build, socket_path, scratch, pair, condition, block_s, settle_s))
                load_average.append(blocks[-1]["load_average_1"])
                if "load" in blocks[-1]:
                    loads.append(blocks[-1]["load"])
                print(f"  pair {pair + 1}/{pairs}: {condition:<7} (load average {load_average[-1]:.1f}, "
                      f"{time.monotonic() - started:.0f} s)", flush=True)
    finally:
        rispad.send_signal(signal.SIGTERM)
        log = rispad.communicate(timeout=30)[0]
    if rispad.returncode != 0:
        raise RuntimeError(f"rispad failed ({rispad.returncode}):\n{log[-4000:]}")
    rt_line = next((line for line in log.splitlines() if "real-time set-up" in line), "")
    columns = rispa_metrics.load(telemetry)
    for block in blocks:
        block.update(block_latency(columns, block["start_t_s"], block["end_t_s"]))
    return summarise(blocks, loads, rt_line, rt_thread, load_average, block_s, settle_s, seed)


def summarise(blocks, loads, rt_line, rt_thread, load_average, block_s, settle_s, seed):
    comparison = compare_blocks(blocks, seed=seed)
    rates = np.array([load["subscriber_rates_hz"] for load in loads])  # blocks x subscribers
    page_rates = [load["page_rate_hz"] for load in loads]
    verified = bool(rates.min() >= 0.95 * RATE_HZ and min(page_rates) >= 0.9 * RATE_HZ)
    figures = {
        "method": f"{len(blocks)} blocks of {block_s:g} s in one rispad run, pairs in seeded random order "
                  f"(seed {seed}), load started/stopped {settle_s:g} s outside each block",
        "rispad_rt_setup": rt_line.strip().removeprefix("rispad: "),
        "rispad_rt_thread": rt_thread,
        "block_s": block_s, "pairs": len(blocks) // 2,
        # The keys scripts/readme_results.py reads: p99 is the median of the block p99s.
        "without": {"p99": comparison["without"]["block_p99_us"]["median"],
                    "median": comparison["without"]["block_median_us"]["median"], **comparison["without"]},
        "with_page_and_5_subscribers_at_50_hz": {"p99": comparison["with"]["block_p99_us"]["median"],
                                                 "median": comparison["with"]["block_median_us"]["median"],
                                                 **comparison["with"]},
        "ratio_p99": comparison["ratio_of_median_block_p99"],
        "paired_p99_ratio": comparison["paired_p99_ratio"],
        "verdict": comparison["verdict"],
        "rispa_web_peak_rss_mib": max(load["web_peak_rss_kib"] for load in loads) / 1024.0,
        "rispa_web_cpu_percent_of_one_core": float(np.mean([load["web_cpu_percent"] for load in loads])),
        "browser_cpu_percent_of_one_core": float(np.mean([load["browser_cpu_percent"] for load in loads])),
        "subscriber_rate_hz": {"min_per_subscriber": rates.min(axis=0).tolist(),
                               "median_per_subscriber": np.median(rates, axis=0).tolist(),
                               "skipped_total": int(sum(sum(load["subscriber_skipped"]) for load in loads))},
        "page_rate_hz": spread(page_rates),
        "load_verified": verified,
        "machine_load_average_1": spread(load_average),
        "machine_busy_percent": {condition: spread([b["machine_busy_percent"] for b in blocks
                                                    if b["condition"] == condition]) for condition in CONDITIONS},
        "blocks": blocks,
    }
    return figures

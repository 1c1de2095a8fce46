"""Tests of the statistics of scripts/live_view_bench.py ((i) of scripts/bench): block figures from telemetry
and the comparison of the two conditions, on hand-made numbers whose answer is known."""
import os
import sys

import numpy as np
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
import live_view_bench  # noqa: E402


def blocks_of(without_p99, with_p99):
    blocks = []
    for pair, (off, on) in enumerate(zip(without_p99, with_p99)):
        blocks.append({"pair": pair, "condition": "without", "p99_us": off, "median_us": off / 4})
        blocks.append({"pair": pair, "condition": "with", "p99_us": on, "median_us": on / 4})
    return blocks


def test_block_latency_takes_only_the_rows_of_its_window():
    columns = {"t": np.arange(0.0, 10.0, 0.02), "latency_us": np.full(500, 50.0)}
    columns["latency_us"][(columns["t"] >= 2.0) & (columns["t"] < 4.0)] = np.arange(100.0)
    block = live_view_bench.block_latency(columns, 2.0, 4.0)
    assert block["periods"] == 100
    assert block["max_us"] == 99.0
    assert block["p99_us"] == pytest.approx(np.percentile(np.arange(100.0), 99))
    assert block["median_us"] == pytest.approx(49.5)


def test_block_latency_refuses_an_empty_window():
    columns = {"t": np.arange(0.0, 1.0, 0.02), "latency_us": np.ones(50)}
    with pytest.raises(ValueError, match="no telemetry rows"):
        live_view_bench.block_latency(columns, 5.0, 6.0)


def test_equal_conditions_are_within_the_limit():
    rng = np.random.default_rng(3)
    noise = rng.uniform(100, 300, size=16)
    result = live_view_bench.compare_blocks(blocks_of(noise, noise * 1.01))
    assert result["ratio_of_median_block_p99"] == pytest.approx(1.01)
    assert result["paired_p99_ratio"]["median"] == pytest.approx(1.01)
    low, high = result["paired_p99_ratio"]["median_95_percent_interval"]
    assert low == pytest.approx(1.01) and high == pytest.approx(1.01)
    assert result["verdict"].startswith("within 1.10")
    assert result["paired_p99_ratio"]["pairs_with_above_without"] == 16


def test_a_load_that_doubles_the_p99_is_above_the_limit():
    rng = np.random.default_rng(4)
    noise = rng.uniform(100, 300, size=16)
    result = live_view_bench.compare_blocks(blocks_of(noise, noise * rng.uniform(1.8, 2.2, size=16)))
    assert 1.8 <= result["paired_p99_ratio"]["median"] <= 2.2
    assert result["verdict"].startswith("above 1.10")
    assert result["paired_p99_ratio"]["wilcoxon_signed_rank_p"] < 0.01


def test_noise_larger_than_the_effect_is_inconclusive():
    without = [100, 200, 100, 200, 100, 200, 100, 200]
    with_load = [200, 100, 200, 100, 200, 100, 200, 100]  # ratios 2 and 0.5, half each
    result = live_view_bench.compare_blocks(blocks_of(without, with_load))  # 8 pairs: enough for a verdict
    assert result["verdict"].startswith("inconclusive")
    assert result["without"]["block_p99_us"]["median"] == 150.0
    assert result["without"]["block_p99_us"]["iqr"] == 100.0


def test_a_pair_missing_a_condition_is_refused():
    blocks = blocks_of([100, 200], [100, 200])[:-1]
    with pytest.raises(ValueError, match="every pair"):
        live_view_bench.compare_blocks(blocks)


def test_load_figures_are_rates_over_the_block():
    before = {"wall_s": 10.0, "page_samples": 100, "received": [0, 5], "skipped": [0, 0], "web_cpu_s": 1.0,
              "browser_cpu_s": 2.0, "web_peak_kib": 8000}
    after = {"wall_s": 12.0, "page_samples": 200, "received": [100, 105], "skipped": [0, 3], "web_cpu_s": 1.1,
             "browser_cpu_s": 2.5, "web_peak_kib": 9000}
    figures = live_view_bench.load_figures(before, after)
    assert figures["page_rate_hz"] == 50.0
    assert figures["subscriber_rates_hz"] == [50.0, 50.0]
    assert figures["subscriber_skipped"] == [0, 3]
    assert figures["web_cpu_percent"] == pytest.approx(5.0)
    assert figures["browser_cpu_percent"] == pytest.approx(25.0)


def test_too_few_pairs_give_no_verdict():
    result = live_view_bench.compare_blocks(blocks_of([100, 200, 150], [300, 600, 450]))
    assert result["verdict"].startswith("too few pairs")

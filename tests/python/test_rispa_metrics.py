"""Tests of scripts/rispa_metrics.py: its definitions on small hand-made files, and the values pinned on
tests/data/telemetry_regulation.csv, which the C++ test tests/firmware/daemon/test_metrics_fixture.cpp
checks against the same JSON."""
import json
import math
import os
import shutil
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
import rispa_metrics  # noqa: E402

DATA = os.path.join(ROOT, "tests", "data", "telemetry_regulation")


def write(tmp_path, text, name="run.csv"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return str(path)


def test_pinned_values_of_the_fixture():
    with open(DATA + ".metrics.json", encoding="utf-8") as handle:
        pinned = json.load(handle)
    window = pinned["window"]
    summary, *_ = rispa_metrics.summarise(rispa_metrics.load(DATA + ".csv"), "pin", start=window["from_s"],
                                          end=window["to_s"], skip_s=window["skip_s"], target_mm=15.0)
    for key in ("rmse_mm", "max_error_mm", "terminal_mm", "control_norm_kpa"):
        assert summary[key] == pytest.approx(pinned[key], rel=1e-12), key
    assert summary["control_norm"] == pytest.approx(pinned["control_norm"], rel=1e-12)
    assert summary["window_s"] == pinned["window_s"]
    assert summary["position_source"] == "true"


def test_definitions_on_a_hand_made_run(tmp_path):
    # Two HCS, four rows: errors (1, -1, 1, -1) on HCS 1 and 0 on HCS 2; commands 3 and 4 kPa throughout.
    text = "t,state,ref1,ref2,true1,true2,cmd1,cmd2,faults\n"
    for k in range(4):
        text += f"{0.02 * (k + 1):.2f},running,5,5,{6 if k % 2 == 0 else 4},5,3,4,\n"
    summary, *_ = rispa_metrics.summarise(rispa_metrics.load(write(tmp_path, text)), "hand")
    assert summary["rmse_mm"] == [1.0, 0.0]
    assert summary["max_error_mm"] == [1.0, 0.0]
    assert summary["terminal_mm"] == [1.0, 0.0]
    assert summary["control_norm_kpa"] == [pytest.approx(6.0), pytest.approx(8.0)]  # sqrt(4 * 9), sqrt(4 * 16)
    assert summary["control_norm"] == pytest.approx(7.0)                            # their mean, not sqrt(36 + 64)
    assert summary["faults"] == 0
    # skip_s leaves the first row out of RMSE and maximum, not out of the control norm.
    summary, *_ = rispa_metrics.summarise(rispa_metrics.load(write(tmp_path, text)), "hand", skip_s=0.05)
    assert summary["rmse_mm"][0] == 1.0 and summary["control_norm_kpa"][0] == pytest.approx(6.0)


def test_rise_and_settling_on_a_ramp(tmp_path):
    text = "t,ref1,true1,cmd1\n" + "".join(f"{k * 0.1:.1f},10,{min(k, 10):d},0\n" for k in range(21))
    summary, *_ = rispa_metrics.summarise(rispa_metrics.load(write(tmp_path, text)), "ramp", target_mm=10.0)
    assert summary["rise_s"] == [pytest.approx(0.8)]        # 1 mm (10 %) at 0.1 s, 9 mm (90 %) at 0.9 s
    assert summary["within_0p3_s"] == [pytest.approx(1.0)]  # 10 mm from 1.0 s on
    assert summary["terminal_to_target_mm"] == [0.0]


def test_header_comments_and_quoted_text_columns(tmp_path):
    text = ('# rispad 1.0, config sha256 ...\n# [model] ...\n'
            't,ref1,true1,cmd1,marker\n0.02,1,1,2,\n0.04,1,2,2,"meal added, 200 ml"\n')
    columns = rispa_metrics.load(write(tmp_path, text))
    assert list(columns["marker"]) == ["", "meal added, 200 ml"]
    summary, *_ = rispa_metrics.summarise(columns, "c")
    assert summary["rmse_mm"] == [pytest.approx(math.sqrt(0.5))]


def test_header_entries_and_phase_spans(tmp_path):
    text = ('# protocol.phase1.name = "healthy"\n# telemetry.every = 1\n'
            't,ref1,true1,cmd1,phase,marker\n0.02,1,1,2,0,\n0.04,1,1,2,1,\n0.06,1,1,2,1,\n0.08,1,1,2,2,\n')
    path = write(tmp_path, text)
    assert rispa_metrics.header(path) == {"protocol.phase1.name": "healthy", "telemetry.every": "1"}
    assert rispa_metrics.phase_spans(rispa_metrics.load(path)) == [(1, 0.04, 0.06), (2, 0.08, 0.08)]


@pytest.mark.skipif(shutil.which("zstd") is None, reason="zstd CLI not installed")
def test_a_zstd_file_reads_as_its_text(tmp_path):
    text = '# file.sequence = 1\nt,ref1,true1,cmd1,marker\n0.02,1,1,2,\n0.04,1,2,2,\n'
    plain = write(tmp_path, text)
    subprocess.run(["zstd", "-q", plain, "-o", plain + ".zst"], check=True)
    packed, unpacked = rispa_metrics.load(plain + ".zst"), rispa_metrics.load(plain)
    assert packed.keys() == unpacked.keys()
    assert all(list(packed[k]) == list(unpacked[k]) for k in packed)
    with pytest.raises(rispa_metrics.TelemetryError, match="zstd cannot decompress"):
        rispa_metrics.load(write(tmp_path, text, name="not.csv.zst"))


@pytest.mark.parametrize("text, message", [
    ("", "no header line"),
    ("x,y\n1,2\n", "no 't' column"),
    ("t,ref1\n", "no telemetry rows"),
    ("t,ref1,true1,cmd1\n0.02,1,1\n", "data row 1 has 3 fields, the header 4"),
    ("t,ref1,true1,cmd1\n0.02,1,abc,1\n", "column 'true1'"),
])
def test_bad_files_are_named(tmp_path, text, message):
    path = write(tmp_path, text)
    with pytest.raises(rispa_metrics.TelemetryError) as error:
        rispa_metrics.load(path)
    assert path in str(error.value) and message in str(error.value)


def test_an_empty_window_is_an_error(tmp_path):
    columns = rispa_metrics.load(write(tmp_path, "t,ref1,true1,cmd1\n0.02,1,1,1\n"))
    with pytest.raises(rispa_metrics.TelemetryError, match="holds no telemetry rows"):
        rispa_metrics.summarise(columns, "late", start=5.0)


def test_command_variation(tmp_path):
    # Commands 0, 2, 1, 4 kPa: total variation 2 + 1 + 3; skip_s leaves the first row (and its step) out.
    text = "t,ref1,true1,cmd1\n" + "".join(f"{0.02 * k:.2f},5,5,{u}\n" for k, u in enumerate((0, 2, 1, 4)))
    summary, *_ = rispa_metrics.summarise(rispa_metrics.load(write(tmp_path, text)), "tv")
    assert summary["command_variation_kpa"] == [pytest.approx(6.0)]
    summary, *_ = rispa_metrics.summarise(rispa_metrics.load(write(tmp_path, text)), "tv", skip_s=0.01)
    assert summary["command_variation_kpa"] == [pytest.approx(4.0)]

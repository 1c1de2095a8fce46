#!/usr/bin/python3
"""The long-trajectory figures of README: a trajectory file of HOURS (a wave that never repeats,
make_trajectory.py) tracked through rispad in virtual time on config/sim.toml, then loaded over the socket in
real time.

    scripts/long_trajectory.py --build build [--hours 4] [--work /tmp/rispa-long]

Prints the tracking RMSE per hour (true - ref over the 5 HCS, the first 300 s of the start from rest left out),
rispad's peak resident size (VmHWM, from wait4), the wall time of the run, and the wall time from
`rispactl program trajectory file=...` to a status that shows the trajectory running with non-zero set-points.
"""
import argparse
import csv
import json
import math
import os
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def hourly_rmse(path):
    sums = {}
    with open(path) as f:
        for row in csv.DictReader(line for line in f if not line.startswith("#")):
            if row["state"] != "running":
                continue
            t = float(row["program_t"])
            if t < 300.0:
                continue
            s = sums.setdefault(int(t // 3600.0), [0.0, 0])
            for i in range(1, 6):
                s[0] += (float(row[f"true{i}"]) - float(row[f"ref{i}"])) ** 2
                s[1] += 1
    return {h: math.sqrt(v[0] / v[1]) for h, v in sorted(sums.items())}


def first_motion(rispad, rispactl, trajectory, work):
    sock = os.path.join(work, "rispad.sock")
    daemon = subprocess.Popen([rispad, "--config", os.path.join(ROOT, "config/sim.toml"), "--socket", sock,
                               "--program", '{"type":"regulation","target_mm":[0],"time_s":1}'],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        for _ in range(500):
            if os.path.exists(sock):
                break
            time.sleep(0.01)
        time.sleep(1.5)  # past the self-test and the first program
        started = time.monotonic()
        reply = subprocess.run([rispactl, "--socket", sock, "program", "trajectory", f"file={trajectory}"],
                               capture_output=True, text=True, check=True)
        replied = time.monotonic() - started
        moving = None
        while time.monotonic() - started < 30.0:
            status = json.loads(subprocess.run([rispactl, "--socket", sock, "status"], capture_output=True,
                                               text=True, check=True).stdout)
            if status["program"]["type"] == "trajectory" and status["state"] == "running" and \
                    max(status["command_kpa"]) > 0.0:
                moving = time.monotonic() - started
                break
        return replied, moving, json.loads(reply.stdout)
    finally:
        daemon.terminate()
        daemon.wait()


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--build", default=os.path.join(ROOT, "build"))
    parser.add_argument("--hours", type=float, default=4.0)
    parser.add_argument("--work", default="/tmp/rispa-long")
    args = parser.parse_args()
    os.makedirs(args.work, exist_ok=True)
    rispad = os.path.join(args.build, "firmware/rispad/rispad")
    rispactl = os.path.join(args.build, "firmware/rispactl/rispactl")
    trajectory = os.path.join(args.work, "wave.csv")
    telemetry = os.path.join(args.work, "telemetry.csv")
    subprocess.run([sys.executable, os.path.join(ROOT, "scripts/make_trajectory.py"), trajectory,
                    "--hours", str(args.hours)], check=True)
    program = json.dumps({"type": "trajectory", "file": trajectory})
    started = time.monotonic()
    run = subprocess.Popen([rispad, "--config", os.path.join(ROOT, "config/sim.toml"), "--virtual-time",
                            "--duration", str(args.hours * 3600.0 + 10.0), "--telemetry", telemetry,
                            "--program", program, "--socket", os.path.join(args.work, "virtual.sock")],
                           stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(run.pid, 0)
    wall = time.monotonic() - started
    err = run.stderr.read().decode()
    if os.waitstatus_to_exitcode(status) != 0:
        sys.exit("rispad failed:\n" + err)
    print(f"trajectory: {os.path.getsize(trajectory) / 1e6:.1f} MB, {args.hours} h at 50 Hz")
    print(f"virtual-time run: {wall:.1f} s wall ({args.hours * 3600.0 / wall:.0f}x real time), "
          f"peak RSS (VmHWM) {usage.ru_maxrss / 1024.0:.1f} MiB, faults in the log: {err.count('fault ')}")
    for hour, rmse in hourly_rmse(telemetry).items():
        print(f"  hour {hour + 1}: RMSE {rmse:.4f} mm")
    replied, moving, reply = first_motion(rispad, rispactl, trajectory, args.work)
    print(f"rispactl program trajectory: reply after {replied:.2f} s ({reply.get('ok')}), running with non-zero "
          f"set-points after {moving:.2f} s" if moving is not None else "never moved")


if __name__ == "__main__":
    main()

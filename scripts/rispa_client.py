#!/usr/bin/python3
"""Example: script an experiment against rispad's command socket.

Loads a preset, arms, records the subscription's samples for a while, disarms, and writes the samples
as CSV with the RMS tracking error per HCS. One JSON object per line each way (firmware/rispad/README.md,
"Subscriptions"):

    scripts/rispa_client.py --socket /run/rispa/rispad.sock --preset normal --seconds 30 --out run.csv
"""
import argparse
import csv
import json
import math
import socket
import sys


class Rispad:
    """One connection to rispad's socket: send a request, read the reply lines."""

    def __init__(self, path, timeout_s=30.0):
        self.sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        self.sock.settimeout(timeout_s)
        self.sock.connect(path)
        self.lines = self.sock.makefile("r", encoding="utf-8")

    def request(self, **request):
        self.sock.sendall((json.dumps(request) + "\n").encode())
        return self.next()

    def next(self):
        line = self.lines.readline()
        if not line:
            raise ConnectionError("rispad closed the connection")
        return json.loads(line)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--socket", default="/run/rispa/rispad.sock")
    parser.add_argument("--preset", default="normal", help="normal, dumping, gastroparesis, dyspepsia")
    parser.add_argument("--seconds", type=float, default=10.0)
    parser.add_argument("--rate", type=float, default=10.0, help="samples per second")
    parser.add_argument("--out", default="experiment.csv")
    args = parser.parse_args()

    control = Rispad(args.socket)
    reply = control.request(cmd="program", type="preset", name=args.preset)  # while running: takes over at once
    if not reply.get("ok"):
        sys.exit(f"program: {reply.get('error')}")
    if reply["state"] != "running":
        reply = control.request(cmd="arm")
        if not reply.get("ok"):
            sys.exit(f"arm: {reply.get('error')}")

    stream = Rispad(args.socket, timeout_s=5.0)
    subscribed = stream.request(cmd="subscribe", rate_hz=args.rate, status_hz=0,
                                fields=["state", "position_mm", "reference_mm", "command_kpa"])
    if not subscribed.get("ok"):
        sys.exit(f"subscribe: {subscribed.get('error')}")
    samples = []
    while not samples or samples[-1]["t_s"] - samples[0]["t_s"] < args.seconds:
        line = stream.next()
        if line["type"] == "sample":
            samples.append(line)
    control.request(cmd="disarm")

    hcs = subscribed["hcs"]
    with open(args.out, "w", newline="") as out:
        writer = csv.writer(out)
        writer.writerow(["t_s", "state"] + [f"{name}{i + 1}" for name in ("pos_mm", "ref_mm", "cmd_kpa")
                                             for i in range(hcs)])
        for s in samples:
            writer.writerow([s["t_s"], s["state"]] + s["position_mm"] + s["reference_mm"] + s["command_kpa"])
    skipped = samples[-1]["skipped"]
    print(f"{len(samples)} samples over {samples[-1]['t_s'] - samples[0]['t_s']:.1f} s "
          f"({skipped} skipped) written to {args.out}")
    for i in range(hcs):
        rms = math.sqrt(sum((s["position_mm"][i] - s["reference_mm"][i]) ** 2 for s in samples) / len(samples))
        print(f"HCS {i + 1}: RMS tracking error {rms:.2f} mm")


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""What the Python client adds to a recognition, against the C++ client, on loopback.

Starts silhouette-server (its shipped person class) on a free port, writes one demo room
with silhouette-sim (361 x 500, the 3DLS's grid), then recognises it N times, one call
at a time, with silhouette-load --scan (C++ gRPC, the CLI's conversion) and with the
Python client (the organized numpy array of the same file, and the file itself, read by
the server). Prints each p50 / p90 and the Python p50 minus the C++ p50.

Usage: bench/python_client_overhead.py --build-dir build [--requests 200]
Needs the package installed (pip install ./client/python) in the python3 that runs it.
"""

from __future__ import annotations

import argparse
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "client" / "python" / "tests"))
from conftest import Server  # noqa: E402  (the tests' server fixture, as a class)
from test_client import read_pcd_xyz  # noqa: E402

from silhouette_client import Client  # noqa: E402


def percentile(values, q):
    values = sorted(values)
    return values[min(len(values) - 1, int(q * len(values)))]


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--build-dir", type=Path, required=True)
    parser.add_argument("--requests", type=int, default=200)
    args = parser.parse_args()
    bin_dir = args.build_dir.resolve() / "bin"
    import conftest
    conftest.BIN_DIR = bin_dir
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        scan = tmp / "room.pcd"
        subprocess.run([str(bin_dir / "silhouette-sim"), "demo", "--index", "3", "--seed", "99",
                        "--out", str(scan)], check=True, stdout=subprocess.DEVNULL)
        server = Server(tmp / "store.db")
        try:
            load = subprocess.run(
                [str(bin_dir / "silhouette-load"), "--server", server.address, "--scan",
                 str(scan), "--concurrency", "1", "--requests", str(args.requests),
                 "--warmup", "10"], check=True, capture_output=True, text=True).stdout
            cpp_p50 = float(re.search(r"p50 ([\d.]+) ms", load).group(1))
            cpp_p90 = float(re.search(r"p90 ([\d.]+) ms", load).group(1))
            points, pose = read_pcd_xyz(scan, with_pose=True)
            results = {}
            with Client(server.address) as client:
                for label, sent, sent_pose in (("numpy array", points, pose),
                                               ("scan file", scan, None)):
                    for _ in range(10):
                        client.recognize(sent, sensor_pose=sent_pose)
                    times = []
                    for _ in range(args.requests):
                        t0 = time.perf_counter()
                        client.recognize(sent, sensor_pose=sent_pose)
                        times.append(1000 * (time.perf_counter() - t0))
                    results[label] = (statistics.median(times), percentile(times, 0.9))
        finally:
            server.stop()
    print(f"scan {points.shape[1]} x {points.shape[0]}, {args.requests} requests, one at a time")
    print(f"C++ (silhouette-load --scan): p50 {cpp_p50:.2f} ms  p90 {cpp_p90:.2f} ms")
    for label, (p50, p90) in results.items():
        print(f"Python, {label:12s}: p50 {p50:.2f} ms  p90 {p90:.2f} ms  "
              f"(p50 {p50 - cpp_p50:+.2f} ms against C++)")
    return 0


if __name__ == "__main__":
    sys.exit(main())

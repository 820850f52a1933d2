#!/usr/bin/python3
"""Person recognition on the range evaluation's own generated scans, measured the way a
user gets it: the scans written by `silhouette-eval range-scans` (the fixed splits and
seeds of docs/EVALUATION_RANGE.md), a silhouette-server with a throw-away store, and the
`silhouette` client. Scoring as bench/heldout_range.py (a person is found when a
detection's centroid lies in its labelled points' box grown by 0.15 m).

    /usr/bin/python3 bench/generated_range.py --build-dir build --split dev --protocol wild \
        [--sensor lidar64|depthcam] [--train-scans N [--export-class FILE]] [--json-out FILE]

The test scans are the evaluation's detection scans (the test stream of the split from
index 1,000,000). Without --train-scans the server's first-start class is measured (the
shipped person model, or --server-arg=--seed-class=FILE); with it, a class registered
from the first N scans of the split's training stream (few-shot). Prints a markdown
report; exit code 0 when everything ran, 1 on a data, server or client error.
"""

import argparse
import os
import shutil
import subprocess
import sys
import tempfile

import heldout_range
from heldout_range import markdown, read_labels, run_one, summarise
from silhouette_api import (DataError, RunError, git_commit, labelled_box, machine,
                            read_pcd_points, write_report)

DETECTION_FIRST_INDEX = 1000000


class GeneratedScan:
    """One written scan: its PCD, its person (label 1) and the mesh placed."""

    def __init__(self, folder, name, mesh):
        self.rel = name
        self.name = name
        self.pcd = os.path.join(folder, name + ".pcd")
        self.positive = True
        points, self.width, self.height = read_pcd_points(self.pcd)
        labels = read_labels(os.path.join(folder, name + ".labels"), self.width * self.height)
        indices = [i for i, v in enumerate(labels) if v == 1]
        box = labelled_box(points, indices)
        # A person the scanner does not see at all (hidden) keeps a box that holds
        # nothing, so it counts as a positive that is never found.
        if box is None:
            box = [[float("inf")] * 3, [float("-inf")] * 3]
        self.persons = [{"label": 1, "mesh_id": mesh, "indices": indices, "box": box}]

    @property
    def mesh_ids(self):
        return [self.persons[0]["mesh_id"]]


def write_scans(eval_bin, data, split, stream, protocol, first, count, folder, sensor="3dls"):
    """Runs `silhouette-eval range-scans`; returns the scans it wrote, in order."""
    cmd = [eval_bin, "range-scans", "--sensor", sensor, "--split", split, "--stream", stream,
           "--protocol", protocol, "--first", str(first), "--count", str(count), "--out", folder]
    if data:
        cmd += ["--data", data]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        raise RunError(f"{' '.join(cmd)}: exit {proc.returncode}: {proc.stderr.strip()}")
    rows = [line.split("\t") for line in proc.stdout.splitlines()[1:] if line.strip()]
    if len(rows) != count:
        raise DataError(f"range-scans wrote {len(rows)} scans, expected {count}")
    return [GeneratedScan(folder, row[0], row[1]) for row in rows]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--build-dir", required=True, help="build directory with bin/")
    parser.add_argument("--data", help="shared data folder (default: the build's)")
    parser.add_argument("--split", choices=("dev", "test"), default="dev")
    parser.add_argument("--protocol", choices=("paper", "wild"), default="wild")
    parser.add_argument("--count", type=int, default=0,
                        help="test scans (default: the protocol's, paper 30, wild 40)")
    parser.add_argument("--train-scans", type=int, default=0,
                        help="register the class from this many training scans (0: the "
                             "server's first-start class)")
    parser.add_argument("--sensor", choices=("3dls", "lidar64", "depthcam"), default="3dls",
                        help="the scans' sensor (silhouette-eval range-scans --sensor)")
    parser.add_argument("--export-class",
                        help="with --train-scans: export the trained class to this file "
                             "(for bench/real_range.py --class-file)")
    parser.add_argument("--server-arg", action="append", default=[],
                        help="an extra silhouette-server flag (repeatable)")
    parser.add_argument("--json-out", help="write the full report as JSON here")
    args = parser.parse_args(argv)
    count = args.count or (30 if args.protocol == "paper" else 40)
    heldout_range.SERVER_ARGS[:] = args.server_arg
    server_bin = os.path.join(args.build_dir, "bin", "silhouette-server")
    client = os.path.join(args.build_dir, "bin", "silhouette")
    eval_bin = os.path.join(args.build_dir, "bin", "silhouette-eval")
    for b in (server_bin, client, eval_bin):
        if not os.access(b, os.X_OK):
            parser.error(f"--build-dir: {b} is not an executable")
    if args.export_class and not args.train_scans:
        parser.error("--export-class needs --train-scans")
    name = "shipped" if args.train_scans == 0 else f"few-shot-{args.train_scans}"
    workdir = tempfile.mkdtemp(prefix="generated_range.")
    try:
        test = write_scans(eval_bin, args.data, args.split, "test", args.protocol,
                           DETECTION_FIRST_INDEX, count, os.path.join(workdir, "test"),
                           args.sensor)
        train = []
        if args.train_scans:
            train = write_scans(eval_bin, args.data, args.split, "train", args.protocol, 0,
                                args.train_scans, os.path.join(workdir, "train"), args.sensor)
        export = os.path.abspath(args.export_class) if args.export_class else None
        run, rows = run_one((server_bin, client, False), not train, train, test, workdir,
                            export_class=export)
    except (RunError, DataError, subprocess.SubprocessError, OSError, ValueError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    finally:
        shutil.rmtree(workdir, ignore_errors=True)
    report = {
        "format": "silhouette generated_range v1",
        "split": args.split, "protocol_conditions": args.protocol, "sensor": args.sensor,
        "test_scans": count,
        "commit": git_commit(os.path.dirname(os.path.abspath(__file__))),
        "machine": machine(), "server_args": args.server_arg,
        "protocols": [{"protocol": name, "runs": [run], "rows": rows,
                       "summary": summarise(rows, [run])}],
    }
    print(f"split {args.split}, {args.protocol} conditions, sensor {args.sensor}, "
          f"{count} test scans\n")
    write_report(markdown(report), report, args.json_out)
    return 0


if __name__ == "__main__":
    sys.exit(main())

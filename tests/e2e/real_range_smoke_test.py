#!/usr/bin/python3
"""Smoke test of bench/real_range.py: a run on one small real frame (the SemanticKITTI
sweep) through silhouette-server and the silhouette CLI, once with the server's
first-start class and once with that class exported and imported (--class-file). It
checks the report's structure, that the persons and their boxes agree with the .label
file read here independently, that found and fp agree with the decided detections and
those boxes, that the ranking pass contains the decided detections, that both runs
answer the same, and the figures of that known run (the shipped class on a fixed frame:
a change of the pipeline or of models/person.class moves them).

    real_range_smoke_test.py --build-dir BUILD --data .../shared/data

Exit 77 (ctest: skipped) when the data folder is missing; present but unreadable data
fails the test.
"""

import argparse
import json
import math
import os
import shutil
import struct
import subprocess
import sys
import tempfile
import unittest

from known_figures import assert_all_close, assert_close

HERE = os.path.dirname(os.path.abspath(__file__))
BENCH = os.path.join(HERE, "..", "..", "bench")
SCRIPT = os.path.join(BENCH, "real_range.py")
FRAME = "semantickitti_000000"
BIN = "lidar_semantickitti_sample/000000.bin"
ARGS = None
SKIP = 77


def kitti_persons(data):
    """{instance: (points, box)} of the person classes, read without the bench."""
    with open(os.path.join(data, BIN), "rb") as f:
        blob = f.read()
    with open(os.path.join(data, BIN[:-4] + ".label"), "rb") as f:
        labels = f.read()
    n = len(blob) // 16
    assert len(labels) == 4 * n
    out = {}
    for i in range(n):
        (v,) = struct.unpack_from("<I", labels, 4 * i)
        if (v & 0xFFFF) not in (30, 31, 32, 253, 254, 255) or v >> 16 == 0:
            continue
        p = struct.unpack_from("<3f", blob, 16 * i)
        count, lo, hi = out.get(v >> 16, (0, [math.inf] * 3, [-math.inf] * 3))
        out[v >> 16] = (count + 1, [min(a, b) for a, b in zip(lo, p)],
                        [max(a, b) for a, b in zip(hi, p)])
    return n, out


def run_script(*extra, data=None):
    cmd = [sys.executable, "-B", SCRIPT, "--build-dir", ARGS.build_dir,
           "--data", data or ARGS.data, "--frames", FRAME] + list(extra)
    return subprocess.run(cmd, capture_output=True, text=True, timeout=600)


def export_first_start_class(path):
    sys.path.insert(0, BENCH)
    from silhouette_api import Server, run_cli
    client = os.path.join(ARGS.build_dir, "bin", "silhouette")
    workdir = os.path.dirname(path)
    server = Server(os.path.join(ARGS.build_dir, "bin", "silhouette-server"), client, True,
                    workdir)
    try:
        run_cli(client, server.address, ["class", "export", "person", path])
    finally:
        server.stop()


class OneFrame(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="real_smoke.")
        cls.reports, cls.procs = [], []
        class_file = os.path.join(cls.tmp, "person.class")
        export_first_start_class(class_file)
        for extra in ([], ["--class-file", class_file]):
            out = os.path.join(cls.tmp, f"report{len(cls.procs)}.json")
            proc = run_script("--json-out", out, *extra)
            cls.procs.append(proc)
            report = None
            if proc.returncode == 0:
                with open(out) as f:
                    report = json.load(f)
            cls.reports.append(report)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp)

    def setUp(self):
        for proc in self.procs:
            self.assertEqual(proc.returncode, 0, proc.stderr)

    def test_structure(self):
        for r in self.reports:
            self.assertEqual(r["format"], "silhouette real_range v1")
            self.assertEqual([row["frame"] for row in r["rows"]], [FRAME])
            self.assertEqual(r["class"]["name"], "person")
            self.assertGreater(r["class"]["num_examples"], 0)
        self.assertEqual(self.reports[0]["class_source"], "the server's first-start class")
        self.assertTrue(self.reports[1]["class_source"].startswith("imported from "))
        self.assertIn(f"| {FRAME} | ", self.procs[0].stdout)

    def test_persons_match_labels(self):
        n, persons = kitti_persons(ARGS.data)
        row = self.reports[0]["rows"][0]
        self.assertEqual(row["points"], n)
        self.assertEqual(row["persons_labelled"], len(persons))
        minimum = self.reports[0]["min_person_points"]
        self.assertEqual(row["persons"], sum(c >= minimum for c, _, _ in persons.values()))
        by_count = sorted((c, lo, hi) for c, lo, hi in persons.values())
        got = sorted((q["points"], q["box"][0], q["box"][1]) for q in row["person_rows"])
        for (c, lo, hi), (gc, glo, ghi) in zip(by_count, got):
            self.assertEqual(c, gc)
            for a in range(3):
                self.assertAlmostEqual(lo[a], glo[a], places=3)
                self.assertAlmostEqual(hi[a], ghi[a], places=3)

    def test_scoring_matches_boxes(self):
        r = self.reports[0]
        grow = r["box_margin_m"]
        row = r["rows"][0]

        def within(d, q):
            return all(q["box"][0][a] - grow <= d["centroid"][a] <= q["box"][1][a] + grow
                       for a in range(3))
        scored = [q for q in row["person_rows"] if q["scored"]]
        no_person = [d for d in row["decided"]
                     if not any(within(d, q) for q in row["person_rows"])]
        self.assertEqual(row["fp_other"], len(no_person))
        self.assertEqual(row["fp"], row["fp_other"] + row["duplicates"])
        self.assertEqual(row["detections"], len(row["decided"]))
        self.assertEqual(row["found"], sum(q["found"] for q in scored))
        self.assertEqual(row["found"] + row["fp"] + row["on_unscored_person"],
                         row["detections"])
        for q in scored:
            hits = [d["margin"] for d in row["decided"] if within(d, q)]
            if q["found"]:
                self.assertTrue(hits)
            if hits:
                self.assertGreaterEqual(q["best_margin"] + 1e-3, max(hits))
            if q["best_margin"] is not None:
                self.assertTrue(1 <= q["rank"] <= row["contours_scored"])
                self.assertEqual(q["nearest_contour_m"], 0.0)
        self.assertTrue(all(d["margin"] >= -1e-9 for d in row["decided"]))
        self.assertGreaterEqual(row["contours_scored"], row["detections"])
        s = r["summary"]
        self.assertEqual((s["frames"], s["persons"], s["found"], s["fp"]),
                         (1, row["persons"], row["found"], row["fp"]))

    def test_figures_of_the_known_run(self):
        # Known figures: `bench/real_range.py --frames semantickitti_000000` (two runs
        # alike): neither scored person becomes a contour, one false positive.
        r = self.reports[0]
        self.assertEqual((r["class"]["num_examples"], r["class"]["num_positive_contours"],
                          r["class"]["num_negative_contours"]), (161, 451, 3469))
        row = r["rows"][0]
        self.assertEqual((row["persons"], row["found"], row["fp"], row["contours_scored"]),
                         (2, 0, 1, 11))
        self.assertEqual([d["num_points"] for d in row["decided"]], [472])
        assert_all_close(self, [d["margin"] for d in row["decided"]], [1.4844], "decided",
                         digits=4)
        assert_all_close(self, [d["margin"] for d in row["ranked"][:3]],
                         [1.4844, -3.0942, -3.2604], "best ranked margins", digits=4)
        assert_all_close(self, [q["nearest_contour_m"] for q in row["person_rows"]
                                if q["scored"]], [15.404, 14.734], "nearest contours", digits=3)

    def test_imported_class_answers_the_same(self):
        a, b = (r["rows"][0] for r in self.reports)
        for key in ("decided", "person_rows", "contours_scored", "fp", "found"):
            self.assertEqual(a[key], b[key], key)


class BrokenData(unittest.TestCase):
    def test_truncated_scan_fails_naming_the_file(self):
        tmp = tempfile.mkdtemp(prefix="real_broken.")
        try:
            folder = os.path.join(tmp, os.path.dirname(BIN))
            os.makedirs(folder)
            with open(os.path.join(ARGS.data, BIN), "rb") as f:
                blob = f.read()
            with open(os.path.join(tmp, BIN), "wb") as f:
                f.write(blob[:-6])
            proc = run_script(data=tmp)
            self.assertEqual(proc.returncode, 1, proc.stderr)
            self.assertIn("000000.bin", proc.stderr)
            self.assertIn("not a whole number of 16-byte points", proc.stderr)
        finally:
            shutil.rmtree(tmp)

    def test_labels_outside_the_scan_fail(self):
        tmp = tempfile.mkdtemp(prefix="real_broken.")
        try:
            folder = os.path.join(tmp, os.path.dirname(BIN))
            os.makedirs(folder)
            with open(os.path.join(ARGS.data, BIN), "rb") as f:
                blob = f.read()
            with open(os.path.join(tmp, BIN), "wb") as f:  # the first 1000 points only
                f.write(blob[:16000])
            proc = run_script(data=tmp)
            self.assertEqual(proc.returncode, 1, proc.stderr)
            self.assertIn("semantickitti_000000.persons", proc.stderr)
            self.assertIn("outside the scan's 1000 points", proc.stderr)
        finally:
            shutil.rmtree(tmp)


def main():
    global ARGS
    parser = argparse.ArgumentParser()
    parser.add_argument("--build-dir", required=True)
    parser.add_argument("--data", required=True)
    ARGS, rest = parser.parse_known_args()
    if not os.path.isdir(ARGS.data):
        print(f"SKIP: {ARGS.data} is missing")
        return SKIP
    result = unittest.main(argv=[sys.argv[0]] + rest, exit=False).result
    return 0 if result.wasSuccessful() else 1


if __name__ == "__main__":
    sys.exit(main())

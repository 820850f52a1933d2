#!/usr/bin/python3
"""Smoke test of bench/generated_range.py: a tiny few-shot run (a class registered from 3
of the range evaluation's training scans, tested on 2 of its detection scans) through
silhouette-eval range-scans, silhouette-server and the silhouette CLI. It checks the
report's structure and counts, that the person box and the found flag agree with the
labels read here independently, that the default-margin detections are a subset of
the ranking pass, and the figures of that known run (seeded scans, deterministic training
and recognition: a change of the pipeline moves them); and a tiny lidar64 run whose
trained class is exported, with its figures.

    generated_range_smoke_test.py --build-dir BUILD --data SHARED_DATA

Exit 77 (ctest: skipped) when the shared data folder is missing; a folder whose meshes
do not load fails the test.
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
SCRIPT = os.path.join(HERE, "..", "..", "bench", "generated_range.py")
ARGS = None
SKIP = 77


def run_script(*extra, data=None):
    cmd = [sys.executable, "-B", SCRIPT, "--build-dir", ARGS.build_dir,
           "--data", data or ARGS.data] + list(extra)
    return subprocess.run(cmd, capture_output=True, text=True, timeout=900)


def person_box(folder, name):
    """AABB of the points labelled 1, read from the files without the script."""
    with open(os.path.join(folder, name + ".pcd"), "rb") as f:
        blob = f.read()
    body = blob[blob.index(b"DATA binary\n") + len(b"DATA binary\n"):]
    with open(os.path.join(folder, name + ".labels")) as f:
        labels = f.read().split()
    assert len(body) == 12 * len(labels), name
    lo, hi = [math.inf] * 3, [-math.inf] * 3
    for i, label in enumerate(labels):
        if label != "1":
            continue
        p = struct.unpack_from("<3f", body, 12 * i)
        if all(math.isfinite(v) for v in p):
            lo = [min(a, b) for a, b in zip(lo, p)]
            hi = [max(a, b) for a, b in zip(hi, p)]
    return lo, hi


class TinyFewShotRun(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="generated_smoke.")
        out = os.path.join(cls.tmp, "report.json")
        cls.proc = run_script("--split", "dev", "--protocol", "paper", "--count", "2",
                              "--train-scans", "3", "--json-out", out)
        cls.report = None
        if cls.proc.returncode == 0:
            with open(out) as f:
                cls.report = json.load(f)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp)

    def setUp(self):
        self.assertEqual(self.proc.returncode, 0, self.proc.stderr)

    def test_structure_and_counts(self):
        r = self.report
        self.assertEqual(r["format"], "silhouette generated_range v1")
        self.assertEqual((r["split"], r["protocol_conditions"], r["test_scans"]),
                         ("dev", "paper", 2))
        p = r["protocols"][0]
        self.assertEqual(p["protocol"], "few-shot-3")
        self.assertEqual([row["scan"] for row in p["rows"]],
                         ["dev-test-paper-1000000", "dev-test-paper-1000001"])
        self.assertEqual([len(row["persons"]) for row in p["rows"]], [1, 1])
        s = p["summary"]
        self.assertEqual((s["test_scans"], s["persons"], s["training_scans"]), (2, 2, 3))
        run = p["runs"][0]
        self.assertEqual(len(run["train"]) + len(run["refused"]), 3)
        self.assertIn("| few-shot-3 | ", self.proc.stdout)

    def test_figures_of_the_known_run(self):
        # Known figures: `bench/generated_range.py --split dev --protocol paper --count 2
        # --train-scans 3` (two runs alike).
        p = self.report["protocols"][0]
        run = p["runs"][0]
        self.assertEqual(run["refused"], [])
        self.assertEqual((run["positive_contours"], run["negative_contours"]), (9, 43))
        assert_close(self, run["training"]["cv_auc"], 0.9974160, "cv_auc")
        assert_close(self, run["training"]["decision_threshold"], -1.1793687, "threshold")
        assert_close(self, run["training"]["expected_recall"], 1.0, "expected_recall")
        self.assertEqual([(r["persons"][0]["points"], r["persons"][0]["found"], r["fp"],
                           r["contours_considered"]) for r in p["rows"]],
                         [(573, True, 0, 10), (5601, True, 2, 12)])
        assert_all_close(self, [r["persons"][0]["best_margin"] for r in p["rows"]],
                         [3.2025, 2.0005], "best margins", digits=4)
        assert_all_close(self, [d["margin"] for r in p["rows"] for d in r["decided"]],
                         [3.2025, 2.0005, 1.0661, 0.8241], "decided margins", digits=4)
        s = p["summary"]
        self.assertEqual((s["found"], s["fp"], s["ranking_negatives"]), (2, 2, 20))
        assert_close(self, s["ranking_auc"], 1.0, "ranking_auc")

    def test_scoring_matches_labels(self):
        folder = os.path.join(self.tmp, "scans")
        proc = subprocess.run(
            [os.path.join(ARGS.build_dir, "bin", "silhouette-eval"), "range-scans", "--data",
             ARGS.data, "--split", "dev", "--stream", "test", "--protocol", "paper",
             "--count", "2", "--out", folder], capture_output=True, text=True)
        self.assertEqual(proc.returncode, 0, proc.stderr)
        p = self.report["protocols"][0]
        for row in p["rows"]:
            lo, hi = person_box(folder, row["scan"])
            person = row["persons"][0]
            for a in range(3):
                self.assertAlmostEqual(person["box"][0][a], lo[a], places=3)
                self.assertAlmostEqual(person["box"][1][a], hi[a], places=3)
            hits = [d for d in row["decided"]
                    if all(lo[a] - 0.15 <= d["centroid"][a] <= hi[a] + 0.15 for a in range(3))]
            self.assertEqual(person["found"], bool(hits))
            self.assertEqual(row["fp"], len(row["decided"]) - (1 if hits else 0))
            self.assertGreaterEqual(row["contours_scored"], row["detections"])


class TinyLidarRunExportsItsClass(unittest.TestCase):
    def test_lidar_scans_train_a_class_that_is_exported(self):
        tmp = tempfile.mkdtemp(prefix="generated_lidar.")
        try:
            out, exported = os.path.join(tmp, "report.json"), os.path.join(tmp, "l.class")
            proc = run_script("--split", "dev", "--protocol", "paper", "--sensor", "lidar64",
                              "--count", "1", "--train-scans", "2", "--export-class",
                              exported, "--json-out", out)
            self.assertEqual(proc.returncode, 0, proc.stderr)
            with open(out) as f:
                r = json.load(f)
            self.assertEqual((r["sensor"], r["test_scans"]), ("lidar64", 1))
            p = r["protocols"][0]
            self.assertEqual([row["scan"] for row in p["rows"]],
                             ["dev-test-lidar64-paper-1000000"])
            run = p["runs"][0]
            # Seeded scans: the first training person gives no contour of its own (too
            # small in its views), the second one trains the class that is exported.
            self.assertEqual((len(run["train"]), len(run["refused"])), (1, 1))
            self.assertNotIn("error", run["training"])
            # Known figures of this command (two runs alike).
            self.assertEqual((run["positive_contours"], run["negative_contours"]), (3, 33))
            assert_close(self, run["training"]["cv_auc"], 1.0, "cv_auc")
            assert_close(self, run["training"]["decision_threshold"], -2.2468567, "threshold")
            row = p["rows"][0]
            self.assertEqual((row["persons"][0]["points"], row["persons"][0]["found"],
                              row["fp"], row["contours_considered"]), (1185, True, 1, 8))
            assert_all_close(self, [d["margin"] for d in row["decided"]], [1.0983, 0.6645],
                             "decided margins", digits=4)
            with open(exported, "rb") as f:
                self.assertEqual(f.read(16), b"SQLite format 3\x00")
        finally:
            shutil.rmtree(tmp)

    def test_export_without_training_is_refused(self):
        proc = run_script("--count", "1", "--export-class", "/nonexistent/x.class")
        self.assertEqual(proc.returncode, 2)
        self.assertIn("--export-class needs --train-scans", proc.stderr)


class BrokenData(unittest.TestCase):
    def test_a_data_folder_without_meshes_fails(self):
        tmp = tempfile.mkdtemp(prefix="generated_broken.")
        try:
            os.makedirs(os.path.join(tmp, "meshes_sweethome3d"))
            with open(os.path.join(tmp, "meshes_sweethome3d", "catalog.tsv"), "w") as f:
                f.write("garbage\n")
            proc = run_script("--count", "1", data=tmp)
            self.assertEqual(proc.returncode, 1)
            self.assertIn("error:", proc.stderr)
        finally:
            shutil.rmtree(tmp)


def main():
    global ARGS
    parser = argparse.ArgumentParser()
    parser.add_argument("--build-dir", required=True)
    parser.add_argument("--data", required=True)
    ARGS, rest = parser.parse_known_args()
    if not os.path.isdir(os.path.join(ARGS.data, "meshes_sweethome3d")):
        print(f"SKIP: {ARGS.data}/meshes_sweethome3d is missing")
        return SKIP
    result = unittest.main(argv=[sys.argv[0]] + rest, exit=False).result
    return 0 if result.wasSuccessful() else 1


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/python3
"""Smoke test of bench/heldout_range.py: a tiny run of the paperlike-to-wild protocol
(class registered from 2 paperlike scans, tested on 1 wild positive and 1 negative)
through silhouette-server and the silhouette CLI. It checks the report's structure and
counts, that both training scans were accepted (their person indices, given in the
.pcd file's order, mark the person), that the person box and the found flag agree with
the labels read here independently, that the default-margin detections agree with the
lowered-margin ranking pass, and the figures of that known run (fixed scans,
deterministic training and recognition: a change of the pipeline moves them).

    heldout_range_smoke_test.py --build-dir BUILD --data .../heldout_dev/range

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
SCRIPT = os.path.join(HERE, "..", "..", "bench", "heldout_range.py")
ARGS = None
SKIP = 77


def person_box(data, rel):
    """AABB of the person's labelled points, read from the files without the script."""
    with open(os.path.join(data, rel + ".json")) as f:
        labels_of_person = [i["label"] for i in json.load(f)["instances"] if i["class"] == "person"]
    with open(os.path.join(data, rel + ".pcd"), "rb") as f:
        blob = f.read()
    body = blob[blob.index(b"DATA binary\n") + len(b"DATA binary\n"):]
    with open(os.path.join(data, rel + ".labels")) as f:
        labels = f.read().split()
    assert len(body) == 12 * len(labels), rel
    lo, hi = [math.inf] * 3, [-math.inf] * 3
    for i, label in enumerate(labels):
        if int(label) not in labels_of_person:
            continue
        p = struct.unpack_from("<3f", body, 12 * i)
        if all(math.isfinite(v) for v in p):
            lo = [min(a, b) for a, b in zip(lo, p)]
            hi = [max(a, b) for a, b in zip(hi, p)]
    return lo, hi


def run_script(*extra, data=None):
    cmd = [sys.executable, "-B", SCRIPT, "--build-dir", ARGS.build_dir,
           "--data", data or ARGS.data] + list(extra)
    return subprocess.run(cmd, capture_output=True, text=True, timeout=600)


class TinyRun(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="heldout_smoke.")
        out = os.path.join(cls.tmp, "report.json")
        cls.proc = run_script("--protocols", "paperlike-to-wild", "--max-train", "2",
                              "--max-test-positives", "1", "--max-test-negatives", "1",
                              "--json-out", out)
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
        self.assertEqual(r["format"], "silhouette heldout_range v1")
        self.assertEqual([p["protocol"] for p in r["protocols"]], ["paperlike-to-wild"])
        p = r["protocols"][0]
        self.assertEqual(len(p["runs"]), 1)
        self.assertEqual([row["scan"] for row in p["rows"]], ["wild/scan000", "wild/scan100"])
        self.assertEqual([row["positive"] for row in p["rows"]], [True, False])
        self.assertEqual([len(row["persons"]) for row in p["rows"]], [1, 0])
        s = p["summary"]
        self.assertEqual((s["test_scans"], s["persons"], s["training_scans"]), (2, 1, 2))
        self.assertIn("| paperlike-to-wild | ", self.proc.stdout)

    def test_training_scans_accepted(self):
        run = self.report["protocols"][0]["runs"][0]
        self.assertEqual(run["refused"], [])
        self.assertEqual(run["train"], ["paperlike/scan000", "paperlike/scan001"])
        self.assertNotIn("error", run["training"])
        self.assertGreaterEqual(run["positive_contours"], 2)
        self.assertGreater(run["training"]["model_version"], 0)

    def test_figures_of_the_known_run(self):
        # Known figures: `bench/heldout_range.py --protocols paperlike-to-wild --max-train 2
        # --max-test-positives 1 --max-test-negatives 1` (two runs alike).
        p = self.report["protocols"][0]
        run = p["runs"][0]
        self.assertEqual((run["positive_contours"], run["negative_contours"]), (6, 27))
        assert_close(self, run["training"]["cv_auc"], 0.9063786, "cv_auc")
        # The calibrated threshold is capped at margin -1.
        assert_close(self, run["training"]["decision_threshold"], -1.0, "threshold")
        assert_close(self, run["training"]["expected_recall"], 0.5, "expected_recall")
        positive, negative = p["rows"]
        self.assertEqual((positive["persons"][0]["points"], positive["persons"][0]["found"],
                          positive["fp"], positive["contours_scored"]), (434, True, 0, 6))
        assert_close(self, positive["persons"][0]["best_margin"], 2.5132, "best margin", digits=4)
        self.assertEqual((negative["fp"], negative["contours_scored"]), (1, 6))
        assert_all_close(self, [d["margin"] for r in p["rows"] for d in r["decided"]],
                         [2.5132, 1.1589], "decided margins", digits=4)
        assert_all_close(self, positive["ranking_negatives"],
                         [-2.6999, -3.599, -4.0242, -4.1099, -5.2886], "ranked negatives",
                         digits=4)
        s = p["summary"]
        self.assertEqual((s["found"], s["fp"], s["ranking_negatives"]), (1, 1, 11))
        assert_close(self, s["ranking_auc"], 1.0, "ranking_auc")

    def test_scoring_matches_labels(self):
        p = self.report["protocols"][0]
        grow = self.report["box_margin_m"]
        found_total = fp_total = 0
        for row in p["rows"]:
            boxes = []
            for person in row["persons"]:
                lo, hi = person_box(ARGS.data, row["scan"].replace("wild/", "wild/positives/"))
                for a in range(3):
                    self.assertAlmostEqual(person["box"][0][a], lo[a], places=3)
                    self.assertAlmostEqual(person["box"][1][a], hi[a], places=3)
                boxes.append((lo, hi))
            hits = [d for d in row["decided"]
                    if any(all(b[0][a] - grow <= d["centroid"][a] <= b[1][a] + grow
                               for a in range(3)) for b in boxes)]
            found = bool(hits) if boxes else None
            if boxes:
                self.assertEqual(row["persons"][0]["found"], found)
                found_total += found
                if hits:  # the decided detection is among the ranked contours
                    self.assertGreaterEqual(row["persons"][0]["best_margin"] + 1e-3,
                                            max(d["margin"] for d in hits))
            self.assertEqual(row["fp"], len(row["decided"]) - (1 if found else 0))
            self.assertEqual(row["fp"], row["fp_other"] + row["duplicates"])
            self.assertTrue(all(d["margin"] >= -1e-9 for d in row["decided"]))
            self.assertGreaterEqual(row["contours_scored"], row["detections"])
            fp_total += row["fp"]
        self.assertEqual(p["summary"]["found"], found_total)
        self.assertEqual(p["summary"]["fp"], fp_total)


class BrokenData(unittest.TestCase):
    def test_truncated_labels_fail_naming_the_file(self):
        tmp = tempfile.mkdtemp(prefix="heldout_broken.")
        try:
            for sub in ("paperlike/positives", "wild/positives", "wild/negatives"):
                os.makedirs(os.path.join(tmp, sub))
                for name in os.listdir(os.path.join(ARGS.data, sub)):
                    os.symlink(os.path.join(ARGS.data, sub, name), os.path.join(tmp, sub, name))
            broken = os.path.join(tmp, "wild", "negatives", "scan102.labels")
            os.unlink(broken)
            with open(broken, "w") as f:
                f.write("0\n1\n")
            proc = run_script("--protocols", "shipped", data=tmp)
            self.assertEqual(proc.returncode, 1)
            self.assertIn("scan102.labels", proc.stderr)
            self.assertIn("2 labels for 180500 points", proc.stderr)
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

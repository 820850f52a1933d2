#!/usr/bin/python3
"""Smoke test of bench/heldout_stereo.py: the whole heldout_dev stereo set (7 objects, 21
train and 21 test pairs) through silhouette-server and the silhouette CLI. It checks the
report's structure and counts, that each row's truth is the pair's truth.json read here
independently, that correct, false positive and miss follow from the answer, and the
figures of the current pipeline (a change in recognition moves them: update them with
the doc). A data folder with a broken pair fails the script.

    heldout_stereo_smoke_test.py --build-dir BUILD --data SHARED_DATA

Exit 77 (ctest: skipped) when heldout_dev/stereo is missing; present but unreadable data
fails the test.
"""

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

from known_figures import assert_close

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(HERE, "..", "..", "bench", "heldout_stereo.py")
ARGS = None
SKIP = 77


def run_script(data, *extra):
    cmd = [sys.executable, "-B", SCRIPT, "--build-dir", ARGS.build_dir, "--data", data]
    return subprocess.run(cmd + list(extra), capture_output=True, text=True, timeout=900)


class WholeSet(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="heldout_stereo_smoke.")
        out = os.path.join(cls.tmp, "report.json")
        cls.proc = run_script(ARGS.data, "--json-out", out)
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
        self.assertEqual(r["format"], "silhouette heldout_stereo v1")
        self.assertEqual(sorted(r["registered"]),
                         ["chair", "cup", "desk", "kettle", "lamp", "table", "vase"])
        pairs = sum(v["pairs"] + len(v["refused"]) for v in r["registered"].values())
        self.assertEqual(pairs, 21)
        self.assertEqual(len(r["rows"]), 21)
        s = r["summary"]
        self.assertEqual(s["correct"] + s["false_positives"] + s["misses"], 21)
        self.assertIn("| 21 | ", self.proc.stdout)

    def test_rows_follow_truth_and_answers(self):
        stereo = os.path.join(ARGS.data, "heldout_dev", "stereo")
        for row in self.report["rows"]:
            with open(os.path.join(stereo, row["pair"], "truth.json")) as f:
                truth = json.load(f)
            self.assertEqual(row["class"], truth["class"])
            self.assertAlmostEqual(row["true_scale_m"], truth["max_pairwise_distance_visible_m"])
            self.assertEqual(row["correct"], row["answer"] == row["class"])
            self.assertEqual(row["false_positive"],
                             bool(row["answer"]) and row["answer"] != row["class"])
            if row["silhouette_scale_m"]:
                self.assertAlmostEqual(
                    row["silhouette_error"],
                    abs(row["silhouette_scale_m"] - row["true_scale_m"]) / row["true_scale_m"])
        # The pairs without their own class: never answered with the left-out class.
        self.assertEqual(len(self.report["negatives"]), 21)
        for row in self.report["negatives"]:
            self.assertNotEqual(row["answer"], row["left_out"])
        for v in self.report["registered"].values():
            for e in v["examples"]:
                with open(os.path.join(stereo, e["pair"], "truth.json")) as f:
                    truth = json.load(f)
                self.assertAlmostEqual(e["true_scale_m"], truth["max_pairwise_distance_visible_m"])

    def test_figures_of_the_current_pipeline(self):
        # Known figures: `bench/heldout_stereo.py` (two runs alike).
        s = self.report["summary"]
        self.assertEqual((s["train_pairs_refused"], s["correct"], s["false_positives"],
                          s["misses"]), (0, 18, 0, 3))
        self.assertEqual((s["negative_pairs"], s["negatives_answered_none"]), (21, 21))
        self.assertEqual((s["train_silhouette_measured"], s["silhouette_scale_measured"],
                          s["scale_measured"]), (21, 20, 14))
        for key, known in (("silhouette_error_median", 0.09143382),
                           ("silhouette_error_p90", 0.40504753),
                           ("scale_error_median", 0.17736880),
                           ("train_silhouette_error_median", 0.03732635),
                           ("train_silhouette_error_p90", 0.09544142)):
            assert_close(self, s[key], known, key)
        self.assertEqual([r["pair"] for r in self.report["rows"] if not r["correct"]],
                         ["test/kettle/pair001", "test/table/pair000", "test/table/pair002"])


class BrokenData(unittest.TestCase):
    def test_a_pair_without_truth_fails(self):
        tmp = tempfile.mkdtemp(prefix="heldout_stereo_broken.")
        try:
            src = os.path.join(ARGS.data, "heldout_dev", "stereo")
            dst = os.path.join(tmp, "heldout_dev", "stereo")
            shutil.copytree(src, dst)
            os.remove(os.path.join(dst, "test", "vase", "pair001", "truth.json"))
            proc = run_script(tmp)
            self.assertEqual(proc.returncode, 1)
            self.assertIn("truth.json is missing", proc.stderr)
        finally:
            shutil.rmtree(tmp)


def main():
    global ARGS
    parser = argparse.ArgumentParser()
    parser.add_argument("--build-dir", required=True)
    parser.add_argument("--data", required=True)
    ARGS, rest = parser.parse_known_args()
    if not os.path.isdir(os.path.join(ARGS.data, "heldout_dev", "stereo")):
        print(f"SKIP: {ARGS.data}/heldout_dev/stereo is missing")
        return SKIP
    result = unittest.main(argv=[sys.argv[0]] + rest, exit=False).result
    return 0 if result.wasSuccessful() else 1


if __name__ == "__main__":
    sys.exit(main())

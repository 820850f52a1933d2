#!/usr/bin/python3
"""Stereo recognition on ../shared/data/heldout_dev/stereo (pairs of an independent
renderer, development data), measured the way a user gets it: a silhouette-server with a
throw-away store and the `silhouette` client. Each object is registered from its train
pairs (`stereo add` with the left mask, one call per pair so that each refusal is seen; the
registered silhouette scale is compared with the truth), then every test pair is
recognised against all registered classes. `--mark box` registers with a box instead of
the mask: the truth's bbox_left_px grown by 4 px on every side (a user's box is not
tight), which the server turns into a mask itself.

    /usr/bin/python3 bench/heldout_stereo.py --build-dir build [--data DIR]
        [--rule fused|thesis] [--mark mask|box] [--json-out FILE]

A test pair is correct when the answer is its object's class; a wrong class is a false
positive, no answer a miss. Then every test pair is recognised once more against the
other classes only (its own left out): a pair without a registered object, where the
right answer is none. The 3D scale D and the silhouette scale of the answer (or of
the best candidate when there is none) are compared with the renderer's truth
(truth.json: max_pairwise_distance_visible_m). The calibration is the pair's calib.json
(P of both cameras), written as an OpenCV FileStorage file for `--calibration`. Prints a
markdown report; exit code 0 when everything ran, 1 on a data, server or client error.
"""

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile

from silhouette_api import (DataError, RunError, Server, fmt, git_commit, machine, run_cli,
                            write_report)


def opencv_calibration(calib_json, path):
    """Writes P1, P2 of a heldout calib.json as an OpenCV FileStorage YAML file."""
    try:
        with open(calib_json) as f:
            c = json.load(f)
        mats = {"P1": c["left"]["P"], "P2": c["right"]["P"]}
    except (OSError, ValueError, KeyError, TypeError) as e:
        raise DataError(f"{calib_json}: no left/right P ({e})") from None
    text = "%YAML:1.0\n---\n"
    for name, m in mats.items():
        if len(m) != 3 or any(len(row) != 4 for row in m):
            raise DataError(f"{calib_json}: {name} is not 3 x 4")
        data = ", ".join(repr(float(v)) for row in m for v in row)
        text += f"{name}: !!opencv-matrix\n   rows: 3\n   cols: 4\n   dt: d\n   data: [ {data} ]\n"
    with open(path, "w") as f:
        f.write(text)


class Pair:
    """One pair folder: its images, mask, truth and calibration (written to workdir)."""

    def __init__(self, folder, workdir):
        self.folder = folder
        self.name = os.path.relpath(folder, os.path.dirname(os.path.dirname(os.path.dirname(
            folder))))
        for f in ("left.png", "right.png", "mask_left.png", "calib.json", "truth.json"):
            if not os.path.isfile(os.path.join(folder, f)):
                raise DataError(f"{folder}: {f} is missing")
        with open(os.path.join(folder, "truth.json")) as f:
            truth = json.load(f)
        self.cls = truth.get("class")
        self.true_scale_m = truth.get("max_pairwise_distance_visible_m")
        self.distance_m = truth.get("distance_m")
        self.bbox = truth.get("bbox_left_px")
        if not self.cls or not isinstance(self.true_scale_m, (int, float)):
            raise DataError(f"{folder}/truth.json: no class or max_pairwise_distance_visible_m")
        self.calibration = os.path.join(workdir, self.name.replace("/", "_") + ".yaml")
        opencv_calibration(os.path.join(folder, "calib.json"), self.calibration)

    def box_arg(self, width=640, height=480):
        """The truth's box [x0, y0, x1, y1] (inclusive) grown by 4 px, as x,y,w,h."""
        if not (isinstance(self.bbox, list) and len(self.bbox) == 4):
            raise DataError(f"{self.folder}/truth.json: no bbox_left_px")
        x0, y0 = max(0, self.bbox[0] - 4), max(0, self.bbox[1] - 4)
        x1, y1 = min(width - 1, self.bbox[2] + 4), min(height - 1, self.bbox[3] + 4)
        return f"{x0},{y0},{x1 - x0 + 1},{y1 - y0 + 1}"

    def args(self):
        return ["--left", os.path.join(self.folder, "left.png"),
                "--right", os.path.join(self.folder, "right.png"),
                "--calibration", self.calibration]


def pairs_of(split_dir, workdir):
    if not os.path.isdir(split_dir):
        raise DataError(f"{split_dir} is missing")
    out = []
    for cls in sorted(os.listdir(split_dir)):
        for p in sorted(os.listdir(os.path.join(split_dir, cls))):
            out.append(Pair(os.path.join(split_dir, cls, p), workdir))
    if not out:
        raise DataError(f"{split_dir} holds no pairs")
    return out


def relative_error(measured, truth):
    return abs(measured - truth) / truth if measured and measured > 0 else None


def percentile(values, q):
    if not values:
        return None
    s = sorted(values)
    return s[min(len(s) - 1, int(round(q * (len(s) - 1))))]


def run(bins, train, test, rule, workdir, mark="mask"):
    server_bin, client = bins
    server = Server(server_bin, client, False, workdir)
    try:
        registered = {}
        for cls in sorted({p.cls for p in train}):
            run_cli(client, server.address, ["class", "create", cls])
            registered[cls] = {"pairs": 0, "refused": [], "examples": []}
        for p in train:
            code, out, err = run_cli(client, server.address,
                                     ["stereo", "add", "--class", p.cls] +
                                     (["--box", p.box_arg()] if mark == "box" else
                                      ["--mask", os.path.join(p.folder, "mask_left.png")]) +
                                     p.args(),
                                     ok_codes=range(256))
            if code == 0:
                registered[p.cls]["pairs"] += 1
                try:
                    example = json.loads(out)["examples"][0]
                except (ValueError, KeyError, IndexError) as e:
                    raise RunError(f"stereo add {p.name}: no example in the answer ({e})") from None
                silhouette = example.get("silhouette_scale_m")
                registered[p.cls]["examples"].append({
                    "pair": p.name, "true_scale_m": p.true_scale_m,
                    "silhouette_scale_m": silhouette, "scale_m": example.get("scale_m"),
                    "silhouette_error": relative_error(silhouette, p.true_scale_m)})
            elif "INVALID_ARGUMENT" in err or "FAILED_PRECONDITION" in err:
                registered[p.cls]["refused"].append({"pair": p.name, "error": err.strip()})
            else:  # not a refusal of the pair: the server or the client failed
                raise RunError(f"stereo add {p.name}: exit {code}: {err.strip()}")
        rows = []
        for p in test:
            args = ["stereo", "recognize"] + p.args()
            if rule:
                args += ["--rule", rule]
            _, out, _ = run_cli(client, server.address, args)
            try:
                answer = json.loads(out)
            except ValueError as e:
                raise RunError(f"stereo recognize {p.name}: output is not JSON ({e})") from None
            candidates = answer.get("candidates", [])
            said = answer.get("class_name", "")
            best = candidates[0] if candidates else {}
            scale = answer.get("scale_m") if said else best.get("scale_m")
            silhouette = answer.get("silhouette_scale_m") if said else best.get(
                "silhouette_scale_m")
            rows.append({
                "pair": p.name, "class": p.cls, "answer": said,
                "correct": said == p.cls, "false_positive": bool(said) and said != p.cls,
                "best_candidate": best.get("class_name", ""), "best_score": best.get("score"),
                "distance_m": p.distance_m, "true_scale_m": p.true_scale_m,
                "scale_m": scale, "scale_error": relative_error(scale, p.true_scale_m),
                "silhouette_scale_m": silhouette,
                "silhouette_error": relative_error(silhouette, p.true_scale_m),
            })
        # Pairs without a registered object: each test pair against the other classes
        # only (its own left out); the right answer is none.
        classes = sorted(registered)
        negatives = []
        for p in test:
            args = ["stereo", "recognize"] + p.args()
            for c in classes:
                if c != p.cls:
                    args += ["--class", c]
            if rule:
                args += ["--rule", rule]
            _, out, _ = run_cli(client, server.address, args)
            said = json.loads(out).get("class_name", "")
            negatives.append({"pair": p.name, "left_out": p.cls, "answer": said})
        return registered, rows, negatives
    finally:
        server.stop()


def summarise(registered, rows, negatives):
    n = len(rows)
    sil = [r["silhouette_error"] for r in rows if r["silhouette_error"] is not None]
    d = [r["scale_error"] for r in rows if r["scale_error"] is not None]
    train = [e["silhouette_error"] for v in registered.values() for e in v["examples"]
             if e["silhouette_error"] is not None]
    return {
        "classes": len(registered),
        "classes_fully_registered": sum(1 for v in registered.values() if not v["refused"]),
        "train_pairs_refused": sum(len(v["refused"]) for v in registered.values()),
        "test_pairs": n, "correct": sum(r["correct"] for r in rows),
        "false_positives": sum(r["false_positive"] for r in rows),
        "misses": sum(1 for r in rows if not r["answer"]),
        "silhouette_scale_measured": len(sil),
        "silhouette_error_median": statistics.median(sil) if sil else None,
        "silhouette_error_p90": percentile(sil, 0.9),
        "scale_measured": len(d),
        "scale_error_median": statistics.median(d) if d else None,
        "train_silhouette_measured": len(train),
        "train_silhouette_error_median": statistics.median(train) if train else None,
        "train_silhouette_error_p90": percentile(train, 0.9),
        "negative_pairs": len(negatives),
        "negatives_answered_none": sum(1 for r in negatives if not r["answer"]),
    }


def pct(v):
    return "-" if v is None else f"{100 * v:.1f} %"


def markdown(report):
    s = report["summary"]
    lines = [
        f"Rule: {report['rule'] or 'the server default'}; train pairs marked by "
        f"{report.get('mark', 'mask')}; {s['classes']} objects, "
        f"{s['classes_fully_registered']} registered from every train pair "
        f"({s['train_pairs_refused']} pairs refused).", "",
        "| test pairs | correct | false positives | no answer | silhouette scale error, "
        "median / 90th pct (measured) | D error, median (measured) |",
        "|---|---|---|---|---|---|",
        f"| {s['test_pairs']} | {s['correct']} | {s['false_positives']} | {s['misses']} | "
        f"{pct(s['silhouette_error_median'])} / {pct(s['silhouette_error_p90'])} "
        f"({s['silhouette_scale_measured']}) | {pct(s['scale_error_median'])} "
        f"({s['scale_measured']}) |", "",
        f"Test pairs recognised without their own class (the right answer is none): "
        f"{s['negatives_answered_none']} of {s['negative_pairs']} answered none.", "",
        f"Registered pairs' silhouette scale against the truth: median error "
        f"{pct(s['train_silhouette_error_median'])}, 90th percentile "
        f"{pct(s['train_silhouette_error_p90'])} ({s['train_silhouette_measured']} pairs).", ""]
    for cls, v in report["registered"].items():
        for r in v["refused"]:
            lines.append(f"- refused: {r['pair']}: {r['error']}")
    lines += ["", "| pair | answer | best candidate | distance m | true scale m | silhouette "
              "scale m | D m |", "|---|---|---|---|---|---|---|"]
    for r in report["rows"]:
        lines.append(f"| {r['pair']} | {r['answer'] or '-'} | {r['best_candidate'] or '-'} | "
                     f"{fmt(r['distance_m'])} | {fmt(r['true_scale_m'])} | "
                     f"{fmt(r['silhouette_scale_m'])} | {fmt(r['scale_m'])} |")
    return "\n".join(lines) + "\n"


def main(argv=None):
    here = os.path.dirname(os.path.abspath(__file__))
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--build-dir", required=True, help="build directory with bin/")
    parser.add_argument("--data", default=os.path.join(here, "..", "..", "shared", "data"),
                        help="shared data folder with heldout_dev/stereo")
    parser.add_argument("--rule", choices=("fused", "thesis"), help="decision rule")
    parser.add_argument("--mark", choices=("mask", "box"), default="mask",
                        help="how the train pairs' object is marked")
    parser.add_argument("--json-out", help="write the full report as JSON here")
    args = parser.parse_args(argv)
    server_bin = os.path.join(args.build_dir, "bin", "silhouette-server")
    client = os.path.join(args.build_dir, "bin", "silhouette")
    for b in (server_bin, client):
        if not os.access(b, os.X_OK):
            parser.error(f"--build-dir: {b} is not an executable")
    workdir = tempfile.mkdtemp(prefix="heldout_stereo.")
    try:
        root = os.path.join(args.data, "heldout_dev", "stereo")
        train = pairs_of(os.path.join(root, "train"), workdir)
        test = pairs_of(os.path.join(root, "test"), workdir)
        registered, rows, negatives = run((server_bin, client), train, test, args.rule, workdir,
                                          args.mark)
    except (RunError, DataError, subprocess.SubprocessError, OSError, ValueError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    finally:
        shutil.rmtree(workdir, ignore_errors=True)
    report = {"format": "silhouette heldout_stereo v1", "rule": args.rule, "mark": args.mark,
              "commit": git_commit(here), "machine": machine(), "registered": registered,
              "rows": rows, "negatives": negatives,
              "summary": summarise(registered, rows, negatives)}
    write_report(markdown(report), report, args.json_out)
    return 0


if __name__ == "__main__":
    sys.exit(main())

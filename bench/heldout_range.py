#!/usr/bin/python3
"""Person recognition on the heldout_dev range scans (an independent simulator), measured
the way a user gets it: a silhouette-server with a throw-away store, driven by the
`silhouette` command-line client (class create, examples add --indices, train,
recognize --json). Protocols and scoring: docs/EVALUATION_HELDOUT.md.

    /usr/bin/python3 bench/heldout_range.py --build-dir build [--json-out FILE]

Prints a markdown report to stdout. Needs only Debian's python3 (no third-party
modules). Exit code 0 when every protocol ran (refused training scans are results, not
errors); 1 when the data cannot be read or the server or a client call fails.
"""

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

from silhouette_api import (DataError, RunError, Server, auc, detections_of, fmt, git_commit,
                            inside, labelled_box, machine, read_pcd_points, run_cli,
                            write_report)

PROTOCOLS = ("paperlike-to-wild", "leave-one-person-out", "shipped")
# A person is found when a detection's centroid lies in the box of its labelled points
# grown by this much on every side (m).
BOX_MARGIN_M = 0.15
# --min-margin of the ranking pass: low enough that every contour with features is
# reported with its c7 margin (sums of a few SVM values stay within +-100).
RANKING_MIN_MARGIN = -1.0e6
PERSON_LABEL_BASE = 100
CLASS = "person"


# ---------------------------------------------------------------------------------------
# Reading the data set


def read_labels(path, n):
    """One integer per point (file order)."""
    try:
        with open(path) as f:
            labels = [int(tok) for tok in f.read().split()]
    except ValueError as e:
        raise DataError(f"{path}: not a list of integers ({e})") from None
    if len(labels) != n:
        raise DataError(f"{path}: {len(labels)} labels for {n} points")
    return labels


class HeldoutScan:
    """One scan: its files, its persons (mesh, label, labelled point indices, box)."""

    def __init__(self, root, rel):
        self.rel = rel  # e.g. "wild/positives/scan003"
        self.name = rel.replace("/positives", "").replace("/negatives", "")
        self.pcd = os.path.join(root, rel + ".pcd")
        self.positive = "/positives/" in rel
        for suffix in (".pcd", ".labels", ".json"):
            if not os.path.isfile(os.path.join(root, rel + suffix)):
                raise DataError(f"{os.path.join(root, rel + suffix)}: missing")
        try:
            with open(os.path.join(root, rel + ".json")) as f:
                meta = json.load(f)
            instances = meta["instances"]
            people = [(i["label"], i["mesh_id"]) for i in instances if i["class"] == CLASS]
        except (OSError, ValueError, KeyError, TypeError) as e:
            raise DataError(f"{rel}.json: {e!r}") from None
        points, self.width, self.height = read_pcd_points(self.pcd)
        labels = read_labels(os.path.join(root, rel + ".labels"), self.width * self.height)
        self.persons = []
        for label, mesh in people:
            if label < PERSON_LABEL_BASE:
                raise DataError(f"{rel}.json: person instance with label {label}")
            indices = [i for i, v in enumerate(labels) if v == label]
            box = labelled_box(points, indices)
            if box is None:
                raise DataError(f"{rel}: person label {label} has no valid point")
            self.persons.append({"label": label, "mesh_id": mesh, "indices": indices, "box": box})
        if self.positive and not self.persons:
            raise DataError(f"{rel}: a positive scan without a person instance")
        if not self.positive and self.persons:
            raise DataError(f"{rel}: a negative scan with a person instance")

    @property
    def mesh_ids(self):
        return sorted({p["mesh_id"] for p in self.persons})


def load_scans(root):
    """paperlike positives, wild positives, wild negatives (sorted by name)."""
    if not os.path.isdir(root):
        raise DataError(f"{root}: not a directory")

    def listed(sub, expect):
        folder = os.path.join(root, sub)
        if not os.path.isdir(folder):
            raise DataError(f"{folder}: missing")
        names = sorted(f[:-4] for f in os.listdir(folder) if f.endswith(".pcd"))
        if len(names) != expect:
            raise DataError(f"{folder}: {len(names)} scans, expected {expect}")
        return [HeldoutScan(root, f"{sub}/{n}") for n in names]

    return (listed("paperlike/positives", 8), listed("wild/positives", 12),
            listed("wild/negatives", 5))


# ---------------------------------------------------------------------------------------
# Server and client


def recognize(client, server, scan, min_margin=None):
    args = ["recognize", scan.pcd, "--class", CLASS]
    if min_margin is not None:
        args.append(f"--min-margin={min_margin}")
    _, out, _ = run_cli(client, server, args)
    try:
        answer = json.loads(out)
    except ValueError as e:
        raise RunError(f"recognize {scan.rel}: output is not JSON ({e})") from None
    return answer


def register(client, server, scans, workdir, rows_reversed=False):
    """Creates the class and adds each scan with its person's points marked (file order;
    `rows_reversed`: bottom row first). Returns (accepted names, refused [{scan, error}],
    positive, negative contours)."""
    run_cli(client, server, ["class", "create", CLASS])
    accepted, refused = [], []
    positives = negatives = 0
    for scan in scans:
        if len(scan.persons) != 1:
            raise DataError(f"{scan.rel}: a training scan needs exactly one person")
        indices_file = os.path.join(workdir, scan.name.replace("/", "_") + ".indices")
        indices = scan.persons[0]["indices"]
        if rows_reversed:
            w, h = scan.width, scan.height
            indices = [(h - 1 - i // w) * w + i % w for i in indices]
        with open(indices_file, "w") as f:
            f.write("\n".join(str(i) for i in indices) + "\n")
        code, out, err = run_cli(client, server,
                                 ["examples", "add", CLASS, scan.pcd, "--indices", indices_file],
                                 ok_codes=(0, 1))
        try:
            answer = json.loads(out)
        except ValueError:
            raise RunError(f"examples add {scan.rel}: exit {code}: {err.strip()}") from None
        if code == 1 and answer.get("refused", 0) == 1:
            # The CLI names the file and the server's reason on stderr.
            reason = [line for line in err.splitlines()
                      if line.strip() and not re.match(r"\d+ of \d+ files refused", line)]
            refused.append({"scan": scan.name, "error": " ".join(" ".join(reason).split())})
            continue
        if code != 0:
            raise RunError(f"examples add {scan.rel}: exit {code}: {err.strip()}")
        accepted.append(scan.name)
        positives += answer["positive_contours"]
        negatives += answer["negative_contours"]
    return accepted, refused, positives, negatives


def train(client, server):
    """The TrainResult; with "error" set when the server refused to train (e.g. every
    training scan was refused)."""
    start = time.monotonic()
    code, out, err = run_cli(client, server, ["train", CLASS], timeout_s=3600,
                             ok_codes=(0, 2 + 9))  # 9: FAILED_PRECONDITION
    wall = time.monotonic() - start
    if code != 0:
        return {"wall_s": round(wall, 2), "error": " ".join(err.split())}
    result = json.loads(out)
    return {"wall_s": round(wall, 2), "server_ms": result.get("duration_ms", 0.0),
            "cv_auc": result.get("cv_auc", 0.0),
            "decision_threshold": result.get("decision_threshold", 0.0),
            "expected_recall": result.get("expected_recall", 0.0),
            "model_version": int(result.get("model_version", 0))}


# ---------------------------------------------------------------------------------------
# Scoring


def score_scan(scan, decided, ranked):
    """One test scan's row. `decided`: the detections at the server's default margin;
    `ranked`: every scored contour (the lowered --min-margin pass)."""
    found = [False] * len(scan.persons)
    fp_other = duplicates = 0
    for d in decided:  # best first
        hits = [k for k, p in enumerate(scan.persons)
                if inside(d["centroid"], p["box"], BOX_MARGIN_M)]
        if not hits:
            fp_other += 1
        elif all(found[k] for k in hits):
            duplicates += 1
        else:
            found[next(k for k in hits if not found[k])] = True
    persons = []
    on_person = [False] * len(ranked)
    for k, p in enumerate(scan.persons):
        margins = []
        for j, d in enumerate(ranked):
            if inside(d["centroid"], p["box"], BOX_MARGIN_M):
                on_person[j] = True
                margins.append(d["margin"])
        persons.append({
            "mesh_id": p["mesh_id"], "label": p["label"], "points": len(p["indices"]),
            "box": [[round(v, 4) for v in p["box"][0]], [round(v, 4) for v in p["box"][1]]],
            "found": found[k],
            "best_margin": round(max(margins), 4) if margins else None,
            "contours_on_person": len(margins),
        })
    negatives = [round(d["margin"], 4) for j, d in enumerate(ranked) if not on_person[j]]
    return {
        "scan": scan.name, "positive": scan.positive, "persons": persons,
        "detections": len(decided), "fp": fp_other + duplicates, "fp_other": fp_other,
        "duplicates": duplicates,
        "decided": [{"margin": round(d["margin"], 4),
                     "centroid": [round(v, 4) for v in d["centroid"]]} for d in decided],
        "ranking_negatives": negatives,
    }


def summarise(rows, runs):
    persons = [p for r in rows for p in r["persons"]]
    found = sum(p["found"] for p in persons)
    fp = sum(r["fp"] for r in rows)
    duplicates = sum(r["duplicates"] for r in rows)
    negatives = [m for r in rows for m in r["ranking_negatives"]]
    value = auc([p["best_margin"] for p in persons], negatives)
    return {
        "test_scans": len(rows), "persons": len(persons), "found": found, "fp": fp,
        "fp_duplicates": duplicates, "fp_other": fp - duplicates,
        "fp_per_10_scans": round(10.0 * fp / len(rows), 3) if rows else None,
        "ranking_auc": round(value, 4) if value is not None else None,
        "ranking_positives": len(persons), "ranking_negatives": len(negatives),
        "persons_without_contour": sum(p["best_margin"] is None for p in persons),
        "contours_considered": sum(r["contours_considered"] or 0 for r in rows),
        "contours_scored": sum(r["contours_scored"] for r in rows),
        "training_scans": sum(len(r["train"]) + len(r["refused"]) for r in runs),
        "training_refused": sum(len(r["refused"]) for r in runs),
        "train_wall_s": round(sum(r["training"]["wall_s"] for r in runs if r["training"]), 2),
        "training_failed": sum(1 for r in runs if r["training"] and "error" in r["training"]),
    }


# ---------------------------------------------------------------------------------------
# Protocols


# Extra silhouette-server flags of every run (--server-arg), e.g. --no-candidate-unions.
SERVER_ARGS = []


def run_one(bins, seed_class, train_scans, test_scans, workdir, fold=None, export_class=None):
    """Registers and trains the class from `train_scans` (or keeps the first-start class),
    recognises `test_scans`; with `export_class`, the trained class is exported there."""
    server_bin, client, rows_reversed = bins
    server = Server(server_bin, client, seed_class, workdir, SERVER_ARGS)
    try:
        run = {"fold": fold, "train": [], "refused": [], "training": None,
               "positive_contours": 0, "negative_contours": 0}
        if train_scans:
            (run["train"], run["refused"], run["positive_contours"],
             run["negative_contours"]) = register(client, server.address, train_scans, workdir,
                                                   rows_reversed)
            run["training"] = train(client, server.address)
            if export_class and "error" not in run["training"]:
                run_cli(client, server.address, ["class", "export", CLASS, export_class])
        else:
            _, out, _ = run_cli(client, server.address, ["class", "get", CLASS])
            info = json.loads(out)
            run["shipped_class"] = {k: info.get(k) for k in
                                    ("name", "active_version", "num_examples", "cv_auc",
                                     "num_positive_contours", "num_negative_contours")}
        rows = []
        untrained = run["training"] is not None and "error" in run["training"]
        for scan in test_scans:
            if untrained:  # no model: nothing can be recognised
                row = score_scan(scan, [], [])
                row.update(contours_considered=None, contours_scored=0, recognize_s=None,
                           fold=fold)
                rows.append(row)
                continue
            start = time.monotonic()
            decided = recognize(client, server.address, scan)
            ranked_answer = recognize(client, server.address, scan, RANKING_MIN_MARGIN)
            row = score_scan(scan, detections_of(decided), detections_of(ranked_answer))
            row["contours_considered"] = ranked_answer.get("contours_considered", 0)
            row["contours_scored"] = len(ranked_answer.get("detections", []))
            row["recognize_s"] = round((time.monotonic() - start) / 2, 3)
            row["fold"] = fold
            rows.append(row)
        return run, rows
    finally:
        server.stop()


def run_protocol(name, data, bins, workdir, limits):
    paperlike, wild_pos, wild_neg = data
    cap = lambda xs, n: xs if n is None else xs[:n]  # noqa: E731
    negatives = cap(wild_neg, limits.max_test_negatives)
    runs, rows = [], []
    if name == "paperlike-to-wild":
        run, got = run_one(bins, False, cap(paperlike, limits.max_train),
                           cap(wild_pos, limits.max_test_positives) + negatives, workdir)
        runs.append(run)
        rows += got
    elif name == "leave-one-person-out":
        positives = paperlike + wild_pos
        meshes = sorted({m for s in positives for m in s.mesh_ids})
        for mesh in meshes:
            held = [s for s in positives if mesh in s.mesh_ids]
            rest = [s for s in positives if mesh not in s.mesh_ids]
            run, got = run_one(bins, False, cap(rest, limits.max_train),
                               cap(held, limits.max_test_positives) + negatives, workdir, mesh)
            runs.append(run)
            rows += got
    elif name == "shipped":
        run, got = run_one(bins, True, [],
                           cap(paperlike + wild_pos, limits.max_test_positives) + negatives,
                           workdir)
        runs.append(run)
        rows += got
    else:
        raise ValueError(name)
    return {"protocol": name, "runs": runs, "rows": rows, "summary": summarise(rows, runs)}


# ---------------------------------------------------------------------------------------
# Report


def short_mesh(mesh):
    return re.sub(r"^.*[#/]", "", mesh)


def markdown(report):
    out = ["| protocol | persons found | fp (dup.) | fp / 10 scans | ranking AUC "
           "| training scans refused | training time |",
           "|---|---|---|---|---|---|---|"]
    for p in report["protocols"]:
        s = p["summary"]
        refused = f"{s['training_refused']} of {s['training_scans']}" \
            if p["protocol"] != "shipped" else "-"
        wall = f"{s['train_wall_s']:.1f} s" if p["protocol"] != "shipped" else "-"
        out.append(f"| {p['protocol']} | {s['found']}/{s['persons']} | {s['fp']} "
                   f"({s['fp_duplicates']}) | {fmt(s['fp_per_10_scans'], 2)} "
                   f"| {fmt(s['ranking_auc'], 4)} | {refused} | {wall} |")
    for p in report["protocols"]:
        out += ["", f"### {p['protocol']}", ""]
        for run in p["runs"]:
            fold = f" (fold {short_mesh(run['fold'])})" if run["fold"] else ""
            by_reason = {}
            for r in run["refused"]:  # "FILE: error: CODE: why": grouped by why
                by_reason.setdefault(r["error"].split(": error: ", 1)[-1], []).append(r["scan"])
            for reason, scans in by_reason.items():
                out.append(f"- refused{fold}: {len(scans)} scans ({', '.join(scans)}): {reason}")
            if run["training"] and "error" in run["training"]:
                out.append(f"- training failed{fold}: {run['training']['error']}")
            elif run["training"]:
                t = run["training"]
                out.append(f"- trained{fold}: {len(run['train'])} scans, "
                           f"+{run['positive_contours']}/-{run['negative_contours']} contours, cv_auc {t['cv_auc']:.4f}, "
                           f"{t['wall_s']:.1f} s")
        out += ["", "| scan | fold | person mesh | found | best margin | fp (dup.) |",
                "|---|---|---|---|---|---|"]
        for r in p["rows"]:
            mesh = ", ".join(short_mesh(q["mesh_id"]) for q in r["persons"]) or "-"
            found = ", ".join("yes" if q["found"] else "no" for q in r["persons"]) or "-"
            margin = ", ".join(fmt(q["best_margin"], 2) for q in r["persons"]) or "-"
            out.append(f"| {r['scan']} | {short_mesh(r['fold']) if r['fold'] else '-'} | {mesh} "
                       f"| {found} | {margin} | {r['fp']} ({r['duplicates']}) |")
    return "\n".join(out) + "\n"


def main(argv=None):
    here = os.path.dirname(os.path.abspath(__file__))
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--build-dir", required=True, help="build directory with bin/")
    parser.add_argument("--data", default=os.path.join(here, "..", "..", "shared", "data",
                                                       "heldout_dev", "range"),
                        help="heldout_dev/range folder (default: ../shared/data/...)")
    parser.add_argument("--protocols", default=",".join(PROTOCOLS),
                        help="comma-separated subset of " + ", ".join(PROTOCOLS))
    parser.add_argument("--json-out", help="write the full report as JSON here")
    parser.add_argument("--indices-rows-reversed", action="store_true",
                        help="write the indices files bottom row first (the order of the "
                             "cloud the client sends), for a client that does not map "
                             "indices given in the file's order")
    parser.add_argument("--server-arg", action="append", default=[],
                        help="an extra silhouette-server flag for every run (repeatable; "
                             "e.g. --server-arg=--no-candidate-unions)")
    parser.add_argument("--max-train", type=int, help="first N training scans only (smoke runs)")
    parser.add_argument("--max-test-positives", type=int, help="first N positive test scans only")
    parser.add_argument("--max-test-negatives", type=int, help="first N negative test scans only")
    args = parser.parse_args(argv)
    SERVER_ARGS[:] = args.server_arg
    protocols = [p for p in args.protocols.split(",") if p]
    for p in protocols:
        if p not in PROTOCOLS:
            parser.error(f"--protocols: unknown protocol '{p}'")
    bins = (os.path.join(args.build_dir, "bin", "silhouette-server"),
            os.path.join(args.build_dir, "bin", "silhouette"))
    for b in bins:
        if not os.access(b, os.X_OK):
            parser.error(f"--build-dir: {b} is not an executable")
    bins += (args.indices_rows_reversed,)
    try:
        data = load_scans(os.path.abspath(args.data))
    except (DataError, OSError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    report = {
        "format": "silhouette heldout_range v1",
        "data": os.path.abspath(args.data),
        "commit": git_commit(here),
        "machine": machine(),
        "box_margin_m": BOX_MARGIN_M,
        "ranking_min_margin": RANKING_MIN_MARGIN,
        "indices_rows_reversed": args.indices_rows_reversed,
        "limits": {"max_train": args.max_train, "max_test_positives": args.max_test_positives,
                   "max_test_negatives": args.max_test_negatives},
        "protocols": [],
    }
    workdir = tempfile.mkdtemp(prefix="heldout_range.")
    try:
        for name in protocols:
            report["protocols"].append(run_protocol(name, data, bins, workdir, args))
    except (RunError, DataError, subprocess.SubprocessError, OSError, ValueError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    finally:
        shutil.rmtree(workdir, ignore_errors=True)
    write_report(markdown(report), report, args.json_out)
    return 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/python3
"""Person recognition on the real frames of ../shared/data (a Kinect frame, a
SemanticKITTI sweep, two Argoverse 2 sweeps, a table scene without a person), measured
the way a user gets it: a silhouette-server with a throw-away store, driven by the
`silhouette` command-line client (`recognize --json`). The persons are the labels in
docs/real_labels (bench/real_labels.py). Scoring and results:
docs/EVALUATION_REAL_SCANS.md, "Persons in real frames, through the API".

    /usr/bin/python3 bench/real_range.py --build-dir build [--class-file F] [--json-out FILE]

Prints a markdown report to stdout. Needs only Debian's python3 (and liblzf.so.1 for
the Kinect frames). Exit code 0 when every frame was recognised; 1 when the data or the
labels cannot be read or the server or a client call fails.
"""

import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time

from silhouette_api import (DataError, RunError, Server, detections_of, fmt, git_commit, inside,
                            labelled_box, machine, read_bin_points, read_pcd_points, run_cli,
                            write_report)

# A person is found when a detection's centroid lies in the box of its labelled points
# grown by this much on every side (m); as bench/heldout_range.py.
BOX_MARGIN_M = 0.15
# --min-margin of the ranking pass: every contour with features is reported.
RANKING_MIN_MARGIN = -1.0e6
# A labelled person with fewer points is not scored (a detection on it is neither found
# nor a false positive): a contour needs points to have a shape.
MIN_PERSON_POINTS = 50

# name, scan file under the data folder, labels file under docs/real_labels, whether the
# file is in a camera optical frame (z forward, y down).
FRAMES = (
    ("kinect_person", "pcl_real_scans/template_alignment/person.pcd", "pcl_person.persons",
     True),
    ("table_scene_mug", "pcl_real_scans/table_scene_mug_stereo_textured.pcd",
     "pcl_table_scene_mug.persons", True),
    ("semantickitti_000000", "lidar_semantickitti_sample/000000.bin",
     "semantickitti_000000.persons", False),
    ("argoverse2_315966265259836000", "lidar_argoverse2_sample/315966265259836000.bin",
     "argoverse2_315966265259836000.persons", False),
    ("argoverse2_315966265360032000", "lidar_argoverse2_sample/315966265360032000.bin",
     "argoverse2_315966265360032000.persons", False),
)


def read_persons(path, n):
    """[(name, indices)] of a .persons file (bench/real_labels.py), indices < n."""
    persons = []
    try:
        with open(path) as f:
            lines = f.read().splitlines()
    except OSError as e:
        raise DataError(f"{path}: {e}") from None
    for number, line in enumerate(lines, 1):
        if not line.strip() or line.startswith("#"):
            continue
        tokens = line.split()
        where = f"{path}:{number}"
        if len(tokens) < 3 or tokens[0] != "person":
            raise DataError(f"{where}: expected 'person NAME POINTS INDICES...'")
        indices = []
        try:
            for t in tokens[3:]:
                first, _, last = t.partition("-")
                lo, hi = int(first), int(last or first)
                if lo > hi:
                    raise ValueError(f"range {t} runs backwards")
                indices.extend(range(lo, hi + 1))
            count = int(tokens[2])
        except ValueError as e:
            raise DataError(f"{where}: {e}") from None
        if len(indices) != count:
            raise DataError(f"{where}: {len(indices)} indices, the line says {count}")
        if indices and (min(indices) < 0 or max(indices) >= n):
            raise DataError(f"{where}: an index outside the scan's {n} points")
        persons.append((tokens[1], indices))
    return persons


def optical_to_rep103(points):
    """The REP-103 sensor frame the server reports an optical-frame scan in (x forward =
    optical z, y left = -optical x, z up = -optical y)."""
    out = points[:]
    out[0::3] = points[2::3]
    out[1::3] = points[0::3]
    out[2::3] = points[1::3]
    for a in (1, 2):
        out[a::3] = type(points)("f", (-v for v in out[a::3]))
    return out


class Frame:
    """One real frame: its scan file and its labelled persons (points, box)."""

    def __init__(self, data, labels_dir, name, rel, labels, optical):
        self.name, self.rel, self.optical = name, rel, optical
        self.path = os.path.join(data, rel)
        if not os.path.isfile(self.path):
            raise DataError(f"{self.path}: missing")
        if rel.endswith(".pcd"):
            points = read_pcd_points(self.path)[0]
        else:
            points = read_bin_points(self.path)
        if optical:
            points = optical_to_rep103(points)
        n = len(points) // 3
        self.num_points = n
        self.persons = []
        for pname, indices in read_persons(os.path.join(labels_dir, labels), n):
            box = labelled_box(points, indices)
            if box is None and indices:
                raise DataError(f"{labels}: {pname} has no finite point")
            self.persons.append({"name": pname, "points": len(indices), "box": box,
                                 "scored": len(indices) >= MIN_PERSON_POINTS})


def box_distance(point, box):
    """Euclidean distance from `point` to the box [min, max] (0 inside)."""
    return math.sqrt(sum(max(box[0][a] - point[a], 0.0, point[a] - box[1][a]) ** 2
                         for a in range(3)))


def score_frame(frame, decided, ranked):
    """One frame's row. `decided`: detections at the class's own margin; `ranked`: every
    scored contour (the lowered --min-margin pass). A detection in the box of a person
    with too few points to score is neither found nor a false positive."""
    boxes = [p["box"] for p in frame.persons]
    found = [False] * len(frame.persons)
    fp_other = duplicates = ignored = 0
    for d in decided:  # best first
        hits = [k for k, b in enumerate(boxes) if b and inside(d["centroid"], b, BOX_MARGIN_M)]
        scored_hits = [k for k in hits if frame.persons[k]["scored"]]
        if not hits:
            fp_other += 1
        elif not scored_hits:
            ignored += 1
        elif all(found[k] for k in scored_hits):
            duplicates += 1
        else:
            found[next(k for k in scored_hits if not found[k])] = True
    persons = []
    for k, p in enumerate(frame.persons):
        on = [bool(p["box"]) and inside(d["centroid"], p["box"], BOX_MARGIN_M) for d in ranked]
        margins = [d["margin"] for d, o in zip(ranked, on) if o]
        # 1 + the contours off this person that outrank its best one.
        rank = 1 + sum(1 for d, o in zip(ranked, on) if not o and d["margin"] > max(margins)) \
            if margins else None
        gaps = [box_distance(d["centroid"], p["box"]) for d in ranked] if p["box"] else []
        persons.append({
            "name": p["name"], "points": p["points"], "scored": p["scored"],
            "nearest_contour_m": round(min(gaps), 3) if gaps else None,
            "box": [[round(v, 4) for v in c] for c in p["box"]] if p["box"] else None,
            "found": found[k] if p["scored"] else None,
            "best_margin": round(max(margins), 4) if margins else None,
            "rank": rank,
            "contours_on_person": len(margins),
        })
    scored = [q for q in persons if q["scored"]]
    return {
        "frame": frame.name, "file": frame.rel, "optical_frame": frame.optical,
        "points": frame.num_points, "persons_labelled": len(persons),
        "persons": len(scored), "found": sum(q["found"] for q in scored),
        "detections": len(decided), "fp": fp_other + duplicates, "fp_other": fp_other,
        "duplicates": duplicates, "on_unscored_person": ignored,
        "decided": [{"margin": round(d["margin"], 4), "num_points": d["num_points"],
                     "centroid": [round(v, 4) for v in d["centroid"]]} for d in decided],
        "person_rows": persons,
        "ranked": [{"margin": round(d["margin"], 4), "num_points": d["num_points"],
                    "centroid": [round(v, 4) for v in d["centroid"]]} for d in ranked],
    }


def recognize(client, server, frame, class_name, min_margin=None):
    args = ["recognize", frame.path, "--class", class_name]
    if frame.optical:
        args.append("--optical-frame")
    if min_margin is not None:
        args.append(f"--min-margin={min_margin}")
    _, out, _ = run_cli(client, server, args)
    try:
        return json.loads(out)
    except ValueError as e:
        raise RunError(f"recognize {frame.rel}: output is not JSON ({e})") from None


def run(bins, frames, class_name, class_file, server_args, workdir):
    server_bin, client = bins
    server = Server(server_bin, client, class_file is None, workdir, server_args, class_file)
    try:
        _, out, _ = run_cli(client, server.address, ["class", "get", class_name])
        info = json.loads(out)
        used = {k: info.get(k) for k in ("name", "description", "active_version", "num_examples",
                                         "cv_auc", "num_positive_contours",
                                         "num_negative_contours")}
        rows = []
        for frame in frames:
            start = time.monotonic()
            decided = recognize(client, server.address, frame, class_name)
            ranked = recognize(client, server.address, frame, class_name, RANKING_MIN_MARGIN)
            row = score_frame(frame, detections_of(decided), detections_of(ranked))
            row["contours_considered"] = ranked.get("contours_considered", 0)
            row["contours_scored"] = len(ranked.get("detections", []))
            row["recognize_s"] = round((time.monotonic() - start) / 2, 3)
            rows.append(row)
        return used, rows
    finally:
        server.stop()


def markdown(report):
    c = report["class"]
    out = [f"Class `{c['name']}` ({report['class_source']}): {c.get('num_examples')} examples, "
           f"+{c.get('num_positive_contours')}/-{c.get('num_negative_contours')} contours, "
           f"cv_auc {fmt(c.get('cv_auc'), 4)}.", "",
           "| frame | points | persons >= 50 pts (labelled) | found | fp (dup.) "
           "| contours scored | each person: best margin (its rank among the frame's contours) |",
           "|---|---:|---|---|---|---:|---|"]
    for r in report["rows"]:
        margins = ", ".join(
            f"{q['name']} {fmt(q['best_margin'], 2)} (rank {q['rank']})"
            if q["best_margin"] is not None else
            f"{q['name']} - (nearest contour {fmt(q['nearest_contour_m'], 2)} m)"
            for q in r["person_rows"] if q["scored"]) or "-"
        out.append(f"| {r['frame']} | {r['points']} | {r['persons']} ({r['persons_labelled']}) "
                   f"| {r['found']}/{r['persons']} | {r['fp']} ({r['duplicates']}) "
                   f"| {r['contours_scored']} | {margins} |")
    s = report["summary"]
    out += ["", f"Total: {s['found']}/{s['persons']} persons found, {s['fp']} false positives "
            f"on {s['frames']} frames; Argoverse 2 pedestrians >= {MIN_PERSON_POINTS} points: "
            f"{s['argoverse_found']}/{s['argoverse_persons']} found, {s['argoverse_fp']} fp."]
    return "\n".join(out) + "\n"


def summarise(rows):
    argo = [r for r in rows if r["frame"].startswith("argoverse2_")]
    return {
        "frames": len(rows), "persons": sum(r["persons"] for r in rows),
        "found": sum(r["found"] for r in rows), "fp": sum(r["fp"] for r in rows),
        "argoverse_persons": sum(r["persons"] for r in argo),
        "argoverse_found": sum(r["found"] for r in argo),
        "argoverse_fp": sum(r["fp"] for r in argo),
    }


def main(argv=None):
    here = os.path.dirname(os.path.abspath(__file__))
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--build-dir", required=True, help="build directory with bin/")
    parser.add_argument("--data", default=os.path.join(here, "..", "..", "shared", "data"),
                        help="the shared data folder (default: ../shared/data)")
    parser.add_argument("--labels-dir", default=os.path.join(here, "..", "docs", "real_labels"),
                        help="folder of the .persons files (default: docs/real_labels)")
    parser.add_argument("--class-file",
                        help="a file `silhouette class export` wrote: imported into a server "
                             "started without its first-start class (default: that class)")
    parser.add_argument("--class", dest="class_name", default="person",
                        help="the class to recognise (default: person)")
    parser.add_argument("--frames", help="comma-separated subset of " +
                        ", ".join(f[0] for f in FRAMES))
    parser.add_argument("--server-arg", action="append", default=[],
                        help="an extra silhouette-server flag (repeatable)")
    parser.add_argument("--json-out", help="write the full report as JSON here")
    args = parser.parse_args(argv)
    chosen = FRAMES
    if args.frames:
        names = [n for n in args.frames.split(",") if n]
        known = {f[0]: f for f in FRAMES}
        for n in names:
            if n not in known:
                parser.error(f"--frames: unknown frame '{n}'")
        chosen = [known[n] for n in names]
    bins = (os.path.join(args.build_dir, "bin", "silhouette-server"),
            os.path.join(args.build_dir, "bin", "silhouette"))
    for b in bins:
        if not os.access(b, os.X_OK):
            parser.error(f"--build-dir: {b} is not an executable")
    if args.class_file and not os.path.isfile(args.class_file):
        parser.error(f"--class-file: {args.class_file} is not a file")
    data = os.path.abspath(args.data)
    try:
        frames = [Frame(data, args.labels_dir, *f) for f in chosen]
    except (DataError, OSError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    workdir = tempfile.mkdtemp(prefix="real_range.")
    try:
        used, rows = run(bins, frames, args.class_name, args.class_file, args.server_arg,
                         workdir)
    except (RunError, subprocess.SubprocessError, OSError, ValueError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    finally:
        shutil.rmtree(workdir, ignore_errors=True)
    report = {
        "format": "silhouette real_range v1",
        "data": data,
        "commit": git_commit(here),
        "machine": machine(),
        "date_utc": time.strftime("%Y-%m-%d %H:%M", time.gmtime()),
        "class_source": (f"imported from {os.path.abspath(args.class_file)}"
                         if args.class_file else "the server's first-start class"),
        "class": used,
        "server_args": args.server_arg,
        "box_margin_m": BOX_MARGIN_M,
        "ranking_min_margin": RANKING_MIN_MARGIN,
        "min_person_points": MIN_PERSON_POINTS,
        "rows": rows,
        "summary": summarise(rows),
    }
    write_report(markdown(report), report, args.json_out)
    return 0


if __name__ == "__main__":
    sys.exit(main())

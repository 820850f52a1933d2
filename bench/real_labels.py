#!/usr/bin/python3
"""Writes (or, with --check, verifies) the person labels of the real frames in
../shared/data that bench/real_range.py scores against: docs/real_labels/*.persons.
How each is made: docs/real_labels/README.md.

    /usr/bin/python3 bench/real_labels.py [--data DIR] [--out DIR] [--check]

Needs only Debian's python3 (and liblzf.so.1 for the Kinect frame). Exit 0 when
written (or all files match with --check), 1 when the data cannot be read or a file
differs.
"""

import argparse
import array
import json
import math
import os
import sys

from silhouette_api import DataError, read_bin_points, read_pcd_points

# Kinect frame: the person is the only surface nearer than this (optical z, m); no valid
# point lies between 0.983 m (the person's farthest) and 1.2 m (the nearest furniture),
# so any cut in that gap gives the same points.
KINECT_PERSON_MAX_Z_M = 1.1
# SemanticKITTI classes that are a person (label & 0xFFFF): person, bicyclist,
# motorcyclist and their moving variants.
KITTI_PERSON_CLASSES = {30: "person", 31: "bicyclist", 32: "motorcyclist",
                        253: "moving-bicyclist", 254: "moving-person",
                        255: "moving-motorcyclist"}
ARGOVERSE_SWEEPS = ("315966265259836000", "315966265360032000")


def runs_of(indices):
    """Ascending indices as tokens 'i' or 'first-last' (inclusive)."""
    out = []
    k = 0
    while k < len(indices):
        j = k
        while j + 1 < len(indices) and indices[j + 1] == indices[j] + 1:
            j += 1
        out.append(str(indices[k]) if j == k else f"{indices[k]}-{indices[j]}")
        k = j + 1
    return out


def persons_text(frame, how, persons):
    """A .persons file: '#' comments, then one line per person:
    `person NAME POINTS TOKENS...`, tokens the point indices in the scan file's order."""
    lines = [f"# frame: {frame}", f"# {how}",
             "# person NAME POINTS INDICES... (scan file order; a-b = a..b inclusive)"]
    for name, indices in persons:
        lines.append(" ".join(["person", name, str(len(indices))] + runs_of(indices)))
    return "\n".join(lines) + "\n"


def kinect_person(data):
    rel = "pcl_real_scans/template_alignment/person.pcd"
    points, w, h = read_pcd_points(os.path.join(data, rel))
    idx = [i for i in range(w * h)
           if math.isfinite(points[3 * i + 2]) and points[3 * i + 2] < KINECT_PERSON_MAX_Z_M]
    if not idx:
        raise DataError(f"{rel}: no point nearer than {KINECT_PERSON_MAX_Z_M} m")
    how = (f"the person: every finite point with optical z < {KINECT_PERSON_MAX_Z_M} m "
           "(bench/real_labels.py)")
    return rel, how, [("kinect_person", idx)]


def mug_scene(data):
    rel = "pcl_real_scans/table_scene_mug_stereo_textured.pcd"
    read_pcd_points(os.path.join(data, rel))  # present and readable
    return rel, "no person: a table with a mug (pcl_real_scans/PROVENANCE.md)", []


def kitti_persons(data):
    rel = "lidar_semantickitti_sample/000000.bin"
    points = read_bin_points(os.path.join(data, rel))
    label_path = os.path.join(data, "lidar_semantickitti_sample/000000.label")
    labels = array.array("I")
    with open(label_path, "rb") as f:
        blob = f.read()
    if len(blob) != 4 * (len(points) // 3):
        raise DataError(f"{label_path}: {len(blob)} bytes for {len(points) // 3} points")
    labels.frombytes(blob)
    if sys.byteorder != "little":
        labels.byteswap()
    by_instance = {}
    no_instance = 0
    for i, v in enumerate(labels):
        cls = v & 0xFFFF
        if cls not in KITTI_PERSON_CLASSES:
            continue
        if v >> 16 == 0:
            no_instance += 1
            continue
        by_instance.setdefault(v >> 16, {}).setdefault(cls, []).append(i)
    persons = []
    for inst in sorted(by_instance):
        classes = by_instance[inst]
        idx = sorted(i for part in classes.values() for i in part)
        names = "+".join(KITTI_PERSON_CLASSES[c] for c in sorted(classes))
        persons.append((f"instance{inst}_{names}", idx))
    how = ("persons: points with label & 0xFFFF in "
           f"{sorted(KITTI_PERSON_CLASSES)}, one person per instance id (label >> 16); "
           f"{no_instance} person-class points with instance 0 (none) left out")
    return rel, how, persons


def argoverse_pedestrians(data, sweep):
    rel = f"lidar_argoverse2_sample/{sweep}.bin"
    points = read_bin_points(os.path.join(data, rel))
    json_path = os.path.join(data, f"lidar_argoverse2_sample/{sweep}.json")
    try:
        with open(json_path) as f:
            cuboids = json.load(f)["cuboids"]
        boxes = [(c["track_uuid"], c["center_xyz_m"], c["size_lwh_m"], c["yaw_rad"],
                  c["num_interior_pts"]) for c in cuboids if c["category"] == "PEDESTRIAN"]
    except (OSError, ValueError, KeyError, TypeError) as e:
        raise DataError(f"{json_path}: {e!r}") from None
    n = len(points) // 3
    persons = []
    for track, centre, size, yaw, expected in boxes:
        # tools/eval/cuboid_points.h PointsInCuboid: |R(yaw)^T (p - centre)| <= size / 2.
        c, s = math.cos(yaw), math.sin(yaw)
        reach = math.hypot(size[0], size[1]) / 2 + 1e-6
        idx = []
        for i in range(n):
            dx = points[3 * i] - centre[0]
            dy = points[3 * i + 1] - centre[1]
            if abs(dx) > reach or abs(dy) > reach:
                continue
            dz = points[3 * i + 2] - centre[2]
            if (abs(c * dx + s * dy) <= size[0] / 2 and abs(-s * dx + c * dy) <= size[1] / 2
                    and abs(dz) <= size[2] / 2):
                idx.append(i)
        if len(idx) != expected:
            raise DataError(f"{json_path}: pedestrian {track}: {len(idx)} points inside its "
                            f"box, the json says num_interior_pts {expected}")
        persons.append((f"pedestrian_{track[:8]}", idx))
    how = ("pedestrians: points inside each PEDESTRIAN cuboid of the json by the rule of "
           "tools/eval/cuboid_points.h (PointsInCuboid), counts equal to num_interior_pts")
    return rel, how, persons


FILES = {
    "pcl_person.persons": kinect_person,
    "pcl_table_scene_mug.persons": mug_scene,
    "semantickitti_000000.persons": kitti_persons,
}
for _sweep in ARGOVERSE_SWEEPS:
    FILES[f"argoverse2_{_sweep}.persons"] = \
        (lambda data, sweep=_sweep: argoverse_pedestrians(data, sweep))


def main(argv=None):
    here = os.path.dirname(os.path.abspath(__file__))
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--data", default=os.path.join(here, "..", "..", "shared", "data"))
    parser.add_argument("--out", default=os.path.join(here, "..", "docs", "real_labels"))
    parser.add_argument("--check", action="store_true",
                        help="compare with the files in --out instead of writing them")
    args = parser.parse_args(argv)
    differ = 0
    try:
        for name, make in FILES.items():
            text = persons_text(*make(os.path.abspath(args.data)))
            path = os.path.join(args.out, name)
            if args.check:
                with open(path) as f:
                    same = f.read() == text
                print(f"{name}: {'same' if same else 'DIFFERS'}")
                differ += not same
            else:
                with open(path, "w") as f:
                    f.write(text)
                print(f"{name}: written")
    except (DataError, OSError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())

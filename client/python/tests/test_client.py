"""The Python client against the real server: every method, the numpy / file /
PointCloud2 inputs, and errors as exceptions with the server's code and message."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

from silhouette_client import (AlreadyExistsError, Client, InvalidArgumentError,
                               NotFoundError, SilhouetteError)
from silhouette_client import wire


def read_pcd_xyz(path, with_pose: bool = False):
    """The organized H x W x 3 points of a binary PCD silhouette-sim wrote (x y z float32),
    so the numpy path is tested on the same scan as the file path; with ``with_pose``
    also its VIEWPOINT as (position, quaternion w x y z)."""
    data = path.read_bytes()
    head, _, body = data.partition(b"DATA binary\n")
    fields = dict(line.split(" ", 1) for line in head.decode().splitlines() if " " in line)
    width, height = int(fields["WIDTH"]), int(fields["HEIGHT"])
    assert fields["FIELDS"].split()[:3] == ["x", "y", "z"], fields["FIELDS"]
    step = 4 * len(fields["FIELDS"].split())
    raw = np.frombuffer(body[:width * height * step], np.uint8).reshape(-1, step)
    points = raw[:, :12].copy().view("<f4").reshape(height, width, 3)
    if not with_pose:
        return points
    view = [float(v) for v in fields["VIEWPOINT"].split()]
    return points, (view[:3], view[3:])


def test_health_and_the_shipped_class(client):
    assert client.health() == "SERVING"
    assert client.health("liveness") == "SERVING"
    names = [c.name for c in client.classes()]
    assert "person" in names
    assert client.get_class("person").active_version >= 1


def test_recognize_a_file_finds_the_person_with_a_3d_box(client, demo_scans):
    path, person = demo_scans[0]
    result = client.recognize(path, classes=["person"])
    assert result.valid_points > 1000
    assert set(result.timings_ms) >= {"labelling", "classification"}
    people = [d for d in result.detections if d.class_name == "person"]
    assert people, result
    best = people[0]
    assert best.margin == pytest.approx(best.score - best.threshold)
    assert best.margin >= 0
    assert best.model_version >= 1
    # A person's box: between 1 and 2.2 m tall, under 1.5 m across.
    assert 1.0 < best.extent[2] < 2.2, best.extent
    assert best.extent[0] < 1.5 and best.extent[1] < 1.5, best.extent
    assert np.all(best.box_min < best.centroid) and np.all(best.centroid < best.box_max)
    assert best.contour.ndim == 2 and best.contour.shape[1] == 2 and len(best.contour) > 10


def test_numpy_and_point_cloud2_send_the_same_points_as_the_file(client, demo_scans):
    path, _ = demo_scans[1]
    by_file = client.recognize(path, classes=["person"])
    points = read_pcd_xyz(path)
    by_array = client.recognize(points, classes=["person"])
    assert by_array.valid_points == by_file.valid_points

    @dataclass
    class Field:
        name: str
        offset: int
        datatype: int
        count: int

    @dataclass
    class PointCloud2:  # shaped like sensor_msgs/PointCloud2
        height: int
        width: int
        fields: list
        is_bigendian: bool
        point_step: int
        row_step: int
        data: bytes
        is_dense: bool

    padded = np.zeros(points.shape[:2] + (4,), "<f4")  # x y z and an intensity
    padded[..., :3] = points
    msg = PointCloud2(points.shape[0], points.shape[1],
                      [Field(n, 4 * i, 7, 1) for i, n in enumerate("xyzi")], False, 16,
                      16 * points.shape[1], padded.tobytes(), False)
    by_ros = client.recognize(msg, classes=["person"])
    assert by_ros.valid_points == by_file.valid_points
    assert [d.class_name for d in by_ros.detections] == [d.class_name for d in by_array.detections]
    # The same bytes reach the server: the same answer to the last bit. (The file also
    # carries the scanner's pose, PCD VIEWPOINT, which levels the floor test, so its
    # scores differ from the array's sent without one; with it, they are the file's.)
    assert [d.score for d in by_ros.detections] == [d.score for d in by_array.detections]
    assert any(d.class_name == "person" for d in by_file.detections)
    _, pose = read_pcd_xyz(path, with_pose=True)
    posed = client.recognize(points, classes=["person"], sensor_pose=pose)
    assert [d.score for d in posed.detections] == [d.score for d in by_file.detections]
    matrix = np.eye(4)
    matrix[:3, 3] = pose[0]
    as_matrix = client.recognize(points, classes=["person"], sensor_pose=matrix)
    assert [d.score for d in as_matrix.detections] == [d.score for d in posed.detections]


def test_register_a_class_train_and_find_it_on_a_scan_it_never_saw(client, demo_scans,
                                                                   capsys):
    client.create_class("walker", "people, registered from Python")
    with pytest.raises(AlreadyExistsError) as taken:
        client.create_class("walker")
    assert "walker" in taken.value.message
    for path, person in demo_scans[:3]:
        added = client.add_examples("walker", path, indices=person)
        assert added.positive_contours >= 1, added
    steps = []
    trained = client.train("walker", on_progress=lambda f, stage: steps.append((f, stage)),
                           progress_bar=True)
    assert "train walker" in capsys.readouterr().err  # the tqdm bar
    assert trained.model_version == 1
    assert 0.5 < trained.cv_auc <= 1.0
    assert steps and steps[-1][0] == pytest.approx(1.0)
    assert [f for f, _ in steps] == sorted(f for f, _ in steps)
    # The fourth room was not trained on.
    path, _ = demo_scans[3]
    found = client.recognize(path, classes=["walker"])
    assert any(d.class_name == "walker" for d in found.detections), found
    versions = client.versions("walker")
    assert [v.version for v in versions] == [1] and versions[0].active
    client.add_examples("walker", demo_scans[3][0], indices=demo_scans[3][1])
    assert client.train("walker").model_version == 2
    assert client.activate("walker", 1).active_version == 1
    assert [v.active for v in client.versions("walker")] == [True, False]
    with pytest.raises(NotFoundError):
        client.activate("walker", 7)


def test_range_images_come_back_as_arrays(client, demo_scans):
    result = client.recognize(demo_scans[0][0], return_range_image=True)
    assert result.views
    view = result.views[0]
    assert view.image.dtype == np.uint8 and view.image.ndim == 2
    assert view.image.max() > 0
    assert all(c.shape[1] == 2 for c in view.contours)


def test_export_and_import_move_a_class(client, demo_scans, tmp_path):
    client.create_class("exported")
    client.add_examples("exported", demo_scans[0][0], indices=demo_scans[0][1])
    client.train("exported")
    path = tmp_path / "exported.silhouette"
    assert client.export_class("exported", path) > 0
    with pytest.raises(FileExistsError):
        client.export_class("exported", path)
    imported = client.import_class(path, name="imported")
    assert imported.name == "imported" and imported.active_version == 1
    assert imported.num_examples == 1
    client.delete_class("imported")
    with pytest.raises(NotFoundError):
        client.get_class("imported")


def test_errors_carry_the_code_and_the_field(client, demo_scans):
    with pytest.raises(NotFoundError) as unknown:
        client.recognize(demo_scans[0][0], classes=["no-such-class"])
    assert "no-such-class" in unknown.value.message
    with pytest.raises(InvalidArgumentError) as bad:
        client.recognize(np.full((4, 5, 3), np.inf, np.float32))
    assert bad.value.message.startswith("scan"), bad.value.message
    with pytest.raises(InvalidArgumentError) as empty_box:
        client.create_class("boxed")
        client.add_examples("boxed", demo_scans[0][0], box=(5, 5, 5, 6, 6, 6))
    assert "examples[0]" in empty_box.value.message
    with pytest.raises(ValueError):
        client.add_examples("boxed", demo_scans[0][0])  # no marking
    with pytest.raises(ValueError):
        wire.scan_message("scan.xyz")
    with pytest.raises(ValueError):
        wire.numpy_cloud(np.zeros((10, 3)))
    assert isinstance(unknown.value, SilhouetteError)


def test_stereo_register_and_recognise_from_arrays(client):
    calibration = {"fx": 500, "fy": 500, "cx": 80, "cy": 60, "baseline_m": 0.1}
    # A red box on a grey, speckled wall, 20 px nearer in the left image than in the right.
    rng = np.random.default_rng(3)
    def pair(x0):
        left = rng.integers(90, 130, (120, 160, 3), dtype=np.uint8)
        right = left.copy()
        left[40:80, x0:x0 + 40] = (30, 30, 200)  # BGR red
        right[40:80, x0 - 20:x0 + 20] = (30, 30, 200)
        return left, right
    left, right = pair(60)
    with pytest.raises(SilhouetteError) as none_yet:
        client.recognize_stereo(left, right, calibration)
    assert none_yet.value.code.name == "FAILED_PRECONDITION"
    client.create_class("redbox")
    scales = client.add_stereo_examples("redbox", left, right, calibration, box=(60, 40, 40, 40))
    assert len(scales) == 1 and scales[0] >= 0
    left2, right2 = pair(70)
    result = client.recognize_stereo(left2, right2, calibration, return_mask=True)
    assert [c.class_name for c in result.candidates] == ["redbox"]
    assert set(result.timings_ms)
    with pytest.raises(InvalidArgumentError) as bad:
        client.recognize_stereo(left, right[:100], calibration)
    assert "right" in bad.value.message, bad.value.message
    with pytest.raises(ValueError):
        client.add_stereo_examples("redbox", left, right, calibration)


def test_unreachable_server_is_unavailable():
    with Client("127.0.0.1:1", timeout=2) as c:
        with pytest.raises(SilhouetteError) as down:
            c.classes()
    assert down.value.code.name in ("UNAVAILABLE", "DEADLINE_EXCEEDED")


def test_large_buffers_are_kept_unless_the_user_chose_otherwise():
    """The first Client raises glibc's thresholds (silhouette_client._allocator), once, and
    not when the environment already sets them or asks for glibc's defaults."""
    import os
    import subprocess
    import sys
    probe = ("from silhouette_client import Client, _allocator\n"
             "Client('127.0.0.1:1').close()\n"
             "print(_allocator._applied, _allocator.keep_large_buffers())\n")
    base = {k: v for k, v in os.environ.items()
            if k not in ("SILHOUETTE_MALLOC_DEFAULTS", "MALLOC_MMAP_THRESHOLD_",
                         "MALLOC_TRIM_THRESHOLD_")}
    for extra, want in (({}, "True True"), ({"SILHOUETTE_MALLOC_DEFAULTS": "1"}, "False False"),
                        ({"MALLOC_TRIM_THRESHOLD_": "1048576"}, "False False")):
        out = subprocess.run([sys.executable, "-c", probe], env={**base, **extra}, check=True,
                             capture_output=True, text=True).stdout.split()
        assert " ".join(out) == want, (extra, out)

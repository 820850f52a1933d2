"""Conversion of what users hold (numpy arrays, files, ROS-shaped messages) into the
service's wire messages, and of its replies back into numpy."""

from __future__ import annotations

import os
import struct
import zlib
from pathlib import Path
from typing import Any, Optional, Union

import numpy as np

from ._proto.silhouette.v1 import silhouette_pb2 as pb

#: Scan file formats the server reads itself (the extension, without the dot).
SCAN_FILE_FORMATS = ("pcd", "ply", "3d", "bin")

PointsLike = Union[np.ndarray, str, os.PathLike, Any]


def _looks_like_point_cloud2(obj: Any) -> bool:
    return all(hasattr(obj, a) for a in ("height", "width", "fields", "point_step", "data"))


def pose_message(pose) -> "pb.Pose":
    """A pose as (position (3,), quaternion (w, x, y, z)) or a 4 x 4 matrix."""
    if isinstance(pose, np.ndarray) and pose.shape == (4, 4):
        r, t = pose[:3, :3], pose[:3, 3]
        w = np.sqrt(max(0.0, 1 + r[0, 0] + r[1, 1] + r[2, 2])) / 2
        x = np.copysign(np.sqrt(max(0.0, 1 + r[0, 0] - r[1, 1] - r[2, 2])) / 2, r[2, 1] - r[1, 2])
        y = np.copysign(np.sqrt(max(0.0, 1 - r[0, 0] + r[1, 1] - r[2, 2])) / 2, r[0, 2] - r[2, 0])
        z = np.copysign(np.sqrt(max(0.0, 1 - r[0, 0] - r[1, 1] + r[2, 2])) / 2, r[1, 0] - r[0, 1])
        position, quaternion = t, (w, x, y, z)
    else:
        position, quaternion = pose
    out = pb.Pose()
    out.position.x, out.position.y, out.position.z = (float(v) for v in position)
    (out.orientation.w, out.orientation.x, out.orientation.y,
     out.orientation.z) = (float(v) for v in quaternion)
    return out


def scan_message(points: PointsLike, optical_frame: bool = False, sensor_pose=None):
    """The wire form of a scan: ``(cloud, None)`` or ``(None, scan_file)``.

    ``points`` is one of
      * an organized numpy array, H x W x 3 (x, y, z in metres, REP-103 sensor frame:
        x forward, y left, z up), NaN for no return;
      * a path to a scan file (.pcd, .ply, .3d, .bin), sent as bytes and read by the
        server's own readers, so the points are exactly those the CLI would send;
      * an object shaped like ROS ``sensor_msgs/PointCloud2`` (height, width, fields
        with name/offset/datatype/count, is_bigendian, point_step, row_step, data).

    ``sensor_pose`` (world from sensor, see :func:`pose_message`) levels the floor test
    for an array or a PointCloud2; a file carries its own (PCD VIEWPOINT, 3DTK .pose).
    Without one the scanner is taken as level.
    """
    if isinstance(points, (str, os.PathLike)):
        path = Path(points)
        fmt = path.suffix.lower().lstrip(".")
        if fmt not in SCAN_FILE_FORMATS:
            raise ValueError(f"{path}: unknown scan file extension (expected "
                             + ", ".join("." + f for f in SCAN_FILE_FORMATS) + ")")
        if sensor_pose is not None:
            raise ValueError("sensor_pose: a scan file carries its own pose")
        return None, pb.ScanFile(format=fmt, data=path.read_bytes(), optical_frame=optical_frame)
    if optical_frame:
        raise ValueError("optical_frame applies to scan files only")
    if isinstance(points, np.ndarray):
        cloud = numpy_cloud(points)
    elif _looks_like_point_cloud2(points):
        cloud = point_cloud2_cloud(points)
    else:
        cloud = None
    if cloud is not None:
        if sensor_pose is not None:
            cloud.sensor_pose.CopyFrom(pose_message(sensor_pose))
        return cloud, None
    raise TypeError("points: expected an H x W x 3 numpy array, a scan file path or a "
                    f"PointCloud2-shaped message, got {type(points).__name__}")


def numpy_cloud(points: np.ndarray) -> "pb.PointCloud":
    """An organized H x W x 3 array as a PointCloud (FLOAT32 x, y, z)."""
    if points.ndim != 3 or points.shape[2] != 3:
        raise ValueError(f"points: expected shape (H, W, 3), got {points.shape}")
    height, width = points.shape[:2]
    data = np.ascontiguousarray(points, dtype="<f4")
    cloud = pb.PointCloud(height=height, width=width, point_step=12, row_step=12 * width,
                          data=data.tobytes(), is_dense=bool(np.isfinite(data).all()))
    for i, name in enumerate("xyz"):
        cloud.fields.add(name=name, offset=4 * i, datatype=pb.PointField.FLOAT32, count=1)
    return cloud


def point_cloud2_cloud(msg: Any) -> "pb.PointCloud":
    """A ROS PointCloud2-shaped message as a PointCloud, its bytes as they are."""
    cloud = pb.PointCloud(height=msg.height, width=msg.width,
                          is_bigendian=bool(getattr(msg, "is_bigendian", False)),
                          point_step=msg.point_step, row_step=getattr(msg, "row_step", 0),
                          data=bytes(msg.data), is_dense=bool(getattr(msg, "is_dense", False)))
    header = getattr(msg, "header", None)
    if header is not None and getattr(header, "frame_id", None):
        cloud.frame_id = header.frame_id
    for f in msg.fields:
        cloud.fields.add(name=f.name, offset=f.offset, datatype=f.datatype, count=f.count)
    return cloud


def color_image(image: Union[np.ndarray, bytes], order: str = "bgr") -> "pb.ColorImage":
    """A colour image: encoded PNG / JPEG bytes, or an H x W x 3 uint8 array whose channel
    order is ``order`` ("bgr", as OpenCV reads, or "rgb"), or an H x W mono array."""
    if isinstance(image, (bytes, bytearray, memoryview)):
        return pb.ColorImage(encoded=bytes(image))
    if not isinstance(image, np.ndarray):
        raise TypeError(f"image: expected bytes or a numpy array, got {type(image).__name__}")
    if image.dtype != np.uint8:
        raise ValueError(f"image: expected uint8 pixels, got {image.dtype}")
    if image.ndim == 2:
        encoding, channels = "mono8", 1
    elif image.ndim == 3 and image.shape[2] == 3:
        if order not in ("bgr", "rgb"):
            raise ValueError(f"order: 'bgr' or 'rgb', got {order!r}")
        encoding, channels = order + "8", 3
    else:
        raise ValueError(f"image: expected (H, W) or (H, W, 3), got {image.shape}")
    data = np.ascontiguousarray(image)
    return pb.ColorImage(raw=pb.RawImage(width=data.shape[1], height=data.shape[0],
                                         encoding=encoding, step=data.shape[1] * channels,
                                         data=data.tobytes()))


def gray_image(image: np.ndarray) -> "pb.GrayImage":
    """An H x W uint8 (or bool) mask as raw pixels, nonzero = object."""
    image = np.asarray(image)
    if image.ndim != 2:
        raise ValueError(f"mask: expected shape (H, W), got {image.shape}")
    data = np.ascontiguousarray(image.astype(np.uint8) if image.dtype == bool else image,
                                dtype=np.uint8)
    return pb.GrayImage(width=data.shape[1], height=data.shape[0], raw=data.tobytes())


def decode_gray(image: "pb.GrayImage") -> Optional[np.ndarray]:
    """A GrayImage reply as an H x W uint8 array (raw, or PNG decoded without OpenCV)."""
    if image.WhichOneof("content") == "raw":
        return np.frombuffer(image.raw, np.uint8).reshape(image.height, image.width)
    if image.WhichOneof("content") == "png":
        try:  # OpenCV when it is there (python3-opencv), else the small decoder below
            import cv2
            return cv2.imdecode(np.frombuffer(image.png, np.uint8), cv2.IMREAD_GRAYSCALE)
        except ImportError:
            return _decode_png_gray(image.png)
    return None


def _decode_png_gray(png: bytes) -> np.ndarray:
    """8-bit grayscale, non-interlaced PNGs (what the server writes), with zlib alone."""
    if png[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError("not a PNG")
    pos, idat, width = 8, b"", 0
    while pos < len(png):
        length, kind = struct.unpack(">I4s", png[pos:pos + 8])
        chunk = png[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            width, height, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", chunk)
            if depth != 8 or colour != 0 or interlace != 0:
                raise ValueError("only 8-bit grayscale non-interlaced PNGs are decoded")
        elif kind == b"IDAT":
            idat += chunk
        pos += 12 + length
    raw = zlib.decompress(idat)
    out = np.zeros((height, width), np.uint8)
    prev = np.zeros(width, np.int32)
    stride = width + 1
    for r in range(height):
        kind, line = raw[r * stride], np.frombuffer(raw, np.uint8, width, r * stride + 1)
        line = line.astype(np.int32)
        if kind == 0:
            cur = line
        elif kind == 2:
            cur = (line + prev) & 0xFF
        else:  # 1 sub, 3 average, 4 Paeth: sequential in x
            cur = np.zeros(width, np.int32)
            for x in range(width):
                a = cur[x - 1] if x > 0 else 0
                b, c = prev[x], (prev[x - 1] if x > 0 else 0)
                if kind == 1:
                    pred = a
                elif kind == 3:
                    pred = (a + b) // 2
                else:
                    p = a + b - c
                    pa, pb_, pc = abs(p - a), abs(p - b), abs(p - c)
                    pred = a if pa <= pb_ and pa <= pc else (b if pb_ <= pc else c)
                cur[x] = (line[x] + pred) & 0xFF
        out[r] = cur
        prev = cur
    return out

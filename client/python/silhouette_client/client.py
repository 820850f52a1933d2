"""The silhouette client: one object per server, methods named as users of inference
servers expect (health, classes, create_class, add_examples, train, recognize, ...)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Callable, Iterable, Iterator, Optional, Sequence, Union

import grpc
import numpy as np

from . import wire
from ._allocator import keep_large_buffers
from ._proto.grpc.health.v1 import health_pb2, health_pb2_grpc
from ._proto.silhouette.v1 import silhouette_pb2 as pb
from ._proto.silhouette.v1 import silhouette_pb2_grpc as pb_grpc
from .errors import SilhouetteError, from_rpc_error
from .types import (Box2D, ClassInfo, Detection, ExamplesAdded, ModelVersion, RangeView,
                    Recognition, StereoCandidate, StereoRecognition, TrainResult)

#: Messages up to this size (the server's default limit for scans is larger).
MAX_MESSAGE_BYTES = 256 * 1024 * 1024
_CHUNK = 1 << 20  # file transfers


def _box(b) -> Box2D:
    return Box2D(b.x, b.y, b.width, b.height)


def _vec(v) -> np.ndarray:
    return np.array([v.x, v.y, v.z])


def _points(ps) -> np.ndarray:
    return np.array([(p.x, p.y) for p in ps], dtype=np.int32).reshape(-1, 2)


def _class_info(c) -> ClassInfo:
    return ClassInfo(c.name, c.description, c.created_unix_ms, c.active_version, c.cv_auc,
                     c.num_examples, c.num_positive_contours, c.num_negative_contours,
                     c.num_stereo_examples)


def _stereo_pair(left, right, calibration, order: str) -> "pb.StereoPair":
    pair = pb.StereoPair(left=wire.color_image(left, order), right=wire.color_image(right, order))
    if isinstance(calibration, dict):
        pair.calibration.values.CopyFrom(pb.StereoCalibration(**calibration))
    elif isinstance(calibration, str):
        pair.calibration.opencv_yaml = calibration
    elif isinstance(calibration, tuple) and len(calibration) == 2:
        pair.calibration.ros_camera_info.left_yaml = calibration[0]
        pair.calibration.ros_camera_info.right_yaml = calibration[1]
    else:
        raise TypeError("calibration: a dict, an OpenCV YAML str or a (left, right) pair of "
                        "CameraInfo YAML texts")
    return pair


class TlsConfig:
    """TLS to the server: the CA that signed it, and a client certificate and key when
    the server asks for one (mutual TLS). Paths to PEM files, or their bytes."""

    def __init__(self, ca: Union[str, bytes, None] = None, cert: Union[str, bytes, None] = None,
                 key: Union[str, bytes, None] = None):
        read = lambda x: Path(x).read_bytes() if isinstance(x, (str, os.PathLike)) else x
        self.ca, self.cert, self.key = read(ca), read(cert), read(key)

    def credentials(self) -> grpc.ChannelCredentials:
        return grpc.ssl_channel_credentials(self.ca, self.key, self.cert)


class Client:
    """A connection to one silhouette server.

    >>> client = Client("localhost:50051")
    >>> client.recognize("scan.pcd").detections

    ``token`` is sent as ``authorization: Bearer <token>`` (servers run with
    ``--tokens-file``); ``tls`` a :class:`TlsConfig` (or ``True`` for the system's CAs).
    ``timeout`` bounds every call, in seconds. Errors raise :class:`SilhouetteError`
    subclasses carrying the gRPC code and the server's message.

    The first client raises glibc's mmap and trim thresholds for the process, so that
    the few-MB buffers of each scan are reused rather than faulted in afresh (see
    ``_allocator.py``; ``SILHOUETTE_MALLOC_DEFAULTS=1`` keeps glibc's defaults).
    """

    def __init__(self, address: str, token: Optional[str] = None,
                 tls: Union[TlsConfig, bool, None] = None, timeout: Optional[float] = 60.0):
        keep_large_buffers()
        options = [("grpc.max_send_message_length", MAX_MESSAGE_BYTES),
                   ("grpc.max_receive_message_length", MAX_MESSAGE_BYTES)]
        if tls:
            creds = tls.credentials() if isinstance(tls, TlsConfig) else grpc.ssl_channel_credentials()
            self._channel = grpc.secure_channel(address, creds, options)
        else:
            self._channel = grpc.insecure_channel(address, options)
        self._metadata = (("authorization", f"Bearer {token}"),) if token else ()
        self._timeout = timeout
        self._recognition = pb_grpc.RecognitionStub(self._channel)
        self._models = pb_grpc.ModelsStub(self._channel)
        self._health = health_pb2_grpc.HealthStub(self._channel)

    def close(self) -> None:
        self._channel.close()

    def __enter__(self) -> "Client":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def _call(self, method, request, name: str):
        try:
            return method(request, timeout=self._timeout, metadata=self._metadata)
        except grpc.RpcError as e:
            raise from_rpc_error(e, name) from None

    def _stream(self, method, request, name: str) -> Iterator:
        try:
            yield from method(request, timeout=self._timeout, metadata=self._metadata)
        except grpc.RpcError as e:
            raise from_rpc_error(e, name) from None

    # ---- health ------------------------------------------------------------------------

    def health(self, service: str = "") -> str:
        """"SERVING" or "NOT_SERVING" ("": the whole server; also
        "silhouette.v1.Recognition", "silhouette.v1.Models", "liveness")."""
        r = self._call(self._health.Check, health_pb2.HealthCheckRequest(service=service),
                       "Health.Check")
        return health_pb2.HealthCheckResponse.ServingStatus.Name(r.status)

    # ---- classes -----------------------------------------------------------------------

    def classes(self) -> list[ClassInfo]:
        r = self._call(self._models.ListClasses, pb.ListClassesRequest(), "Models.ListClasses")
        return [_class_info(c) for c in r.classes]

    def get_class(self, name: str) -> ClassInfo:
        return _class_info(self._call(self._models.GetClass, pb.GetClassRequest(name=name),
                                      "Models.GetClass"))

    def create_class(self, name: str, description: str = "") -> ClassInfo:
        return _class_info(self._call(self._models.CreateClass,
                                      pb.CreateClassRequest(name=name, description=description),
                                      "Models.CreateClass"))

    def delete_class(self, name: str) -> None:
        self._call(self._models.DeleteClass, pb.DeleteClassRequest(name=name),
                   "Models.DeleteClass")

    # ---- training ----------------------------------------------------------------------

    def add_examples(self, name: str, points: wire.PointsLike, *,
                     mask: Optional[np.ndarray] = None,
                     indices: Optional[Sequence[int]] = None,
                     box: Optional[Sequence[float]] = None,
                     optical_frame: bool = False, sensor_pose=None) -> ExamplesAdded:
        """Adds one scan with its object marked (exactly one of the three):

        * ``box``: (xmin, ymin, zmin, xmax, ymax, zmax) in metres, sensor frame;
        * ``indices``: the object's points, numbered as in ``points`` (row * width + column
          of the array, or the file's own point order);
        * ``mask``: H x W, nonzero = object, over the scanner's own range image.

        Its other contours become the class's negatives.
        """
        marks = [m is not None for m in (mask, indices, box)]
        if sum(marks) != 1:
            raise ValueError("add_examples: give exactly one of mask=, indices= or box=")
        cloud, file = wire.scan_message(points, optical_frame, sensor_pose)
        example = pb.ScanExample(scan=cloud, scan_file=file)
        if box is not None:
            b = [float(v) for v in box]
            if len(b) != 6:
                raise ValueError(f"box: expected 6 numbers, got {len(b)}")
            example.box.min.x, example.box.min.y, example.box.min.z = b[:3]
            example.box.max.x, example.box.max.y, example.box.max.z = b[3:]
        elif indices is not None:
            example.indices.indices.extend(int(i) for i in indices)
        else:
            example.mask.CopyFrom(wire.gray_image(mask))
        request = pb.AddExamplesRequest(class_name=name,
                                        examples=[pb.TrainingExample(scan=example)])
        r = self._call(self._models.AddExamples, request, "Models.AddExamples")
        return ExamplesAdded(list(r.example_ids), r.positive_contours, r.negative_contours)

    def train(self, name: str, *, descriptors: Sequence[str] = (),
              target_fp_rate: Optional[float] = None,
              on_progress: Optional[Callable[[float, str], None]] = None,
              progress_bar: bool = False) -> TrainResult:
        """Trains the class's SVMs (and eigenspace); its new version is served at once.

        ``on_progress(fraction, stage)`` is called as the server reports; with
        ``progress_bar`` a tqdm bar (python3-tqdm) shows it.
        """
        request = pb.TrainClassRequest(class_name=name, descriptors=list(descriptors))
        if target_fp_rate is not None:
            request.target_fp_rate = target_fp_rate
        bar = None
        if progress_bar:
            from tqdm import tqdm
            bar = tqdm(total=100, desc=f"train {name}", unit="%")
        result = None
        try:
            for step in self._stream(self._models.TrainClass, request, "Models.TrainClass"):
                if on_progress is not None:
                    on_progress(step.fraction, step.stage)
                if bar is not None:
                    bar.set_postfix_str(step.stage)
                    bar.update(round(100 * step.fraction) - bar.n)
                if step.HasField("result"):
                    result = step.result
        finally:
            if bar is not None:
                bar.close()
        if result is None:
            raise SilhouetteError(grpc.StatusCode.INTERNAL, "training ended without a result",
                                  "Models.TrainClass")
        return TrainResult(result.model_version, result.cv_auc, result.decision_threshold,
                           result.duration_ms, [m.descriptor_name for m in result.models])

    # ---- versions ----------------------------------------------------------------------

    def versions(self, name: str) -> list[ModelVersion]:
        r = self._call(self._models.ListVersions, pb.ListVersionsRequest(name=name),
                       "Models.ListVersions")
        return [ModelVersion(v.version, v.created_unix_ms, v.active, v.cv_auc,
                             v.decision_threshold, [m.descriptor_name for m in v.models])
                for v in r.versions]

    def activate(self, name: str, version: int) -> ClassInfo:
        return _class_info(self._call(self._models.ActivateVersion,
                                      pb.ActivateVersionRequest(name=name, version=version),
                                      "Models.ActivateVersion"))

    # ---- recognition -------------------------------------------------------------------

    def recognize(self, points: wire.PointsLike, *, classes: Sequence[str] = (),
                  min_margin: float = 0.0, descriptors: Sequence[str] = (),
                  return_range_image: bool = False, optical_frame: bool = False,
                  sensor_pose=None) -> Recognition:
        """Recognises objects in one scan (see :func:`wire.scan_message` for ``points``
        and ``sensor_pose``)."""
        cloud, file = wire.scan_message(points, optical_frame, sensor_pose)
        options = pb.RecognizeOptions(classes=list(classes), min_margin=min_margin,
                                      descriptors=list(descriptors),
                                      return_range_image=return_range_image)
        r = self._call(self._recognition.RecognizeScan,
                       pb.RecognizeScanRequest(scan=cloud, scan_file=file, options=options),
                       "Recognition.RecognizeScan")
        detections = [Detection(d.class_name, d.score, d.threshold, d.score - d.threshold,
                                d.model_version, d.view_index, _vec(d.centroid), _vec(d.extent),
                                _box(d.bbox), _points(d.contour), d.num_points)
                      for d in r.detections]
        views = [RangeView(v.view_index, wire.decode_gray(v.range_image),
                           [_points(c.points) for c in v.contours]) for v in r.views]
        return Recognition(detections, {t.stage: t.ms for t in r.timings},
                           r.contours_considered, r.valid_points, views)

    def recognize_stereo(self, left: Union[np.ndarray, bytes], right: Union[np.ndarray, bytes],
                         calibration, *, order: str = "bgr", classes: Sequence[str] = (),
                         return_mask: bool = False) -> StereoRecognition:
        """Recognises a non-textured object in a rectified stereo pair.

        ``left``/``right``: encoded PNG/JPEG bytes or uint8 arrays (channel ``order``
        "bgr" or "rgb"). ``calibration``: a dict ``{fx, fy, cx, cy, baseline_m}``, an
        OpenCV YAML text with P1 and P2 (str), or a pair of ROS CameraInfo YAML texts.
        """
        pair = _stereo_pair(left, right, calibration, order)
        r = self._call(self._recognition.RecognizeStereo,
                       pb.RecognizeStereoRequest(pair=pair, classes=list(classes),
                                                 return_mask=return_mask),
                       "Recognition.RecognizeStereo")
        candidates = [StereoCandidate(c.class_name, c.score, c.accepted, c.measured, c.error_p,
                                      c.colour_similarity, c.shape_similarity, c.scale_m,
                                      c.train_scale_m, c.why_not) for c in r.candidates]
        return StereoRecognition(r.class_name, r.scale_m, r.silhouette_scale_m,
                                 _box(r.bbox) if r.HasField("bbox") else None, candidates,
                                 {t.stage: t.ms for t in r.timings},
                                 wire.decode_gray(r.mask) if r.HasField("mask") else None)

    def add_stereo_examples(self, name: str, left: Union[np.ndarray, bytes],
                            right: Union[np.ndarray, bytes], calibration, *,
                            box: Optional[Sequence[int]] = None,
                            mask: Optional[np.ndarray] = None,
                            order: str = "bgr") -> list[float]:
        """Registers one labelled stereo pair of the class: its object marked by ``box``
        (x, y, width, height in the left image) or ``mask`` (over the left image).
        Returns the 3D scale (D, metres) measured on it (0: too few curve matches)."""
        if (box is None) == (mask is None):
            raise ValueError("add_stereo_examples: give exactly one of box= or mask=")
        example = pb.StereoExample(pair=_stereo_pair(left, right, calibration, order))
        if box is not None:
            x, y, w, h = (int(v) for v in box)
            example.bbox.CopyFrom(pb.BoundingBox2D(x=x, y=y, width=w, height=h))
        else:
            example.mask.CopyFrom(wire.gray_image(mask))
        r = self._call(self._models.AddStereoExamples,
                       pb.AddStereoExamplesRequest(class_name=name, examples=[example]),
                       "Models.AddStereoExamples")
        return [e.scale_m for e in r.examples]

    # ---- export / import ---------------------------------------------------------------

    def export_class(self, name: str, path: Union[str, os.PathLike]) -> int:
        """Writes the class (examples, stereo examples, active model) to a new file;
        returns its size. FileExistsError when ``path`` exists."""
        path = Path(path)
        with open(path, "xb") as out:
            size = 0
            try:
                for chunk in self._stream(self._models.ExportClass,
                                          pb.ExportClassRequest(name=name), "Models.ExportClass"):
                    out.write(chunk.data)
                    size += len(chunk.data)
            except BaseException:
                out.close()
                path.unlink()
                raise
        return size

    def import_class(self, path: Union[str, os.PathLike], name: str = "") -> ClassInfo:
        """Stores the class file under ``name`` ("": its own); served at once."""
        data = Path(path).read_bytes()

        def chunks() -> Iterable:
            for i in range(0, max(len(data), 1), _CHUNK):
                yield pb.ImportClassChunk(data=data[i:i + _CHUNK], name=name if i == 0 else "")

        return _class_info(self._call(self._models.ImportClass, chunks(), "Models.ImportClass"))

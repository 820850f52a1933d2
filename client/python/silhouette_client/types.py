"""Typed results of the silhouette service (plain dataclasses, built from its replies)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

import numpy as np


@dataclass(frozen=True)
class Box2D:
    """A box in pixels: of a range image (range pipeline) or of the left image (stereo)."""

    x: int
    y: int
    width: int
    height: int


@dataclass(frozen=True)
class Detection:
    """One object found in a scan.

    ``score`` is the class's decision value and ``margin`` its distance above the class
    threshold (a detection is reported when ``margin >= min_margin``). ``centroid`` and
    ``extent`` (metres, sensor frame: x forward, y left, z up) give the object's 3D box;
    ``box`` and ``contour`` locate it on the range image of view ``view_index``.
    """

    class_name: str
    score: float
    threshold: float
    margin: float
    model_version: int
    view_index: int
    centroid: np.ndarray  # (3,)
    extent: np.ndarray  # (3,)
    box: Box2D
    contour: np.ndarray  # (N, 2) int, range-image pixels (x, y)
    num_points: int

    @property
    def box_min(self) -> np.ndarray:
        return self.centroid - self.extent / 2

    @property
    def box_max(self) -> np.ndarray:
        return self.centroid + self.extent / 2


@dataclass(frozen=True)
class RangeView:
    """A rendered range image (near = bright, 0 = no surface) and its contours."""

    view_index: int
    image: np.ndarray  # (H, W) uint8
    contours: list  # of (N, 2) int arrays


@dataclass(frozen=True)
class Recognition:
    """What RecognizeScan answered: detections best first, each stage's time."""

    detections: list[Detection]
    timings_ms: dict[str, float]
    contours_considered: int
    valid_points: int
    views: list[RangeView] = field(default_factory=list)


@dataclass(frozen=True)
class StereoCandidate:
    class_name: str
    score: float
    accepted: bool
    measured: bool
    error_p: float
    colour_similarity: float
    shape_similarity: float
    scale_m: float
    train_scale_m: float
    why_not: str


@dataclass(frozen=True)
class StereoRecognition:
    """What RecognizeStereo answered: ``class_name`` is "" when nothing was accepted."""

    class_name: str
    scale_m: float
    silhouette_scale_m: float
    box: Optional[Box2D]
    candidates: list[StereoCandidate]
    timings_ms: dict[str, float]
    mask: Optional[np.ndarray] = None  # (H, W) uint8 over the left image, when asked


@dataclass(frozen=True)
class ClassInfo:
    name: str
    description: str
    created_unix_ms: int
    active_version: int  # 0: never trained
    cv_auc: float
    num_examples: int
    num_positive_contours: int
    num_negative_contours: int
    num_stereo_examples: int


@dataclass(frozen=True)
class ModelVersion:
    version: int
    created_unix_ms: int
    active: bool
    cv_auc: float
    decision_threshold: float
    descriptors: list[str]


@dataclass(frozen=True)
class ExamplesAdded:
    example_ids: list[int]
    positive_contours: int
    negative_contours: int


@dataclass(frozen=True)
class TrainResult:
    model_version: int
    cv_auc: float
    decision_threshold: float
    duration_ms: float
    descriptors: list[str]

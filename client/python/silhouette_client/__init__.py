"""silhouette-client: Python client of the silhouette recognition service.

    from silhouette_client import Client
    client = Client("localhost:50051")
    for d in client.recognize("scan.pcd").detections:
        print(d.class_name, d.margin, d.centroid)
"""

from .client import Client, TlsConfig
from .errors import (AlreadyExistsError, FailedPreconditionError, InvalidArgumentError,
                     NotFoundError, PermissionDeniedError, SilhouetteError, UnavailableError)
from .types import (Box2D, ClassInfo, Detection, ExamplesAdded, ModelVersion, RangeView,
                    Recognition, StereoCandidate, StereoRecognition, TrainResult)

__all__ = [
    "Client", "TlsConfig", "SilhouetteError", "InvalidArgumentError", "NotFoundError",
    "AlreadyExistsError", "FailedPreconditionError", "PermissionDeniedError",
    "UnavailableError", "Box2D", "ClassInfo", "Detection", "ExamplesAdded", "ModelVersion",
    "RangeView", "Recognition", "StereoCandidate", "StereoRecognition", "TrainResult",
]
__version__ = "0.1.0"

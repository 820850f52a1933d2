"""Errors of the silhouette service as Python exceptions.

Every failed call raises a :class:`SilhouetteError` carrying the gRPC status code and the
server's message, which names the field and the problem (``"examples[0].scan.box: ..."``).
The common codes have subclasses, so callers can catch what they handle.
"""

from __future__ import annotations

import grpc


class SilhouetteError(Exception):
    """A call the service refused or could not complete."""

    def __init__(self, code: grpc.StatusCode, message: str, method: str = ""):
        self.code = code
        self.message = message
        self.method = method
        where = f"{method}: " if method else ""
        super().__init__(f"{where}{code.name}: {message}")


class InvalidArgumentError(SilhouetteError):
    """The request is malformed; the message names the field."""


class NotFoundError(SilhouetteError):
    """An unknown class, version or descriptor."""


class AlreadyExistsError(SilhouetteError):
    """A class name that is taken."""


class FailedPreconditionError(SilhouetteError):
    """The call cannot run in the store's state (e.g. a class another replica trains)."""


class PermissionDeniedError(SilhouetteError):
    """The token lacks the scope the call needs, or none was given."""


class UnavailableError(SilhouetteError):
    """The server (or its store) cannot be reached; retrying later may help."""


_BY_CODE = {
    grpc.StatusCode.INVALID_ARGUMENT: InvalidArgumentError,
    grpc.StatusCode.NOT_FOUND: NotFoundError,
    grpc.StatusCode.ALREADY_EXISTS: AlreadyExistsError,
    grpc.StatusCode.FAILED_PRECONDITION: FailedPreconditionError,
    grpc.StatusCode.PERMISSION_DENIED: PermissionDeniedError,
    grpc.StatusCode.UNAUTHENTICATED: PermissionDeniedError,
    grpc.StatusCode.UNAVAILABLE: UnavailableError,
}


def from_rpc_error(error: grpc.RpcError, method: str = "") -> SilhouetteError:
    """The exception for a failed gRPC call."""
    code = error.code() if hasattr(error, "code") else grpc.StatusCode.UNKNOWN
    details = error.details() if hasattr(error, "details") else str(error)
    return _BY_CODE.get(code, SilhouetteError)(code, details or "", method)

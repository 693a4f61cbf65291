"""A Python client of the rotation service (HTTP API v1), and the ``rotation`` command line.

    from rotation_client import Client, cardan

    with Client("http://127.0.0.1:8000") as client:
        answer = client.convert(rotation=cardan(10, 20, 30), unit="deg", to="quaternion")

See the package README for the conventions, the binary transport, errors and retries.
"""

from __future__ import annotations

__version__ = "0.1.0"

from .client import (
    BINARY_THRESHOLD,
    Answer,
    AsyncClient,
    Client,
    Conventions,
    RotationConventions,
)
from .errors import ProblemError
from .rotations import (
    Quaternions,
    axis_angle,
    cardan,
    davenport,
    euler,
    key,
    matrix,
    mrp,
    quaternion,
    quaternions,
    rotation_vector,
    segment,
    srt,
    step,
    transform_matrix,
    ypr,
)

__all__ = [
    "BINARY_THRESHOLD",
    "Answer",
    "AsyncClient",
    "Client",
    "Conventions",
    "ProblemError",
    "Quaternions",
    "RotationConventions",
    "__version__",
    "axis_angle",
    "cardan",
    "davenport",
    "euler",
    "key",
    "matrix",
    "mrp",
    "quaternion",
    "quaternions",
    "rotation_vector",
    "segment",
    "srt",
    "step",
    "transform_matrix",
    "ypr",
]

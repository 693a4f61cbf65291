"""Point arrays as binary bodies: NumPy ``.npy`` or raw little-endian float64.

Large point sets cost far more to write and parse as JSON text (about 20 bytes and a float
parse per coordinate) than as 8 raw bytes. Operations that take and return points accept

- ``Content-Type: application/x-npy``: a ``.npy`` file (format 1.0 or 2.0) of float64, shape (n, 3)
  (either byte order; Fortran order is fine); no object arrays, never unpickled;
- ``Content-Type: application/octet-stream``: n x 3 little-endian float64, row after row;

with the rest of the request as JSON in the ``request`` query parameter, and answer in either
format when ``Accept`` asks for it (the JSON echo of the conventions then travels in the
``X-Conventions`` header). Malformed arrays are 422 ``invalid-array`` problems, NaN and infinity
422 ``non-finite``, like their JSON counterparts.
"""

from __future__ import annotations

import io
import warnings

import numpy as np
from numpy.lib import format as npy_format

from ..core._arrays import Array
from .errors import ApiError, item

NPY = "application/x-npy"
RAW = "application/octet-stream"
BINARY_TYPES = (NPY, RAW)
JSON = "application/json"


def _invalid(msg: str) -> ApiError:
    return ApiError("invalid-array", msg, [item(("body",), msg, "invalid_array")])


def decode(raw: bytes, media: str) -> Array:
    """An (n, 3) float64 point array from a binary body; 422 problems for anything else."""
    if media == RAW:
        if len(raw) % 24:
            raise _invalid(
                f"{len(raw)} bytes is not a whole number of points (24 bytes: 3 float64 each)"
            )
        points = np.frombuffer(raw, dtype="<f8").reshape(-1, 3)
    else:
        try:
            stream = io.BytesIO(raw)
            version = npy_format.read_magic(stream)
            # A damaged header makes NumPy try its Python-2 fallback and warn; not our concern.
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                if version == (1, 0):
                    shape, fortran, dtype = npy_format.read_array_header_1_0(stream)
                elif version == (2, 0):
                    shape, fortran, dtype = npy_format.read_array_header_2_0(stream)
                else:  # 3.0 only differs for non-Latin-1 field names, never for float64
                    raise ValueError(f"unsupported .npy format version {version}")
        except Exception as exc:
            raise _invalid(f"not a .npy array: {type(exc).__name__}: {exc}") from None
        if dtype.kind != "f" or dtype.itemsize != 8:
            raise _invalid(f"the array must be float64, not {dtype}")
        if len(shape) != 2 or shape[1] != 3:
            raise _invalid(f"the array must have shape (n, 3), not {shape}")
        start = stream.tell()
        if len(raw) - start != shape[0] * 24:
            raise _invalid(
                f"the array data is truncated or too long: {len(raw) - start} bytes for "
                f"{shape[0]} points ({shape[0] * 24} expected)"
            )
        # a view of the body's bytes, not a copy (they are not written to)
        points = np.frombuffer(raw, dtype=dtype, offset=start).reshape(
            shape, order="F" if fortran else "C"
        )
        points = points.astype(np.float64, copy=False)
    if not np.isfinite(points).all():
        index = int(np.argmin(np.isfinite(points).all(axis=1)))
        msg = f"point {index} has a non-finite coordinate"
        raise ApiError("non-finite", msg, [item(("body", "points", index), msg, "finite_number")])
    return points


def encode(points: Array, media: str) -> bytes:
    """Binary bytes of a float64 array in ``media``: .npy, or raw little-endian row-major."""
    a = np.ascontiguousarray(points, dtype="<f8")
    if media == RAW:
        return a.tobytes()
    header = io.BytesIO()
    npy_format.write_array_header_1_0(header, npy_format.header_data_from_array_1_0(a))
    return b"".join((header.getvalue(), a.data))  # one copy of the data


def _quality(value: str) -> float:
    try:
        return float(value)
    except ValueError:
        return 1.0


def negotiate(accept: str) -> str | None:
    """The binary type an ``Accept`` header prefers, or None for JSON (also for */* or none).

    The first acceptable type in the header wins; ``q=0`` excludes a type.
    """
    for part in accept.split(","):
        media, *params = (p.strip().lower() for p in part.split(";"))
        if any(p.startswith("q=") and _quality(p[2:]) == 0 for p in params):
            continue
        if media in BINARY_TYPES:
            return media
        if media in (JSON, "application/*", "*/*") or media.endswith("+json"):
            return None
    return None

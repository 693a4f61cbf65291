"""Arrays as binary bodies: NumPy ``.npy`` or raw little-endian float64.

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
import re
import warnings

import numpy as np
from numpy.lib import format as npy_format

from ..core import Array, all_finite
from .errors import ApiError, item

NPY = "application/x-npy"
RAW = "application/octet-stream"
BINARY_TYPES = (NPY, RAW)
JSON = "application/json"

_MAGIC = b"\x93NUMPY"
# The header numpy.save writes for a 2-D float64 array: parsed by a regular expression, because
# NumPy's own reader evaluates the header with ast.literal_eval (~25 µs, a tenth of a small
# request). Anything else (other spacing, dtypes, shapes) goes through NumPy's reader.
_HEADER = re.compile(
    rb"\{'descr': '([<|]f8)', 'fortran_order': (True|False), 'shape': \((\d+), (\d+)\), \} *\n"
)


def _invalid(msg: str) -> ApiError:
    return ApiError("invalid-array", msg, [item(("body",), msg, "invalid_array")])


def _npy_header(raw: bytes) -> tuple[tuple[int, ...], bool, np.dtype[np.generic], int]:
    """(shape, fortran_order, dtype, data offset) of a .npy body."""
    if raw[:8] == _MAGIC + b"\x01\x00" and len(raw) >= 10:
        end = 10 + int.from_bytes(raw[8:10], "little")
        match = _HEADER.fullmatch(raw, 10, end)
        if match:
            shape: tuple[int, ...] = (int(match[3]), int(match[4]))
            return shape, match[2] == b"True", np.dtype(np.float64), end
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
    # literal_eval accepts (True, 3): booleans are ints to Python, not to a shape
    if not all(type(n) is int for n in shape):
        raise _invalid(f"the array shape must be whole numbers, not {shape}")
    return shape, fortran, dtype, stream.tell()


def decode(raw: bytes, media: str, field: str = "points", columns: int = 3) -> Array:
    """An (n, ``columns``) float64 array from a binary body that stands for the request field
    ``field``; 422 problems for anything else."""
    width = 8 * columns
    if media == RAW:
        if len(raw) % width:
            raise _invalid(
                f"{len(raw)} bytes is not a whole number of rows ({width} bytes: {columns} "
                "float64 each)"
            )
        array = np.frombuffer(raw, dtype="<f8").reshape(-1, columns)
    else:
        shape, fortran, dtype, start = _npy_header(raw)
        if dtype.kind != "f" or dtype.itemsize != 8:
            raise _invalid(f"the array must be float64, not {dtype}")
        if len(shape) != 2 or shape[1] != columns:
            raise _invalid(f"the array must have shape (n, {columns}), not {shape}")
        if len(raw) - start != shape[0] * width:
            raise _invalid(
                f"the array data is truncated or too long: {len(raw) - start} bytes for "
                f"{shape[0]} rows ({shape[0] * width} expected)"
            )
        # a view of the body's bytes, not a copy (they are not written to)
        array = np.frombuffer(raw, dtype=dtype, offset=start).reshape(
            shape, order="F" if fortran else "C"
        )
        array = array.astype(np.float64, copy=False)
    if not all_finite(array):
        index = int(np.argmin(np.isfinite(array).all(axis=1)))
        msg = f"{field} {index} has a non-finite value"
        raise ApiError("non-finite", msg, [item(("body", field, index), msg, "finite_number")])
    return array


def encode(array: Array, media: str) -> bytes:
    """Binary bytes of a float64 array in ``media``: .npy, or raw little-endian row-major."""
    a = np.ascontiguousarray(array, dtype="<f8")
    if media == RAW:
        return a.tobytes()
    # the header numpy.save writes (format 1.0), padded to 128 bytes like NumPy's
    text = f"{{'descr': '<f8', 'fortran_order': False, 'shape': {a.shape!r}, }}"
    header = text.encode("latin-1").ljust(127 - 10) + b"\n"
    if len(header) + 10 > 128:
        header = text.encode("latin-1").ljust(-(-(len(text) + 11) // 64) * 64 - 11) + b"\n"
    return b"".join((_MAGIC, b"\x01\x00", len(header).to_bytes(2, "little"), header, a.data))


def _quality(value: str) -> float:
    try:
        return float(value)
    except ValueError:
        return 1.0


def negotiate(accept: str, offered: tuple[str, ...] = BINARY_TYPES) -> str | None:
    """The type of ``offered`` (default: the binary ones) that an ``Accept`` header prefers,
    or None for JSON (also for */* or none).

    The first acceptable type in the header wins; ``q=0`` excludes a type.
    """
    if not accept:
        return None
    if accept in offered:  # the header is one offered type, as the service's clients send it
        return accept
    for part in accept.split(","):
        media, *params = (p.strip().lower() for p in part.split(";"))
        if any(p.startswith("q=") and _quality(p[2:]) == 0 for p in params):
            continue
        if media in offered:
            return media
        if media in (JSON, "application/*", "*/*") or media.endswith("+json"):
            return None
    return None

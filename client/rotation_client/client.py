"""``Client`` and ``AsyncClient``: one method per operation of the rotation service's API v1.

Every method takes the request's fields as keyword arguments (``None`` means "not sent", so the
service's defaults and presets apply) and returns the JSON answer as a dict, with every
``points`` and ``frames`` array in it as a float64 NumPy array. Points may be given as NumPy
arrays or nested lists.

Transport. Point sets of at least ``binary_threshold`` rows (default
:data:`BINARY_THRESHOLD`, measured: see the package README) travel as ``.npy`` bodies and
answers instead of JSON, for ``rotate``, ``apply`` and ``slerp`` (whose answer, frames x points
rows, is fetched as one array beside a JSON request for the rest when it is that large); large
``quaternions(...)`` batches go to ``convert`` as an (N, 4) ``.npy`` body where the server takes
one (API v1 part 2), else as JSON. Either way the answer is the same dict.

Errors. A 4xx or 5xx answer raises :class:`~rotation_client.ProblemError`. Failing to talk to
the service raises httpx's own exceptions (all subclasses of :class:`httpx.TransportError`):
:class:`httpx.ConnectError`, :class:`httpx.TimeoutException` (``ConnectTimeout``,
``ReadTimeout``, ``WriteTimeout``, ``PoolTimeout``), :class:`httpx.RemoteProtocolError`,
:class:`httpx.ReadError`, :class:`httpx.WriteError`.

Retries. Every operation is a pure function of its request, so sending a request again can
never do harm; the client retries (``retries`` times, default 2, after 0.1 s and 0.2 s) when a
connection could not be made or was broken before an answer arrived: ``ConnectError``,
``ConnectTimeout``, ``RemoteProtocolError`` (e.g. a kept-alive connection the server had just
closed), ``ReadError`` and ``WriteError`` (connection resets). It never retries an answer (no
4xx, no 5xx: a 503 "overloaded" is the caller's to handle) and never a read, write or pool
timeout (the server may be busy with a large request; sending it again would double the load).
"""

from __future__ import annotations

import asyncio
import io
import json
import re
import time
from collections.abc import Coroutine, Generator, Mapping, Sequence, Sized
from dataclasses import dataclass
from types import TracebackType
from typing import Any, Generic, Literal, Self, TypedDict, TypeVar, Unpack
from urllib.parse import quote

import httpx
import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import __version__
from .errors import ProblemError
from .rotations import Quaternions, Rotation, Rotations

Answer = dict[str, Any]
Points = ArrayLike

JSON = "application/json"
NPY = "application/x-npy"
#: Point rows from which the client sends and receives ``.npy`` instead of JSON (measured with
#: ``./dev bench transport``; see the package README).
BINARY_THRESHOLD = 64
#: A slerp answer with points comes as one .npy array (plus a second, JSON request for the
#: frames' rotations) from ``SLERP_SPLIT`` x ``binary_threshold`` frame x point rows with at
#: least ``binary_threshold / 8`` points per frame (fewer: the rotations are most of the answer;
#: measured, as above).
SLERP_SPLIT = 32
#: Longest URL-encoded ``request`` query parameter sent beside a binary body: servers cap the
#: request line (uvicorn/h11 at 16 KiB for the whole head), so longer fields go as JSON.
MAX_QUERY = 8 * 1024
DEFAULT_TIMEOUT = 30.0
RETRIED = (
    httpx.ConnectError,
    httpx.ConnectTimeout,
    httpx.RemoteProtocolError,
    httpx.ReadError,
    httpx.WriteError,
)


class Conventions(TypedDict, total=False):
    """Request-level conventions, accepted by every operation (docs/conventions.md)."""

    preset: str
    vectors: Literal["row", "column"]
    handedness: Literal["left", "right"]
    output_handedness: Literal["left", "right"]
    axes: str
    output_axes: str
    unit: Literal["rad", "deg"]
    euler: Mapping[str, str]


class RotationConventions(Conventions, total=False):
    """Conventions of operations that answer rotations: which forms (``to``, a name or a list
    of names) and, for servers that have it, the Davenport output's ``{"axes", "frame"}``."""

    to: str | Sequence[str]
    davenport: Mapping[str, object]


@dataclass(frozen=True)
class Request:
    """One HTTP exchange a plan asks for (see :class:`Operations`)."""

    method: str
    path: str
    content: bytes | None = None
    content_type: str = JSON
    accept: str = JSON
    query: str | None = None  #: the ``request`` parameter that goes with a binary body


#: An operation's plan: yields the requests it needs, is sent their responses, returns the
#: answer. Plans do no I/O, so the sync and async clients share them.
Plan = Generator[Request, httpx.Response, Answer]
R = TypeVar("R")


def _default(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, Quaternions):
        return value.to_json()
    if isinstance(value, Mapping):
        return dict(value)
    raise TypeError(f"{type(value).__name__} cannot be sent as JSON")


def _json(body: Mapping[str, Any]) -> bytes:
    return json.dumps(body, default=_default, separators=(",", ":")).encode()


def _fields(**fields: Any) -> dict[str, Any]:
    body = {name: value for name, value in fields.items() if value is not None}
    if isinstance(body.get("to"), str):
        body["to"] = [body["to"]]
    return body


def _npy(array: NDArray[np.float64]) -> bytes:
    buffer = io.BytesIO()
    np.save(buffer, np.ascontiguousarray(array, dtype="<f8"), allow_pickle=False)
    return buffer.getvalue()


# The header the service (and numpy.save) writes for a float64 array: read by a regular
# expression, as NumPy's reader evaluates it with ast.literal_eval (~50 µs).
_NPY_HEADER = re.compile(
    rb"\{'descr': '<f8', 'fortran_order': False, 'shape': \(([\d, ]*)\), \} *\n"
)


def _load_npy(content: bytes, shape: tuple[int, ...]) -> NDArray[np.float64]:
    """The float64 array in a .npy answer, of ``shape`` (-1: any length); ValueError for
    anything else."""
    end = 10 + int.from_bytes(content[8:10], "little")
    match = _NPY_HEADER.fullmatch(content, 10, end) if content[:8] == b"\x93NUMPY\x01\x00" else None
    if match:
        found = tuple(int(n) for n in match[1].split(b",") if n.strip())
        # a copy: a view of the answer's bytes would be read-only, unlike a JSON answer's arrays
        array = np.frombuffer(content, dtype="<f8", offset=end).reshape(found).copy()
    else:
        array = np.load(io.BytesIO(content), allow_pickle=False)
    if (
        array.dtype != np.float64
        or len(array.shape) != len(shape)
        or any(n not in (-1, m) for n, m in zip(shape, array.shape, strict=True))
    ):
        raise ValueError(
            f"expected a float64 array of shape {shape}, got {array.dtype} {array.shape}"
        )
    return np.asarray(array, dtype=np.float64)


def _to_arrays(value: Any) -> Any:
    """Turn the ``points`` and ``frames`` arrays of a JSON answer into float64 arrays, in place
    (lists of objects, such as slerp's frames, are searched instead)."""
    if isinstance(value, dict):
        for name, item in value.items():
            arrays = name in ("points", "frames") and isinstance(item, list)
            if arrays and (not item or not isinstance(item[0], dict)):
                value[name] = _array(item, (0, 3) if name == "points" else (len(item), 0, 3))
                continue
            if isinstance(item, dict | list):
                _to_arrays(item)
    elif isinstance(value, list):
        for item in value:
            if isinstance(item, dict):
                _to_arrays(item)
    return value


def _array(items: list[Any], empty: tuple[int, ...]) -> NDArray[np.float64]:
    array = np.array(items, dtype=np.float64)
    return array if array.size else array.reshape(empty)  # [] and [[], []] keep 3 columns


def _answer(response: httpx.Response) -> Answer:
    if not response.is_success:
        raise ProblemError.from_response(response)
    answer: Answer = _to_arrays(json.loads(response.content))
    return answer


def _binary_rows(value: Any, threshold: int | None) -> NDArray[np.float64] | None:
    """``value`` as an (n, 3) float64 array if it is a point set of at least ``threshold``
    rows; None otherwise (then it goes as JSON, and the service judges it)."""
    if threshold is None or not hasattr(value, "__len__") or len(value) < threshold:
        return None
    try:
        array = np.asarray(value)
    except ValueError:  # ragged lists
        return None
    if array.ndim != 2 or array.shape[1] != 3 or array.dtype.kind not in "fiu":
        return None
    return array.astype(np.float64, copy=False)


def _query(fields: Mapping[str, Any]) -> str | None:
    """The JSON ``request`` parameter of a binary body, or None if it would be too long."""
    text = _json(fields).decode()
    return text if len(quote(text, safe="")) <= MAX_QUERY else None


def _without(body: Mapping[str, Any], name: str) -> dict[str, Any]:
    return {k: v for k, v in body.items() if k != name}


def _json_plan(method: str, path: str, body: Mapping[str, Any] | bytes | None = None) -> Plan:
    if body is None:
        response = yield Request(method, path)
    else:
        content = body if isinstance(body, bytes) else _json(body)
        response = yield Request(method, path, content)
    return _answer(response)


class Operations(Generic[R]):
    """The operations, written once for both clients: each method builds a :data:`Plan` and
    hands it to ``_run``, which the sync client runs to an :data:`Answer` and the async one to
    a coroutine of one."""

    binary_threshold: int | None
    _json_convert = False  #: the server answered 415 to a binary convert body

    def _run(self, plan: Plan) -> R:
        raise NotImplementedError

    # --- plans with a binary transport ----------------------------------------------------

    def _points_plan(self, path: str, body: dict[str, Any]) -> Plan:
        """rotate and transform/apply: the answer is ``{"points", "conventions"}``."""
        array = _binary_rows(body.get("points"), self.binary_threshold)
        query = _query(_without(body, "points")) if array is not None else None
        if array is None or query is None:
            return (yield from _json_plan("POST", path, body))
        response = yield Request("POST", path, _npy(array), NPY, NPY, query)
        if not response.is_success:
            raise ProblemError.from_response(response)
        points = _load_npy(response.content, (-1, 3))
        return {"points": points, "conventions": json.loads(response.headers["x-conventions"])}

    def _slerp_plan(self, body: dict[str, Any]) -> Plan:
        """slerp with points: a binary body from ``binary_threshold`` points; for large answers
        (see :data:`SLERP_SPLIT`) the frame x point rows as one .npy array (the request with
        points, ``Accept: application/x-npy``) beside the JSON answer of the same request
        without points, whose frames then get their rows of that array."""
        threshold = self.binary_threshold
        times = body.get("times")
        frames = body.get("frames", len(times) if isinstance(times, Sized) else 0)
        array = None if threshold is None else _binary_rows(body.get("points"), 0)
        if threshold is None or array is None or not len(array) or not isinstance(frames, int):
            return (yield from _json_plan("POST", "/v1/slerp", body))
        n = len(array)
        query = _query(_without(body, "points")) if n >= threshold else None
        split = frames * n >= threshold * SLERP_SPLIT and 8 * n >= threshold
        if query is None and not split:
            return (yield from _json_plan("POST", "/v1/slerp", body))
        content, media = (_npy(array), NPY) if query is not None else (_json(body), JSON)
        response = yield Request("POST", "/v1/slerp", content, media, NPY if split else JSON, query)
        if not split:
            return _answer(response)
        if not response.is_success:
            raise ProblemError.from_response(response)
        content = response.content
        rest = yield from _json_plan("POST", "/v1/slerp", _without(body, "points"))
        stacked = _load_npy(content, (len(rest["frames"]), len(array), 3))
        for frame, rotated in zip(rest["frames"], stacked, strict=True):
            frame["points"] = rotated
        return rest

    def _convert_plan(self, body: dict[str, Any]) -> Plan:
        """convert: a :class:`Quaternions` batch of ``binary_threshold`` or more as an (N, 4)
        .npy body; a server without that transport (415) gets JSON, now and from then on."""
        rotations = body.get("rotations")
        threshold = self.binary_threshold
        if (
            isinstance(rotations, Quaternions)
            and threshold is not None
            and len(rotations) >= threshold
            and not self._json_convert
        ):
            query = _query(_without(body, "rotations"))
            if query is not None:
                response = yield Request("POST", "/v1/convert", _npy(rotations.wxyz), NPY, JSON,
                                         query)  # fmt: skip
                if response.status_code != 415:
                    return _answer(response)
                self._json_convert = True
        return (yield from _json_plan("POST", "/v1/convert", body))

    # --- rotations --------------------------------------------------------------------------

    def convert(
        self,
        *,
        rotation: Rotation | None = None,
        rotations: Rotations | None = None,
        **conventions: Unpack[RotationConventions],
    ) -> R:
        """POST /v1/convert: one ``rotation`` or a batch ``rotations`` in the forms of ``to``."""
        body = _fields(rotation=rotation, rotations=rotations, **conventions)
        return self._run(self._convert_plan(body))

    def rotate(
        self,
        *,
        rotation: Rotation | None = None,
        points: Points | None = None,
        rotations: Rotations | None = None,
        **conventions: Unpack[Conventions],
    ) -> R:
        """POST /v1/rotate: ``points`` rotated by ``rotation`` (v' = v R with row vectors).
        Answer: ``{"points": ndarray (n, 3), "conventions"}``."""
        body = _fields(rotation=rotation, rotations=rotations, points=points, **conventions)
        return self._run(self._points_plan("/v1/rotate", body))

    def compose(
        self,
        *,
        rotations: Rotations | None = None,
        batches: Sequence[Rotations] | None = None,
        frame: Literal["world", "body"] | None = None,
        **conventions: Unpack[RotationConventions],
    ) -> R:
        """POST /v1/compose: ``rotations`` applied in order (the first first)."""
        body = _fields(rotations=rotations, batches=batches, frame=frame, **conventions)
        return self._run(_json_plan("POST", "/v1/compose", body))

    def inverse(
        self,
        *,
        rotation: Rotation | None = None,
        rotations: Rotations | None = None,
        **conventions: Unpack[RotationConventions],
    ) -> R:
        """POST /v1/inverse (API v1 part 2): the inverse of ``rotation`` or of each of
        ``rotations``."""
        body = _fields(rotation=rotation, rotations=rotations, **conventions)
        return self._run(_json_plan("POST", "/v1/inverse", body))

    def relative(
        self,
        *,
        start: Rotation | None = None,
        end: Rotation | None = None,
        starts: Rotations | None = None,
        ends: Rotations | None = None,
        frame: Literal["world", "body"] | None = None,
        **conventions: Unpack[RotationConventions],
    ) -> R:
        """POST /v1/relative: the rotation carrying ``start`` to ``end``, and its angle."""
        body = _fields(start=start, end=end, starts=starts, ends=ends, frame=frame, **conventions)
        return self._run(_json_plan("POST", "/v1/relative", body))

    # --- transforms -------------------------------------------------------------------------

    def transform(
        self,
        *,
        rotation: Rotation,
        scale: ArrayLike | None = None,
        translation: ArrayLike | None = None,
        **conventions: Unpack[Conventions],
    ) -> R:
        """POST /v1/transform: the 4x4 matrix M = MS MR MP (row vectors) of the parts."""
        body = _fields(scale=scale, rotation=rotation, translation=translation, **conventions)
        return self._run(_json_plan("POST", "/v1/transform", body))

    def decompose(
        self,
        *,
        matrix: ArrayLike,
        reflection: str | None = None,
        **conventions: Unpack[RotationConventions],
    ) -> R:
        """POST /v1/transform/decompose: a 4x4 matrix into scale, rotation and translation."""
        body = _fields(matrix=matrix, reflection=reflection, **conventions)
        return self._run(_json_plan("POST", "/v1/transform/decompose", body))

    def apply(
        self, *, transform: Rotation, points: Points, **conventions: Unpack[Conventions]
    ) -> R:
        """POST /v1/transform/apply: ``points`` transformed by ``transform`` (``srt(...)`` or
        ``transform_matrix(...)``). Answer: ``{"points": ndarray (n, 3), "conventions"}``."""
        body = _fields(transform=transform, points=points, **conventions)
        return self._run(self._points_plan("/v1/transform/apply", body))

    def transform_compose(
        self, *, transforms: Sequence[Rotation], **conventions: Unpack[Conventions]
    ) -> R:
        """POST /v1/transform/compose: the single 4x4 transform equal to ``transforms`` in
        application order."""
        body = _fields(transforms=transforms, **conventions)
        return self._run(_json_plan("POST", "/v1/transform/compose", body))

    def transform_inverse(self, *, transform: Rotation, **conventions: Unpack[Conventions]) -> R:
        """POST /v1/transform/inverse: the inverse of an affine 4x4 transform."""
        body = _fields(transform=transform, **conventions)
        return self._run(_json_plan("POST", "/v1/transform/inverse", body))

    # --- interpolation ----------------------------------------------------------------------

    def slerp(
        self,
        *,
        start: Rotation,
        end: Rotation,
        frames: int | None = None,
        times: ArrayLike | None = None,
        method: str | None = None,
        path: Literal["shortest", "direct"] | None = None,
        extrapolation: str | None = None,
        points: Points | None = None,
        **conventions: Unpack[RotationConventions],
    ) -> R:
        """POST /v1/slerp: ``frames`` equally spaced frames (both ends included) or frames at
        ``times`` (0 = start, 1 = end); with ``points``, each frame's ``points`` is an ndarray
        (n, 3)."""
        body = _fields(start=start, end=end, frames=frames, times=times, method=method,
                       path=path, extrapolation=extrapolation, points=points,
                       **conventions)  # fmt: skip
        return self._run(self._slerp_plan(body))

    def keyframes(
        self,
        *,
        keys: Sequence[Mapping[str, object]],
        times: ArrayLike | None = None,
        frame_rate: float | None = None,
        method: str | None = None,
        extrapolation: str | None = None,
        angular_velocity_frame: Literal["world", "body"] | None = None,
        points: Points | None = None,
        **conventions: Unpack[RotationConventions],
    ) -> R:
        """POST /v1/keyframes: a timeline through ``keys`` (``key(time, rotation)``) sampled at
        ``times`` or at ``frame_rate``."""
        body = _fields(keys=keys, times=times, frame_rate=frame_rate, method=method,
                       extrapolation=extrapolation, angular_velocity_frame=angular_velocity_frame,
                       points=points, **conventions)  # fmt: skip
        return self._run(_json_plan("POST", "/v1/keyframes", body))

    # --- motion -----------------------------------------------------------------------------

    def trajectory(
        self,
        *,
        points: Points,
        steps: Sequence[Mapping[str, object]],
        method: Literal["quaternion", "matrix"] | None = None,
        **conventions: Unpack[RotationConventions],
    ) -> R:
        """POST /v1/trajectory: the points after every single application of the ``steps``
        (``step(rotation, repeat)``). Answer ``frames``: ndarray (1 + sum of repeats, n, 3)."""
        body = _fields(points=points, steps=steps, method=method, **conventions)
        return self._run(_json_plan("POST", "/v1/trajectory", body))

    def motion(
        self,
        *,
        speed: float,
        turn: Rotation,
        steps: int,
        position: ArrayLike | None = None,
        rotation: Rotation | None = None,
        forward: ArrayLike | None = None,
        frame: Literal["world", "body"] | None = None,
        **conventions: Unpack[RotationConventions],
    ) -> R:
        """POST /v1/motion: a model moving ``speed`` along its forward axis per frame while it
        turns by ``turn``, for ``steps`` frames."""
        body = _fields(position=position, rotation=rotation, forward=forward, speed=speed,
                       turn=turn, frame=frame, steps=steps, **conventions)  # fmt: skip
        return self._run(_json_plan("POST", "/v1/motion", body))

    def integrate(
        self,
        *,
        dt: float,
        omega: ArrayLike | None = None,
        steps: int | None = None,
        segments: Sequence[Mapping[str, object]] | None = None,
        rotation: Rotation | None = None,
        frame: Literal["world", "body"] | None = None,
        every: int | None = None,
        **conventions: Unpack[RotationConventions],
    ) -> R:
        """POST /v1/integrate: orientations under a constant angular velocity ``omega`` for
        ``steps`` steps of ``dt``, or piecewise-constant ``segments`` (``segment(omega, n)``)."""
        body = _fields(rotation=rotation, dt=dt, omega=omega, steps=steps, segments=segments,
                       frame=frame, every=every, **conventions)  # fmt: skip
        return self._run(_json_plan("POST", "/v1/integrate", body))

    def rigid_body(
        self,
        *,
        inertia: ArrayLike,
        omega: ArrayLike,
        dt: float,
        steps: int,
        rotation: Rotation | None = None,
        omega_frame: Literal["body", "world"] | None = None,
        every: int | None = None,
        **conventions: Unpack[RotationConventions],
    ) -> R:
        """POST /v1/rigid-body: a torque-free rigid body of ``inertia`` (principal moments or a
        3x3 tensor) spinning at ``omega``, over ``steps`` steps of ``dt``."""
        body = _fields(inertia=inertia, rotation=rotation, omega=omega, omega_frame=omega_frame,
                       dt=dt, steps=steps, every=every, **conventions)  # fmt: skip
        return self._run(_json_plan("POST", "/v1/rigid-body", body))

    # --- geometry (API v1 part 2) -----------------------------------------------------------

    def align(
        self,
        *,
        source: Points,
        target: Points,
        weights: ArrayLike | None = None,
        **conventions: Unpack[RotationConventions],
    ) -> R:
        """POST /v1/align: the rotation R minimising sum w_i |target_i - R source_i|^2."""
        body = _fields(source=source, target=target, weights=weights, **conventions)
        return self._run(_json_plan("POST", "/v1/align", body))

    def mean(
        self,
        *,
        rotations: Rotations,
        weights: ArrayLike | None = None,
        **conventions: Unpack[RotationConventions],
    ) -> R:
        """POST /v1/mean: the (weighted) chordal L2 mean of ``rotations``."""
        body = _fields(rotations=rotations, weights=weights, **conventions)
        return self._run(_json_plan("POST", "/v1/mean", body))

    def random(
        self, *, count: int, seed: int | None = None, **conventions: Unpack[RotationConventions]
    ) -> R:
        """POST /v1/random: ``count`` uniformly distributed rotations (reproducible with
        ``seed``)."""
        body = _fields(count=count, seed=seed, **conventions)
        return self._run(_json_plan("POST", "/v1/random", body))

    # --- the rest ---------------------------------------------------------------------------

    def presets(self) -> R:
        """GET /v1/presets (API v1 part 2): every preset and what it fixes."""
        return self._run(_json_plan("GET", "/v1/presets"))

    def health(self) -> R:
        """GET /healthz: ``{"status": "ok"}`` when the service can serve."""
        return self._run(_json_plan("GET", "/healthz"))

    def call(
        self, path: str, body: Mapping[str, Any] | bytes | None = None, *, method: str = "POST"
    ) -> R:
        """Any operation by its path (``"convert"``, ``"/v1/convert"`` or ``"/healthz"``):
        ``body`` is sent as JSON (bytes as they are, with ``Content-Type: application/json``);
        the answer is decoded like every other one."""
        if not path.startswith("/"):
            path = f"/v1/{path}"
        return self._run(_json_plan(method.upper(), path, body))


def _headers(api_key: str | None, extra: Mapping[str, str] | None) -> dict[str, str]:
    headers = {"User-Agent": f"rotation-client/{__version__}", "Accept": JSON,
               "Content-Type": JSON, **(extra or {})}  # fmt: skip
    if api_key is not None:
        headers["X-API-Key"] = api_key
    return headers


def _http_kwargs(request: Request) -> dict[str, Any]:
    # JSON in and out are the client's default headers: per-request headers cost httpx a
    # merge (~20-100 µs), a good part of a small request's time on the client
    kwargs: dict[str, Any] = {"content": request.content}
    if request.content_type != JSON or request.accept != JSON:
        kwargs["headers"] = {"Content-Type": request.content_type, "Accept": request.accept}
    if request.query is not None:
        kwargs["params"] = {"request": request.query}
    return kwargs


def _backoff(attempt: int) -> float:
    return 0.1 * 2.0**attempt


class Client(Operations[Answer]):
    """A synchronous client of the rotation service at ``base_url``; use it as a context
    manager (or call :meth:`close`), so that its connections are closed.

    ``api_key`` is sent as ``X-API-Key``. ``timeout`` is httpx's (seconds, or an
    :class:`httpx.Timeout`). ``retries`` bounds the retries of broken connections (see the
    module doc), ``binary_threshold`` the point rows from which arrays travel as ``.npy``
    (``None``: always JSON). ``headers`` are added to every request.
    """

    def __init__(
        self,
        base_url: str,
        api_key: str | None = None,
        *,
        timeout: float | httpx.Timeout = DEFAULT_TIMEOUT,
        retries: int = 2,
        binary_threshold: int | None = BINARY_THRESHOLD,
        headers: Mapping[str, str] | None = None,
    ) -> None:
        self.retries = retries
        self.binary_threshold = binary_threshold
        self.http = httpx.Client(
            base_url=base_url, headers=_headers(api_key, headers), timeout=timeout
        )

    def __enter__(self) -> Self:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        self.close()

    def close(self) -> None:
        self.http.close()

    def _send(self, request: Request) -> httpx.Response:
        attempt = 0
        while True:
            try:
                return self.http.request(request.method, request.path, **_http_kwargs(request))
            except RETRIED:
                if attempt >= self.retries:
                    raise
            time.sleep(_backoff(attempt))
            attempt += 1

    def _run(self, plan: Plan) -> Answer:
        request = next(plan)
        while True:
            response = self._send(request)
            try:
                request = plan.send(response)
            except StopIteration as done:
                answer: Answer = done.value
                return answer


class AsyncClient(Operations[Coroutine[Any, Any, Answer]]):
    """The asynchronous twin of :class:`Client` (same arguments, same methods, awaited); use it
    with ``async with``, or ``await client.aclose()``."""

    def __init__(
        self,
        base_url: str,
        api_key: str | None = None,
        *,
        timeout: float | httpx.Timeout = DEFAULT_TIMEOUT,
        retries: int = 2,
        binary_threshold: int | None = BINARY_THRESHOLD,
        headers: Mapping[str, str] | None = None,
    ) -> None:
        self.retries = retries
        self.binary_threshold = binary_threshold
        self.http = httpx.AsyncClient(
            base_url=base_url, headers=_headers(api_key, headers), timeout=timeout
        )

    async def __aenter__(self) -> Self:
        return self

    async def __aexit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        await self.aclose()

    async def aclose(self) -> None:
        await self.http.aclose()

    async def _send(self, request: Request) -> httpx.Response:
        attempt = 0
        while True:
            try:
                return await self.http.request(
                    request.method, request.path, **_http_kwargs(request)
                )
            except RETRIED:
                if attempt >= self.retries:
                    raise
            await asyncio.sleep(_backoff(attempt))
            attempt += 1

    def _run(self, plan: Plan) -> Coroutine[Any, Any, Answer]:
        return self._drive(plan)

    async def _drive(self, plan: Plan) -> Answer:
        request = next(plan)
        while True:
            response = await self._send(request)
            try:
                request = plan.send(response)
            except StopIteration as done:
                answer: Answer = done.value
                return answer

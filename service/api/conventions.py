"""A request's conventions, applied in one place: request values -> the core's frame -> response.

:func:`resolve` reads the request's conventions (preset + explicit fields) into a
:class:`Conventions` object, and that object is the only place where they are applied:

- *in*: request angles become radians, rotations become unit quaternions (Euler angles with
  the preset's sequence filled in, keyed angles put in order, yaw/pitch/roll read as the Euler
  angles the preset says they are), and every value is re-expressed in the response's axes at
  once (points and translations as points, angular velocities as axial vectors, inertia as a
  tensor, 4x4 matrices as transforms, scale factors permuted; see :mod:`service.core.axes`).
  Matrices pass their ``vectors`` convention to the core, which makes the row/column switch. So
  everything a handler computes is already in the output frame.
- *out*: quaternions become the requested forms, angles the output unit, matrices the output
  vector convention; every number leaves finite (else 422 ``non-finite-result``) and without
  negative zeros.

The conventions come from two presets (:mod:`service.api.presets`), the input's ``preset`` and
the response's ``output_preset``, and explicit fields, which win over both.

A handler then reads: parse -> ``conv = resolve(body)`` -> core call -> ``conv.*_out`` / render.
"""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Sequence
from dataclasses import dataclass, replace
from functools import lru_cache
from typing import Any, cast

import numpy as np

from ..config import Settings
from ..core import (
    TINY,
    Array,
    RotationError,
    all_finite,
    axes,
    axis_angle,
    davenport,
    euler,
    matrix,
    mrp,
    quaternion,
    single,
    transform,
)
from .errors import ApiError, Loc, domain_problem, item
from .presets import PRESETS, WITH_YPR, Ypr
from .schemas.common import (
    AnglesByAxis,
    AxisAngleIn,
    CardanIn,
    ConventionsIn,
    ConventionsOut,
    DavenportIn,
    DavenportOutput,
    EulerFrame,
    EulerIn,
    EulerSequence,
    Handedness,
    MatrixIn,
    MrpIn,
    OutputForm,
    Preset,
    QuaternionIn,
    RotationIn,
    RotationOut,
    RotationVectorIn,
    Unit,
    Vectors,
    YprIn,
)
from .schemas.transforms import MatrixTransformIn, SrtIn, TransformIn

#: Appended to the description of every /v1 operation (the OpenAPI test requires it).
CONVENTIONS_DOC = """
**Conventions.** Angles are radians unless `"unit": "deg"` (`output_unit` for the response
alone). Matrices are written in the `vectors` convention: `row` (default, the design document's
v' = v M) or `column` (v' = M v), the two being transposes (`output_vectors` for the response
alone). **Axes**: inputs are in `axes` (what +x, +y, +z point to, e.g. `RUF`; `handedness`
`left`/`right` is shorthand for `RUF`/`RUB`), outputs in `output_axes` (default: the same).
Between the two, with P the signed permutation from `axes` to `output_axes`: points,
positions, translations and directions become P v; rotations and matrices (3x3 and 4x4,
either convention) P R Pᵀ; quaternions (w, det(P) P v); rotation vectors, axis-angle axes and
angular velocities det(P) P ω (they are axial); inertia tensors P I Pᵀ; scale factors are
permuted; Euler, Cardan and yaw/pitch/roll angles are recomputed in the output axes. `preset`
sets an engine's axes, vectors, unit, Euler sequence/frame (for Euler inputs that omit them, and
the `euler` output) and yaw/pitch/roll (`dxlib` default, `directx`, `opengl`, `scipy`, `ros`,
`unity`, `unreal`, `blender`, `godot`, `threejs`, `gltf`, `babylon`, `opencv`, `ned`: `GET
/v1/presets`); `output_preset` sets the response's from another engine; explicit fields win.
Quaternions are named (w, x, y, z), scalar first, Hamilton product; outputs have w >= 0.
`cardan` is X, then Y, then Z about the fixed axes (v' = v Rx Ry Rz). The response echoes the
resolved `conventions`.
"""

#: The request fields that :func:`resolve` reads (besides ``euler``).
_FIELDS = ("preset", "output_preset", "axes", "output_axes", "handedness", "output_handedness",
           "vectors", "output_vectors", "unit", "output_unit")  # fmt: skip

_DEG = math.pi / 180.0  # np.deg2rad's factor
_RAD = 180.0 / math.pi  # np.rad2deg's factor


def non_finite_result() -> ApiError:
    msg = "the result is not finite in float64 (overflow); use smaller inputs"
    return ApiError("non-finite-result", msg, [item(("body",), msg, "non_finite_result")])


def clean(values: Array) -> Array:
    """``values`` as they may leave: finite (else 422 non-finite-result) and with -0.0 turned
    into 0.0 (``+ 0.0``, in place when the array owns its data: results are fresh arrays)."""
    if not all_finite(values):
        raise non_finite_result()
    if values.flags.owndata and values.flags.writeable:
        values += 0.0
        return values
    result: Array = values + 0.0
    return result


@lru_cache(maxsize=64)
def _change(source: str, target: str) -> axes.ChangeOfBasis:
    return axes.ChangeOfBasis.between(source, target)


def no_ypr(preset: Preset, loc: Loc) -> ApiError:
    msg = (
        f"preset {preset!r} defines no yaw/pitch/roll (its engine's API names none); the "
        f"presets that do: {', '.join(WITH_YPR)}. Send Euler angles instead (keyed by axis, "
        '{"x", "y", "z"}, for the preset\'s sequence)'
    )
    return ApiError("no-ypr", msg, [item(loc, msg, "no_ypr")])


def _keyed(angles: AnglesByAxis, sequence: EulerSequence, loc: Loc) -> tuple[float, float, float]:
    """Angles keyed by axis, in sequence order: only a Tait–Bryan sequence names each once."""
    if sequence[0] == sequence[2]:
        msg = (
            f"angles keyed by axis need a Tait–Bryan sequence (x, y and z once each); "
            f"{sequence!r} turns about {sequence[0]} twice: send the angles as a list in "
            "sequence order"
        )
        raise ApiError("angles-by-axis", msg, [item((*loc, "angles"), msg, "angles_by_axis")])
    first, second, third = (getattr(angles, axis) for axis in sequence)
    return first, second, third


def _incomplete(r: RotationIn) -> bool:
    """An Euler input that omits its sequence or frame, or keys its angles by axis."""
    return type(r) is EulerIn and (len(r.model_fields_set) < 4 or type(r.angles) is not tuple)


def _by_axis(sequence: str, angles: list[float]) -> dict[str, Any]:
    """The ``by_axis`` member of an Euler output (Tait–Bryan sequences only)."""
    if sequence[0] == sequence[2]:
        return {}
    return {"by_axis": dict(zip(sequence, angles, strict=True))}


@dataclass(frozen=True)
class Conventions:
    preset: Preset
    vectors: Vectors
    handedness: Handedness
    output_handedness: Handedness
    unit: Unit
    euler_sequence: EulerSequence
    euler_frame: EulerFrame
    #: from the input's to the output's coordinates; None when they are the same
    basis: axes.ChangeOfBasis | None
    output_preset: Preset
    axes: str
    output_axes: str
    output_vectors: Vectors
    output_unit: Unit
    #: for Euler inputs that omit them
    input_sequence: EulerSequence
    input_frame: EulerFrame
    #: what yaw, pitch and roll mean in the inputs and in the outputs (None: no meaning)
    ypr: Ypr | None
    output_ypr: Ypr | None
    #: the 'davenport' output's unit axes (3, 3), in the output coordinates, and frame; None
    #: when the request has no `davenport`
    davenport: tuple[Array, EulerFrame] | None = None

    def echo(self) -> ConventionsOut:
        """The conventions as the response states them."""
        return {
            "preset": self.preset,
            "vectors": self.vectors,
            "handedness": self.handedness,
            "output_handedness": self.output_handedness,
            "unit": self.unit,
            "euler": {"sequence": self.euler_sequence, "frame": self.euler_frame},
            "output_preset": self.output_preset,
            "axes": self.axes,
            "output_axes": self.output_axes,
            "output_vectors": self.output_vectors,
            "output_unit": self.output_unit,
            "input_euler": {"sequence": self.input_sequence, "frame": self.input_frame},
        }

    # --- in: request values -> the core's frame ---------------------------------------------

    def angles(self, value: Any) -> Array:
        """Request angles (in ``unit``) as radians."""
        a = np.asarray(value, dtype=np.float64)
        return np.deg2rad(a) if self.unit == "deg" else a

    def points(self, value: Any) -> Array:
        """Points, positions, translations or directions (n, 3), in the output coordinates."""
        p: Array = np.asarray(value, dtype=np.float64).reshape(-1, 3)
        return self.basis.points(p) if self.basis else p

    def axial(self, value: Any) -> Array:
        """Angular velocities (..., 3) in radians per unit time, in the output coordinates."""
        w = self.angles(value)
        return self.basis.axial(w) if self.basis else w

    def scales(self, value: Any) -> Array:
        """Scale factors along the axes (n, 3), in the output coordinates (permuted)."""
        s: Array = np.asarray(value, dtype=np.float64).reshape(-1, 3)
        return self.basis.diagonal(s) if self.basis else s

    def tensor(self, value: Any) -> Array:
        """A 3x3 tensor (inertia) in the output coordinates; principal moments (3,), the
        diagonal of such a tensor, permuted."""
        a = np.asarray(value, dtype=np.float64)
        if self.basis is None:
            return a
        return self.basis.matrix(a) if a.shape == (3, 3) else self.basis.diagonal(a)

    def rotation(self, rotation: RotationIn, loc: Loc, settings: Settings) -> Array:
        """The unit quaternion (4,) of one request rotation, in the output coordinates."""
        rotation = self._plain(rotation, loc)
        q = self._single(rotation)
        if q is None:  # matrices, and inputs the batched kernels must reject
            one: Array = self.rotations([rotation], [loc], settings)[0]
            return one
        a = np.array(q)
        return self.basis.quaternion(a) if self.basis else a

    def _plain(self, r: RotationIn, loc: Loc) -> RotationIn:
        """``r`` in a form the converters take: an Euler input with the preset's sequence and
        frame where it omits them and keyed angles put in sequence order; yaw/pitch/roll as
        the Euler angles the preset says they are (signs times angles, intrinsic)."""
        if isinstance(r, EulerIn):
            given = r.model_fields_set
            if "sequence" in given and "frame" in given and isinstance(r.angles, tuple):
                return r
            sequence = r.sequence if "sequence" in given else self.input_sequence
            frame = r.frame if "frame" in given else self.input_frame
            angles = r.angles
            if isinstance(angles, AnglesByAxis):
                angles = _keyed(angles, sequence, loc)
            return EulerIn.model_construct(
                type="euler", sequence=sequence, frame=frame, angles=angles
            )
        if isinstance(r, YprIn):
            if self.ypr is None:
                raise no_ypr(self.preset, loc)
            s0, s1, s2 = self.ypr.signs
            angles = (s0 * r.yaw, s1 * r.pitch, s2 * r.roll)
            return EulerIn.model_construct(
                type="euler", sequence=self.ypr.sequence, frame="intrinsic", angles=angles
            )
        return r

    def _single(self, r: RotationIn) -> single.Quaternion | None:
        """The scalar path (:mod:`service.core.single`) for one valid rotation, else None."""
        scale = _DEG if self.unit == "deg" else 1.0
        if isinstance(r, CardanIn):
            return single.from_euler(_scaled(r.angles, scale), "xyz", "extrinsic")
        if isinstance(r, EulerIn):
            return single.from_euler(_scaled(r.angles, scale), r.sequence, r.frame)
        if isinstance(r, QuaternionIn):
            q = (r.w, r.x, r.y, r.z)
            return cast(single.Quaternion, single.unit(q)) if _directed(q) else None
        if isinstance(r, AxisAngleIn):
            return single.from_axis_angle(r.axis, r.angle * scale) if _directed(r.axis) else None
        if isinstance(r, RotationVectorIn):
            v = _scaled(r.vector, scale)
            return single.from_rotvec(v) if math.isfinite(single.norm(v)) else None
        if isinstance(r, MrpIn):  # dimensionless: no unit
            return single.from_mrp(r.vector)
        return None

    def rotations(
        self, rotations: Sequence[RotationIn], locs: Sequence[Loc], settings: Settings
    ) -> Array:
        """Unit quaternions (n, 4) of request rotations, in the output coordinates, converted
        in one vectorised call per type. ``locs[i]`` is the JSON path of ``rotations[i]``: the
        first invalid rotation in request order is reported there."""
        # only the items that need it (a pass over 10⁵ items costs ~10 ms, _plain on each ~40)
        needy = [i for i, r in enumerate(rotations) if type(r) is YprIn or _incomplete(r)]
        if needy:
            rotations = list(rotations)
            for i in needy:
                rotations[i] = self._plain(rotations[i], locs[i])
        groups: dict[tuple[Any, ...], list[int]] = defaultdict(list)
        for i, rotation in enumerate(rotations):
            groups[_group_key(rotation)].append(i)
        q = np.empty((len(rotations), 4))
        failures: list[tuple[int, RotationError]] = []
        for key, members in groups.items():
            try:
                q[members] = self._group(key[0], [rotations[i] for i in members], settings)
            except RotationError as exc:
                failures.append((members[exc.index[0]] if exc.index else members[0], exc))
        if failures:  # report the first bad rotation in request order, whatever its type
            position, first = min(failures, key=lambda f: f[0])
            field = () if first.field in (None, "quaternion") else (first.field,)
            raise domain_problem(first, (*locs[position], *field))
        return self.basis.quaternion(q) if self.basis else q

    def _group(self, kind: type, items: list[Any], settings: Settings) -> Array:
        """Quaternions of rotations that all have the same type (and Euler sequence/frame, or
        orthonormalize flag)."""
        if kind is CardanIn:
            return euler.cardan_to_quaternion(self.angles([r.angles for r in items]))
        if kind is EulerIn:
            first = items[0]
            angles = self.angles([r.angles for r in items])
            return euler.to_quaternion(angles, first.sequence, first.frame)
        if kind is AxisAngleIn:
            angle = self.angles([r.angle for r in items])
            return axis_angle.to_quaternion([r.axis for r in items], angle)
        if kind is RotationVectorIn:
            return axis_angle.rotvec_to_quaternion(self.angles([r.vector for r in items]))
        if kind is QuaternionIn:
            return quaternion.normalize([(r.w, r.x, r.y, r.z) for r in items])
        if kind is MatrixIn:
            M = matrix.check(
                [r.matrix for r in items],
                tolerance=settings.matrix_tolerance,
                orthonormalize=items[0].orthonormalize,
            )
            return matrix.to_quaternion(M, vectors=self.vectors)
        if kind is MrpIn:
            return mrp.to_quaternion([r.vector for r in items])
        if kind is DavenportIn:
            angles = self.angles([r.angles for r in items])
            return davenport.to_quaternion([r.axes for r in items], angles, items[0].frame)
        raise TypeError(f"unknown rotation type {kind}")  # pragma: no cover - schema forbids it

    def transforms(
        self, transforms: Sequence[TransformIn], locs: Sequence[Loc], settings: Settings
    ) -> Array:
        """Column-form 4x4 matrices (n, 4, 4) of request transforms, in the output coordinates;
        every "srt" item in one vectorised call, every "matrix" item in another."""
        out = np.empty((len(transforms), 4, 4))
        parts = [i for i, t in enumerate(transforms) if isinstance(t, SrtIn)]
        if parts:
            srt = [cast(SrtIn, transforms[i]) for i in parts]
            rotation_locs = [(*locs[i], "rotation") for i in parts]
            q = self.rotations([t.rotation for t in srt], rotation_locs, settings)
            translation = self.points([t.translation for t in srt])
            scale = self.scales([t.scale for t in srt])
            out[parts] = transform.from_parts(scale, q, translation, vectors="column")
        given = [i for i, t in enumerate(transforms) if isinstance(t, MatrixTransformIn)]
        if given:
            M = [cast(MatrixTransformIn, transforms[i]).matrix for i in given]
            try:
                out[given] = self.matrix4(M, settings)
            except RotationError as exc:
                raise domain_problem(exc, (*locs[given[exc.index[0]]], "matrix")) from None
        return out

    def matrix4(self, M: Any, settings: Settings) -> Array:
        """Affine 4x4 matrices written in ``vectors`` convention, checked, in column form and the
        output coordinates."""
        C = transform.check(M, vectors=self.vectors, tolerance=settings.matrix_tolerance)
        return self.basis.transform(C) if self.basis else C

    # --- out: core results -> response values ----------------------------------------------

    def points_out(self, points: Array) -> Array:
        """Points, positions, translations, matrices or other plain numbers, as they leave."""
        return clean(points)

    def angles_out(self, radians: Array) -> Array:
        """Radians as response angles (in ``output_unit``)."""
        return clean(np.rad2deg(radians) if self.output_unit == "deg" else radians)

    def angle_out(self, radians: float) -> float:
        return (radians * _RAD if self.output_unit == "deg" else radians) + 0.0

    def matrix4_out(self, C: Array) -> list[list[float]]:
        """Column-form 4x4 matrices in the response's ``output_vectors`` convention."""
        rows: list[list[float]] = clean(matrix.from_column(C, self.output_vectors)).tolist()
        return rows

    def render(self, q: Array, forms: Sequence[OutputForm]) -> list[RotationOut]:
        """The requested output forms of unit quaternions (n, 4), one dict per rotation."""
        if len(q) == 1:
            return [self.render_one(q[0], forms)]
        q = quaternion.canonical(q) + 0.0
        columns: dict[str, list[Any]] = {}
        # Each intermediate is computed once: the Cardan angles are the Euler xyz extrinsic
        # ones, and the rotation vector is the axis times the angle.
        extracted: dict[tuple[str, str], tuple[list[Any], list[bool]]] = {}

        def angles_of(sequence: EulerSequence, frame: EulerFrame) -> tuple[list[Any], list[bool]]:
            if (sequence, frame) not in extracted:
                angles, lock = euler.from_quaternion(q, sequence, frame)
                extracted[sequence, frame] = self.angles_out(angles).tolist(), lock.tolist()
            return extracted[sequence, frame]

        if "quaternion" in forms:
            columns["quaternion"] = [dict(zip("wxyz", row, strict=True)) for row in q.tolist()]
        if "matrix" in forms:
            M = matrix.from_quaternion(q, vectors=self.output_vectors)
            columns["matrix"] = clean(M).tolist()
        if "cardan" in forms:
            columns["cardan"] = [
                {"angles": a, "gimbal_lock": g}
                for a, g in zip(*angles_of("xyz", "extrinsic"), strict=True)
            ]
        if "euler" in forms:
            sequence, frame = self.euler_sequence, self.euler_frame
            columns["euler"] = [
                {
                    "sequence": sequence,
                    "frame": frame,
                    "angles": a,
                    "gimbal_lock": g,
                    **_by_axis(sequence, a),
                }
                for a, g in zip(*angles_of(sequence, frame), strict=True)
            ]
        if "axis_angle" in forms or "rotation_vector" in forms:
            axis, angle = axis_angle.from_quaternion(q)
            if "axis_angle" in forms:
                columns["axis_angle"] = [
                    {"axis": a, "angle": t}
                    for a, t in zip(
                        clean(axis).tolist(), self.angles_out(angle).tolist(), strict=True
                    )
                ]
            if "rotation_vector" in forms:
                columns["rotation_vector"] = self.angles_out(axis * angle[..., None]).tolist()
        if "ypr" in forms and self.output_ypr is not None:  # `to` names it only if defined
            s0, s1, s2 = self.output_ypr.signs
            columns["ypr"] = [
                {"yaw": s0 * a + 0.0, "pitch": s1 * b + 0.0, "roll": s2 * c + 0.0,
                 "gimbal_lock": g}
                for (a, b, c), g in zip(
                    *angles_of(self.output_ypr.sequence, "intrinsic"), strict=True
                )
            ]  # fmt: skip
        if "mrp" in forms:
            columns["mrp"] = clean(mrp.from_quaternion(q)).tolist()
        if "davenport" in forms and self.davenport is not None:
            columns["davenport"] = self._davenport_out(q)
        names = list(columns)
        rows = zip(*columns.values(), strict=True)
        return [cast(RotationOut, dict(zip(names, values, strict=True))) for values in rows]

    def render_one(self, q: Array, forms: Sequence[OutputForm]) -> RotationOut:
        """The requested output forms of one unit quaternion (4,), by the scalar path."""
        qc = single.canonical(cast(single.Quaternion, tuple(q.tolist())))
        w, x, y, z = qc
        out: dict[str, Any] = {}
        if "quaternion" in forms:
            out["quaternion"] = {"w": w + 0.0, "x": x + 0.0, "y": y + 0.0, "z": z + 0.0}
        if "matrix" in forms:
            M = single.to_matrix(qc)
            if self.output_vectors == "row":
                M = cast(single.Matrix, tuple(zip(*M, strict=True)))
            out["matrix"] = [[v + 0.0 for v in row] for row in M]
        extracted: dict[tuple[str, str], dict[str, Any]] = {}
        for form, sequence, frame in (
            ("cardan", "xyz", "extrinsic"),
            ("euler", self.euler_sequence, self.euler_frame),
        ):
            if form in forms:
                if (sequence, frame) not in extracted:  # the Cardan angles are Euler xyz extrinsic
                    angles, lock = single.to_euler(qc, sequence, frame)
                    angles_out = [self.angle_out(a) for a in angles]
                    extracted[sequence, frame] = {"angles": angles_out, "gimbal_lock": lock}
                value = extracted[sequence, frame]
                out[form] = (
                    {"sequence": sequence, "frame": frame, **value,
                     **_by_axis(sequence, value["angles"])}
                    if form == "euler" else value
                )  # fmt: skip
        if "axis_angle" in forms or "rotation_vector" in forms:
            axis, angle = single.to_axis_angle(qc)
            if "axis_angle" in forms:
                out["axis_angle"] = {
                    "axis": [c + 0.0 for c in axis],
                    "angle": self.angle_out(angle),
                }
            if "rotation_vector" in forms:
                out["rotation_vector"] = [self.angle_out(c * angle) for c in axis]
        if "ypr" in forms and self.output_ypr is not None:  # `to` names it only if defined
            sequence = self.output_ypr.sequence
            if (sequence, "intrinsic") not in extracted:
                angles, lock = single.to_euler(qc, sequence, "intrinsic")
                angles_out = [self.angle_out(a) for a in angles]
                extracted[sequence, "intrinsic"] = {"angles": angles_out, "gimbal_lock": lock}
            value = extracted[sequence, "intrinsic"]
            (a, b, c), (s0, s1, s2) = value["angles"], self.output_ypr.signs
            out["ypr"] = {"yaw": s0 * a + 0.0, "pitch": s1 * b + 0.0, "roll": s2 * c + 0.0,
                          "gimbal_lock": value["gimbal_lock"]}  # fmt: skip
        if "mrp" in forms:
            out["mrp"] = [c + 0.0 for c in single.to_mrp(qc)]
        if "davenport" in forms and self.davenport is not None:
            out["davenport"] = self._davenport_out(np.array([qc]))[0]
        return cast(RotationOut, out)

    def _davenport_out(self, q: Array) -> list[dict[str, Any]]:
        """The 'davenport' outputs of unit quaternions (n, 4) (batched: it is rarely asked)."""
        assert self.davenport is not None
        n, frame = self.davenport
        angles, lock = davenport.from_quaternion(q, n, frame)
        axes_out = clean(n.copy()).tolist()
        return [
            {"axes": axes_out, "frame": frame, "angles": a, "gimbal_lock": g}
            for a, g in zip(self.angles_out(angles).tolist(), lock.tolist(), strict=True)
        ]

    def quaternions(self, value: Any) -> Array:
        """Quaternions (n, 4), (w, x, y, z) in the request's coordinates, of any non-zero
        length, as unit quaternions in the output coordinates (a binary batch, or random
        rotations drawn in the request's coordinates)."""
        q = quaternion.normalize(value)
        return self.basis.quaternion(q) if self.basis else q

    def form_array(self, q: Array, form: OutputForm) -> Array:
        """One output form of unit quaternions (n, 4) as one array, for binary answers: the
        numbers of :meth:`render`, without the gimbal-lock flags (and the Euler/Davenport
        conventions, which the X-Conventions header and the request say)."""
        q = quaternion.canonical(q) + 0.0
        if form == "quaternion":
            return clean(q)
        if form == "matrix":
            return clean(matrix.from_quaternion(q, vectors=self.output_vectors))
        if form == "cardan":
            return self.angles_out(euler.quaternion_to_cardan(q)[0])
        if form == "euler":
            angles = euler.from_quaternion(q, self.euler_sequence, self.euler_frame)[0]
            return self.angles_out(angles)
        if form in ("axis_angle", "rotation_vector"):
            axis, angle = axis_angle.from_quaternion(q)
            if form == "rotation_vector":
                return self.angles_out(axis * angle[..., None])
            return clean(np.concatenate([axis, self.angles_out(angle)[..., None]], axis=-1))
        if form == "mrp":
            return clean(mrp.from_quaternion(q))
        if form == "ypr":
            assert self.output_ypr is not None  # resolve() refuses `ypr` without one
            angles = euler.from_quaternion(q, self.output_ypr.sequence, "intrinsic")[0]
            return clean(self.angles_out(angles) * np.array(self.output_ypr.signs, dtype=float))
        assert form == "davenport" and self.davenport is not None  # the schema ensures it
        return self.angles_out(davenport.from_quaternion(q, *self.davenport)[0])

    def squared_angles_out(self, radians2: Array) -> Array:
        """Squared angles (a covariance of rotation vectors) in the response's unit squared."""
        return clean(radians2 * _RAD**2 if self.output_unit == "deg" else radians2)


def _scaled(v: Any, scale: float) -> tuple[float, float, float]:
    """Three floats (Euler angles once :meth:`Conventions._plain` put them in order) times
    ``scale``."""
    return (v[0] * scale, v[1] * scale, v[2] * scale) if scale != 1.0 else v


def _directed(v: tuple[float, ...]) -> bool:
    """Not (numerically) zero: the batched kernels reject what this refuses."""
    return max(abs(c) for c in v) >= TINY


def _group_key(rotation: RotationIn) -> tuple[Any, ...]:
    if isinstance(rotation, EulerIn):
        return (EulerIn, rotation.sequence, rotation.frame)
    if isinstance(rotation, DavenportIn):
        return (DavenportIn, rotation.frame)
    if isinstance(rotation, MatrixIn):
        return (MatrixIn, rotation.orthonormalize)
    return (type(rotation),)


def _conflict(short: str, value: str, name: str, system: str, hand: str) -> ApiError:
    msg = (
        f"{short} {value!r} disagrees with {name} {system!r}, which is {hand}-handed; give "
        f"one of them, or values that agree ({short} is shorthand: left = RUF, right = RUB)"
    )
    return ApiError("conflicting-handedness", msg, [item(("body", short), msg, "conflict")])


def _axes(given: dict[str, Any], name: str, short: str, base: str) -> tuple[str, Handedness]:
    """The axis system of one side (``name`` = axes or output_axes) and its handedness: the
    explicit axes, which ``short`` (the handedness field) must agree with; else the shorthand,
    which keeps ``base`` (the preset's axes) when it has that handedness; else ``base``."""
    if name in given:
        system: str = given[name]
        hand = axes.handedness(system, name)
        if short in given and given[short] != hand:
            raise _conflict(short, given[short], name, system, hand)
        return system, hand
    hand = axes.handedness(base)
    if short in given and given[short] != hand:
        hand = given[short]
        return axes.HANDEDNESS_AXES[hand], hand
    return base, hand


@lru_cache(maxsize=256)
def _resolved(key: tuple[tuple[str, Any], ...]) -> Conventions:
    given = dict(key)
    preset = PRESETS[given.get("preset", "dxlib")]
    output = PRESETS[given.get("output_preset", preset.name)]
    input_axes, handedness = _axes(given, "axes", "handedness", preset.axes)
    base = output.axes if "output_preset" in given else input_axes
    output_axes, output_handedness = _axes(given, "output_axes", "output_handedness", base)
    sequence, frame = given.get("euler", (output.sequence, output.frame))
    return Conventions(
        preset=preset.name,
        vectors=given.get("vectors", preset.vectors),
        handedness=handedness,
        output_handedness=output_handedness,
        unit=given.get("unit", preset.unit),
        euler_sequence=sequence,
        euler_frame=frame,
        basis=None if input_axes == output_axes else _change(input_axes, output_axes),
        output_preset=output.name,
        axes=input_axes,
        output_axes=output_axes,
        output_vectors=given.get("output_vectors", given.get("vectors", output.vectors)),
        output_unit=given.get("output_unit", given.get("unit", output.unit)),
        input_sequence=preset.sequence,
        input_frame=preset.frame,
        ypr=preset.ypr,
        output_ypr=output.ypr,
    )


def resolve(request: ConventionsIn) -> Conventions:
    """The request's conventions: explicit fields win over the presets (``preset`` for the
    inputs, ``output_preset``, default ``preset``, for the response). Output fields default to
    the explicit input field, then to the output preset: ``output_axes`` to ``output_preset``'s
    axes, else ``axes``; ``output_vectors``/``output_unit`` to ``vectors``/``unit`` when given,
    else to the output preset's. A `to` that names ``ypr`` needs an output preset that has one
    (422 ``no-ypr``); the default `to` leaves it out there."""
    fields = request.model_fields_set
    key = tuple((name, getattr(request, name)) for name in _FIELDS if name in fields)
    if "euler" in fields:
        key += (("euler", (request.euler.sequence, request.euler.frame)),)
    conventions = _resolved(key)
    if conventions.output_ypr is None and "to" in fields:
        to: list[OutputForm] = getattr(request, "to", [])
        if "ypr" in to:
            raise no_ypr(conventions.output_preset, ("body", "to", to.index("ypr")))
    if isinstance(request, DavenportOutput) and "davenport" in fields:
        # per request, not cached with the rest: the axes are the request's own
        conventions = replace(conventions, davenport=_davenport_axes(request, conventions.basis))
    return conventions


def _davenport_axes(
    request: DavenportOutput, basis: axes.ChangeOfBasis | None
) -> tuple[Array, EulerFrame]:
    """The 'davenport' output's axes, checked (422 at body.davenport.axes), normalised and
    re-expressed in the output coordinates as the directions they are, and its frame."""
    spec = request.davenport
    try:
        n = davenport.check_axes(spec.axes)
    except RotationError as exc:
        raise domain_problem(exc, ("body", "davenport", "axes", *exc.index)) from None
    return (basis.points(n) if basis else n), spec.frame

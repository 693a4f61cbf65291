"""Resolve a request's conventions (preset + explicit fields) in one place."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..core._arrays import Array
from .schemas.common import (
    ConventionsIn,
    EulerFrame,
    EulerSequence,
    Handedness,
    Preset,
    Unit,
    Vectors,
)

#: Appended to the description of every /v1 operation (the OpenAPI test requires it).
CONVENTIONS_DOC = """
**Conventions.** Angles are radians unless `"unit": "deg"`. Matrices are written in the
`vectors` convention: `row` (default, the design document's v' = v M) or `column` (v' = M v);
the two are transposes. Inputs are in `handedness` (default `left`), outputs in
`output_handedness` (default: the same); switching mirrors z. `preset` fills in all three and
the Euler output sequence (`dxlib` default, `directx`, `opengl`, `scipy`, `ros`); explicit
fields win. Quaternions are named (w, x, y, z), scalar first, Hamilton product; outputs have
w >= 0. `cardan` is X, then Y, then Z about the fixed axes (v' = v Rx Ry Rz). The response
echoes the resolved `conventions`.
"""


@dataclass(frozen=True)
class Conventions:
    preset: Preset
    vectors: Vectors
    handedness: Handedness
    output_handedness: Handedness
    unit: Unit
    euler_sequence: EulerSequence
    euler_frame: EulerFrame

    @property
    def mirrored(self) -> bool:
        """Inputs and outputs are in different coordinate systems (z is mirrored between them)."""
        return self.handedness != self.output_handedness

    def angle_in(self, value: Any) -> Array:
        """Request angles (in ``unit``) as radians."""
        a = np.asarray(value, dtype=np.float64)
        return np.deg2rad(a) if self.unit == "deg" else a

    def angle_out(self, radians: Array) -> Array:
        """Radians as response angles (in ``unit``)."""
        return np.rad2deg(radians) if self.unit == "deg" else radians

    def echo(self) -> dict[str, Any]:
        return {
            "preset": self.preset,
            "vectors": self.vectors,
            "handedness": self.handedness,
            "output_handedness": self.output_handedness,
            "unit": self.unit,
            "euler": {"sequence": self.euler_sequence, "frame": self.euler_frame},
        }


# (vectors, handedness, euler sequence, euler frame) of each preset
PRESETS: dict[Preset, tuple[Vectors, Handedness, EulerSequence, EulerFrame]] = {
    "dxlib": ("row", "left", "xyz", "extrinsic"),  # the design document; MV1SetRotationXYZ
    "directx": ("row", "left", "zxy", "extrinsic"),  # XMMatrixRotationRollPitchYaw: Z, X, Y
    "opengl": ("column", "right", "xyz", "extrinsic"),
    "scipy": ("column", "right", "xyz", "extrinsic"),  # Rotation.from_euler("xyz")
    "ros": ("column", "right", "xyz", "extrinsic"),  # REP 103 roll-pitch-yaw, fixed axes
}


def resolve(request: ConventionsIn) -> Conventions:
    """Explicit request fields win over the preset; output handedness defaults to the input's."""
    given = request.model_fields_set
    vectors, handedness, sequence, frame = PRESETS[request.preset]
    if "vectors" in given:
        vectors = request.vectors
    if "handedness" in given:
        handedness = request.handedness
    if "euler" in given:
        sequence, frame = request.euler.sequence, request.euler.frame
    return Conventions(
        preset=request.preset,
        vectors=vectors,
        handedness=handedness,
        output_handedness=request.output_handedness if "output_handedness" in given else handedness,
        unit=request.unit,
        euler_sequence=sequence,
        euler_frame=frame,
    )

"""The response of GET /v1/presets."""

from __future__ import annotations

from typing import Annotated, NotRequired

from pydantic import Field
from typing_extensions import TypedDict

from .common import EulerSpecOut, Handedness, Preset, Unit, Vectors


class YprSpecOut(TypedDict):
    """What yaw, pitch and roll mean in a preset: each angle's signed axis, in this order."""

    yaw: Annotated[str, Field(description="Signed axis of the first turn, e.g. '+z'.")]
    pitch: Annotated[str, Field(description="Signed axis of the second turn, about the new axes.")]
    roll: Annotated[str, Field(description="Signed axis of the third turn.")]
    euler: Annotated[
        EulerSpecOut,
        Field(description="The Euler angles they are: yaw, pitch, roll times their signs."),
    ]
    api: Annotated[str, Field(description="The engine call that takes them.")]
    meaning: Annotated[str, Field(description="What a positive angle does to a model.")]


class PresetOut(TypedDict):
    name: Preset
    axes: Annotated[str, Field(description="What +x, +y, +z point to (R/L, U/D, F/B).")]
    handedness: Handedness
    vectors: Vectors
    euler: Annotated[
        EulerSpecOut,
        Field(description="For Euler inputs that omit sequence or frame, and Euler outputs."),
    ]
    unit: Annotated[Unit, Field(description="The angle unit of the engine's API.")]
    ypr: NotRequired[YprSpecOut]
    quaternion: Annotated[str, Field(description="How the engine writes a quaternion.")]
    source: Annotated[str, Field(description="The engine API this preset mirrors.")]


class PresetsResponse(TypedDict):
    presets: list[PresetOut]

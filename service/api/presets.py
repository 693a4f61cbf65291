"""The presets: each engine's or library's conventions, as docs/conventions.md §11 states them.

A preset fixes the axes, the vector convention, the Euler sequence and frame (for Euler inputs
that omit them and for Euler outputs), the angle unit of the engine's API and, where the engine
names them, what yaw, pitch and roll mean. Every engine's quaternion is Hamilton's and every
engine's column matrix of a rotation is the same numbers in its own axes, so a preset needs no
sign rule for those: only Unreal's FRotator turns two of its named angles the other way, and that
lives in its ``ypr`` alone. :func:`service.api.conventions.resolve` applies them.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..core import axes
from .schemas.common import EulerFrame, EulerSequence, Preset, Unit, Vectors
from .schemas.presets import PresetOut


@dataclass(frozen=True)
class Ypr:
    """Yaw, then pitch about the new axes, then roll about the newer ones (intrinsic): each a
    turn about a signed axis, e.g. Unreal's FRotator yaw +z, pitch -y, roll -x."""

    yaw: str
    pitch: str
    roll: str
    api: str
    meaning: str

    @property
    def sequence(self) -> EulerSequence:
        """The Euler sequence these turns are, read intrinsically."""
        return self.yaw[1] + self.pitch[1] + self.roll[1]  # type: ignore[return-value]

    @property
    def signs(self) -> tuple[float, float, float]:
        """Euler angles (sequence order) = signs * (yaw, pitch, roll), and back."""
        return tuple(-1.0 if a[0] == "-" else 1.0 for a in (self.yaw, self.pitch, self.roll))  # type: ignore[return-value]


@dataclass(frozen=True)
class PresetSpec:
    name: Preset
    axes: str
    vectors: Vectors
    sequence: EulerSequence
    frame: EulerFrame
    unit: Unit
    ypr: Ypr | None
    quaternion: str
    source: str

    def describe(self) -> PresetOut:
        out: PresetOut = {
            "name": self.name,
            "axes": self.axes,
            "handedness": axes.handedness(self.axes),
            "vectors": self.vectors,
            "euler": {"sequence": self.sequence, "frame": self.frame},
            "unit": self.unit,
            "quaternion": self.quaternion,
            "source": self.source,
        }
        if self.ypr is not None:
            y = self.ypr
            out["ypr"] = {
                "yaw": y.yaw,
                "pitch": y.pitch,
                "roll": y.roll,
                "euler": {"sequence": y.sequence, "frame": "intrinsic"},
                "api": y.api,
                "meaning": y.meaning,
            }
        return out


_TURNS_RIGHT_NOSE_DOWN = "+yaw turns right, +pitch nose down, +roll right side up"
_ROLL_PITCH_YAW = "+yaw turns {yaw}, +pitch nose {pitch}, +roll right side down"

_LIST = [
    PresetSpec(
        "dxlib", "RUF", "row", "xyz", "extrinsic", "rad", None, "(w; x y z), the design document",
        "DX Library (the design document): MV1SetRotationXYZ (x, then y, then z about the fixed "
        "axes), row vectors v' = v M, MATRIX m[row][col] with the translation in m[3]",
    ),
    PresetSpec(
        "directx", "RUF", "row", "zxy", "extrinsic", "rad",
        Ypr("+y", "+x", "+z", "XMQuaternionRotationRollPitchYaw(Pitch, Yaw, Roll)",
            _TURNS_RIGHT_NOSE_DOWN),
        "XMVECTOR (x, y, z, w)",
        "DirectXMath: XMMatrixRotationRollPitchYaw / XMQuaternionRotationRollPitchYaw(Pitch, "
        "Yaw, Roll) (roll about z, then pitch about x, then yaw about y, fixed axes), "
        "XMVector3Transform (v·M), row-major XMMATRIX with the translation in r[3]",
    ),
    PresetSpec(
        "opengl", "RUB", "column", "xyz", "extrinsic", "rad", None,
        "glm::quat(w, x, y, z) (stored x, y, z, w)",
        "OpenGL eye space and GLM: glm::quat(vec3(x, y, z)) (x, then y, then z about the fixed "
        "axes), M·v, mat4 column-major m[col][row] (GLM's yawPitchRoll is another convention)",
    ),
    PresetSpec(
        "scipy", "RUB", "column", "xyz", "extrinsic", "rad", None,
        "as_quat(): (x, y, z, w) unless scalar_first=True",
        "scipy.spatial.transform.Rotation: from_euler('xyz', ...) (lowercase = extrinsic), "
        "as_matrix() for column vectors; no axes of its own (RUB by convention)",
    ),
    PresetSpec(
        "ros", "FLU", "column", "xyz", "extrinsic", "rad",
        Ypr("+z", "+y", "+x", "tf2::Quaternion::setRPY(roll, pitch, yaw)",
            _ROLL_PITCH_YAW.format(yaw="left", pitch="down")),
        "tf2::Quaternion(x, y, z, w), geometry_msgs/Quaternion {x, y, z, w}",
        "ROS REP 103 body axes (x forward, y left, z up) and tf2: setRPY(roll, pitch, yaw) = "
        "roll about x, then pitch about y, then yaw about z, fixed axes (tf2's setEuler is a "
        "different rotation: y, x, z); Matrix3x3 * v",
    ),
    PresetSpec(
        "unity", "RUF", "column", "zxy", "extrinsic", "deg", None, "Quaternion(x, y, z, w)",
        "Unity: Quaternion.Euler(x, y, z) and transform.eulerAngles (degrees; z, then x, then "
        "y about the fixed axes), Matrix4x4 * v (column-major, index row + 4 col)",
    ),
    PresetSpec(
        "unreal", "FRU", "row", "zyx", "intrinsic", "deg",
        Ypr("+z", "-y", "-x", "FRotator(Pitch, Yaw, Roll)",
            "+yaw turns right, +pitch nose up, +roll right side down"),
        "FQuat(X, Y, Z, W)",
        "Unreal Engine: x forward, y right, z up; FRotator(Pitch, Yaw, Roll) = ypr (yaw about "
        "up, then pitch about the new right, then roll about the new forward; its pitch and "
        "roll turn the other way from the Euler angles); FMatrix::TransformVector (v·M), "
        "translation in M[3]",
    ),
    PresetSpec(
        "blender", "RFU", "column", "xyz", "extrinsic", "rad", None, "Quaternion((w, x, y, z))",
        "Blender (mathutils): Euler((x, y, z), 'XYZ'), the default rotation_mode (x, then y, "
        "then z about the fixed axes), Matrix @ Vector; z up, the front view looks along +y",
    ),
    PresetSpec(
        "godot", "RUB", "column", "yxz", "intrinsic", "rad", None, "Quaternion(x, y, z, w)",
        "Godot 4: Basis.from_euler(Vector3(x, y, z)) and Node3D.rotation, order YXZ (Basis = "
        "Y·X·Z: z, then x, then y about the fixed axes), Basis * v; Vector3.FORWARD = (0, 0, -1)",
    ),
    PresetSpec(
        "threejs", "RUB", "column", "xyz", "intrinsic", "rad", None, "Quaternion(x, y, z, w)",
        "three.js: new Euler(x, y, z, 'XYZ') (intrinsic: x, then the new y, then the new z), "
        "applyMatrix4 (M·v), Matrix4.elements column-major",
    ),
    PresetSpec(
        "gltf", "RUB", "column", "xyz", "extrinsic", "rad", None, "rotation: [x, y, z, w]",
        "glTF 2.0 node rotation [x, y, z, w] and column-major matrix (y up, assets face +z; "
        "three.js and Blender's importer read these coordinates as they are); glTF has no "
        "Euler angles, so the preset's are a free choice",
    ),
    PresetSpec(
        "babylon", "RUF", "row", "yxz", "intrinsic", "rad",
        Ypr("+y", "+x", "+z", "Quaternion.RotationYawPitchRoll(yaw, pitch, roll)",
            _TURNS_RIGHT_NOSE_DOWN),
        "Quaternion(x, y, z, w)",
        "Babylon.js, left-handed scene: mesh.rotation (x, y, z) = "
        "Quaternion.RotationYawPitchRoll(y, x, z) (y, then the new x, then the new z), "
        "Vector3.TransformCoordinates (v·M), Matrix.m row-major with the translation in m[12..14]",
    ),
    PresetSpec(
        "opencv", "RDF", "column", "xyz", "extrinsic", "rad", None, "cv::Quat(w, x, y, z)",
        "OpenCV camera (x right, y down, z along the optical axis): x_cam = R·X + t, "
        "cv::Rodrigues = rotation_vector, cv::Mat row-major; OpenCV has no default Euler "
        "angles, so the preset's are a free choice",
    ),
    PresetSpec(
        "ned", "FRD", "column", "zyx", "intrinsic", "rad",
        Ypr("+z", "+y", "+x", "PX4 matrix::Euler(roll, pitch, yaw)",
            _ROLL_PITCH_YAW.format(yaw="right", pitch="up")),
        "PX4 Quaternion(w, x, y, z)",
        "Aerospace body axes FRD (x nose, y right wing, z down) in NED world axes: 3-2-1, yaw "
        "about z, then pitch about the new y, then roll about the new x; v_ned = C·v_body "
        "(PX4 matrix: Euler, Dcm, Quaternion)",
    ),
]  # fmt: skip

PRESETS: dict[Preset, PresetSpec] = {p.name: p for p in _LIST}
#: The presets that define yaw, pitch and roll, for the errors that name them.
WITH_YPR: tuple[Preset, ...] = tuple(p.name for p in _LIST if p.ypr is not None)

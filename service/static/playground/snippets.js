// "Copy as": the current conversion as a curl command, as a rotation_client call, and as the
// equivalent scipy code. The scipy code is written from the conventions the service echoed, so
// it states every convention switch (row vectors, scalar-first quaternions, a change of axes).

const HANDEDNESS_AXES = { left: "RUF", right: "RUB" };
// letter -> (physical axis, sign) in (right, up, back), as the service's core.axes
const DIRECTIONS = { R: [0, 1], L: [0, -1], U: [1, 1], D: [1, -1], B: [2, 1], F: [2, -1] };

/** A JSON value as a Python literal. */
export function py(value) {
  if (value === true) return "True";
  if (value === false) return "False";
  if (value === null) return "None";
  if (Array.isArray(value)) return `[${value.map(py).join(", ")}]`;
  if (typeof value === "object") {
    return `{${Object.entries(value).map(([k, v]) => `${JSON.stringify(k)}: ${py(v)}`).join(", ")}}`;
  }
  return typeof value === "string" ? JSON.stringify(value) : String(value);
}

function shellQuote(text) {
  return `'${text.replaceAll("'", "'\\''")}'`;
}

export function curl(url, request, withKey) {
  const key = withKey ? ' -H "X-API-Key: $ROTATION_API_KEY"' : "";
  return `curl -s ${url} -H 'content-type: application/json'${key} -d ${shellQuote(JSON.stringify(request))}`;
}

export function client(base, request, withKey) {
  const args = Object.entries(request).map(([k, v]) => `${k}=${py(v)}`).join(", ");
  const key = withKey ? ', api_key=os.environ["ROTATION_API_KEY"]' : "";
  return [
    ...(withKey ? ["import os", ""] : []),
    "from rotation_client import Client",
    "",
    `with Client(${py(base)}${key}) as client:`,
    `    answer = client.convert(${args})`,
    'print(answer["rotation"])',
  ].join("\n");
}

/** The 3x3 matrix whose columns are the directions of the axes `letters` (core.axes.frame). */
function frame(letters) {
  const A = [[0, 0, 0], [0, 0, 0], [0, 0, 0]];
  [...letters].forEach((c, column) => {
    const [row, sign] = DIRECTIONS[c];
    A[row][column] = sign;
  });
  return A;
}

/** P = A_outᵀ A_in: coordinates in `from` -> coordinates in `to`. */
function change(from, to) {
  const A = frame(from), B = frame(to);
  return [0, 1, 2].map((i) => [0, 1, 2].map((j) => B[0][i] * A[0][j] + B[1][i] * A[1][j] + B[2][i] * A[2][j]));
}

/** scipy code that builds the same rotation as `request` and prints it in every form of
 * `answer` (the service's answer to `request`, whose echoed conventions it follows). */
export function scipy(request, answer) {
  const c = answer.conventions;
  const deg = c.unit === "deg";
  const D = deg ? ", degrees=True" : "";
  const r = request.rotation;
  const lines = ["import numpy as np", "from scipy.spatial.transform import Rotation", ""];
  const row = c.vectors === "row";
  switch (r.type) {
    case "cardan":
      lines.push('# Cardan angles (X, then Y, then Z about the fixed axes) are scipy\'s extrinsic "xyz"');
      lines.push(`r = Rotation.from_euler("xyz", ${py(r.angles)}${D})`);
      break;
    case "euler": {
      const frameName = r.frame || c.euler.frame;
      const sequence = r.sequence || c.euler.sequence;
      const seq = frameName === "intrinsic" ? sequence.toUpperCase() : sequence;
      lines.push(`# ${frameName} ${sequence}: scipy writes intrinsic sequences in capitals`);
      lines.push(`r = Rotation.from_euler(${py(seq)}, ${py(r.angles)}${D})`);
      break;
    }
    case "axis_angle":
      lines.push(`axis = np.array(${py(r.axis)})`);
      lines.push(`r = Rotation.from_rotvec(${py(r.angle)} * axis / np.linalg.norm(axis)${D})`);
      break;
    case "rotation_vector":
      lines.push(`r = Rotation.from_rotvec(${py(r.vector)}${D})`);
      break;
    case "quaternion":
      lines.push("# scipy stores (x, y, z, w); scalar_first=True reads (w, x, y, z)");
      lines.push(`r = Rotation.from_quat(${py([r.w, r.x, r.y, r.z])}, scalar_first=True)`);
      break;
    case "matrix":
      lines.push(r.orthonormalize ? "# scipy always takes the nearest rotation (the service only with orthonormalize)"
        : "# scipy takes the nearest rotation of any matrix; the service refuses one that is not a rotation");
      if (row) {
        lines.push("# row vectors (v' = v M): scipy's matrices are for column vectors, the transpose");
        lines.push(`r = Rotation.from_matrix(np.array(${py(r.matrix)}).T)`);
      } else {
        lines.push(`r = Rotation.from_matrix(${py(r.matrix)})`);
      }
      break;
    default:
      lines.push(`# no scipy equivalent written for ${py(r.type)} here`);
  }
  const from = c.axes || HANDEDNESS_AXES[c.handedness];
  const to = c.output_axes || HANDEDNESS_AXES[c.output_handedness];
  if (from !== to) {
    lines.push(`# from the input axes ${from} to the output axes ${to}: R' = P R Pᵀ`);
    lines.push(`P = np.array(${py(change(from, to))})`);
    lines.push("r = Rotation.from_matrix(P @ r.as_matrix() @ P.T)");
  }
  const out = answer.rotation;
  lines.push("");
  lines.push("print(r.as_quat(canonical=True, scalar_first=True))  # quaternion (w, x, y, z), w >= 0");
  lines.push(row ? "print(r.as_matrix().T)  # row vectors: v' = v M" : "print(r.as_matrix())  # column vectors: v' = M v");
  lines.push(`print(r.as_euler("xyz"${D}))  # Cardan angles`);
  if (out && out.euler) {
    const seq = out.euler.frame === "intrinsic" ? out.euler.sequence.toUpperCase() : out.euler.sequence;
    lines.push(`print(r.as_euler(${py(seq)}${D}))  # Euler ${out.euler.sequence}, ${out.euler.frame}`);
  }
  lines.push(`print(r.as_rotvec(${deg ? "degrees=True" : ""}))  # rotation vector`);
  return lines.join("\n");
}

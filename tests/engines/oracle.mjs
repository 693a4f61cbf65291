// Test-only: runs three.js's and Babylon.js's own maths classes on the inputs given as JSON on
// stdin and prints what they compute as JSON (tests/engines/node.py drives it). The packages are
// the pinned ones of package-lock.json beside this file, which ./dev installs with `npm ci` into
// $VENV/node; ENGINE_MODULES names that node_modules folder.
//
// Request: {"engine": "three" | "babylon", "op": ..., "inputs": [[a, b, c] or [x, y, z, w], ...],
//           "order": "XYZ" (three.js Euler order), "points": [[x, y, z], ...]}
// Answer: one {"q": [x, y, z, w], "m": [16 numbers as the engine stores them],
//              "points": [[x, y, z], ...] (each way the engine rotates points), "euler"?: [...]}
// per input.
import { join } from "node:path";
import { pathToFileURL } from "node:url";

const load = (path) => import(pathToFileURL(join(process.env.ENGINE_MODULES, path)).href);

let text = "";
for await (const chunk of process.stdin) text += chunk;
const request = JSON.parse(text);

const xyz = (v) => [v.x, v.y, v.z];

async function three() {
  const THREE = await load("three/build/three.module.js");
  const order = request.order ?? "XYZ";
  return request.inputs.map((input) => {
    let q, euler;
    if (request.op === "euler") {
      euler = new THREE.Euler(input[0], input[1], input[2], order);
      q = new THREE.Quaternion().setFromEuler(euler);
    } else {
      q = new THREE.Quaternion(input[0], input[1], input[2], input[3]);
      euler = new THREE.Euler().setFromQuaternion(q, order);
    }
    const m =
      request.op === "euler"
        ? new THREE.Matrix4().makeRotationFromEuler(euler)
        : new THREE.Matrix4().makeRotationFromQuaternion(q);
    const points = request.points.map((p) => [
      xyz(new THREE.Vector3(...p).applyQuaternion(q)),
      xyz(new THREE.Vector3(...p).applyMatrix4(m)),
      xyz(new THREE.Vector3(...p).applyEuler(euler)),
    ]);
    return { q: [q.x, q.y, q.z, q.w], m: Array.from(m.elements), points, euler: [euler.x, euler.y, euler.z] };
  });
}

async function babylon() {
  const { PerformanceConfigurator } = await load("@babylonjs/core/Engines/performanceConfigurator.js");
  PerformanceConfigurator.SetMatrixPrecision(true); // float64 matrices (Float32Array otherwise)
  const { Quaternion, Matrix, Vector3 } = await load("@babylonjs/core/Maths/math.vector.js");
  return request.inputs.map((input) => {
    let q, m;
    if (request.op === "ypr") {
      q = Quaternion.RotationYawPitchRoll(input[0], input[1], input[2]);
      m = Matrix.RotationYawPitchRoll(input[0], input[1], input[2]);
    } else {
      q =
        request.op === "euler" // mesh.rotation (x, y, z)
          ? Quaternion.FromEulerAngles(input[0], input[1], input[2])
          : new Quaternion(input[0], input[1], input[2], input[3]);
      m = new Matrix();
      q.toRotationMatrix(m);
    }
    const points = request.points.map((p) => [xyz(Vector3.TransformCoordinates(new Vector3(...p), m))]);
    return { q: [q.x, q.y, q.z, q.w], m: Array.from(m.m), points, euler: xyz(q.toEulerAngles()) };
  });
}

const answer = request.engine === "three" ? await three() : await babylon();
process.stdout.write(JSON.stringify(answer));

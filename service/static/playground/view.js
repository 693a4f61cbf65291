// The 3-D view: a model with its own axes and the world axes, drawn with three.js.
//
// Every rotation and point shown here comes from the service, already re-expressed in
// three.js's coordinates (x right, y up, z towards the viewer: the axes "RUB", right-handed,
// column vectors), which the page asks for with output_handedness "right" (or output_axes
// "RUB"). The page never converts a rotation itself; it only places the axes of the user's
// coordinate system (e.g. "RUF": z away from the viewer) where their letters say they point.

import * as THREE from "three";
import { OrbitControls } from "three/addons/OrbitControls.js";

// letter -> direction in three.js's space (R, U, B are +x, +y, +z there)
const DIRECTIONS = {
  R: [1, 0, 0], L: [-1, 0, 0], U: [0, 1, 0], D: [0, -1, 0], B: [0, 0, 1], F: [0, 0, -1],
};
const AXIS_COLOURS = [0xd62728, 0x2ca02c, 0x1f77b4]; // x, y, z
const HOME = new THREE.Vector3(2.8, 2.6, 3.9);
const MODEL_SCALE = 1.3; // the nose tip is then 1.45 from the origin (main.js's NOSE)

/** Where the axes of the coordinate system `letters` point, as three.js vectors. */
export function axesOf(letters) {
  return [...letters].map((c) => new THREE.Vector3(...DIRECTIONS[c]));
}

/** A sprite showing `text`, drawn on a canvas (system fonts: nothing is fetched). */
function label(text, colour) {
  const canvas = document.createElement("canvas");
  canvas.width = canvas.height = 64;
  const ctx = canvas.getContext("2d");
  ctx.font = "bold 40px sans-serif";
  ctx.textAlign = "center";
  ctx.textBaseline = "middle";
  ctx.fillStyle = colour;
  ctx.fillText(text, 32, 34);
  const sprite = new THREE.Sprite(new THREE.SpriteMaterial({
    map: new THREE.CanvasTexture(canvas), depthTest: false,
  }));
  sprite.scale.set(0.32, 0.32, 1);
  return sprite;
}

function arrow(direction, length, colour, head = 0.12) {
  return new THREE.ArrowHelper(direction, new THREE.Vector3(), length, colour, head, head * 0.6);
}

function css(colour) {
  return `#${colour.toString(16).padStart(6, "0")}`;
}

/** Axes arrows with labels; `names` like ["x", "y", "z"]. */
function axesGroup(axes, length, names, { dashed = false, light = false } = {}) {
  const group = new THREE.Group();
  axes.forEach((dir, i) => {
    const colour = light ? new THREE.Color(AXIS_COLOURS[i]).lerp(new THREE.Color(0xffffff), 0.35)
      : new THREE.Color(AXIS_COLOURS[i]);
    group.add(arrow(dir, length, colour.getHex(), light ? 0.1 : 0.14));
    if (dashed) { // the negative half, dashed
      const geometry = new THREE.BufferGeometry().setFromPoints([
        new THREE.Vector3(), dir.clone().multiplyScalar(-length * 0.6)]);
      const line = new THREE.Line(geometry, new THREE.LineDashedMaterial({
        color: colour, dashSize: 0.06, gapSize: 0.05 }));
      line.computeLineDistances();
      group.add(line);
    }
    const tag = label(names[i], css(colour.getHex()));
    tag.position.copy(dir.clone().multiplyScalar(length + 0.16));
    group.add(tag);
  });
  return group;
}

/** A small aeroplane in the coordinate system `axes` (its x, y, z as three.js vectors): the
 * nose along +z, the fin along +y, the right wing tip (+x) marked. Boxes and a cone only, so
 * that a left-handed system needs no mirrored geometry. */
function model(axes) {
  const group = new THREE.Group();
  const [ex, ey, ez] = axes;
  const at = (x, y, z) => new THREE.Vector3()
    .addScaledVector(ex, x).addScaledVector(ey, y).addScaledVector(ez, z);
  const box = (size, centre, colour) => {
    // sizes along the system's x, y, z -> along three.js's axes
    const s = new THREE.Vector3().addScaledVector(ex, size[0]).addScaledVector(ey, size[1])
      .addScaledVector(ez, size[2]);
    const mesh = new THREE.Mesh(new THREE.BoxGeometry(Math.abs(s.x), Math.abs(s.y), Math.abs(s.z)),
      new THREE.MeshLambertMaterial({ color: colour }));
    mesh.position.copy(at(...centre));
    group.add(mesh);
  };
  box([0.22, 0.2, 1.5], [0, 0, 0], 0xd9dde3); // fuselage
  box([1.9, 0.05, 0.5], [0, 0, 0.1], 0x8a9bb0); // wings
  box([0.72, 0.03, 0.22], [0, 0, -0.64], 0x8a9bb0); // tail plane
  box([0.03, 0.34, 0.24], [0, 0.27, -0.64], 0x2ca02c); // fin: +y
  box([0.16, 0.07, 0.52], [0.95, 0, 0.1], 0xd62728); // right wing tip: +x
  const nose = new THREE.Mesh(new THREE.ConeGeometry(0.11, 0.36, 16),
    new THREE.MeshLambertMaterial({ color: 0x1f77b4 }));
  nose.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), ez);
  nose.position.copy(at(0, 0, 0.93));
  group.add(nose);
  group.scale.setScalar(MODEL_SCALE);
  return group;
}

export class View {
  constructor(canvas, caption) {
    this.canvas = canvas;
    this.caption = caption;
    // preserveDrawingBuffer: the browser tests read the pixels back
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0xf5f6f8);
    this.camera = new THREE.PerspectiveCamera(40, 1, 0.1, 100);
    this.camera.position.copy(HOME);
    this.controls = new OrbitControls(this.camera, canvas);
    this.controls.enableDamping = false;
    this.controls.addEventListener("change", () => this.render());
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x8d8d99, 2.2));
    const sun = new THREE.DirectionalLight(0xffffff, 1.6);
    sun.position.set(3, 5, 4);
    this.scene.add(sun);
    const grid = new THREE.GridHelper(4, 8, 0xc5c9d0, 0xdde0e5);
    grid.position.y = -1.2;
    this.scene.add(grid);
    this.world = new THREE.Group();
    this.body = new THREE.Group();
    this.extras = new THREE.Group();
    this.scene.add(this.world, this.body, this.extras);
    this.axes = null;
    canvas.addEventListener("keydown", (event) => this.key(event));
    new ResizeObserver(() => this.resize()).observe(canvas.parentElement);
    this.resize();
  }

  /** Draw the world axes and the model for the coordinate system `letters` (e.g. "RUF"). */
  setSystem(letters) {
    if (letters === this.letters) return;
    this.letters = letters;
    this.axes = axesOf(letters);
    this.world.clear();
    this.world.add(axesGroup(this.axes, 1.6, ["x", "y", "z"], { dashed: true, light: true }));
    this.body.clear();
    this.body.add(model(this.axes));
    this.body.add(axesGroup(this.axes, 1.25, ["x′", "y′", "z′"]));
    this.render();
  }

  /** Turn the model by the unit quaternion {w, x, y, z} (three.js's coordinates). */
  setRotation(q) {
    this.body.quaternion.set(q.x, q.y, q.z, q.w);
    this.body.visible = true;
    this.render();
  }

  /** A dashed line through the origin along `direction` (a THREE.Vector3), or none. */
  setStepAxis(direction, colour = 0xff8c00) {
    this.clearExtras("step-axis");
    if (!direction) return this.render();
    const d = direction.clone().normalize().multiplyScalar(2.1);
    const geometry = new THREE.BufferGeometry().setFromPoints([d.clone().negate(), d]);
    const line = new THREE.Line(geometry, new THREE.LineDashedMaterial({
      color: colour, dashSize: 0.1, gapSize: 0.06, linewidth: 2 }));
    line.computeLineDistances();
    line.name = "step-axis";
    this.extras.add(line);
    this.render();
  }

  /** A path through `points` ([[x, y, z], ...] in three.js's coordinates) with a marker per
   * point that fades from dark to light, like the design document's figure 1. */
  setPath(points, { colour = 0x1f77b4, markers = true, name = "path" } = {}) {
    this.clearExtras(name);
    const group = new THREE.Group();
    group.name = name;
    const vectors = points.map((p) => new THREE.Vector3(...p));
    group.add(new THREE.Line(new THREE.BufferGeometry().setFromPoints(vectors),
      new THREE.LineBasicMaterial({ color: colour })));
    if (markers) {
      const sphere = new THREE.SphereGeometry(0.035, 12, 8);
      const dark = new THREE.Color(0x111111), light = new THREE.Color(0xd0d4da);
      vectors.forEach((v, i) => {
        const colourI = dark.clone().lerp(light, i / Math.max(1, vectors.length - 1));
        const dot = new THREE.Mesh(sphere, new THREE.MeshBasicMaterial({ color: colourI }));
        dot.position.copy(v);
        group.add(dot);
      });
    }
    this.extras.add(group);
    this.render();
  }

  clearExtras(name) {
    for (const child of [...this.extras.children]) {
      if (!name || child.name === name) this.extras.remove(child);
    }
  }

  showModel(visible) {
    this.body.visible = visible;
    this.render();
  }

  look(where) {
    const positions = {
      front: new THREE.Vector3(0, 0, 6), top: new THREE.Vector3(0, 6, 0.001),
      side: new THREE.Vector3(6, 0, 0), reset: HOME,
    };
    this.camera.position.copy(positions[where]);
    this.controls.target.set(0, 0, 0);
    this.controls.update();
    this.render();
  }

  /** Arrow keys turn the camera around the model, + and - move it closer or further. */
  key(event) {
    const offset = this.camera.position.clone().sub(this.controls.target);
    const spherical = new THREE.Spherical().setFromVector3(offset);
    const step = Math.PI / 24;
    const moves = {
      ArrowLeft: () => { spherical.theta -= step; },
      ArrowRight: () => { spherical.theta += step; },
      ArrowUp: () => { spherical.phi = Math.max(0.05, spherical.phi - step); },
      ArrowDown: () => { spherical.phi = Math.min(Math.PI - 0.05, spherical.phi + step); },
      "+": () => { spherical.radius = Math.max(2, spherical.radius * 0.9); },
      "-": () => { spherical.radius = Math.min(20, spherical.radius * 1.1); },
    };
    const move = moves[event.key];
    if (!move) return;
    event.preventDefault();
    move();
    this.camera.position.copy(this.controls.target).add(new THREE.Vector3().setFromSpherical(spherical));
    this.camera.lookAt(this.controls.target);
    this.render();
  }

  resize() {
    const box = this.canvas.parentElement;
    const width = box.clientWidth, height = Math.max(240, Math.min(520, width * 0.75));
    this.renderer.setSize(width, height, false);
    this.canvas.style.width = `${width}px`;
    this.canvas.style.height = `${height}px`;
    this.camera.aspect = width / height;
    this.camera.updateProjectionMatrix();
    this.render();
  }

  render() {
    this.renderer.render(this.scene, this.camera);
  }
}

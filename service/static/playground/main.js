// The playground: the forms, the conventions, the view and the animations, wired to the API.

import * as api from "./api.js";
import * as snippets from "./snippets.js";
import { View, axesOf } from "./view.js";

const $ = (selector, root = document) => root.querySelector(selector);
const $$ = (selector, root = document) => [...root.querySelectorAll(selector)];

// the presets of servers without GET /v1/presets
const FALLBACK_PRESETS = ["dxlib", "directx", "opengl", "scipy", "ros"];
const SEQUENCES = ["xyz", "xzy", "yxz", "yzx", "zxy", "zyx", "xyx", "xzx", "yxy", "yzy", "zxz", "zyz"];
const COMMON_AXES = ["RUF", "RUB", "RFU", "FRU", "FLU", "RDF", "FRD"];
const HANDEDNESS_AXES = { left: "RUF", right: "RUB" };
const FIGURE_1 = {
  points: [[1, 0, 0]],
  steps: [
    { rotation: { type: "axis_angle", axis: [0, 0, 1], angle: Math.PI / 10 }, repeat: 10 },
    { rotation: { type: "axis_angle", axis: [0, 1, 0], angle: Math.PI / 10 }, repeat: 10 },
  ],
};
const NOSE = [0, 0, 1.45]; // the model's nose tip, in its own axes (view.js)
const DEFAULT_KEYS = [[0, [0, 0, 0]], [1, [0, 0, 90]], [2, [90, 0, 90]]];

const state = {
  source: "cardan", // the form being edited: the input
  axesSupported: false,
  controller: null, // aborts a conversion that a newer one replaces
  good: null, // {request, answer} of the last conversion that succeeded
  steps: null, // the Euler turns in three.js's coordinates, and how to describe them
  snippet: "curl",
  conversions: 0,
  presetsPending: false, // GET /v1/presets failed (no key yet): ask again after a conversion
};
let view = null;

// --- reading and writing the forms ---------------------------------------------------------

function number(input) {
  const text = input.value.trim();
  const value = Number(text);
  // not a number: sent as typed, so that the service's own message lands next to the field
  return text !== "" && Number.isFinite(value) ? value : text;
}

function field(form, loc) {
  return $(`[data-loc="${loc}"]`, form);
}

function vector(form, prefix, n = 3) {
  return Array.from({ length: n }, (_, i) => number(field(form, `${prefix}.${i}`)));
}

function formOf(name) {
  return $(`.form[data-form="${name}"]`);
}

/** The rotation input of the form `name`, as the API's tagged object. */
function readRotation(name) {
  const form = formOf(name);
  switch (name) {
    case "cardan": return { type: "cardan", angles: vector(form, "angles") };
    case "euler": return {
      type: "euler", sequence: field(form, "sequence").value, frame: field(form, "frame").value,
      angles: vector(form, "angles"),
    };
    case "axis_angle": return { type: "axis_angle", axis: vector(form, "axis"), angle: number(field(form, "angle")) };
    case "rotation_vector": return { type: "rotation_vector", vector: vector(form, "vector") };
    case "quaternion": return {
      type: "quaternion", w: number(field(form, "w")), x: number(field(form, "x")),
      y: number(field(form, "y")), z: number(field(form, "z")),
    };
    case "matrix": {
      const r = { type: "matrix", matrix: [0, 1, 2].map((i) => vector(form, `matrix.${i}`)) };
      if (field(form, "orthonormalize").checked) r.orthonormalize = true;
      return r;
    }
  }
  throw new Error(name);
}

function show(value) {
  const rounded = Number(value.toFixed(6));
  return Object.is(rounded, -0) ? "0" : String(rounded);
}

function write(form, loc, value) {
  field(form, loc).value = show(value);
}

/** Write the service's answer into every form but the one being edited. */
function fill(rotation) {
  const put = {
    cardan: (f) => {
      rotation.cardan.angles.forEach((a, i) => write(f, `angles.${i}`, a));
    },
    euler: (f) => {
      rotation.euler.angles.forEach((a, i) => write(f, `angles.${i}`, a));
    },
    axis_angle: (f) => {
      rotation.axis_angle.axis.forEach((a, i) => write(f, `axis.${i}`, a));
      write(f, "angle", rotation.axis_angle.angle);
    },
    rotation_vector: (f) => rotation.rotation_vector.forEach((a, i) => write(f, `vector.${i}`, a)),
    quaternion: (f) => ["w", "x", "y", "z"].forEach((k) => write(f, k, rotation.quaternion[k])),
    matrix: (f) => rotation.matrix.forEach((r, i) => r.forEach((a, j) => write(f, `matrix.${i}.${j}`, a))),
  };
  for (const [name, fill] of Object.entries(put)) {
    if (name !== state.source && rotation[name]) fill(formOf(name));
  }
  $(".gimbal", formOf("cardan")).hidden = !rotation.cardan?.gimbal_lock;
  $(".gimbal", formOf("euler")).hidden = !rotation.euler?.gimbal_lock;
}

function setSource(name) {
  state.source = name;
  for (const form of $$(".form")) {
    const legend = $("legend", form);
    form.classList.toggle("source", form.dataset.form === name);
    $(".badge", legend)?.remove();
    if (form.dataset.form === name) legend.insertAdjacentHTML("beforeend", ' <span class="badge input">input</span>');
  }
}

function eulerNames() {
  const form = formOf("euler");
  const sequence = field(form, "sequence").value;
  $$(".axis-name", form).forEach((el, i) => { el.textContent = `${["1st", "2nd", "3rd"][i]} (${sequence[i]})`; });
}

// --- conventions ----------------------------------------------------------------------------

function conventions() {
  const out = {};
  for (const name of ["preset", "vectors", "handedness", "output_handedness", "unit", "axes", "output_axes"]) {
    const el = document.getElementById(name);
    if (el && !el.closest("label").hidden && el.value.trim()) out[name] = el.value.trim();
  }
  return out;
}

/** The same conventions, with every output in three.js's coordinates (the axes RUB). */
function forView(request) {
  const out = { ...request };
  delete out.output_handedness;
  delete out.output_axes;
  if (state.axesSupported) out.output_axes = "RUB";
  else out.output_handedness = "right";
  return out;
}

function systemOf(echo, which) {
  return (which === "input" ? echo.axes : echo.output_axes)
    || HANDEDNESS_AXES[which === "input" ? echo.handedness : echo.output_handedness];
}

function describe(echo) {
  const unit = echo.unit === "deg" ? "degrees" : "radians";
  const input = systemOf(echo, "input"), output = systemOf(echo, "output");
  const systems = input === output ? `axes ${input}` : `input axes ${input}, output axes ${output}`;
  return `The service resolved: preset ${echo.preset} · ${echo.vectors} vectors · ${systems} · ${unit} · `
    + `Euler output ${echo.euler.sequence} ${echo.euler.frame}.`;
}

// --- the conversion -------------------------------------------------------------------------

function convertRequest() {
  const euler = formOf("euler");
  return {
    ...conventions(),
    rotation: readRotation(state.source),
    euler: { sequence: field(euler, "sequence").value, frame: field(euler, "frame").value },
  };
}

function status(text, kind = "") {
  const el = $("#status");
  el.textContent = text;
  el.className = `status ${kind}`;
}

let timer = null;
function soon() {
  clearTimeout(timer);
  timer = setTimeout(convert, 150);
}

async function convert() {
  state.controller?.abort();
  const controller = (state.controller = new AbortController());
  const request = convertRequest();
  const scopes = [formOf(state.source), $("#conventions"), formOf("euler")];
  const started = performance.now();
  try {
    const answer = await api.post("v1/convert", request, { signal: controller.signal });
    api.clear($("#forms"), $("#conventions"));
    state.good = { request, answer };
    fill(answer.rotation);
    $("#resolved").textContent = describe(answer.conventions);
    $(".vectors-note").textContent = answer.conventions.vectors === "row" ? "row vectors: v' = v M" : "column vectors: v' = M v";
    $("#answer").textContent = JSON.stringify(answer, null, 2);
    const input = systemOf(answer.conventions, "input"), output = systemOf(answer.conventions, "output");
    $("#forms-hint").textContent = input === output
      ? "Edit any form; the one you edit is the input, the others are the service's answer."
      : `Edit any form; the one you edit is read in the input axes ${input}, the others are the service's answer in the output axes ${output}.`;
    status(`Converted by POST /v1/convert in ${Math.round(performance.now() - started)} ms.`);
    state.conversions += 1;
    document.body.dataset.conversions = String(state.conversions);
    if (state.presetsPending) presets(); // the key that made this call work lets it list them
    await drawRotation(answer);
  } catch (error) {
    if (error.name === "AbortError") return;
    api.clear($("#forms"), $("#conventions"));
    const body = api.show(error, scopes, $("#forms .error[data-error-for=body]"));
    status(`The service answered ${body.status || "nothing"}: ${body.title || body.detail}. See the marked field.`, "bad");
  }
  updateSnippet();
}

// --- the view -------------------------------------------------------------------------------

/** Show the answer's rotation and its Euler turns one at a time, re-expressed by the service in
 * three.js's axes. */
async function drawRotation(answer) {
  if (!view) return;
  const echo = answer.conventions;
  const out = answer.rotation;
  const e = out.euler;
  const turns = [[0, 0, 0], [e.angles[0], 0, 0], [e.angles[0], e.angles[1], 0], e.angles];
  // the answer's own forms are in the output system: send them back declared so
  const system = state.axesSupported ? { axes: systemOf(echo, "output") } : { handedness: echo.output_handedness };
  const request = forView({
    ...system, unit: echo.unit, to: ["quaternion"],
    rotations: [{ type: "quaternion", ...out.quaternion },
      ...turns.map((angles) => ({ type: "euler", sequence: e.sequence, frame: e.frame, angles }))],
  });
  try {
    const viewed = await api.post("v1/convert", request);
    const q = viewed.rotations.map((r) => r.quaternion);
    view.setSystem(systemOf(echo, "output"));
    view.clearExtras();
    state.steps = { q: q.slice(1), euler: e, unit: echo.unit, system: systemOf(echo, "output") };
    view.setRotation(q[0]);
    $("#view-caption").textContent = `World axes x, y, z: ${systemOf(echo, "output")} `
      + `(${axesWords(systemOf(echo, "output"))}); x′, y′, z′ are the model's own axes, turned.`;
    $("#gimbal-banner").hidden = !e.gimbal_lock;
    $("#gimbal-banner").textContent = `Gimbal lock (Euler ${e.sequence}, ${e.frame}): the first and third turns are about the same axis.`;
    $("#step-text").textContent = `Euler ${e.sequence}, ${e.frame}: choose a turn to see the model after it.`;
  } catch (error) {
    if (error.name !== "AbortError") status(`Drawing failed: ${error.message}`, "bad");
  }
}

function axesWords(letters) {
  const words = { R: "right", L: "left", U: "up", D: "down", F: "away from you", B: "towards you" };
  return [...letters].map((c, i) => `${"xyz"[i]} ${words[c]}`).join(", ");
}

function showStep(k) {
  if (!state.steps || !view) return;
  stopPlayer();
  const { q, euler, unit, system } = state.steps;
  view.setRotation(q[k]);
  if (k === 0) {
    view.setStepAxis(null);
    $("#step-text").textContent = `Before the turns: the model at rest (Euler ${euler.sequence}, ${euler.frame}).`;
    return;
  }
  const axis = euler.sequence[k - 1];
  const direction = axesOf(system)["xyz".indexOf(axis)];
  // extrinsic: about the fixed world axis; intrinsic: about the model's axis as the earlier
  // turns left it (the earlier turns' rotation, as the service gave it, applied to the axis)
  const before = q[k - 1];
  const turned = euler.frame === "intrinsic"
    ? direction.clone().applyQuaternion(before)
    : direction;
  view.setStepAxis(turned);
  const angle = show(euler.angles[k - 1]);
  const about = euler.frame === "intrinsic" ? `the model's own ${axis}′ axis` : `the world ${axis} axis`;
  const lock = euler.gimbal_lock && k === 3 ? " It is the axis of the first turn: gimbal lock." : "";
  $("#step-text").textContent = `Turn ${k} of 3: ${angle} ${unit} about ${about} (dashed).${lock}`;
}

// --- animations -----------------------------------------------------------------------------

const player = { frames: [], index: 0, handle: null, describe: () => "" };

function stopPlayer() {
  if (player.handle) clearInterval(player.handle);
  player.handle = null;
  $("#player-toggle").textContent = "Play";
}

function showFrame(i) {
  player.index = i;
  view?.setRotation(player.frames[i]);
  $("#player-frame").value = String(i);
  $("#player-text").textContent = player.describe(i);
}

function play(frames, describe, fps = 30) {
  stopPlayer();
  Object.assign(player, { frames, describe, index: 0, fps });
  $("#player").hidden = false;
  $("#player-frame").max = String(frames.length - 1);
  resume();
}

function resume() {
  if (player.index >= player.frames.length - 1) player.index = 0;
  $("#player-toggle").textContent = "Pause";
  showFrame(player.index);
  player.handle = setInterval(() => {
    if (player.index >= player.frames.length - 1) return stopPlayer();
    showFrame(player.index + 1);
  }, 1000 / player.fps);
}

async function runPanel(panel, path, request, done) {
  const scopes = [panel, $("#conventions"), formOf(state.source)];
  api.clear(panel, formOf(state.source));
  try {
    const answer = await api.post(path, request);
    done(answer);
    $("#answer").textContent = JSON.stringify(answer, null, 2);
  } catch (error) {
    const body = api.show(error, scopes, $(".error[data-error-for=body]", panel), { end: "rotation" });
    status(`The service answered ${body.status || "nothing"} to POST /${path}: ${body.title || body.detail}.`, "bad");
  }
}

function slerp() {
  const panel = $("#slerp");
  const request = forView({
    ...conventions(),
    start: { type: "cardan", angles: vector(panel, "start.angles") },
    end: readRotation(state.source),
    frames: number(field(panel, "frames")),
    method: field(panel, "method").value,
    path: field(panel, "path").value,
    points: [NOSE],
    to: ["quaternion"],
  });
  runPanel(panel, "v1/slerp", request, (answer) => {
    view.clearExtras();
    view.setStepAxis(null);
    view.setPath(answer.frames.map((f) => f.points[0]), { colour: 0xff8c00, markers: false, name: "trail" });
    const unit = answer.conventions.unit;
    play(answer.frames.map((f) => f.rotation.quaternion), (i) => {
      const f = answer.frames[i];
      return `${answer.method}: frame ${i + 1} of ${answer.frames.length}, t = ${show(f.t)}, ${show(f.angle)} ${unit} from the start; the orange line is the nose's path`;
    });
    status(`POST /v1/slerp: ${answer.frames.length} frames.`);
  });
}

function addKey(time, angles) {
  const row = document.createElement("tr");
  const i = $("#keys").children.length;
  row.innerHTML = `<td><input data-loc="keys.${i}.time" inputmode="decimal" size="4" aria-label="key ${i + 1} time"></td>`
    + [0, 1, 2].map((j) => `<td><input data-loc="keys.${i}.rotation.angles.${j}" inputmode="decimal" size="5" aria-label="key ${i + 1} ${"xyz"[j]}"></td>`).join("");
  $("#keys").append(row);
  field(row, `keys.${i}.time`).value = String(time);
  angles.forEach((a, j) => { field(row, `keys.${i}.rotation.angles.${j}`).value = String(a); });
}

function keyframes() {
  const panel = $("#keyframes");
  const keys = $$("#keys tr").map((row, i) => ({
    time: number(field(row, `keys.${i}.time`)),
    rotation: { type: "cardan", angles: vector(row, `keys.${i}.rotation.angles`) },
  }));
  const request = forView({
    ...conventions(), keys, method: field(panel, "method").value,
    frame_rate: number(field(panel, "frame_rate")), to: ["quaternion"],
  });
  runPanel(panel, "v1/keyframes", request, (answer) => {
    view.clearExtras();
    view.setStepAxis(null);
    const unit = answer.conventions.unit;
    play(answer.frames.map((f) => f.rotation.quaternion), (i) => {
      const f = answer.frames[i];
      const w = f.angular_velocity.map(show).join(", ");
      return `${answer.method}: time ${show(f.time)}, angular velocity (${w}) ${unit}/time unit`;
    }, 30);
    status(`POST /v1/keyframes: ${answer.frames.length} frames.`);
  });
}

function trajectory() {
  const panel = $("#trajectory");
  const request = { ...conventions(), ...FIGURE_1, unit: "rad" }; // figure 1's angles are radians
  runPanel(panel, "v1/trajectory", forView(request), async (answer) => {
    stopPlayer();
    $("#player").hidden = true;
    view.clearExtras();
    view.setStepAxis(null);
    view.showModel(false);
    view.setPath(answer.frames.map((f) => f[0]));
    $("#step-text").textContent = "Figure 1: the point starts dark and gets lighter with every turn (the model is hidden; change the rotation to bring it back).";
    status(`POST /v1/trajectory: ${answer.frames.length} frames.`);
    const picture = await api.post("v1/trajectory", request, { accept: "image/svg+xml" });
    const img = $("#trajectory-svg");
    if (img.src) URL.revokeObjectURL(img.src);
    img.src = URL.createObjectURL(picture);
    img.hidden = false;
  });
}

// --- copy as --------------------------------------------------------------------------------

function updateSnippet() {
  const code = $("#snippet");
  if (!state.good) {
    code.textContent = "(no successful conversion yet)";
    return;
  }
  const { request, answer } = state.good;
  const url = new URL("v1/convert", location.href).href;
  const base = new URL(".", location.href).href.replace(/\/$/, "");
  const withKey = Boolean($("#api-key").value.trim());
  code.textContent = {
    curl: () => snippets.curl(url, request, withKey),
    client: () => snippets.client(base, request, withKey),
    scipy: () => snippets.scipy(request, answer),
  }[state.snippet]();
}

async function copySnippet() {
  const text = $("#snippet").textContent;
  try {
    await navigator.clipboard.writeText(text);
    status("Copied to the clipboard.");
  } catch {
    const range = document.createRange(); // no clipboard access: select it for Ctrl+C
    range.selectNodeContents($("#snippet"));
    getSelection().removeAllRanges();
    getSelection().addRange(range);
    status("Selected: press Ctrl+C (or ⌘C) to copy.");
  }
}

// --- start ----------------------------------------------------------------------------------

async function presets() {
  const select = $("#preset");
  let names = FALLBACK_PRESETS;
  try {
    const answer = await api.get("v1/presets");
    if (answer && Array.isArray(answer.presets)) {
      names = answer.presets.map((p) => p.name);
      state.axesSupported = answer.presets.some((p) => "axes" in p);
    }
    state.presetsPending = false;
  } catch {
    // a server that wants a key first: the five presets every server has, until one is typed
    state.presetsPending = true;
  }
  const chosen = select.value;
  select.innerHTML = names.map((n) => `<option value="${n}">${n}</option>`).join("");
  if (names.includes(chosen)) select.value = chosen;
  for (const el of $$(".axes")) el.hidden = !state.axesSupported;
  $("#axes-list").innerHTML = COMMON_AXES.map((a) => `<option value="${a}"></option>`).join("");
}

function wire() {
  for (const form of $$(".form")) {
    const edit = (event) => {
      const el = event.target;
      // the Euler form's sequence and frame choose the output when another form is the input
      if (el.dataset.output && form.dataset.form !== state.source) return soon();
      setSource(form.dataset.form);
      soon();
    };
    form.addEventListener("input", edit);
    form.addEventListener("change", (event) => { if (event.target.type === "checkbox") edit(event); });
  }
  field(formOf("euler"), "sequence").addEventListener("change", eulerNames);
  $("#conventions").addEventListener("input", soon);
  $("#api-key").addEventListener("input", updateSnippet);
  for (const button of $$("[data-step]")) button.addEventListener("click", () => showStep(Number(button.dataset.step)));
  $("#steps-play").addEventListener("click", () => {
    [0, 1, 2, 3].forEach((k) => setTimeout(() => showStep(k), 900 * k));
  });
  for (const where of ["front", "top", "side", "reset"]) {
    $(`#view-${where}`).addEventListener("click", () => view?.look(where));
  }
  $("#slerp-play").addEventListener("click", slerp);
  $("#keyframes-play").addEventListener("click", keyframes);
  $("#trajectory-draw").addEventListener("click", trajectory);
  $("#key-add").addEventListener("click", () => {
    const rows = $$("#keys tr");
    const last = rows.length ? number(field(rows.at(-1), `keys.${rows.length - 1}.time`)) : -1;
    addKey((Number(last) || 0) + 1, [0, 0, 0]);
  });
  $("#key-remove").addEventListener("click", () => { if ($$("#keys tr").length > 2) $("#keys tr:last-child").remove(); });
  $("#player-toggle").addEventListener("click", () => (player.handle ? stopPlayer() : resume()));
  $("#player-frame").addEventListener("input", (event) => { stopPlayer(); showFrame(Number(event.target.value)); });
  for (const tab of $$("[data-snippet]")) {
    tab.addEventListener("click", () => {
      state.snippet = tab.dataset.snippet;
      for (const t of $$("[data-snippet]")) t.setAttribute("aria-selected", String(t === tab));
      updateSnippet();
    });
  }
  $("#copy-button").addEventListener("click", copySnippet);
}

async function start() {
  const select = field(formOf("euler"), "sequence");
  select.innerHTML = SEQUENCES.map((s) => `<option value="${s}">${s}</option>`).join("");
  select.value = "zyx";
  field(formOf("euler"), "frame").value = "intrinsic";
  eulerNames();
  DEFAULT_KEYS.forEach(([t, a]) => addKey(t, a));
  try {
    view = new View($("#canvas"), $("#view-caption"));
  } catch (error) {
    $("#view-caption").textContent = `No 3-D view: this browser has no WebGL (${error.message}). The forms still work.`;
  }
  await presets();
  setSource("cardan");
  wire();
  await convert();
  document.body.dataset.ready = "true";
}

start();

// Calls to the service's public API, and its problem answers shown next to the fields they
// concern (errors[].loc), never in an alert box.

/** A problem+json answer (RFC 9457), or a network failure dressed as one. */
export class Problem extends Error {
  constructor(body) {
    super(body.detail || body.title || "request failed");
    this.body = body;
  }
}

function headers(extra = {}) {
  const out = { ...extra };
  const key = document.getElementById("api-key").value.trim();
  if (key) out["x-api-key"] = key;
  return out;
}

async function answer(response, kind) {
  if (response.ok) return kind === "blob" ? response.blob() : response.json();
  let body;
  try {
    body = await response.json();
  } catch {
    body = { status: response.status, title: response.statusText, detail: `HTTP ${response.status}` };
  }
  throw new Problem(body);
}

/** POST `body` as JSON to `path` (relative to the page); the JSON answer, or with `accept`
 * another media type, as a Blob. */
export async function post(path, body, { accept, signal } = {}) {
  let response;
  try {
    response = await fetch(path, {
      method: "POST",
      headers: headers({ "content-type": "application/json", ...(accept ? { accept } : {}) }),
      body: JSON.stringify(body),
      signal,
    });
  } catch (error) {
    if (error.name === "AbortError") throw error;
    throw new Problem({ title: "The service did not answer", detail: String(error) });
  }
  return answer(response, accept ? "blob" : "json");
}

/** GET `path`: the JSON answer, or null for a 404 (an endpoint this server does not have). */
export async function get(path) {
  const response = await fetch(path, { headers: headers() });
  if (response.status === 404) return null;
  return answer(response, "json");
}

/** Remove the problems shown in `scopes`. */
export function clear(...scopes) {
  for (const scope of scopes) {
    for (const el of scope.querySelectorAll(".invalid")) {
      el.classList.remove("invalid");
      el.removeAttribute("aria-invalid");
    }
    for (const el of scope.querySelectorAll(".error")) el.textContent = "";
  }
}

function labelOf(field) {
  const label = field.closest("label");
  const text = label ? label.textContent.trim() : field.getAttribute("aria-label") || "";
  return text.split("\n")[0].trim();
}

/** The JSON path an element stands for: its data-loc after those of its ancestors, so that a
 * fieldset data-loc="rotation" and an input in it data-loc="angles.1" make rotation.angles.1. */
function pathOf(el) {
  const parts = [];
  for (let node = el; node; node = node.parentElement) {
    if (node.dataset && node.dataset.loc) parts.unshift(node.dataset.loc);
  }
  return parts.join(".");
}

/** The element of `scopes` whose path is the longest prefix of `loc`. */
function target(scopes, loc) {
  const candidates = scopes.flatMap((scope) => [scope, ...scope.querySelectorAll("[data-loc]")])
    .filter((el) => el.dataset.loc);
  for (let n = loc.length; n > 0; n--) {
    const key = loc.slice(0, n).join(".");
    const found = candidates.find((el) => pathOf(el) === key);
    if (found) return found;
  }
  return null;
}

/** Show `problem` next to its fields: each error at the element of `scopes` its loc names
 * (["body", "rotation", "w"] -> the path rotation.w or, failing that, rotation), in the
 * error line of the fieldset that holds it; what no field claims goes to `fallback`. */
export function show(problem, scopes, fallback, rename = {}) {
  const body = problem.body || { detail: String(problem) };
  const errors = body.errors && body.errors.length ? body.errors : [{ loc: [], msg: body.detail }];
  for (const error of errors) {
    const loc = error.loc[0] === "body" ? error.loc.slice(1) : [...error.loc];
    if (loc[0] in rename) loc[0] = rename[loc[0]]; // e.g. slerp's "end" is the rotation form
    const el = target(scopes, loc.map(String));
    let line = fallback;
    let text = error.msg;
    if (el) {
      if (el.matches("input, select")) {
        el.classList.add("invalid");
        el.setAttribute("aria-invalid", "true");
        text = `${labelOf(el)}: ${error.msg}`;
      }
      line = el.closest("fieldset, section").querySelector(".error") || fallback;
    }
    if (!line.id) line.id = `error-${Math.random().toString(36).slice(2)}`;
    if (el && el.matches("input, select")) el.setAttribute("aria-describedby", line.id);
    line.textContent = line.textContent ? `${line.textContent} ${text}` : text;
  }
  return body;
}

// Small DOM helpers shared by the pages: element creation, number and time formatting,
// and the problem+json error box (each JSON Pointer next to its message).

export function el(tag, attrs = {}, ...children) {
  const node = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (v == null || v === false) continue;
    if (k === "class") node.className = v;
    else if (k.startsWith("on")) node.addEventListener(k.slice(2), v);
    else node.setAttribute(k, v === true ? "" : v);
  }
  for (const c of children.flat()) {
    if (c == null || c === false) continue;
    node.append(c instanceof Node ? c : document.createTextNode(String(c)));
  }
  return node;
}

export function fmt(x, digits = 4) {
  if (x == null || Number.isNaN(x)) return "–";
  if (typeof x !== "number") return String(x);
  if (x !== 0 && (Math.abs(x) < 1e-3 || Math.abs(x) >= 1e5)) return x.toExponential(digits - 1);
  return Number(x.toPrecision(digits)).toString();
}

export function duration(s) {
  if (s == null || s < 0) return "–";
  if (s < 60) return `${Math.round(s)} s`;
  if (s < 3600) return `${Math.floor(s / 60)} min ${Math.round(s % 60)} s`;
  return `${Math.floor(s / 3600)} h ${Math.round((s % 3600) / 60)} min`;
}

export function when(iso) {
  if (!iso) return "–";
  const d = new Date(iso);
  return Number.isNaN(d.getTime()) ? iso : d.toLocaleString();
}

export function stateBadge(state) {
  return el("span", { class: `state state-${state}` }, state);
}

export function progressBar(progress, state) {
  const fraction = state === "succeeded" ? 1 : (progress && progress.fraction) || 0;
  const eta = progress && progress.eta_s != null && progress.eta_s >= 0 &&
    (state === "running" || state === "cancelling") ? ` · ETA ${duration(progress.eta_s)}` : "";
  return el("div", { class: "progress", title: progress ? progress.stage || "" : "" },
    el("div", { class: "progress-fill", style: `width: ${(100 * fraction).toFixed(1)}%` }),
    el("span", { class: "progress-text" }, `${(100 * fraction).toFixed(0)} %${eta}`));
}

export function tagList(tags) {
  return Object.entries(tags || {}).map(([k, v]) => el("span", { class: "tag" }, `${k}:${v}`));
}

// The daemon's problem body: title, detail, and one row per {pointer, detail}.
export function problemBox(err) {
  const p = err.problem || {};
  const rows = (p.errors || []).map((e) =>
    el("li", { class: "problem-error" },
      el("code", { class: "pointer" }, e.pointer || "(body)"), " ", el("span", {}, e.detail)));
  return el("div", { class: "problem", role: "alert" },
    el("strong", {}, `${err.status || ""} ${p.title || "Error"}`),
    el("p", { class: "problem-detail" }, p.detail || err.message),
    rows.length ? el("ul", { class: "problem-errors" }, rows) : null);
}

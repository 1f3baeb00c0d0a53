// #/submit: a scene pasted, uploaded or picked from api/examples, submitted as a job or
// as a sweep; a refused body shows the daemon's 422 with each JSON Pointer and message.
import * as api from "./api.js";
import { el, problemBox } from "./view.js";

function parseList(text) {
  // "0.1, 0.5, 1" or a JSON array: each entry is a JSON value.
  const t = text.trim();
  if (!t) return [];
  if (t.startsWith("[")) return JSON.parse(t);
  return t.split(",").map((s) => JSON.parse(s.trim()));
}

function parseTags(text) {
  const tags = {};
  for (const part of text.split(",").map((s) => s.trim()).filter(Boolean)) {
    const i = part.indexOf(":");
    if (i <= 0) throw new Error(`tag "${part}" is not KEY:VALUE`);
    tags[part.slice(0, i)] = part.slice(i + 1);
  }
  return tags;
}

export function submitPage(main) {
  const scene = el("textarea", { id: "scene-text", rows: 22, spellcheck: "false",
    placeholder: "paste a scene JSON (api/scene.md), upload a file or pick an example" });
  const picker = el("select", { id: "example-picker" }, el("option", { value: "" }, "examples…"));
  const upload = el("input", { id: "scene-file", type: "file", accept: ".json,application/json" });
  const tags = el("input", { id: "job-tags", placeholder: "tags KEY:VALUE, KEY:VALUE" });
  const result = el("div", { id: "submit-result" });
  const parameter = el("input", { id: "sweep-parameter", placeholder: "/contact/rotation_threshold/mu_c" });
  const values = el("input", { id: "sweep-values", placeholder: "0.1, 0.3, 0.5" });
  const seeds = el("input", { id: "sweep-seeds", placeholder: "seeds 1, 2 (optional)" });
  const fit = el("select", { id: "sweep-fit" },
    el("option", { value: "none" }, "no fit"),
    el("option", { value: "saturating_exponential" }, "fit μ* = A − B exp(−C x)"));

  api.get("/ui/examples.json").then((names) => {
    for (const n of names) picker.append(el("option", { value: n }, n));
  }).catch((err) => result.replaceChildren(problemBox(err)));
  picker.addEventListener("change", async () => {
    if (!picker.value) return;
    scene.value = await api.text(`/ui/example-${picker.value}.json`);
  });
  upload.addEventListener("change", async () => {
    if (upload.files[0]) scene.value = await upload.files[0].text();
  });

  function readScene() {
    try {
      return JSON.parse(scene.value);
    } catch (err) {
      result.replaceChildren(el("div", { class: "problem", role: "alert" },
        el("strong", {}, "Not JSON"), el("p", { class: "problem-detail" }, err.message)));
      return null;
    }
  }

  async function send(path, body, page) {
    result.replaceChildren(el("p", { class: "muted" }, "submitting…"));
    try {
      const doc = await api.post(path, body);
      location.hash = `#/${page}/${doc.id}`;
    } catch (err) {
      result.replaceChildren(problemBox(err));
    }
  }

  async function submitJob(e) {
    e.preventDefault();
    const doc = readScene();
    if (!doc) return;
    let tagMap;
    try { tagMap = parseTags(tags.value); } catch (err) {
      return result.replaceChildren(problemBox({ message: err.message }));
    }
    // With tags the body is {scene, tags} (service.md); the pointers then start at /scene.
    send("/v1/jobs", Object.keys(tagMap).length ? { scene: doc, tags: tagMap } : doc, "job");
  }

  async function submitSweep(e) {
    e.preventDefault();
    const doc = readScene();
    if (!doc) return;
    let body;
    try {
      body = { scene: doc, parameter: parameter.value.trim(), values: parseList(values.value) };
      const s = parseList(seeds.value);
      if (s.length) body.seeds = s;
      if (fit.value !== "none") body.fit = fit.value;
      const tagMap = parseTags(tags.value);
      if (Object.keys(tagMap).length) body.tags = tagMap;
    } catch (err) {
      return result.replaceChildren(problemBox({ message: "values and seeds: " + err.message }));
    }
    send("/v1/sweeps", body, "sweep");
  }

  main.append(
    el("h1", {}, "Submit"),
    el("div", { class: "toolbar" }, picker, upload, tags),
    scene,
    el("form", { id: "job-form", onsubmit: submitJob },
      el("button", { type: "submit", id: "submit-job" }, "Submit job")),
    el("form", { id: "sweep-form", class: "sweep-form", onsubmit: submitSweep },
      el("h2", {}, "…or a sweep of this scene"),
      el("label", {}, "parameter (JSON Pointer) ", parameter),
      el("label", {}, "values ", values),
      el("label", {}, seeds),
      fit,
      el("button", { type: "submit", id: "submit-sweep" }, "Submit sweep")),
    result);
  return { stop() {} };
}

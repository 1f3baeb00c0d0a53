// #/job/ID: one job, live from its event stream: progress, the stress and fabric curves
// against strain, the critical-state window and means (GET .../analysis), the force and
// torque distributions with their alpha/beta fits, the velocity profile, the packing of a
// stored frame (GET .../frames/{k}) and the job's log. Cancel, delete and download here.
import * as api from "./api.js";
import { Chart } from "./charts.js";
import { EventStream } from "./event_stream.js";
import { drawPacking } from "./packing.js";
import { duration, el, fmt, problemBox, progressBar, stateBadge, tagList, when } from "./view.js";

const TERMINAL = new Set(["succeeded", "failed", "cancelled"]);
const ANALYSIS_EVERY_MS = 5000;
const FRAME_EVERY_MS = 3000;

// Charts of the observables against strain: [id, title, [[record field, label], ...]].
const CURVES = [
  ["chart-qp", "Stress ratio", [["q_over_p", "q/p"], ["mu_star", "μ* (wall)"], ["mu_star_bulk", "μ* (bulk)"]]],
  ["chart-phi", "Solid fraction", [["solid_fraction", "φ"]]],
  ["chart-z", "Coordination", [["coordination", "Z"], ["coordination_no_rattlers", "Z (no rattlers)"]]],
  ["chart-aniso", "Fabric anisotropy", [["anisotropy", "a"]]],
  ["chart-fractions", "Blocked and sliding", [["blocked_fraction", "blocked discs"], ["sliding_fraction", "sliding contacts"]]],
];
const DISTRIBUTIONS = [
  ["normal_force", "Normal force f_n/⟨f_n⟩"],
  ["tangential_force", "Tangential force |f_t|/⟨|f_t|⟩"],
  ["rolling_torque", "Rolling torque |τ|/⟨|τ|⟩"],
];

export function jobPage(main, id) {
  let stopped = false;
  let job = null;
  let stream = null;
  let observables = 0;
  let analysisTimer = null, frameTimer = null, redrawPending = false;
  const timers = new Set();

  const header = el("div", { class: "job-header" });
  const actions = el("div", { class: "toolbar" });
  const notice = el("div", { id: "job-notice" });
  const streamStatus = el("span", { id: "stream-status", class: "muted" });
  const curveGrid = el("div", { class: "grid" });
  const critical = el("div", { id: "critical-state" }, el("p", { class: "muted" },
    "The critical-state window and its means appear once the run has sheared."));
  const distGrid = el("div", { class: "grid", id: "distributions" });
  const profileBox = el("div", { id: "velocity-profile" });
  const logBox = el("pre", { id: "job-log", class: "log" });

  // The packing panel.
  const canvas = el("canvas", { id: "packing", width: 640, height: 400 });
  const frameInput = el("input", { id: "frame-index", type: "number", value: -1, min: -1, step: 1 });
  const follow = el("input", { id: "frame-follow", type: "checkbox", checked: true });
  const colorBy = el("select", { id: "color-by" },
    el("option", { value: "blocked" }, "blocked by μ_c (red) / free to rotate (blue)"),
    el("option", { value: "omega" }, "|ω| (dark → bright, bright from the 90th percentile)"));
  const contactsBox = el("input", { id: "show-contacts", type: "checkbox", checked: true });
  const frameInfo = el("p", { id: "frame-info", class: "muted" }, "no frame loaded yet");
  let frame = null;

  main.append(header, actions, notice,
    el("h2", {}, "Observables ", streamStatus), curveGrid,
    el("h2", {}, "Critical state"), critical,
    el("h2", {}, "Packing"),
    el("div", { class: "toolbar" },
      el("label", {}, "frame ", frameInput), el("label", {}, follow, " follow the latest"),
      el("label", {}, "colour ", colorBy), el("label", {}, contactsBox, " contact forces")),
    canvas, frameInfo,
    el("h2", {}, "Distributions (critical state)"), distGrid,
    el("h2", {}, "Velocity profile"), profileBox,
    el("h2", {}, "Log"), logBox);

  const charts = CURVES.map(([cid, title, fields]) => {
    const box = el("div", { id: cid, class: "chart" });
    curveGrid.append(box);
    return { fields, chart: new Chart(box, { title, x: "strain", series: fields.map(([, label]) => ({ label })) }) };
  });

  function later(fn, ms) {
    const t = setTimeout(() => { timers.delete(t); fn(); }, ms);
    timers.add(t);
    return t;
  }

  function scheduleRedraw() {
    if (redrawPending) return;
    redrawPending = true;
    requestAnimationFrame(() => {
      redrawPending = false;
      if (!stopped) for (const c of charts) c.chart.redraw();
    });
  }

  function renderHeader() {
    const p = job.progress || {};
    const t = job.timings || {};
    header.replaceChildren(
      el("h1", {}, "Job ", el("code", { id: "job-id" }, job.id), " ", stateBadge(job.state)),
      el("p", {}, el("strong", {}, job.scene_name || "(unnamed scene)"), " ", tagList(job.tags),
        job.sweep_id ? el("a", { href: `#/sweep/${job.sweep_id}` }, ` sweep ${job.sweep_id}`) : null),
      el("div", { class: "job-progress" }, progressBar(job.progress, job.state),
        el("span", { class: "muted" },
          ` stage ${p.stage || "–"} (${(p.stage_index ?? -1) + 1}/${p.stage_count ?? "–"})` +
          ` · step ${p.step ?? "–"} · strain ${fmt(p.strain)} of ${fmt(p.target_strain)}` +
          ` · ${fmt(p.steps_per_second, 3)} steps/s`)),
      el("p", { class: "muted" }, `created ${when(job.created_at)} · started ${when(t.started_at)}` +
        ` · finished ${when(t.finished_at)} · run ${duration(t.run_s)}`));
    const terminal = TERMINAL.has(job.state);
    actions.replaceChildren(
      el("button", { id: "job-cancel", disabled: terminal, onclick: cancel }, "Cancel"),
      el("button", { id: "job-delete", disabled: !terminal, onclick: remove }, "Delete"),
      el("button", { id: "job-download", disabled: !terminal, onclick: download }, "Download trajectory"),
      el("a", { href: "#/jobs" }, "all jobs"));
    if (job.error) {
      notice.replaceChildren(el("div", { class: "problem" }, el("strong", {}, job.error.kind),
        el("p", {}, job.error.message), job.error.hint ? el("p", { class: "muted" }, job.error.hint) : null));
    }
  }

  async function act(fn) {
    try { await fn(); } catch (err) { notice.replaceChildren(problemBox(err)); }
  }
  function cancel() {
    act(async () => { job = { ...job, ...(await api.post(`/v1/jobs/${id}/cancel`)) }; renderHeader(); });
  }
  function remove() {
    if (!confirm(`Delete job ${id} and its files?`)) return;
    act(async () => { await api.del(`/v1/jobs/${id}`); location.hash = "#/jobs"; });
  }
  function download() {
    act(() => api.download(`/v1/jobs/${id}/trajectory`, `${id}.h5`));
  }

  function onObservables(r) {
    observables += 1;
    if (r.stage === "shear") {
      charts.forEach(({ fields, chart }) => chart.push(r.strain, fields.map(([f]) => r[f] ?? null)));
      scheduleRedraw();
      if (r.strain > 0 && !analysisTimer && !TERMINAL.has(job.state)) refreshAnalysis();
    }
    // The frame of an output step is written just after its record: from the second
    // record on, the first frame (step 0) exists.
    if (observables === 2 && follow.checked && !frame) loadFrame();
  }

  function onEvent(e) {
    const d = e.data || {};
    if (e.type === "observables") onObservables(d);
    else if (e.type === "progress") { job.progress = d; renderHeader(); }
    else if (e.type === "state") { job.state = d.state; renderHeader(); }
    else if (e.type === "log") logBox.append(`${e.time || ""} ${d.message}\n`);
    else if (e.type === "end") finish();
  }

  async function finish() {
    try {
      job = await api.get(`/v1/jobs/${id}`);
    } catch (err) { return notice.replaceChildren(problemBox(err)); }
    if (stopped) return;
    renderHeader();
    if (job.summary && typeof job.summary === "object") showAnalysis(job.summary);
    if (observables >= 2) loadFrame();
  }

  async function refreshAnalysis() {
    clearTimeout(analysisTimer);
    analysisTimer = -1;  // one refresh loop at a time
    try {
      const a = await api.get(`/v1/jobs/${id}/analysis`);
      if (!stopped && !TERMINAL.has(job.state)) showAnalysis(a);
    } catch (err) {
      if (err.status !== 409) critical.replaceChildren(problemBox(err));
    }
    if (!stopped && !TERMINAL.has(job.state)) analysisTimer = later(refreshAnalysis, ANALYSIS_EVERY_MS);
  }

  function showAnalysis(a) {
    const cs = a.critical_state || {};
    const avg = a.averages || {};
    const reached = cs.reached;
    const rows = Object.entries(avg).map(([name, m]) => el("tr", {},
      el("td", {}, name), el("td", {}, fmt(m.mean)), el("td", {}, "± " + fmt(m.error, 2)),
      el("td", {}, fmt(m.stddev, 3)), el("td", {}, m.samples)));
    critical.replaceChildren(
      el("p", { id: "critical-summary" }, reached
        ? `Critical state from strain ${fmt(cs.strain_begin)} to ${fmt(cs.strain_end)} (${cs.records} records; shaded on the curves, dashed lines the means with their error bands)`
        : `Critical state not reached: ${cs.reason || "not enough strain yet"}`,
        a.partial ? el("span", { class: "muted" }, " · partial: the job still runs") : null,
        ` · sheared ${fmt(cs.sheared_strain)} · peak q/p ${fmt(a.peak_q_over_p)} · transient hardness ${fmt(a.transient_hardness)}`),
      rows.length ? el("table", { class: "averages", id: "averages" },
        el("thead", {}, el("tr", {}, ["quantity", "mean", "error", "std dev", "samples"].map((h) => el("th", {}, h)))),
        el("tbody", {}, rows)) : "");
    for (const { fields, chart } of charts) {
      const means = fields.map(([f]) => avg[f] || null);
      chart.setWindow(reached ? cs.strain_begin : null, reached ? cs.strain_end : null, means);
    }
    showDistributions(a.distributions || {});
    showProfile(a.velocity_profile);
  }

  const distCharts = {};
  function showDistributions(dists) {
    for (const [key, title] of DISTRIBUTIONS) {
      const d = dists[key];
      if (!d || !d.x || !d.x.length) continue;
      if (!distCharts[key]) {
        const box = el("div", { class: "chart", id: `dist-${key}` });
        const caption = el("p", { class: "muted fit" });
        distGrid.append(el("div", {}, box, caption));
        distCharts[key] = { caption, chart: new Chart(box, { title, x: "x", logX: true, logY: true,
          series: [{ label: "P(x)", points: true }] }) };
      }
      const pts = d.x.map((x, i) => [x, d.density[i]]).filter(([x, p]) => x > 0 && p > 0);
      distCharts[key].chart.replace(pts.map((p) => p[0]), [pts.map((p) => p[1])]);
      distCharts[key].chart.redraw();
      distCharts[key].caption.textContent =
        `fit: P ∝ x^α below 1, P ∝ exp(β(1 − x)) above: α = ${fmt(d.alpha, 3)} ± ${fmt(d.alpha_error, 2)}, ` +
        `β = ${fmt(d.beta, 3)} ± ${fmt(d.beta_error, 2)} · ${d.samples} samples over ${d.records} records` +
        (d.reason ? ` · ${d.reason}` : "");
    }
  }

  let profileChart = null;
  function showProfile(v) {
    if (!v || !v.y_over_l || !v.y_over_l.length) return;
    if (!profileChart) {
      const box = el("div", { class: "chart", id: "chart-profile" });
      profileBox.append(box);
      profileChart = new Chart(box, { title: `v_x/v against y/L (${v.frames} frames)`, x: "y/L",
        series: [{ label: "v_x/v", points: true }] });
    }
    profileChart.replace(v.y_over_l, [v.vx_over_v]);
    profileChart.redraw();
  }

  async function loadFrame() {
    clearTimeout(frameTimer);
    const k = follow.checked ? -1 : Number(frameInput.value);
    try {
      const f = await api.get(`/v1/jobs/${id}/frames/${k}`);
      if (stopped) return;
      frame = f;
      if (follow.checked) frameInput.value = frame.index;
      frameInput.max = frame.frame_count - 1;
      drawFrame();
    } catch (err) {
      frameInfo.replaceChildren(problemBox(err));
    }
    if (!stopped && follow.checked && !TERMINAL.has(job.state))
      frameTimer = later(loadFrame, FRAME_EVERY_MS);
  }

  function drawFrame() {
    if (!frame) return;
    const [lx, h] = frame.box.edges;
    canvas.height = Math.round(Math.min(640, Math.max(200, canvas.width * h / lx)));
    drawPacking(canvas, frame, { colorBy: colorBy.value, showContacts: contactsBox.checked });
    canvas.dataset.frame = String(frame.index);
    frameInfo.textContent = `frame ${frame.index} of ${frame.frame_count} · step ${frame.step} · ` +
      `time ${fmt(frame.time)} · strain ${fmt(frame.strain)} · ${frame.position.length} discs · ` +
      (frame.lees_edwards_offset != null ? `Lees–Edwards offset ${fmt(frame.lees_edwards_offset)} (orange tick) · ` : "") +
      (frame.contacts ? `${frame.contacts.pair.length} contacts (line width ∝ |f_n|)` : "no contacts stored (output.fields)") +
      (frame.blocked ? "" : " · no blocked flags stored");
  }

  frameInput.addEventListener("change", () => { follow.checked = false; loadFrame(); });
  follow.addEventListener("change", () => { if (follow.checked) loadFrame(); });
  colorBy.addEventListener("change", drawFrame);
  contactsBox.addEventListener("change", drawFrame);

  (async () => {
    try {
      job = await api.get(`/v1/jobs/${id}`);
    } catch (err) {
      header.replaceChildren(problemBox(err));
      return;
    }
    if (stopped) return;
    renderHeader();
    stream = new EventStream(id, {
      onEvent,
      onStatus: (s) => { streamStatus.textContent = `· stream ${s}`; },
    }).start();
    // The browser tests drop the connection through this, as a network failure would.
    window.shearcellStream = stream;
  })();

  return {
    stop() {
      stopped = true;
      if (stream) stream.stop();
      clearTimeout(analysisTimer);
      clearTimeout(frameTimer);
      for (const t of timers) clearTimeout(t);
      for (const { chart } of charts) chart.destroy();
    },
  };
}

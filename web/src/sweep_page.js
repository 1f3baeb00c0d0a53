// #/sweep/ID: a sweep from GET /v1/sweeps/ID, refreshed while it runs: any quantity of
// its table against the swept value with the error bars over seeds, the fitted curve and
// its parameters (for mu_star), and every point's jobs as links.
import * as api from "./api.js";
import { Chart } from "./charts.js";
import { el, fmt, problemBox, stateBadge } from "./view.js";

const REFRESH_MS = 3000;
const TERMINAL = new Set(["succeeded", "failed", "cancelled"]);
const FIT_SAMPLES = 60;

export function sweepPage(main, id) {
  let stopped = false;
  let timer = null;
  let sweep = null;
  let chart = null;
  const header = el("div", {});
  const quantity = el("select", { id: "sweep-quantity" });
  const chartBox = el("div", { class: "chart", id: "sweep-chart" });
  const fitBox = el("p", { id: "sweep-fit", class: "muted" });
  const tableBox = el("div", { id: "sweep-table" });
  main.append(header, el("div", { class: "toolbar" }, el("label", {}, "quantity ", quantity)),
    chartBox, fitBox, tableBox);
  quantity.addEventListener("change", render);

  const numeric = (v) => typeof v === "number";

  function render() {
    const table = sweep.table || [];
    const names = [...new Set(table.flatMap((r) => Object.keys(r.quantities || {})))].sort();
    if (!quantity.options.length || quantity.options.length !== names.length) {
      const keep = quantity.value || (names.includes("mu_star") ? "mu_star" : names[0]);
      quantity.replaceChildren(...names.map((n) => el("option", { value: n, selected: n === keep }, n)));
    }
    const q = quantity.value;
    header.replaceChildren(
      el("h1", {}, "Sweep ", el("code", {}, sweep.id), " ", stateBadge(sweep.state)),
      el("p", {}, `parameter ${sweep.parameter} · values ${JSON.stringify(sweep.values)} · seeds ` +
        `${JSON.stringify(sweep.seeds)} · ` +
        Object.entries(sweep.counts || {}).map(([k, v]) => `${v} ${k}`).join(", ")),
      el("button", { id: "sweep-cancel", disabled: TERMINAL.has(sweep.state), onclick: cancel }, "Cancel sweep"),
      " ", el("a", { href: `#/jobs?tag=sweep:${sweep.id}` }, "its jobs in the list"));

    const rows = table.filter((r) => numeric(r.value) && r.quantities && r.quantities[q]);
    const xs = rows.map((r) => r.value);
    const means = rows.map((r) => r.quantities[q].mean);
    const errors = rows.map((r) => r.quantities[q].error);
    const fit = sweep.fit && sweep.fit.parameters && q === "mu_star" ? sweep.fit : null;
    // The fitted curve drawn from the daemon's parameters (its formula, sampled for the line).
    let curveX = [], curveY = [];
    if (fit && xs.length) {
      const lo = Math.min(...xs), hi = Math.max(...xs);
      const { A, B, C } = fit.parameters;
      curveX = Array.from({ length: FIT_SAMPLES }, (_, i) => lo + (hi - lo) * i / (FIT_SAMPLES - 1));
      curveY = curveX.map((x) => A.value - B.value * Math.exp(-C.value * x));
    }
    // One x axis for both: the points at their values, the curve between them.
    const allX = [...new Set([...xs, ...curveX])].sort((a, b) => a - b);
    const at = (x, keys, vals) => { const i = keys.indexOf(x); return i >= 0 ? vals[i] : null; };
    if (chart && chart.quantity !== q) {
      chart.destroy();
      chart = null;
    }
    if (!chart) {
      chart = new Chart(chartBox, {
        title: `${q} against ${sweep.parameter}`, x: sweep.parameter, height: 300,
        series: [{ label: `${q} (mean over seeds)`, points: true }, { label: "fit", dash: [6, 4] }],
        onPick: (idx) => {
          const x = chart.data[0][idx];
          const job = (sweep.jobs || []).find((j) => j.value === x && j.state === "succeeded");
          if (job) location.hash = `#/job/${job.job_id}`;
        },
      });
      chart.quantity = q;
    }
    chart.replace(allX, [allX.map((x) => at(x, xs, means)), allX.map((x) => at(x, curveX, curveY))]);
    chart.setErrors([allX.map((x) => at(x, xs, errors)), null]);
    chart.redraw();

    if (sweep.fit) {
      const p = sweep.fit.parameters || {};
      fitBox.textContent = `${sweep.fit.formula || sweep.fit.model}: ` +
        ["A", "B", "C"].filter((k) => p[k]).map((k) => `${k} = ${fmt(p[k].value)} ± ${fmt(p[k].error, 2)}`).join(", ") +
        ` · ${sweep.fit.points} points · ${sweep.fit.converged ? "converged" : "not converged"}` +
        (sweep.fit.message ? ` · ${sweep.fit.message}` : "");
    } else {
      fitBox.textContent = "no fit requested (fit: saturating_exponential fits μ*)";
    }

    const jobsOf = (value) => (sweep.jobs || []).filter((j) => JSON.stringify(j.value) === JSON.stringify(value));
    tableBox.replaceChildren(el("table", { class: "sweep" },
      el("thead", {}, el("tr", {}, ["value", `${q} mean`, "error", "runs", "critical state", "jobs"].map((h) => el("th", {}, h)))),
      el("tbody", {}, table.map((r) => {
        const m = r.quantities && r.quantities[q];
        return el("tr", {},
          el("td", {}, JSON.stringify(r.value)), el("td", {}, m ? fmt(m.mean) : "–"),
          el("td", {}, m ? "± " + fmt(m.error, 2) : "–"), el("td", {}, r.runs_succeeded ?? "–"),
          el("td", {}, r.critical_state_reached ?? "–"),
          el("td", {}, jobsOf(r.value).map((j) =>
            el("a", { href: `#/job/${j.job_id}`, class: `state-${j.state}`, title: j.state }, `seed ${j.seed} `))));
      }))));
  }

  async function cancel() {
    try {
      await api.post(`/v1/sweeps/${id}/cancel`);
      refresh();
    } catch (err) { tableBox.prepend(problemBox(err)); }
  }

  async function refresh() {
    clearTimeout(timer);
    try {
      sweep = await api.get(`/v1/sweeps/${id}`);
      if (stopped) return;
      render();
    } catch (err) {
      if (stopped) return;
      header.replaceChildren(problemBox(err));
    }
    if (!stopped && !(sweep && TERMINAL.has(sweep.state))) timer = setTimeout(refresh, REFRESH_MS);
  }

  refresh();
  return { stop() { stopped = true; clearTimeout(timer); if (chart) chart.destroy(); } };
}

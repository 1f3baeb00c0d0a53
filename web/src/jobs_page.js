// #/jobs: the job list from GET /v1/jobs, filtered by state and tag, paged with the
// daemon's page tokens, refreshed every 2 s without reloading the page.
import * as api from "./api.js";
import { el, progressBar, stateBadge, tagList, when, problemBox } from "./view.js";

const STATES = ["", "queued", "running", "cancelling", "succeeded", "failed", "cancelled"];
const REFRESH_MS = 2000;

export function jobsPage(main, query) {
  const state = query.get("state") || "";
  const tag = query.get("tag") || "";
  const limit = query.get("limit") || "20";  // page size; #/jobs?limit=N
  const pages = [""];  // page tokens of the pages seen, for "previous"
  let page = 0;
  let timer = null;
  let stopped = false;

  const stateSelect = el("select", { id: "filter-state" },
    STATES.map((s) => el("option", { value: s, selected: s === state }, s || "any state")));
  const tagInput = el("input", { id: "filter-tag", placeholder: "tag KEY:VALUE", value: tag });
  const apply = () => {
    const q = new URLSearchParams();
    if (limit !== "20") q.set("limit", limit);
    if (stateSelect.value) q.set("state", stateSelect.value);
    if (tagInput.value.trim()) q.set("tag", tagInput.value.trim());
    location.hash = "#/jobs" + (q.toString() ? "?" + q : "");
  };
  stateSelect.addEventListener("change", apply);
  tagInput.addEventListener("keydown", (e) => { if (e.key === "Enter") apply(); });
  const prev = el("button", { id: "page-prev", onclick: () => { page -= 1; refresh(); } }, "‹ previous");
  const next = el("button", { id: "page-next", onclick: () => { page += 1; refresh(); } }, "next ›");
  const body = el("tbody", { id: "jobs-body" });
  const status = el("p", { class: "muted", id: "jobs-status" });
  main.append(
    el("h1", {}, "Jobs"),
    el("div", { class: "toolbar" }, stateSelect, tagInput,
      el("button", { onclick: apply }, "Filter"), prev, next),
    el("table", { class: "jobs" },
      el("thead", {}, el("tr", {}, ["Job", "Scene", "State", "Progress", "Tags", "Created", "Finished"]
        .map((h) => el("th", {}, h)))),
      body),
    status);

  function row(job) {
    const link = job.sweep_id
      ? el("a", { href: `#/sweep/${job.sweep_id}`, class: "muted" }, " (sweep)") : null;
    return el("tr", { "data-job": job.id },
      el("td", {}, el("a", { href: `#/job/${job.id}` }, job.id), link),
      el("td", {}, job.scene_name || "–"),
      el("td", {}, stateBadge(job.state)),
      el("td", {}, progressBar(job.progress, job.state)),
      el("td", {}, tagList(job.tags)),
      el("td", {}, when(job.created_at)),
      el("td", {}, when(job.timings && job.timings.finished_at)));
  }

  async function refresh() {
    clearTimeout(timer);
    const q = new URLSearchParams({ limit });
    if (state) q.set("state", state);
    if (tag) q.set("tag", tag);
    if (pages[page]) q.set("page_token", pages[page]);
    try {
      const result = await api.get("/v1/jobs?" + q);
      if (stopped) return;
      body.replaceChildren(...result.jobs.map(row));
      if (result.next_page_token) pages[page + 1] = result.next_page_token;
      else pages.length = page + 1;
      prev.disabled = page === 0;
      next.disabled = !result.next_page_token;
      status.replaceChildren(result.jobs.length
        ? `page ${page + 1} · ${result.jobs.length} job(s) · refreshed ${new Date().toLocaleTimeString()}`
        : "no job matches");
    } catch (err) {
      if (stopped) return;
      status.replaceChildren(problemBox(err));
    }
    if (!stopped) timer = setTimeout(refresh, REFRESH_MS);
  }

  refresh();
  return { stop() { stopped = true; clearTimeout(timer); } };
}

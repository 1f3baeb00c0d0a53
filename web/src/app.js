// The dashboard's entry: the token prompt, the hash router (#/jobs, #/submit, #/job/ID,
// #/sweep/ID) and the header line from /v1/service-info.
import * as api from "./api.js";
import { jobsPage } from "./jobs_page.js";
import { submitPage } from "./submit_page.js";
import { jobPage } from "./job_page.js";
import { sweepPage } from "./sweep_page.js";

const main = document.getElementById("page");
let current = null;  // the page shown: {stop()} ends its polls and streams

// Shows the token form; resolves once a token is saved (api.js retries the request).
function askForToken(reason) {
  const dialog = document.getElementById("token-dialog");
  const form = document.getElementById("token-form");
  const input = document.getElementById("token-input");
  document.getElementById("token-error").textContent = reason || "";
  dialog.hidden = false;
  input.focus();
  return new Promise((resolve) => {
    form.onsubmit = (e) => {
      e.preventDefault();
      api.setToken(input.value.trim());
      input.value = "";
      dialog.hidden = true;
      resolve();
    };
  });
}

function parseHash() {
  const [path, query] = (location.hash.replace(/^#/, "") || "/jobs").split("?");
  const parts = path.split("/").filter(Boolean);
  return { parts, query: new URLSearchParams(query || "") };
}

function route() {
  if (current && current.stop) current.stop();
  main.innerHTML = "";
  const { parts, query } = parseHash();
  for (const a of document.querySelectorAll("nav a")) {
    a.classList.toggle("active", a.getAttribute("href") === "#/" + parts[0]);
  }
  if (parts[0] === "submit") current = submitPage(main);
  else if (parts[0] === "job" && parts[1]) current = jobPage(main, parts[1]);
  else if (parts[0] === "sweep" && parts[1]) current = sweepPage(main, parts[1]);
  else current = jobsPage(main, query);
}

async function start() {
  api.onTokenNeeded(askForToken);
  // /healthz never needs the token and says whether the others do, so the page can ask
  // for it before its first call instead of after a refused one.
  const health = await (await fetch("/healthz")).json();
  if (health.auth === "bearer" && !api.token()) await askForToken("");
  try {
    const info = await api.get("/v1/service-info");
    document.getElementById("service-info").textContent =
      `${info.service} ${info.version} · ${info.workers} worker(s) · auth ${info.auth}`;
  } catch (err) {
    document.getElementById("service-info").textContent = "service-info: " + err.message;
  }
  window.addEventListener("hashchange", route);
  route();
}

start();

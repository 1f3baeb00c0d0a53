// Every call the dashboard makes to shearcelld goes through here: the bearer token (from
// sessionStorage, never in a URL), JSON bodies, and problem+json errors as ApiError.

const TOKEN_KEY = "shearcell-token";

export class ApiError extends Error {
  constructor(status, problem) {
    super((problem && (problem.detail || problem.title)) || `HTTP ${status}`);
    this.status = status;
    this.problem = problem || {};
  }
}

let askForToken = null;  // set by the app: shows the token form, resolves when one is saved

export function onTokenNeeded(handler) { askForToken = handler; }
export function token() { return sessionStorage.getItem(TOKEN_KEY) || ""; }
export function setToken(value) { sessionStorage.setItem(TOKEN_KEY, value); }
export function clearToken() { sessionStorage.removeItem(TOKEN_KEY); }

export function authHeaders(extra = {}) {
  const headers = { ...extra };
  if (token()) headers["Authorization"] = "Bearer " + token();
  return headers;
}

async function problemOf(resp) {
  const text = await resp.text();
  try { return JSON.parse(text); } catch (_) { return { detail: text.slice(0, 500) }; }
}

// fetch() with the token; a 401 asks for the token once and retries.
export async function request(method, path, { body, signal, headers } = {}) {
  for (let attempt = 0; ; attempt++) {
    const init = { method, signal, headers: authHeaders(headers) };
    if (body !== undefined) {
      init.body = typeof body === "string" ? body : JSON.stringify(body);
      init.headers["Content-Type"] = "application/json";
    }
    const resp = await fetch(path, init);
    if (resp.status === 401 && attempt === 0 && askForToken) {
      const problem = await problemOf(resp);
      clearToken();
      await askForToken(problem.detail);
      continue;
    }
    return resp;
  }
}

export async function json(method, path, options) {
  const resp = await request(method, path, options);
  if (!resp.ok) throw new ApiError(resp.status, await problemOf(resp));
  if (resp.status === 204) return null;
  return resp.json();
}

export const get = (path, options) => json("GET", path, options);
export const post = (path, body, options) => json("POST", path, { ...options, body });
export const del = (path, options) => json("DELETE", path, options);

export async function text(path, options) {
  const resp = await request("GET", path, options);
  if (!resp.ok) throw new ApiError(resp.status, await problemOf(resp));
  return resp.text();
}

// Saves a response body as a file: the token is a header, so a plain link cannot do it.
export async function download(path, filename) {
  const resp = await request("GET", path);
  if (!resp.ok) throw new ApiError(resp.status, await problemOf(resp));
  const url = URL.createObjectURL(await resp.blob());
  const a = document.createElement("a");
  a.href = url;
  a.download = filename;
  document.body.appendChild(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 10000);
}

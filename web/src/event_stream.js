// A job's event stream over fetch() (EventSource cannot send the bearer header): NDJSON,
// one event per line, empty lines are heartbeats. After a dropped connection it reconnects
// with ?after=<last seq seen>, so no event is lost or repeated.
import { request } from "./api.js";

export class EventStream {
  constructor(jobId, { onEvent, onStatus }) {
    this.jobId = jobId;
    this.onEvent = onEvent;
    this.onStatus = onStatus || (() => {});
    this.lastSeq = 0;
    this.reconnects = 0;
    this.stopped = false;
    this.controller = null;
  }

  start() { this.loop(); return this; }

  stop() {
    this.stopped = true;
    if (this.controller) this.controller.abort();
  }

  // Drops the connection as a network failure would (used by the browser tests too).
  drop() { if (this.controller) this.controller.abort("drop"); }

  async loop() {
    let delay = 500;
    while (!this.stopped) {
      this.controller = new AbortController();
      let ended = false;
      try {
        this.onStatus(this.reconnects ? `reconnected (after seq ${this.lastSeq})` : "live");
        const resp = await request("GET", `/v1/jobs/${this.jobId}/events?after=${this.lastSeq}`,
          { signal: this.controller.signal, headers: { Accept: "application/x-ndjson" } });
        if (!resp.ok) {
          const wait = Number(resp.headers.get("Retry-After") || 2) * 1000;
          this.onStatus(`stream refused (${resp.status}); retrying`);
          await resp.body?.cancel();
          await sleep(wait);
          continue;
        }
        ended = await this.read(resp.body.getReader());
        delay = 500;
      } catch (err) {
        if (this.stopped) return;
      }
      if (ended) {
        this.onStatus("ended");
        return;
      }
      if (this.stopped) return;
      this.reconnects += 1;
      this.onStatus(`connection lost; reconnecting after seq ${this.lastSeq}`);
      await sleep(delay);
      delay = Math.min(delay * 2, 5000);
    }
  }

  // True once the job's `end` event arrived.
  async read(reader) {
    const decoder = new TextDecoder();
    let buffer = "";
    for (;;) {
      const { value, done } = await reader.read();
      if (done) return false;
      buffer += decoder.decode(value, { stream: true });
      let nl;
      while ((nl = buffer.indexOf("\n")) >= 0) {
        const line = buffer.slice(0, nl).trim();
        buffer = buffer.slice(nl + 1);
        if (!line) continue;  // heartbeat
        const event = JSON.parse(line);
        if (event.seq <= this.lastSeq) continue;
        this.lastSeq = event.seq;
        this.onEvent(event);
        if (event.type === "end") {
          reader.cancel().catch(() => {});
          return true;
        }
      }
    }
  }
}

const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

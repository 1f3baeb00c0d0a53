#!/usr/bin/python3
"""Crash consistency of shearcelld under SIGKILL at random moments (issue 14).

Starts the daemon on a temporary data directory (loopback only), and in each round lets
two client threads submit jobs (each with its own Idempotency-Key and scene name) and
sweeps (each with its own Idempotency-Key and tag) for a random time, then kills the daemon with SIGKILL
and starts it again. After the last round it lets every job finish and checks the
contract (service.md "Durability"):

  * every acknowledged job (201/200 with an id) and sweep (201 with an id) is present;
    its status parses, its state is one of the state machine's, and every job finishes
    (succeeded: a kill must never fail a job); a finished job's observables, log,
    events and trajectory are readable and agree with its status;
  * a sweep lists exactly its jobs, each of which exists and carries the sweep's tag;
  * nothing unacknowledged exists or runs: a job or sweep whose request was in flight
    at a kill is sent again with its Idempotency-Key after the restart (as a client
    must), so in the end each request maps to exactly one job or sweep, never two, and
    one stored just before the kill is the one the retry is answered with (200);
  * a submission the daemon refused (4xx/503) left nothing.

usage: crash_consistency.py [--kills N] [--seed S] [--daemon PATH] [--scene PATH]
Prints the figures (kills, jobs, sweeps, lost) and exits 1 on any violation.
"""
import argparse
import http.client
import json
import os
import pathlib
import random
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time

ROOT = pathlib.Path(__file__).resolve().parents[2]
STATES = {"queued", "running", "cancelling", "succeeded", "failed", "cancelled"}
TERMINAL = {"succeeded", "failed", "cancelled"}


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Daemon:
    def __init__(self, binary, data_dir, port, log_path):
        self.binary, self.data_dir, self.port, self.log_path = binary, data_dir, port, log_path
        self.proc = None

    def start(self, timeout=30.0):
        log = open(self.log_path, "ab")
        self.proc = subprocess.Popen(
            [self.binary, "--port", str(self.port), "--bind", "127.0.0.1", "--data-dir",
             self.data_dir, "--workers", "1", "--max-queue", "48", "--log-level", "warn",
             "--heartbeat-s", "0.2"],
            stdout=log, stderr=log)
        log.close()
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError(f"shearcelld exited with {self.proc.returncode} at start; "
                                   f"see {self.log_path}")
            try:
                status, _ = request(self.port, "GET", "/healthz", timeout=1)
                if status == 200:
                    return
            except OSError:
                pass
            time.sleep(0.02)
        raise RuntimeError("shearcelld did not answer /healthz in time")

    def kill(self):
        self.proc.send_signal(signal.SIGKILL)
        self.proc.wait()

    def stop(self):
        if self.proc and self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=60)
            except subprocess.TimeoutExpired:
                self.kill()


def request(port, method, path, body=None, headers=None, timeout=10.0):
    """(status, body bytes); raises OSError (connection refused/reset) when the daemon dies."""
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=timeout)
    try:
        data = None if body is None else json.dumps(body).encode()
        h = dict(headers or {})
        if data is not None:
            h["Content-Type"] = "application/json"
        conn.request(method, path, body=data, headers=h)
        resp = conn.getresponse()
        return resp.status, resp.read()
    except http.client.HTTPException as e:  # a half-sent answer: the daemon died mid-reply
        raise ConnectionError(str(e)) from e
    finally:
        conn.close()


class Ledger:
    """What the clients were told, and what they sent without hearing back."""

    def __init__(self):
        self.lock = threading.Lock()
        self.jobs = {}          # request name -> acknowledged job id
        self.job_bodies = {}    # request name -> (key, body) of a submission in flight
        self.job_refused = set()
        self.refusals = {}      # "status type" -> count, for the report
        self.sweeps = {}        # request tag -> (sweep id, number of values)
        self.sweep_bodies = {}  # request tag -> (key, body) of a sweep request in flight
        self.sweeps_refused = set()
        self.sweeps_replayed = 0  # retries answered 200 with the sweep stored before a kill
        self.counter = 0

    def count_refusal(self, status, raw):  # called with the lock held
        try:
            kind = json.loads(raw).get("type", "").rsplit("/", 1)[-1]
        except ValueError:
            kind = "?"
        key = f"{status} {kind}"
        self.refusals[key] = self.refusals.get(key, 0) + 1

    def next_name(self, kind):
        with self.lock:
            self.counter += 1
            return f"cc-{kind}-{self.counter}"


def job_body(base, name):
    scene = json.loads(json.dumps(base))
    scene["name"] = name  # the same seed for all: a packing known to compress in time
    return scene


def sweep_body(base, tag, rng):
    values = [round(rng.uniform(0.003, 0.006), 4) for _ in range(rng.randrange(2, 4))]
    return {"scene": base, "parameter": "/protocol/1/strain", "values": values,
            "tags": {"req": tag}}


def submit_job(port, ledger, name, key, body):
    """True when acknowledged or refused (answered), False when the answer never came."""
    try:
        status, raw = request(port, "POST", "/v1/jobs", body, {"Idempotency-Key": key})
    except OSError:
        return False
    with ledger.lock:
        if status in (200, 201):
            ledger.jobs[name] = json.loads(raw)["id"]
        else:
            ledger.job_refused.add(name)
            ledger.count_refusal(status, raw)
        ledger.job_bodies.pop(name, None)
    return True


def submit_sweep(port, ledger, tag, key, body):
    """As submit_job, for a sweep request."""
    try:
        status, raw = request(port, "POST", "/v1/sweeps", body, {"Idempotency-Key": key})
    except OSError:
        return False
    with ledger.lock:
        if status in (200, 201):
            ledger.sweeps[tag] = (json.loads(raw)["id"], len(body["values"]))
            ledger.sweeps_replayed += status == 200
        else:
            ledger.sweeps_refused.add(tag)
            ledger.count_refusal(status, raw)
        ledger.sweep_bodies.pop(tag, None)
    return True


def client_loop(port, ledger, base, rng, stop, gap_s):
    while not stop.is_set():
        if rng.random() < 0.2:
            tag = ledger.next_name("sweep")
            body = sweep_body(base, tag, rng)
            with ledger.lock:
                ledger.sweep_bodies[tag] = (f"key-{tag}", body)
            if not submit_sweep(port, ledger, tag, f"key-{tag}", body):
                return
            continue
        name = ledger.next_name("job")
        key = f"key-{name}"
        body = job_body(base, name)
        with ledger.lock:
            ledger.job_bodies[name] = (key, body)
        if not submit_job(port, ledger, name, key, body):
            return  # the daemon died: this submission is in flight
        time.sleep(rng.uniform(0, 2 * gap_s))


def retry_in_flight(port, ledger):
    """The client's side of the contract: resend every unanswered request with its key."""
    with ledger.lock:
        pending = [(submit_job, name, key, body) for name, (key, body) in ledger.job_bodies.items()]
        pending += [(submit_sweep, tag, key, body)
                    for tag, (key, body) in ledger.sweep_bodies.items()]
    for submit, name, key, body in pending:
        while not submit(port, ledger, name, key, body):
            time.sleep(0.05)


def get_json(port, path):
    status, raw = request(port, "GET", path, timeout=30)
    return status, (json.loads(raw) if raw else None)


def all_jobs(port):
    jobs, token = [], None
    while True:
        path = "/v1/jobs?limit=200" + (f"&page_token={token}" if token else "")
        status, page = get_json(port, path)
        assert status == 200, (path, status, page)
        jobs += page["jobs"]
        token = page.get("next_page_token")
        if not token:
            return jobs


def check(port, data_dir, ledger, problems):
    """Every check of the contract; appends a line per violation to problems."""
    def bad(msg):
        problems.append(msg)

    listed = {j["id"]: j for j in all_jobs(port)}
    acked_ids = {}
    for name, jid in ledger.jobs.items():
        if jid in acked_ids.values():
            bad(f"job {jid} acknowledged for two requests")
        acked_ids[name] = jid
    sweep_jobs = {}
    for tag, (sid, n_values) in ledger.sweeps.items():
        status, sweep = get_json(port, f"/v1/sweeps/{sid}")
        if status != 200:
            bad(f"acknowledged sweep {sid} ({tag}) answers {status}: lost")
            continue
        ids = [e.get("job_id") or e.get("id") for e in sweep.get("jobs", [])]
        if len(ids) != n_values:
            bad(f"sweep {sid} lists {len(ids)} jobs for {n_values} values")
        for jid in ids:
            sweep_jobs[jid] = sid
    # Sweeps nobody was told about: none (every request in flight was retried).
    for j in listed.values():
        tags = j.get("tags") or {}
        tag, sid = tags.get("req"), tags.get("sweep")
        if tag is None:
            continue
        if sid is None:
            bad(f"job {j['id']} has a sweep request tag but no sweep")
        elif tag in ledger.sweeps:
            if ledger.sweeps[tag][0] != sid:
                bad(f"job {j['id']} of request {tag} belongs to sweep {sid}, not the one acked")
        else:
            bad(f"job {j['id']} of sweep {sid}: request {tag} was refused or never answered")
    for jid, sid in sweep_jobs.items():
        if jid not in listed:
            bad(f"sweep {sid} lists job {jid}, which does not exist: lost")
        elif (listed[jid].get("tags") or {}).get("sweep") != sid:
            bad(f"job {jid} is listed by sweep {sid} but is not tagged with it")
    # Plain jobs: each request maps to at most one job, and only acknowledged ones exist.
    by_name = {}
    for j in listed.values():
        if "sweep" in (j.get("tags") or {}):
            if j["id"] not in sweep_jobs:
                bad(f"job {j['id']} of sweep {j['tags']['sweep']} is not listed by it")
            continue
        by_name.setdefault(j.get("scene_name"), []).append(j["id"])
    for name, ids in by_name.items():
        if len(ids) > 1:
            bad(f"request {name} has {len(ids)} jobs {ids}: a retried submission duplicated")
        elif name in ledger.job_refused:
            bad(f"refused request {name} left job {ids[0]}")
        elif name not in ledger.jobs:
            bad(f"job {ids[0]} ({name}) was never acknowledged")
    for name, jid in acked_ids.items():
        if jid not in listed:
            bad(f"acknowledged job {jid} ({name}) is missing: lost")
    # Every job present: consistent status and readable files.
    for jid in listed:
        check_job(port, data_dir, jid, bad)
    return listed


def check_job(port, data_dir, jid, bad):
    status, job = get_json(port, f"/v1/jobs/{jid}")
    if status != 200 or job.get("state") not in STATES:
        bad(f"job {jid}: status {status}, state {job and job.get('state')}")
        return
    if job["state"] != "succeeded":
        bad(f"job {jid} ended {job['state']}: {json.dumps(job.get('error'))}")
    folder = pathlib.Path(data_dir) / "jobs" / jid
    try:
        on_disk = json.loads((folder / "status.json").read_text())
        if on_disk.get("state") != job["state"]:
            bad(f"job {jid}: status.json says {on_disk.get('state')}, the API {job['state']}")
        last_id = 0
        for line in (folder / "events.ndjson").read_text().splitlines():
            event = json.loads(line)
            if event["seq"] <= last_id:
                bad(f"job {jid}: event seq not increasing ({last_id} then {event['seq']})")
            last_id = event["seq"]
    except (OSError, ValueError, KeyError) as e:
        bad(f"job {jid}: unreadable file: {e}")
        return
    if job["state"] not in TERMINAL:
        return
    for sub in ("observables", "log", "trajectory"):
        status, raw = request(port, "GET", f"/v1/jobs/{jid}/{sub}", timeout=30)
        if status != 200:
            bad(f"job {jid}: /{sub} answers {status}")
        elif sub == "trajectory" and job["state"] == "succeeded" and not raw.startswith(b"\x89HDF"):
            bad(f"job {jid}: trajectory is not an HDF5 file")
        elif sub == "observables":
            page = json.loads(raw)
            if page.get("state") != job["state"] or (
                    job["state"] == "succeeded" and not page.get("items")):
                bad(f"job {jid}: /observables says {page.get('state')} with "
                    f"{len(page.get('items') or [])} records")
    status, raw = request(port, "GET", f"/v1/jobs/{jid}/events", timeout=30)
    try:
        events = [json.loads(line) for line in raw.splitlines() if line.strip()]
    except ValueError as e:
        events = []
        bad(f"job {jid}: an event line does not parse: {e}")
    if status != 200 or not events or events[-1].get("type") != "end" or \
            events[-1].get("data", {}).get("state") != job["state"]:
        bad(f"job {jid}: the event stream ({status}, {len(events)} events) does not end with "
            f"the job's state {job['state']}")


def wait_all_finished(port, timeout):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        jobs = all_jobs(port)
        if all(j["state"] in TERMINAL for j in jobs):
            return True
        time.sleep(0.5)
    return False


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--kills", type=int, default=50)
    ap.add_argument("--seed", type=int, default=14)
    ap.add_argument("--daemon", default=str(ROOT / "build/bin/shearcelld"))
    ap.add_argument("--scene", default=str(ROOT / "tests/server/scenes/small.json"))
    ap.add_argument("--max-round-s", type=float, default=1.5, help="longest time between kills")
    ap.add_argument("--submit-gap-s", type=float, default=0.5,
                    help="mean pause of each client between submissions")
    ap.add_argument("--drain-timeout-s", type=float, default=600)
    ap.add_argument("--keep", action="store_true", help="keep the data directory")
    args = ap.parse_args()

    rng = random.Random(args.seed)
    base = json.loads(pathlib.Path(args.scene).read_text())
    # Tiny jobs (16 discs, a bounded compression, a short shear; about 0.5 s each) that
    # write observables, frames and checkpoints often: they finish within a few rounds, so
    # kills land in every phase (queued, running, checkpointing, finishing, recovering).
    base["particles"]["count"] = 16
    base["protocol"][0] = {"stage": "compress", "max_steps": 20000,
                           "until": {"kinetic_energy_per_disc": 1e-3, "pressure_tolerance": 0.5}}
    base["protocol"][-1]["strain"] = 0.005
    base["output"].update({"observables_every": {"strain": 0.001},
                           "frames_every": {"strain": 0.0025},
                           "checkpoint_every": {"strain": 0.001}})
    work = tempfile.mkdtemp(prefix="shearcell-crash-")
    data_dir = os.path.join(work, "data")
    daemon = Daemon(args.daemon, data_dir, free_port(), os.path.join(work, "daemon.log"))
    ledger = Ledger()
    problems = []
    t0 = time.monotonic()
    try:
        daemon.start()
        for kill in range(args.kills):
            retry_in_flight(daemon.port, ledger)
            stop = threading.Event()
            threads = [threading.Thread(target=client_loop,
                                        args=(daemon.port, ledger, base,
                                              random.Random(rng.random()), stop,
                                              args.submit_gap_s))
                       for _ in range(2)]
            for t in threads:
                t.start()
            time.sleep(rng.uniform(0.0, args.max_round_s))
            daemon.kill()  # SIGKILL at a random moment of the clients' work
            stop.set()
            for t in threads:
                t.join()
            daemon.start()
        retry_in_flight(daemon.port, ledger)
        if not wait_all_finished(daemon.port, args.drain_timeout_s):
            problems.append(f"jobs still unfinished after {args.drain_timeout_s} s")
        listed = check(daemon.port, data_dir, ledger, problems)
    finally:
        daemon.stop()
    elapsed = time.monotonic() - t0
    sweep_jobs = sum(1 for j in listed.values() if "sweep" in (j.get("tags") or {}))
    print(f"kills: {args.kills} (seed {args.seed}), {elapsed:.0f} s")
    print(f"jobs: {len(listed)} stored ({len(ledger.jobs)} acknowledged submissions, "
          f"{sweep_jobs} sweep jobs); all finished: {not any('unfinished' in p for p in problems)}")
    print(f"sweeps: {len(ledger.sweeps)} acknowledged ({ledger.sweeps_replayed} of them by a "
          f"retry's replay of a sweep stored before the kill), {len(ledger.sweep_bodies)} "
          f"unanswered")
    print(f"refused submissions (4xx/503): {len(ledger.job_refused)} jobs, "
          f"{len(ledger.sweeps_refused)} sweeps ({ledger.refusals}); none left anything: "
          f"{not any('refused' in p for p in problems)}")
    lost = [p for p in problems if "lost" in p]
    print(f"lost: {len(lost)}; violations: {len(problems)}")
    for p in problems:
        print("  " + p)
    if args.keep or problems:
        print(f"data directory kept: {data_dir}")
    else:
        shutil.rmtree(work, ignore_errors=True)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())

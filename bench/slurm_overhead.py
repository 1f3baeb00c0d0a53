#!/usr/bin/python3
"""The Slurm executor's cost against the local executor, as figures (asserts nothing).

For each executor configuration a fresh daemon runs the same scene RUNS times, one job
at a time; per job, from the 201 of POST /v1/jobs (polling GET /v1/jobs/{id} every 20 ms):
  running  seconds until the job resource says running (submission-to-running latency);
  total    seconds until it says succeeded.
Medians (min-max) are printed. Needs a Slurm cluster (SLURM_CONF); bench/slurm_overhead.sh
starts the single-node test cluster for it.
usage: slurm_overhead.py BIN_DIR RUNS
"""
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
import urllib.request

BIN, RUNS = sys.argv[1], int(sys.argv[2])
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "client"))
from scenes import small_scene  # noqa: E402

SCENE = small_scene(strain=0.1)


def call(url, method="GET", body=None):
    data = json.dumps(body).encode() if body is not None else None
    req = urllib.request.Request(url, data=data, method=method,
                                 headers={"Content-Type": "application/json"})
    with urllib.request.urlopen(req, timeout=30) as resp:
        return json.loads(resp.read())


def start(args, work):
    err = open(os.path.join(work, "err"), "wb")
    proc = subprocess.Popen([os.path.join(BIN, "shearcelld"), "--port", "0", "--log-level", "warn",
                             *args], stderr=err, stdout=subprocess.DEVNULL)
    for _ in range(400):
        text = open(os.path.join(work, "err")).read()
        if '"listening"' in text:
            port = json.loads([l for l in text.splitlines() if '"listening"' in l][0])["port"]
            return proc, f"http://127.0.0.1:{port}"
        if proc.poll() is not None:
            sys.exit(f"shearcelld {' '.join(args)} exited: {text}")
        time.sleep(0.05)
    sys.exit("shearcelld did not start")


def one_job(url):
    t0 = time.monotonic()
    job = call(url + "/v1/jobs", "POST", SCENE)
    running = None
    while True:
        doc = call(url + "/v1/jobs/" + job["id"])
        now = time.monotonic() - t0
        if running is None and doc["state"] in ("running", "succeeded"):
            running = now
        if doc["state"] in ("succeeded", "failed", "cancelled"):
            assert doc["state"] == "succeeded", doc
            return running, now
        time.sleep(0.02)


def fmt(xs):
    return f"{statistics.median(xs):6.2f} s ({min(xs):.2f}-{max(xs):.2f})"


CONFIGS = [
    ("local executor (--workers 1)", ["--workers", "1"]),
    ("slurm executor, --slurm-poll-s 2 (default)", ["--executor", "slurm"]),
    ("slurm executor, --slurm-poll-s 0.25", ["--executor", "slurm", "--slurm-poll-s", "0.25"]),
]
results = {name: ([], []) for name, _ in CONFIGS}
daemons = []
try:
    for name, args in CONFIGS:
        work = tempfile.mkdtemp(prefix="shearcell-slurm-bench-")
        store = ["--shared-dir", os.path.join(work, "shared")] if "slurm" in args else [
            "--data-dir", os.path.join(work, "data")]
        proc, url = start(args + store, work)
        daemons.append((name, proc, url))
    for _ in range(RUNS):  # interleaved: the machine's load affects every configuration alike
        for name, proc, url in daemons:
            r, t = one_job(url)
            results[name][0].append(r)
            results[name][1].append(t)
finally:
    for _, proc, _ in daemons:
        proc.terminate()
        proc.wait()
print(f"scene: tests/client/scenes.py small_scene(strain=0.1) (64 discs), {RUNS} runs each, "
      "one job at a time")
print(f"{'configuration':45s} {'submit -> running':26s} {'submit -> succeeded':26s}")
for name, (r, t) in results.items():
    print(f"{name:45s} {fmt(r):26s} {fmt(t):26s}")

#!/usr/bin/env bash
# Service overhead figures (prints them; asserts nothing):
#  1. streaming overhead: run_s of the same scene without and with live consumers (one
#     NDJSON stream and one long-poll follower), median of N runs each;
#  2. GET /v1/jobs/{id} latency (p50/p99) while the workers are busy and streams are open.
# usage: bench/service_overhead.sh [build/bin/shearcelld] [runs]
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${1:-build/bin/shearcelld}
RUNS=${2:-5}
WORK=$(mktemp -d /tmp/shearcell-bench.XXXXXX)
"$BIN" --port 0 --data-dir "$WORK/data" --workers 1 --log-level warn 2> "$WORK/err" &
PID=$!
trap 'kill -TERM $PID 2>/dev/null; wait $PID 2>/dev/null; rm -rf "$WORK"' EXIT
for _ in $(seq 1 50); do grep -q listening "$WORK/err" && break; sleep 0.1; done
PORT=$(grep -o '"event":"listening"[^}]*' "$WORK/err" | grep -o '"port":[0-9]*' | cut -d: -f2)
echo "machine: $(nproc) cores, $(uname -sr); commit $(git rev-parse --short HEAD 2>/dev/null || echo '?')"
/usr/bin/python3 - "$PORT" "$RUNS" tests/server/scenes/small.json "$PID" <<'PY'
import json, os, statistics, sys, threading, time, urllib.request

port, runs, scene_path, pid = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3], sys.argv[4]
TICK = os.sysconf("SC_CLK_TCK")

def daemon_cpu():
    # utime + stime of the whole daemon (workers and HTTP threads), seconds
    fields = open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / TICK
base = f"http://127.0.0.1:{port}"
scene = json.load(open(scene_path))
scene["protocol"][1]["strain"] = 0.5
scene["output"]["observables_every"] = {"strain": 0.002}

def call(method, path, body=None):
    req = urllib.request.Request(base + path, method=method,
                                 data=None if body is None else json.dumps(body).encode(),
                                 headers={"Content-Type": "application/json"})
    with urllib.request.urlopen(req, timeout=120) as r:
        return json.loads(r.read() or b"null")

def run(consumers):
    cpu0 = daemon_cpu()
    job = call("POST", "/v1/jobs", scene)["id"]
    threads = []
    if consumers:
        def stream():
            with urllib.request.urlopen(f"{base}/v1/jobs/{job}/events", timeout=120) as r:
                for line in r:
                    if b'"type":"end"' in line:
                        return
        def poll():
            cursor = 0
            while True:
                page = call("GET", f"/v1/jobs/{job}/observables?after={cursor}&wait=5")
                cursor = page["next"]
                if page["done"]:
                    return
        threads = [threading.Thread(target=stream), threading.Thread(target=poll)]
        for t in threads:
            t.start()
    while True:
        doc = call("GET", f"/v1/jobs/{job}")
        if doc["state"] in ("succeeded", "failed", "cancelled"):
            break
        time.sleep(0.05)
    for t in threads:
        t.join()
    assert doc["state"] == "succeeded", doc["error"]
    return doc["timings"]["run_s"], doc["last_seq"], daemon_cpu() - cpu0

plain, live, cpu_plain, cpu_live = [], [], [], []
for i in range(runs):  # interleaved, so drift of the machine hits both alike
    s, _, c = run(False)
    plain.append(s)
    cpu_plain.append(c)
    s, events, c = run(True)
    live.append(s)
    cpu_live.append(c)
mp, ml = statistics.median(plain), statistics.median(live)
cp, cl = statistics.median(cpu_plain), statistics.median(cpu_live)
print(f"streaming overhead, wall: run_s median {mp:.3f} s without consumers, {ml:.3f} s with an "
      f"NDJSON stream + long-poll ({events} events/run): {100 * (ml - mp) / mp:+.1f} % "
      f"(spread of single runs: {min(plain):.3f}-{max(plain):.3f} s)")
print(f"streaming overhead, daemon CPU (all threads): {cp:.3f} s vs {cl:.3f} s per run: "
      f"{100 * (cl - cp) / cp:+.1f} %")

# Latency of GET /v1/jobs/{id} under load: a long job running, 4 streams open, 4 clients.
long_scene = dict(scene)
long_scene["protocol"] = [scene["protocol"][0], dict(scene["protocol"][1], strain=50.0)]
job = call("POST", "/v1/jobs", long_scene)["id"]
stop = False
def hold():
    with urllib.request.urlopen(f"{base}/v1/jobs/{job}/events", timeout=300) as r:
        for _ in r:
            if stop:
                return
holders = [threading.Thread(target=hold, daemon=True) for _ in range(4)]
for t in holders:
    t.start()
lat = []
def client(n):
    for _ in range(n):
        t0 = time.perf_counter()
        call("GET", f"/v1/jobs/{job}")
        lat.append(time.perf_counter() - t0)
clients = [threading.Thread(target=client, args=(250,)) for _ in range(4)]
t0 = time.perf_counter()
for t in clients:
    t.start()
for t in clients:
    t.join()
elapsed = time.perf_counter() - t0
stop = True
call("POST", f"/v1/jobs/{job}/cancel")
lat.sort()
p = lambda q: 1000 * lat[min(len(lat) - 1, int(q * len(lat)))]
print(f"GET /v1/jobs/{{id}} under load (1 job running, 4 streams, 4 clients, {len(lat)} requests): "
      f"p50 {p(0.5):.2f} ms, p99 {p(0.99):.2f} ms, max {1000 * lat[-1]:.2f} ms, "
      f"{len(lat) / elapsed:.0f} req/s")
PY

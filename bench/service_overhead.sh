#!/usr/bin/env bash
# The service's two speed targets (issue 5), printed as figures; asserts nothing.
#  1. A job run through the daemon while a client streams its observables, against the same
#     scene through `shearcell run`: wall time from submit to the stream's end event, against
#     the CLI process's wall time. Interleaved runs, medians.
#  2. GET /v1/jobs/{id} latency while every worker is busy (one simulation per core, four
#     event streams open), from the C++ load generator build/bin/status_latency; with the
#     default --worker-nice and with --worker-nice 0 to show what the priority buys.
# usage: bench/service_overhead.sh [build/bin] [runs]
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${1:-build/bin}
RUNS=${2:-5}
PY=/usr/bin/python3
WORK=$(mktemp -d /tmp/shearcell-bench.XXXXXX)
PID=
stop_daemon() {
  if [[ -n $PID ]]; then
    kill -TERM "$PID" 2>/dev/null || true
    wait "$PID" 2>/dev/null || true
  fi
  PID=
}
trap 'stop_daemon; rm -rf "$WORK"' EXIT

# start_daemon ARGS...: a fresh data directory; sets PID and PORT.
start_daemon() {
  rm -rf "$WORK/data"
  "$BIN/shearcelld" --port 0 --data-dir "$WORK/data" --log-level warn "$@" 2> "$WORK/err" &
  PID=$!
  for _ in $(seq 1 100); do grep -q '"listening"' "$WORK/err" && break; sleep 0.05; done
  PORT=$(grep -o '"port":[0-9]*' "$WORK/err" | head -1 | cut -d: -f2)
}

# The example scene of the README, sheared to 0.2, with five times its observable rate so
# the stream works.
$PY - > "$WORK/scene.json" <<'PY'
import json
scene = json.load(open("api/examples/quick_shear.json"))
scene["protocol"][1].pop("until", None)  # measured over a fixed strain, not to the critical state
scene["protocol"][1]["strain"] = 0.2  # the figures in docs/service.md were measured so
scene["output"]["observables_every"] = {"strain": 0.001}
print(json.dumps(scene))
PY

echo "machine: $(nproc) cores ($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs))," \
  "$(uname -sr), load $(cut -d' ' -f1-3 /proc/loadavg); commit $(git rev-parse --short HEAD)"

start_daemon --workers 1
$PY - "$PORT" "$RUNS" "$WORK" "$BIN" <<'PY'
import json, statistics, subprocess, sys, threading, time, urllib.request

port, runs, work, bin_dir = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3], sys.argv[4]
base = f"http://127.0.0.1:{port}"
scene_path = f"{work}/scene.json"
scene = open(scene_path, "rb").read()

def cli_run():
    t0 = time.perf_counter()
    subprocess.run([f"{bin_dir}/shearcell", "run", scene_path, "--out", f"{work}/cli.h5"],
                   check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0

def daemon_run():
    t0 = time.perf_counter()
    req = urllib.request.Request(base + "/v1/jobs", data=scene,
                                 headers={"Content-Type": "application/json"})
    job = json.loads(urllib.request.urlopen(req).read())["id"]
    observables = 0
    def follow():  # a second consumer: the long-poll of the observables
        cursor = 0
        while True:
            with urllib.request.urlopen(
                    f"{base}/v1/jobs/{job}/observables?after={cursor}&wait=5") as r:
                page = json.loads(r.read())
            cursor = page["next"]
            if page["done"]:
                return
    poller = threading.Thread(target=follow)
    poller.start()
    with urllib.request.urlopen(f"{base}/v1/jobs/{job}/events") as r:
        for line in r:
            event = json.loads(line)
            if event.get("type") == "observables":
                observables += 1
            if event.get("type") == "end":
                break
    wall = time.perf_counter() - t0
    poller.join()
    doc = json.loads(urllib.request.urlopen(f"{base}/v1/jobs/{job}").read())
    assert doc["state"] == "succeeded", doc["error"]
    return wall, doc["timings"]["run_s"], observables

cli, daemon, run_s = [], [], []
for _ in range(runs):  # interleaved, so drift of the machine hits both alike
    cli.append(cli_run())
    wall, inside, events = daemon_run()
    daemon.append(wall)
    run_s.append(inside)
mc, md, mr = statistics.median(cli), statistics.median(daemon), statistics.median(run_s)
print(f"1. quick_shear to strain 0.2 (256 discs, observables every 0.001 strain), {runs} interleaved runs each:")
print(f"   shearcell run (process wall):             median {mc:.3f} s "
      f"(runs {min(cli):.3f}-{max(cli):.3f})")
print(f"   daemon, submit to end event, NDJSON stream + long-poll ({events} observable events): "
      f"median {md:.3f} s (runs {min(daemon):.3f}-{max(daemon):.3f}); job run_s {mr:.3f} s")
print(f"   daemon / CLI: {md / mc:.3f} ({100 * (md - mc) / mc:+.1f} %)")
PY
stop_daemon

# Every worker busy: one simulation per core, each followed by two open streams.
latency_under_load() {
  start_daemon --workers "$(nproc)" "$@"
  local jobs=()
  for _ in $(seq 1 "$(nproc)"); do
    jobs+=("$($PY - "$PORT" "$WORK/scene.json" <<'PY'
import json, sys, urllib.request
scene = json.load(open(sys.argv[2]))
scene["protocol"][1]["strain"] = 50.0  # far longer than the measurement
req = urllib.request.Request(f"http://127.0.0.1:{sys.argv[1]}/v1/jobs",
                             data=json.dumps(scene).encode(),
                             headers={"Content-Type": "application/json"})
print(json.loads(urllib.request.urlopen(req).read())["id"])
PY
)")
  done
  local streams=()
  for j in "${jobs[@]}"; do
    for _ in 1 2; do
      curl -sN "http://127.0.0.1:$PORT/v1/jobs/$j/events" > /dev/null &
      streams+=($!)
    done
  done
  # Let the compressions start and the streams connect.
  local waited=0
  until curl -s "http://127.0.0.1:$PORT/metrics" | grep -q "^shearcell_workers_busy $(nproc)"; do
    sleep 0.1
    if ((++waited > 600)); then
      echo "service_overhead: the workers did not all start within 60 s; daemon log:" >&2
      cat "$WORK/err" >&2
      exit 1
    fi
  done
  sleep 1
  echo "   ${*:-defaults}: $(curl -s "http://127.0.0.1:$PORT/metrics" | grep -E '^shearcell_(workers_busy|streams_active) ' | tr '\n' ' ')"
  for mode in "" --fresh-connections; do
    "$BIN/status_latency" "$PORT" "${jobs[0]}" --requests 3000 --clients 2 $mode | sed 's/^/     /'
  done
  kill "${streams[@]}" 2>/dev/null || true
  stop_daemon
}
echo "2. GET /v1/jobs/{id} with every worker busy ($(nproc) workers, 2 streams per job, 2 clients):"
latency_under_load
latency_under_load --worker-nice 0

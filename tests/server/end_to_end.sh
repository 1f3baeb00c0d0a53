#!/usr/bin/env bash
# End-to-end test of the real shearcelld binary, driven with curl: submit, poll, stream,
# download, analysis, a sweep, cancel; SIGKILL with jobs queued, running and finished and
# a restart that accounts for each; 8 submitters and 8 streamers at once; SIGTERM.
# usage: end_to_end.sh path/to/shearcelld path/to/scenes
set -euo pipefail
BIN=${1:?shearcelld binary}
SCENES=${2:?scenes dir}
PY=/usr/bin/python3
WORK=$(mktemp -d /tmp/shearcell-e2e.XXXXXX)
DATA=$WORK/data
PID=
cleanup() {
  if [ -n "$PID" ] && kill -0 "$PID" 2>/dev/null; then kill -9 "$PID" 2>/dev/null || true; fi
  rm -rf "$WORK"
}
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; [ -f "$WORK/daemon.err" ] && tail -20 "$WORK/daemon.err" >&2; exit 1; }
step() { echo "== $*"; }

start_daemon() {
  : > "$WORK/daemon.err"
  "$BIN" --port 0 --data-dir "$DATA" --workers 2 --http-threads 32 --max-streams 24 \
    --heartbeat-s 1 "$@" 2> "$WORK/daemon.err" &
  PID=$!
  PORT=
  for _ in $(seq 1 100); do
    PORT=$(grep -o '"event":"listening"[^}]*' "$WORK/daemon.err" | grep -o '"port":[0-9]*' | head -1 | cut -d: -f2 || true)
    [ -n "$PORT" ] && break
    sleep 0.1
  done
  [ -n "$PORT" ] || fail "daemon printed no port"
  BASE=http://127.0.0.1:$PORT
  curl -sf "$BASE/healthz" > /dev/null || fail "healthz"
}
jget() { $PY -c 'import sys,json; d=json.load(sys.stdin); print(eval(sys.argv[1], {"d": d}))' "$1"; }
state_of() { curl -sf "$BASE/v1/jobs/$1" | jget 'd["state"]'; }
wait_state() {  # id, states regex, timeout s
  local s=
  for _ in $(seq 1 $(( $3 * 10 ))); do
    s=$(state_of "$1")
    [[ $s =~ ^($2)$ ]] && return 0
    sleep 0.1
  done
  fail "job $1 is $s, wanted $2"
}
submit() {  # file -> id
  local out
  out=$(curl -sS -w '\n%{http_code}' --json @"$1" "$BASE/v1/jobs")
  [ "$(tail -1 <<< "$out")" = 201 ] || fail "submit $1: $out"
  head -1 <<< "$out" | jget 'd["id"]'
}

SMALL=$SCENES/small.json
LONG=$WORK/long.json  # tens of seconds: cancelled or interrupted while it runs
MID=$WORK/mid.json    # a few seconds: killed mid-run, then resumed to the end
$PY - "$SMALL" "$LONG" "$MID" <<'PYEOF'
import json, sys
s = json.load(open(sys.argv[1]))
s["output"]["observables_every"] = {"strain": 0.01}
s["output"]["frames_every"] = {"strain": 0.2}
s["output"]["checkpoint_every"] = {"strain": 0.02}
s["protocol"][1]["strain"] = 5.0
json.dump(s, open(sys.argv[2], "w"))
s["protocol"][1]["strain"] = 2.0
json.dump(s, open(sys.argv[3], "w"))
PYEOF

step "start"
start_daemon
curl -sf "$BASE/v1/service-info" | jget 'd["limits"]["max_streams"]' | grep -qx 24 || fail "service-info"

step "busy port is an error"
set +e
"$BIN" --port "$PORT" --data-dir "$WORK/other" 2> "$WORK/busy.err"
rc=$?
set -e
[ $rc -eq 1 ] || fail "second daemon on a busy port exited $rc"
grep -q "cannot bind" "$WORK/busy.err" || fail "busy port message: $(cat "$WORK/busy.err")"

step "submit, poll, stream, download, analysis"
JOB=$(submit "$SMALL")
wait_state "$JOB" succeeded 60
curl -sf -N "$BASE/v1/jobs/$JOB/events" > "$WORK/events.ndjson"
tail -1 "$WORK/events.ndjson" | jget 'd["type"]' | grep -qx end || fail "stream does not end with end"
curl -sf -D "$WORK/traj.h" -o "$WORK/traj.h5" "$BASE/v1/jobs/$JOB/trajectory"
len=$(grep -i '^content-length' "$WORK/traj.h" | tr -d '\r' | awk '{print $2}')
[ "$len" = "$(stat -c %s "$WORK/traj.h5")" ] || fail "trajectory length $len"
head -c 4 "$WORK/traj.h5" | od -c | grep -q 'H   D   F' || fail "not HDF5"
grep -qi 'content-type: application/x-hdf5' "$WORK/traj.h" || fail "trajectory type"
curl -sf "$BASE/v1/jobs/$JOB/analysis" | jget '"critical_state" in d' | grep -qx True || fail "analysis"
curl -sf "$BASE/v1/jobs/$JOB/log" | grep -q "state succeeded" || fail "log"
[ "$(curl -s -o /dev/null -w '%{http_code}' "$BASE/v1/jobs/j00000000000000000000")" = 404 ] || fail "404"

step "sweep of 3 values"
$PY - "$SMALL" "$WORK/sweep.json" <<'PYEOF'
import json, sys
s = json.load(open(sys.argv[1]))
s["protocol"][1]["strain"] = 0.12
json.dump({"scene": s, "parameter": "/contact/rotation_threshold/mu_c", "values": [0.1, 0.5, 1.0],
           "fit": "saturating_exponential"}, open(sys.argv[2], "w"))
PYEOF
SWEEP=$(curl -sf --json @"$WORK/sweep.json" "$BASE/v1/sweeps" | jget 'd["id"]')
for _ in $(seq 1 600); do
  st=$(curl -sf "$BASE/v1/sweeps/$SWEEP" | jget 'd["state"]')
  [ "$st" = succeeded ] && break
  [[ $st =~ failed|cancelled ]] && fail "sweep $st"
  sleep 0.1
done
[ "$st" = succeeded ] || fail "sweep still $st"
curl -sf "$BASE/v1/sweeps/$SWEEP" | jget 'len(d["table"])' | grep -qx 3 || fail "sweep table"

step "cancel"
C=$(submit "$LONG")
wait_state "$C" running 30
[ "$(curl -s -o /dev/null -w '%{http_code}' -X POST "$BASE/v1/jobs/$C/cancel")" = 202 ] || fail "cancel 202"
wait_state "$C" cancelled 20
[ "$(curl -s -o /dev/null -w '%{http_code}' -X POST "$BASE/v1/jobs/$C/cancel")" = 200 ] || fail "cancel again 200"

step "SIGKILL with jobs finished, running and queued; restart"
R1=$(submit "$MID")
R2=$(submit "$MID")
Q1=$(submit "$SMALL")
Q2=$(submit "$SMALL")
wait_state "$R1" running 30
wait_state "$R2" running 30
for _ in $(seq 1 200); do
  s1=$(curl -sf "$BASE/v1/jobs/$R1" | jget '(d["progress"] or {}).get("strain", 0) > 0.05')
  [ "$s1" = True ] && [ -f "$DATA/jobs/$R1/checkpoint.h5" ] && break
  sleep 0.1
done
[ "$(state_of "$Q1")" = queued ] || fail "Q1 should be queued"
kill -9 "$PID"
wait "$PID" 2>/dev/null || true
start_daemon
[ "$(state_of "$JOB")" = succeeded ] || fail "finished job changed"
[ "$(state_of "$C")" = cancelled ] || fail "cancelled job changed"
REF=$(submit "$MID")  # the uninterrupted run R1 must equal
for id in "$R1" "$R2" "$Q1" "$Q2" "$REF"; do wait_state "$id" succeeded 120; done
curl -sf "$BASE/v1/jobs/$R1" | jget 'd["resumes"]' | grep -qx 1 || fail "R1 resumes"
curl -sf "$BASE/v1/jobs/$R1/events" > "$WORK/r1.ndjson"
curl -sf "$BASE/v1/jobs/$REF/events" > "$WORK/ref.ndjson"
grep -q '"resumed":true' "$WORK/r1.ndjson" || fail "no resume event"
$PY - "$WORK/r1.ndjson" "$WORK/ref.ndjson" <<'PYEOF' || fail "R1 event log"
import json, sys
ev = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
ref = [json.loads(l) for l in open(sys.argv[2]) if l.strip()]
assert [e["seq"] for e in ev] == list(range(1, len(ev) + 1)), "seq gaps"
steps = [e["data"]["step"] for e in ev if e["type"] == "observables"]
ref_steps = [e["data"]["step"] for e in ref if e["type"] == "observables"]
assert steps == ref_steps, f"observables differ from the uninterrupted run: {len(steps)} vs {len(ref_steps)}"
assert ev[-1]["type"] == "end"
PYEOF

step "8 submitters and 8 streamers at once"
mkdir -p "$WORK/par"
pids=()
for i in $(seq 1 8); do
  (
    id=$(curl -sf --json @"$SMALL" -H "Idempotency-Key: par-$i" "$BASE/v1/jobs" | jget 'd["id"]')
    echo "$id" > "$WORK/par/$i.id"
    curl -sf -N --max-time 120 "$BASE/v1/jobs/$id/events" > "$WORK/par/$i.ndjson"
  ) &
  pids+=($!)
done
for p in "${pids[@]}"; do wait "$p" || fail "a submitter/streamer failed"; done
for i in $(seq 1 8); do
  id=$(cat "$WORK/par/$i.id")
  [ -n "$id" ] || fail "submitter $i got no id"
  tail -1 "$WORK/par/$i.ndjson" | jget 'd["type"]' | grep -qx end || fail "streamer $i did not see the end"
  [ "$(state_of "$id")" = succeeded ] || fail "job $id not succeeded"
done
n=$(curl -sf "$BASE/v1/jobs?limit=1000" | jget 'len(d["jobs"])')
[ "$n" = 18 ] || fail "expected 18 jobs in the store, found $n"

step "SIGTERM exits within seconds"
L=$(submit "$LONG")
wait_state "$L" running 30
t0=$(date +%s.%N)
kill -TERM "$PID"
set +e
wait "$PID"
rc=$?
set -e
t1=$(date +%s.%N)
PID=
[ $rc -eq 0 ] || fail "exit code $rc after SIGTERM"
$PY -c "import sys; sys.exit(0 if $t1 - $t0 < 5 else 1)" || fail "SIGTERM took too long"
$PY -c "import json,sys; d=json.load(open(sys.argv[1])); sys.exit(0 if d['state']=='running' and d['interrupted'] else 1)" \
  "$DATA/jobs/$L/status.json" || fail "interrupted job must stay running for the resume"
echo "PASS"

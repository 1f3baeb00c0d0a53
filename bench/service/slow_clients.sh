#!/usr/bin/env bash
# Status latency under slow clients (issue 14): GET /v1/jobs/{id} from 2 authenticated
# keep-alive clients (build/bin/status_latency) while 0, 16, 64 and 256 connections from
# other loopback addresses send request headers one byte a second and never finish them.
# Prints the figures; asserts nothing. The daemon runs with its defaults (--http-threads,
# --header-timeout-s, --max-connections-per-client) and a token.
# usage: bench/service/slow_clients.sh [build/bin] [requests per client]
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=${1:-build/bin}
REQUESTS=${2:-2000}
WORK=$(mktemp -d /tmp/shearcell-slow.XXXXXX)
PID=
trap '[[ -n $PID ]] && kill -TERM $PID 2>/dev/null; wait 2>/dev/null; rm -rf "$WORK"' EXIT
echo -n bench-token > "$WORK/token"
"$BIN/shearcelld" --port 0 --data-dir "$WORK/data" --log-level warn \
  --token-file "$WORK/token" 2> "$WORK/err" &
PID=$!
for _ in $(seq 1 100); do grep -q '"listening"' "$WORK/err" && break; sleep 0.05; done
PORT=$(grep -o '"port":[0-9]*' "$WORK/err" | head -1 | cut -d: -f2)
ID=$(curl -sf -H 'Authorization: Bearer bench-token' -H 'Content-Type: application/json' \
  --data @tests/server/scenes/small.json "http://127.0.0.1:$PORT/v1/jobs" |
  /usr/bin/python3 -c 'import json,sys; print(json.load(sys.stdin)["id"])')
echo "shearcelld on port $PORT, job $ID; $(git rev-parse --short HEAD), $(nproc) cores"
for slow in 0 16 64 256; do
  args=()
  [[ $slow -gt 0 ]] && args=(--slow "$slow")
  echo "--- $slow slow connections"
  "$BIN/status_latency" "$PORT" "$ID" --requests "$REQUESTS" --clients 2 --token bench-token \
    "${args[@]}"
  sleep 6  # the slow connections' threads come back by the header deadline
done

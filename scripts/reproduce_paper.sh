#!/usr/bin/env bash
# The paper's mu_c study in one command: builds, starts shearcelld (2 workers, its own data
# directory), runs scripts/studies/reproduce_paper.py through the Python client, stops the
# daemon, and prints how long it took. Arguments go to reproduce_paper.py, e.g.
#   ./scripts/reproduce_paper.sh                       # 1024 discs, 12 mu_c, 3 seeds, LE + walls
#   ./scripts/reproduce_paper.sh --discs 256 --seeds 1 --values 0,0.05,0.1,0.2,0.5,2
# Tables go to docs/data/reproduction (--out DIR to change); the daemon's data to
# ${REPRO_DATA:-/tmp/shearcell-reproduction}; REPRO_WORKERS (default 2) sets its workers.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" >/dev/null
data=${REPRO_DATA:-/tmp/shearcell-reproduction}
mkdir -p "$data"
port=$(/usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
build/bin/shearcelld --port "$port" --data-dir "$data" --workers "${REPRO_WORKERS:-2}" >"$data/daemon.log" 2>&1 &
daemon=$!
trap 'kill "$daemon" 2>/dev/null; wait "$daemon" 2>/dev/null || true' EXIT
for _ in $(seq 100); do
  curl -sf "http://127.0.0.1:$port/healthz" >/dev/null && break
  sleep 0.1
done
start=$(date +%s)
/usr/bin/python3 scripts/studies/reproduce_paper.py --url "http://127.0.0.1:$port" "$@"
echo "reproduce_paper.sh: $(( $(date +%s) - start )) s for the study (daemon log: $data/daemon.log)"
# Seed means, fits, figures and the tables of docs/reproduction.md; the check recomputes
# mu*_bulk and the shear rate from the jobs' stored trajectories.
out=docs/data/reproduction
for ((k = 1; k <= $#; k++)); do [ "${!k}" = --out ] && { j=$((k + 1)); out=${!j}; }; done
# A study into its own folder draws its figures there, not over docs/figures' (the main study's).
figures=docs/figures
[ "$out" = docs/data/reproduction ] || figures=$out/figures
/usr/bin/python3 scripts/studies/reproduction_report.py --data "$out" --figures "$figures" \
  --check "$data" --markdown

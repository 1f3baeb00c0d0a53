#!/usr/bin/env bash
# Wall time of a whole `shearcell run` (generation, compression and shear) of the standard
# benchmark scene with particles.count = N and SHEAR_STEPS shear steps, on one thread and
# with `threads` left open, for one or more builds interleaved round by round. Prints each
# run's time and final state hash (equal hashes: the same run to the bit).
#   scripts/bench_whole_run.sh ROUNDS N SHEAR_STEPS SHEARCELL...
#   e.g. scripts/bench_whole_run.sh 2 16384 2000 build/bin/shearcell /tmp/old/shearcell
set -euo pipefail
cd "$(dirname "$0")/.."
rounds=${1:?usage: bench_whole_run.sh ROUNDS N SHEAR_STEPS SHEARCELL...}
n=${2:?disc count}
steps=${3:?shear steps}
shift 3
(($#)) || { echo "give at least one shearcell binary" >&2; exit 2; }
[[ $rounds =~ ^[1-9][0-9]*$ && $n =~ ^[1-9][0-9]*$ && $steps =~ ^[0-9]+$ ]] ||
  { echo "ROUNDS and N are whole numbers of at least 1, SHEAR_STEPS a whole number" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
sed "s/\"count\": 1024/\"count\": $n/; s/\"steps\": 20000/\"steps\": $steps/" \
  api/examples/lees_edwards_benchmark.json >"$work/scene.json"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "date: $(date -u +%FT%TZ)  N: $n  shear steps: $steps"
for ((r = 1; r <= rounds; r++)); do
  for bin in "$@"; do
    for threads in 1 0; do
      start=$EPOCHREALTIME
      "$bin" run "$work/scene.json" --out "$work/t.h5" --threads "$threads" >"$work/s.json" \
        2>"$work/err" || { cat "$work/err" >&2; exit 1; }
      end=$EPOCHREALTIME
      hash=$(/usr/bin/python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["state_hash"])' "$work/s.json")
      label=$([ "$threads" = 0 ] && echo "left open" || echo 1)
      awk -v r="$r" -v b="$bin" -v l="$label" -v s="$start" -v e="$end" -v h="$hash" \
        'BEGIN { printf "round %d %s threads=%s: %.2f s wall, state_hash %s\n", r, b, l, e - s, h }'
      rm -f "$work"/t.h5*
    done
  done
done

#!/usr/bin/env bash
# The full model on generated packings of N discs, 1 and 2 threads (docs/performance.md,
# "generated packings"). The standard benchmark scene is used with particles.count = N. Each
# N gets its own packing, compressed by the scene's own protocol; nothing is replicated.
# A replicated packing (bench_vs_lammps.sh, the issue's --replicate rows) repeats one
# 1024-disc tile, and it runs faster on one thread than a packing of its size drawn whole.
# Rounds alternate the thread counts; rates are medians of REPEAT runs inside each call.
#   scripts/bench_generated.sh [ROUNDS] [REPEAT] [N ...]     (default 2 3 1024 4096 16384)
# Environment: BUILD_DIR or CORE_THROUGHPUT (a built binary).
set -euo pipefail
cd "$(dirname "$0")/.."
rounds=${1:-2}
repeat=${2:-3}
shift $(($# < 2 ? $# : 2))
sizes=("$@")
((${#sizes[@]})) || sizes=(1024 4096 16384)
bench_bin=${CORE_THROUGHPUT:-}
if [ -z "$bench_bin" ]; then
  build=${BUILD_DIR:-build}
  cmake --build "$build" --target core_throughput -j2 >/dev/null
  bench_bin=$build/bin/core_throughput
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "commit: $(git rev-parse --short HEAD 2>/dev/null || echo unknown)  rounds: $rounds  repeats: $repeat"
for n in "${sizes[@]}"; do
  [[ $n =~ ^[0-9]+$ ]] && ((n >= 64)) || { echo "N must be a disc count of at least 64, not '$n'" >&2; exit 2; }
  scene=$work/generated_$n.json
  sed "s/\"count\": 1024/\"count\": $n/" api/examples/lees_edwards_benchmark.json >"$scene"
  steps=$((5000 * 1024 / n))
  ((steps < 100)) && steps=100
  for ((r = 1; r <= rounds; r++)); do
    declare -A wall=()
    for threads in 1 2; do
      line=$("$bench_bin" --scene "$scene" --model full --steps "$steps" --repeat "$repeat" \
        --threads "$threads" | grep '^shearcell full')
      wall[$threads]=$(echo "$line" | awk '{print $(NF - 1)}')
      echo "round $r: $line"
    done
    echo "    N=$n round $r: 2 threads / 1 thread = x$(awk -v a="${wall[2]}" -v b="${wall[1]}" 'BEGIN {printf "%.2f", a / b}') (wall rate)"
  done
done

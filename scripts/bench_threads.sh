#!/usr/bin/env bash
# 2 threads against 1, full model, on the replicated benchmark packing (core_throughput
# --replicate, replicas numbered along a Z-curve), for one or more builds interleaved:
# every round runs each build with 1 and then 2 threads at each N, so a slow half hour of
# the machine falls on all of them alike. Rates are wall particle-steps/s, medians of
# REPEAT runs inside each call; the summary gives each build's median ratio per N.
#   scripts/bench_threads.sh ROUNDS REPEAT "REPLICATE..." CORE_THROUGHPUT...
#   e.g. scripts/bench_threads.sh 3 3 "1 2 4 8" build/bin/core_throughput /tmp/old/core_throughput
set -euo pipefail
rounds=${1:?usage: bench_threads.sh ROUNDS REPEAT "REPLICATE..." CORE_THROUGHPUT...}
repeat=${2:?repeats}
read -r -a replicas <<<"${3:?replica counts per side, e.g. \"1 4\"}"
shift 3
(($#)) || { echo "give at least one core_throughput binary" >&2; exit 2; }
for b in "$@"; do [ -x "$b" ] || { echo "not an executable: $b" >&2; exit 2; }; done
[[ $rounds =~ ^[1-9][0-9]*$ && $repeat =~ ^[1-9][0-9]*$ ]] ||
  { echo "ROUNDS and REPEAT are whole numbers of at least 1" >&2; exit 2; }
for k in "${replicas[@]}"; do
  [[ $k =~ ^[1-9][0-9]*$ ]] || { echo "a replica count per side is a whole number of at least 1, not '$k'" >&2; exit 2; }
done
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "date: $(date -u +%FT%TZ)  rounds: $rounds  repeats: $repeat"
results=$(mktemp)
trap 'rm -f "$results"' EXIT
for ((r = 1; r <= rounds; r++)); do
  for k in "${replicas[@]}"; do
    n=$((1024 * k * k))
    steps=$((40000 / (k * k)))
    ((steps < 150)) && steps=150
    for b in "$@"; do
      for threads in 1 2; do
        line=$("$b" --model full --replicate "$k" --steps "$steps" --repeat "$repeat" \
          --threads "$threads" | grep '^shearcell full')
        echo "round $r $b: $line"
        echo "$b $n $threads $(echo "$line" | awk '{print $(NF - 1)}')" >>"$results"
      done
    done
  done
done
echo "# build N: 2-thread / 1-thread wall rate, per round, and the median"
/usr/bin/python3 - "$results" <<'PY'
import statistics, sys
rows = [l.split() for l in open(sys.argv[1])]
rates = {}
for build, n, threads, rate in rows:
    rates.setdefault((build, int(n)), {}).setdefault(threads, []).append(float(rate))
for (build, n), r in sorted(rates.items(), key=lambda kv: (kv[0][1], kv[0][0])):
    ratios = [two / one for one, two in zip(r["1"], r["2"])]
    print(f"{build} N={n}: " + " ".join(f"{x:.2f}x" for x in ratios) +
          f"  median {statistics.median(ratios):.2f}x  (1 thread {statistics.median(r['1']):.3g}, 2 threads {statistics.median(r['2']):.3g})")
PY

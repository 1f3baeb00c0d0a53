#!/usr/bin/env bash
# Side-by-side throughput of shearcell and LAMMPS on the standard benchmark scene
# (shared anchors: in.shear2d; ours: api/examples/lees_edwards_benchmark.json), in one
# session, medians of REPEAT runs. Usage: scripts/bench_vs_lammps.sh [REPEAT] [STEPS]
# Needs the Debian package lammps (WITH_LAMMPS=1 ./scripts/install-deps.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
repeat=${1:-3}
steps=${2:-20000}
deck=${LAMMPS_DECK:-../shared/anchors/lammps/in.shear2d}
build=${BUILD_DIR:-build}
command -v lmp >/dev/null || { echo "lmp not found: WITH_LAMMPS=1 ./scripts/install-deps.sh" >&2; exit 2; }
[ -f "$deck" ] || { echo "LAMMPS deck not found at $deck (set LAMMPS_DECK)" >&2; exit 2; }
cmake --build "$build" --target core_throughput -j"$(nproc)" >/dev/null
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cp "$deck" "$work/in.shear2d"

median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }

echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
echo "commit: $(git rev-parse --short HEAD 2>/dev/null || echo unknown)  steps: $steps  repeats: $repeat"
for rep in 1 4; do
  n=$((1024 * rep * rep))
  rates=()
  for ((k = 0; k < repeat; k++)); do
    ts=$( (cd "$work" && lmp -in in.shear2d -var NSTEP "$steps" -var REP "$rep" -log none) |
      awk '/Performance:/ {r=$(NF-1)} END {print r}')
    rates+=("$(awk -v t="$ts" -v n="$n" 'BEGIN {printf "%.4e", t * n}')")
  done
  lammps=$(printf '%s\n' "${rates[@]}" | median)
  ours_full=$("$build/bin/core_throughput" --replicate "$rep" --steps "$steps" --repeat "$repeat" --model full |
    awk '/particle-steps/ {print $(NF-1)}')
  ours_free=$("$build/bin/core_throughput" --replicate "$rep" --steps "$steps" --repeat "$repeat" --model frictionless |
    awk '/particle-steps/ {print $(NF-1)}')
  awk -v n="$n" -v l="$lammps" -v f="$ours_full" -v g="$ours_free" 'BEGIN {
    printf "N=%-6d LAMMPS full %.3e | shearcell full %.3e (x%.2f) | shearcell frictionless %.3e (x%.2f of full)  [particle-steps/s]\n",
      n, l, f, f / l, g, g / f }'
done

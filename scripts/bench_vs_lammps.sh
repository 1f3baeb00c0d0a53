#!/usr/bin/env bash
# The rows of the performance table (issue 13, docs/performance.md), shearcell beside LAMMPS
# where LAMMPS has the model, on the standard benchmark scene (shared anchors: in.shear2d;
# ours: api/examples/lees_edwards_benchmark.json), both codes in one session, runs of the
# two codes interleaved. Rates are particle-steps per second of the shear stage, by wall
# time and by CPU time of the process (LAMMPS: its loop time times its "% CPU use"): on a
# shared machine the CPU rate is the steadier one, and ratios are quoted from it.
#   scripts/bench_vs_lammps.sh [REPEAT] [STEPS]      (STEPS at 1024 discs; fewer for more discs)
# LAMMPS runs the deck's replicated tiles (its `replicate`) and, from 4096 discs, a packing
# the deck compressed whole at N ("lammps-whole"): tiles that repeat one arrangement repeat
# one sequence of branch outcomes, which a core runs faster (1.5-1.7x for LAMMPS at 16384 discs,
# docs/performance.md). Ours always renumbers the replicas along a Z-curve, like a packing
# drawn whole, so the ratios are quoted against lammps-whole.
# Environment: LAMMPS_MAX_REP (default 8: LAMMPS up to 65536 discs), LAMMPS_WHOLE_MAX_REP
# (default 4: a whole packing up to 16384 discs; compressing 65536 takes LAMMPS about 10
# minutes), OURS_MAX_REP (default
# 32: shearcell up to 1,048,576 discs), CSV (default docs/data/performance/latest.csv),
# BUILD_DIR or CORE_THROUGHPUT (a built binary), LAMMPS_DECK. Needs the Debian package lammps (WITH_LAMMPS=1 ./scripts/install-deps.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
repeat=${1:-3}
steps=${2:-20000}
[[ $repeat =~ ^[1-9][0-9]*$ && $steps =~ ^[1-9][0-9]*$ ]] ||
  { echo "REPEAT and STEPS are whole numbers of at least 1, not '$repeat' and '$steps'" >&2; exit 2; }
# the shared anchors sit beside the main checkout (also when this is a git worktree of it)
main_checkout=$(cd "$(git rev-parse --git-common-dir 2>/dev/null || echo .git)/.." && pwd)
deck=${LAMMPS_DECK:-$main_checkout/../shared/anchors/lammps/in.shear2d}
# the deck writes its prepared packing as prep_${seed}.data, seed being its own default
deck_seed=$(awk '$1 == "variable" && $2 == "seed" && $3 == "index" {print $4}' "$deck")
[ -n "$deck_seed" ] || { echo "no 'variable seed index' in $deck" >&2; exit 2; }
build=${BUILD_DIR:-build}
lammps_max_rep=${LAMMPS_MAX_REP:-8}
lammps_whole_max_rep=${LAMMPS_WHOLE_MAX_REP:-4}
ours_max_rep=${OURS_MAX_REP:-32}
csv=${CSV:-docs/data/performance/latest.csv}
command -v lmp >/dev/null || { echo "lmp not found: WITH_LAMMPS=1 ./scripts/install-deps.sh" >&2; exit 2; }
[ -f "$deck" ] || { echo "LAMMPS deck not found at $deck (set LAMMPS_DECK)" >&2; exit 2; }
bench_bin=${CORE_THROUGHPUT:-}  # a core_throughput binary to use instead of building one
if [ -z "$bench_bin" ]; then
  cmake --build "$build" --target core_throughput -j2 >/dev/null
  bench_bin=$build/bin/core_throughput
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cp "$deck" "$work/in.shear2d"
# The deck's timed half (from its `clear` on): run on a packing the deck prepared and kept.
sed -n '/^clear/,$p' "$deck" >"$work/in.timed"
grep -q '^read_data' "$work/in.timed" || { echo "no timed half (clear ... read_data) in $deck" >&2; exit 2; }
mkdir -p "$(dirname "$csv")"
echo "code,model,n,threads,steps,wall_rate,cpu_rate,peak_rss_bytes" >"$csv"

median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
steps_for() { awk -v s="$steps" -v n="$1" 'BEGIN {k = int(s * 1024 / n); print (k < 100 ? 100 : k)}'; }

# lammps_timed DECK ARGS... -> "wall_rate cpu_rate peak_rss" of its last run (the timed
# shear), medians of $repeat runs of `lmp -in DECK ARGS...`
lammps_timed() {
  local deck_file=$1 walls=() cpus=() rss=()
  shift
  for ((k = 0; k < repeat; k++)); do
    (cd "$work" && /usr/bin/time -f "rss_kb %M" lmp -in "$deck_file" "$@" -log none \
      >out.txt 2>time.txt)
    read -r w c < <(awk '/^Loop time of/ {t=$4; s=$9; n=$12} /% CPU use/ {p=$1} END {
        sub("%", "", p); printf "%.4e %.4e\n", s * n / t, s * n / (t * p / 100) }' "$work/out.txt")
    walls+=("$w") cpus+=("$c")
    rss+=("$(awk '/rss_kb/ {print $2 * 1024}' "$work/time.txt")")
  done
  echo "$(printf '%s\n' "${walls[@]}" | median) $(printf '%s\n' "${cpus[@]}" | median) $(printf '%s\n' "${rss[@]}" | median)"
}

# lammps PAIR REP STEPS: the whole deck, its 1024-disc packing replicated REP x REP
lammps() { lammps_timed in.shear2d -var PAIR "$1" -var REP "$2" -var NSTEP "$3"; }

# lammps_whole PAIR N STEPS: the deck's timed half on a packing of N discs it compressed
# whole (prepared once per PAIR and N; the compression is not timed)
lammps_whole() {
  local packing=whole_$1_$2
  if [ ! -f "$work/prep_$packing.data" ]; then
    (cd "$work" && lmp -in in.shear2d -var PAIR "$1" -var N "$2" -var NSTEP 0 -log none \
      >prep.txt 2>&1 && mv "prep_$deck_seed.data" "prep_$packing.data") ||
      { echo "LAMMPS could not prepare $2 discs: $(tail -3 "$work/prep.txt")" >&2; return 1; }
  fi
  lammps_timed in.timed -var PAIR "$1" -var REP 1 -var NSTEP "$3" -var seed "$packing"
}

# ours MODEL REP STEPS THREADS -> "wall_rate cpu_rate peak_rss" (medians inside core_throughput)
ours() {
  /usr/bin/time -f "rss_kb %M" "$bench_bin" --model "$1" --replicate "$2" \
    --steps "$3" --repeat "$repeat" --threads "$4" >"$work/ours.txt" 2>"$work/ours_time.txt"
  awk '/particle-steps/ {for (i = 1; i <= NF; i++) if ($i == "per") c = $(i - 1); w = $(NF - 1)}
       END {printf "%s %s ", w, c}' "$work/ours.txt"
  awk '/rss_kb/ {print $2 * 1024}' "$work/ours_time.txt"
}

row() {  # row CODE MODEL N THREADS STEPS "wall cpu rss"
  read -r w c r <<<"$6"
  echo "$1,$2,$3,$4,$5,$w,$c,$r" >>"$csv"
  printf '%-9s %-17s N=%-8d threads=%d steps=%-6d wall %.3e  cpu %.3e particle-steps/s  peak RSS %6.1f MB (%4.0f B/disc)\n' \
    "$1" "$2" "$3" "$4" "$5" "$w" "$c" "$(awk -v r="$r" 'BEGIN {print r / 1e6}')" "$(awk -v r="$r" -v n="$3" 'BEGIN {print r / n}')"
}

ratio() { awk -v a="$1" -v b="$2" 'BEGIN {printf "%.2f", a / b}'; }
cpu_of() { echo "$1" | awk '{print $2}'; }

echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "commit: $(git rev-parse --short HEAD 2>/dev/null || echo unknown)  steps at 1024 discs: $steps  repeats: $repeat"
echo
echo "## 1 thread, shearcell beside LAMMPS"
for rep in 1 4 8 32; do
  n=$((1024 * rep * rep))
  s=$(steps_for "$n")
  if ((rep <= lammps_max_rep)); then
    lf=$(lammps full "$rep" "$s"); row lammps full "$n" 1 "$s" "$lf"
    ((rep == 1)) && row lammps-whole full "$n" 1 "$s" "$lf"  # one tile is a whole packing
  fi
  if ((rep <= ours_max_rep)); then
    of=$(ours full "$rep" "$s" 1); row shearcell full "$n" 1 "$s" "$of"
    ((rep <= lammps_max_rep)) && echo "    full model: shearcell / LAMMPS pair granular = x$(ratio "$(cpu_of "$of")" "$(cpu_of "$lf")") (CPU rate, LAMMPS on tiles)"
  fi
  if ((rep > 1 && rep <= lammps_whole_max_rep && rep <= ours_max_rep)); then
    lw=$(lammps_whole full "$n" "$s"); row lammps-whole full "$n" 1 "$s" "$lw"
    echo "    full model: shearcell / LAMMPS pair granular = x$(ratio "$(cpu_of "$of")" "$(cpu_of "$lw")") (CPU rate, LAMMPS on a whole packing)"
  fi
  if ((rep <= 4 && rep <= lammps_max_rep && rep <= ours_max_rep)); then
    lh=$(lammps hertz "$rep" "$s"); row lammps hertz_tangential "$n" 1 "$s" "$lh"
    ((rep == 1)) && row lammps-whole hertz_tangential "$n" 1 "$s" "$lh"
    oh=$(ours hertz_tangential "$rep" "$s" 1); row shearcell hertz_tangential "$n" 1 "$s" "$oh"
    echo "    Hertz + tangential: shearcell / LAMMPS gran/hertz/history = x$(ratio "$(cpu_of "$oh")" "$(cpu_of "$lh")") (CPU rate, LAMMPS on tiles)"
    if ((rep > 1 && rep <= lammps_whole_max_rep)); then
      lhw=$(lammps_whole hertz "$n" "$s"); row lammps-whole hertz_tangential "$n" 1 "$s" "$lhw"
      echo "    Hertz + tangential: shearcell / LAMMPS gran/hertz/history = x$(ratio "$(cpu_of "$oh")" "$(cpu_of "$lhw")") (CPU rate, LAMMPS on a whole packing)"
    fi
    oz=$(ours frictionless "$rep" "$s" 1); row shearcell frictionless "$n" 1 "$s" "$oz"
    echo "    frictionless / full (shearcell) = x$(ratio "$(cpu_of "$oz")" "$(cpu_of "$of")") (CPU rate)"
  fi
done
echo
echo "## 2 threads vs 1 (shearcell, full model; wall rate: threads pay in wall time only)"
for rep in 1 4; do
  n=$((1024 * rep * rep))
  s=$(steps_for "$n")
  o1=$(ours full "$rep" "$s" 1); row shearcell full "$n" 1 "$s" "$o1"
  o2=$(ours full "$rep" "$s" 2); row shearcell full "$n" 2 "$s" "$o2"
  echo "    2 threads / 1 thread = x$(ratio "$(echo "$o2" | awk '{print $1}')" "$(echo "$o1" | awk '{print $1}')") (wall rate)"
done
echo
echo "rows written to $csv (plot: /usr/bin/python3 scripts/plot_performance.py $csv)"

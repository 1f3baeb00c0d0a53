#!/usr/bin/env bash
# The state hash (and digests of the summary's observables, run info and analysis) of the
# fixed scenes in scripts/state_hash_scenes/, each run to its end, some with 1 and 2
# threads. Two builds that print the same lines run the same physics to the bit: the check
# that a refactoring changed no behaviour (issue 12). Usage:
#   scripts/state_hashes.sh PATH/TO/shearcell > hashes.txt    # then diff two such files
set -euo pipefail
bin=${1:?usage: state_hashes.sh PATH/TO/shearcell}
scenes="$(cd "$(dirname "$0")" && pwd)/state_hash_scenes"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
run() {  # run SCENE THREADS
  "$bin" run "$scenes/$1.json" --out "$tmp/t.h5" --threads "$2" >"$tmp/s.json" 2>"$tmp/err" || true
  /usr/bin/python3 - "$1" "$2" "$tmp/s.json" <<'PY'
import hashlib, json, sys
name, threads, path = sys.argv[1:4]
s = json.load(open(path))
digest = lambda v: hashlib.md5(json.dumps(v, sort_keys=True).encode()).hexdigest()[:12]
print(f"{name:28s} threads={threads} {s['status']:9s} steps={s['steps']:<7d} "
      f"hash={s['state_hash']} observables={digest(s['observables'])} "
      f"info={digest(s['info'])} analysis={digest(s.get('analysis'))}")
PY
  rm -f "$tmp"/t.h5*
}
run binary_impact 1
run small 1
run small 2
run restart_small 1
run le_readings_relax 1
run periodic_pressure 1
run walls_small 1
run walls_small 2
run walls_linear_readings 1
run le_fixed_small 1
run le_fixed_small 2
run quick_shear_short 1
run lees_edwards_benchmark_short 1
run lees_edwards_benchmark_short 2

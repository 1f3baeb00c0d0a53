#!/usr/bin/env bash
# The long cases of the extremes suite (issue 11), too slow for the test command. Each runs
# the real command line and asserts on its summary: the run either ends with finite numbers
# or fails early with a diagnostic naming the cause; never a NaN in the output.
#
#   tests/extremes/run_long.sh [BUILD_DIR] [CASE...]     (default: build, every case)
#
# Cases and their cost on the project machine (2-core EPYC, one core each):
#   stiff_springs     400 discs between walls, k_t = 4e4, k_r = 1e4, default dt_fraction:
#                     the compression must settle (it ran 2e6 steps and failed before)
#   gas_1e7           1e7 steps of an undamped frictionless gas: energy drift < 1e-3
#   low_inertia       I = 1e-5 shear of a 64-disc packing (strain 0.005)
#   low_pressure      sigma_conf = 1e-6 through compression and shear
#   paper_walls       api/examples/paper_walls.json at the default max_overlap (long)
#   le_benchmark      api/examples/lees_edwards_benchmark.json at the default max_overlap
set -euo pipefail
BUILD_DIR=${1:-build}
shift || true
CLI="$BUILD_DIR/bin/shearcell"
PY=/usr/bin/python3
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
[ -x "$CLI" ] || { echo "no $CLI: build first" >&2; exit 2; }

# check SUMMARY EXPECT: EXPECT is "ok" (succeeded, no NaN) or "fail:<words in the message>"
check() {
  "$PY" - "$1" "$2" <<'PYEOF'
import json, math, sys
text = open(sys.argv[1]).read()
if "NaN" in text or "Infinity" in text:
    sys.exit("non-finite number in the summary")
summary = json.loads(text)
expect = sys.argv[2]
status = summary["status"]
if expect == "ok":
    if status != "succeeded":
        sys.exit("expected success, got %s: %s" % (status, summary.get("failure")))
else:
    words = expect.split(":", 1)[1]
    failure = summary.get("failure") or {}
    if status != "failed" or words not in failure.get("message", "") + failure.get("hint", ""):
        sys.exit("expected a failure naming '%s', got %s %s" % (words, status, failure))
d = summary["diagnostics"]
print("  steps %d, %s mode %.1f steps/period, energy residual %.2e, overlap max %.3f mean %.4f, "
      "sliding %.3f, warnings %s" % (summary["steps"], d["period_mode"], d["steps_per_period"],
      d["energy_balance"]["relative_residual"], d["max_overlap"], d["mean_overlap"],
      d["sliding_fraction"], [w["code"] for w in summary["warnings"]]))
PYEOF
}

run_case() {  # NAME SCENE EXPECT [extra check]
  local name=$1 scene=$2 expect=$3
  echo "== $name"
  local start=$SECONDS
  nice -n 10 "$CLI" run "$scene" --out "$WORK/$name.h5" > "$WORK/$name.json" 2> "$WORK/$name.log" || true
  check "$WORK/$name.json" "$expect"
  echo "  $((SECONDS - start)) s"
}

scene_stiff_springs() {
  cat > "$WORK/stiff_springs.json" <<'JSON'
{"name": "stiff-springs", "seed": 3,
 "particles": {"count": 400, "radius": {"distribution": "uniform_mass", "min": 0.25, "max": 1.0}},
 "contact": {"normal": {"stiffness": 1.0e4, "damping": 50.0},
             "tangential": {"stiffness": 4.0e4, "damping": 25.0, "mu_static": 0.4},
             "rolling": {"stiffness": 1.0e4, "damping": 50.0, "mu_static": 0.1}},
 "boundary": {"type": "walls", "confining_pressure": 1.0},
 "protocol": [{"stage": "compress", "until": {"kinetic_energy_per_disc": 1.0e-7},
               "max_steps": 2000000}]}
JSON
  run_case stiff_springs "$WORK/stiff_springs.json" ok
}

scene_gas_1e7() {
  "$PY" - "$WORK/gas.json" <<'PYEOF'
import json, math, sys
discs = [{"position": [1.5 + 3.0 * (k % 4), 1.5 + 3.0 * (k // 4)], "radius": 0.5,
          "velocity": [math.cos(1.7 * k), math.sin(2.3 * k)]} for k in range(16)]
json.dump({"name": "gas", "particles": {"discs": discs},
           "contact": {"normal": {"stiffness": 1.0e4}},
           "boundary": {"type": "periodic", "box": [12, 12]},
           "protocol": [{"stage": "run", "steps": 10000000}],
           "output": {"observables_every": {"steps": 1000000}}}, open(sys.argv[1], "w"))
PYEOF
  run_case gas_1e7 "$WORK/gas.json" ok
  "$PY" -c "import json,sys; r=json.load(open('$WORK/gas_1e7.json'))['diagnostics']['energy_balance']['relative_residual']; sys.exit(0 if abs(r) < 1e-3 else 'energy drift %g' % r)"
}

scene_shear_variant() {  # NAME INERTIAL PRESSURE STRAIN
  cat > "$WORK/$1.json" <<JSON
{"name": "$1", "seed": 5,
 "particles": {"count": 64, "radius": {"distribution": "uniform_mass", "min": 0.25, "max": 1.0}},
 "contact": {"normal": {"stiffness": 1.0e4, "damping": 50.0},
             "tangential": {"stiffness": 8.0e3, "damping": 25.0, "mu_static": 0.4},
             "rolling": {"stiffness": 2.0e3, "damping": 10.0, "mu_static": 0.1},
             "rotation_threshold": {"mu_c": 0.5}},
 "boundary": {"type": "lees_edwards", "confining_pressure": $3},
 "protocol": [{"stage": "compress", "until": {"kinetic_energy_per_disc": 1.0e-8},
               "max_steps": 5000000,
               "contact": {"tangential": null, "rolling": null, "rotation_threshold": null}},
              {"stage": "shear", "inertial_number": $2, "strain": $4}],
 "output": {"observables_every": {"strain": 0.001}}}
JSON
  run_case "$1" "$WORK/$1.json" ok
}

CASES=("$@")
[ ${#CASES[@]} -gt 0 ] || CASES=(stiff_springs gas_1e7 low_inertia low_pressure le_benchmark paper_walls)
for c in "${CASES[@]}"; do
  case $c in
    stiff_springs) scene_stiff_springs ;;
    gas_1e7) scene_gas_1e7 ;;
    low_inertia) scene_shear_variant low_inertia 1.0e-5 1.0 0.005 ;;
    low_pressure) scene_shear_variant low_pressure 1.0e-3 1.0e-6 0.05 ;;
    le_benchmark) run_case le_benchmark "$ROOT/api/examples/lees_edwards_benchmark.json" ok ;;
    paper_walls) run_case paper_walls "$ROOT/api/examples/paper_walls.json" ok ;;
    *) echo "unknown case $c" >&2; exit 2 ;;
  esac
done
echo "all long extremes cases passed"

#!/usr/bin/env bash
# False-alarm and detection rates of the critical-state detector (core/analysis/README.md,
# "Critical state"): first on long synthetic series (bench/critical_state_false_alarms),
# then on real ones: api/examples/quick_shear.json (256 discs) sheared to STRAIN without
# stopping at the critical state, for each mu_c in MUC, its shear records tested whole and
# window by window from strain FROM on.
#
#   BUILD_DIR=build TRIALS=500 STRAIN=2 MUC="0.5 0" FROM=0.5 KEEP=dir scripts/critical_state_rates.sh
#
# KEEP: a folder to keep the records of each run in (records-muc<mu_c>.txt), for
# `critical_state_false_alarms --records FILE` later.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build}
TRIALS=${TRIALS:-500}
STRAIN=${STRAIN:-2}
MUC=${MUC:-"0.5 0"}
FROM=${FROM:-0.5}
PY=/usr/bin/python3
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT

echo "== synthetic series ($(git rev-parse --short HEAD 2>/dev/null || echo '?'))"
"$BUILD_DIR/bin/critical_state_false_alarms" --trials "$TRIALS"

for muc in $MUC; do
  echo
  echo "== quick_shear.json, mu_c = $muc, sheared to strain $STRAIN (no until)"
  $PY - "$muc" "$STRAIN" > "$WORK/scene.json" <<'PY'
import json, sys
scene = json.load(open("api/examples/quick_shear.json"))
shear = scene["protocol"][1]
shear.pop("until", None)  # the whole strain: the series is what is measured
shear["strain"] = float(sys.argv[2])
scene["contact"]["rotation_threshold"]["mu_c"] = float(sys.argv[1])
scene["output"]["frames_every"] = {"strain": 1.0}
print(json.dumps(scene))
PY
  start=$(date +%s)
  nice -n 10 "$BUILD_DIR/bin/shearcell" run "$WORK/scene.json" --out "$WORK/run.h5" > "$WORK/summary.json"
  echo "(run: $(( $(date +%s) - start )) s wall)"
  PYTHONPATH=client/python $PY - "$WORK/run.h5" > "$WORK/records.txt" <<'PY'
import sys
from shearcell.trajectory import Trajectory
with Trajectory(sys.argv[1]) as t:
    stage = t.observable("stage_index").value
    cols = [t.observable(n).value for n in ("strain", "void_ratio", "p", "q_over_p")]
    for k in range(len(stage)):
        if stage[k] == 1:  # the shear stage
            print(" ".join(repr(float(c[k])) for c in cols))
PY
  "$BUILD_DIR/bin/critical_state_false_alarms" --records "$WORK/records.txt" --from "$FROM"
  if [ -n "${KEEP:-}" ]; then mkdir -p "$KEEP" && cp "$WORK/records.txt" "$KEEP/records-muc$muc.txt"; fi
done

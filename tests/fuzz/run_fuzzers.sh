#!/usr/bin/env bash
# Builds the libFuzzer targets with ASan+UBSan (clang, in build-fuzz/) and runs each for
# SECONDS (default 600) on the seed corpus (make_seeds.py) plus the kept findings.
# Findings land in build-fuzz/findings/<target>/; fix them and copy each input to
# tests/fuzz/regressions/<target>/ (fuzz_regression_test replays them in the normal build).
#   usage: tests/fuzz/run_fuzzers.sh [SECONDS]    env: FUZZ_BUILD_DIR, FUZZ_PARALLEL=1
set -euo pipefail
cd "$(dirname "$0")/../.."
seconds=${1:-600}
build=${FUZZ_BUILD_DIR:-build-fuzz}
targets=(scene_codec http_request)

CC=clang CXX=clang++ cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DSHEARCELL_FUZZ=ON -DSHEARCELL_SANITIZE=address,undefined \
  -DCMAKE_CXX_FLAGS="-fno-sanitize-recover=undefined" >/dev/null
cmake --build "$build" -j2 --target "${targets[@]/#/fuzz_}"

/usr/bin/python3 tests/fuzz/make_seeds.py . "$build/corpus"
run() {
  local t=$1
  mkdir -p "$build/corpus/$t" "$build/findings/$t"
  cp -n tests/fuzz/regressions/"$t"/* "$build/corpus/$t"/ 2>/dev/null || true
  # The corpus is the first directory (new inputs go there); max_len fits a scene request.
  local rc=0
  # The HTTP target's job store lives in TMPDIR: in memory, job creation's fsyncs are cheap
  # (5x the executions per second of /tmp on disk).
  [[ -d /dev/shm ]] && export TMPDIR=/dev/shm
  "$build/bin/fuzz_$t" "$build/corpus/$t" -max_total_time="$seconds" -max_len=16384 \
    -timeout=20 -print_final_stats=1 -artifact_prefix="$build/findings/$t/" \
    >"$build/findings/$t.log" 2>&1 || rc=$?
  echo "fuzz_$t: exit $rc; $(grep -E '^(stat::number_of_executed_units|stat::peak_rss)' \
    "$build/findings/$t.log" | tr '\n' ' ')$(ls "$build/findings/$t" | wc -l) findings"
  return $rc
}
status=0
if [[ ${FUZZ_PARALLEL:-0} == 1 ]]; then
  pids=()
  for t in "${targets[@]}"; do run "$t" & pids+=($!); done
  for p in "${pids[@]}"; do wait "$p" || status=1; done
else
  for t in "${targets[@]}"; do run "$t" || status=1; done
fi
exit $status

#!/usr/bin/env bash
# CI's sanitizer builds (issue 14): the core, JSON, analysis and I/O suites under
# ASan+UBSan (build-asan/, without the server), and the server suite under TSan
# (build-tsan/). Any report fails the run: UBSan halts on the first error, ASan and TSan
# exit non-zero. Suppressions, each with its reason: tests/sanitizers/*.supp.
# BUILD_ROOT (default .) holds the two build dirs; prints each step's wall seconds and
# CPU seconds (user + system of its processes): on a shared machine the wall time is the
# scheduler's, the CPU time over the cores is what a machine of its own would take.
set -euo pipefail
cd "$(dirname "$0")/.."
root=${BUILD_ROOT:-.}
jobs=$(nproc)
supp=$PWD/tests/sanitizers
cpu_file=$(mktemp)
trap 'rm -f "$cpu_file"' EXIT
children_cpu_s() {  # the CPU seconds of this shell's finished children, from `times`
  awk 'NR == 2 { s = 0; for (i = 1; i <= NF; ++i) { split($i, a, "m"); sub(/s$/, "", a[2]);
       s += a[1] * 60 + a[2] } printf "%.0f", s }' "$cpu_file"
}
step() {  # step NAME COMMAND...: runs and times one step
  local name=$1 t0=$SECONDS c0
  shift
  times >"$cpu_file"  # a builtin in this shell: a subshell would count none of them
  c0=$(children_cpu_s)
  "$@"
  times >"$cpu_file"
  echo "sanitizers: $name took $((SECONDS - t0)) s, $(($(children_cpu_s) - c0)) CPU s"
}
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=0"
export LSAN_OPTIONS="suppressions=$supp/lsan.supp:print_suppressions=0"
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$supp/tsan.supp"

asan=$root/build-asan
step "ASan+UBSan configure+build" bash -c "cmake -S . -B '$asan' -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DSHEARCELL_SANITIZE=address,undefined -DSHEARCELL_WITH_SERVER=OFF \
  -DSHEARCELL_WERROR='${SHEARCELL_WERROR:-OFF}' >/dev/null && \
  cmake --build '$asan' -j$jobs --target core_tests json_tests io_tests analysis_tests run_tests \
  shearcell io_frame_writer_helper"
# Not the install test: it checks packaging (the Release build runs it), and its consumer
# project would need the sanitizer flags to link the instrumented library.
step "ASan+UBSan tests" ctest --test-dir "$asan" --output-on-failure -j"$jobs" --timeout 900 \
  -E install_and_find_package

tsan=$root/build-tsan
step "TSan configure+build" bash -c "cmake -S . -B '$tsan' -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DSHEARCELL_SANITIZE=thread -DSHEARCELL_WERROR='${SHEARCELL_WERROR:-OFF}' >/dev/null && \
  cmake --build '$tsan' -j$jobs --target server_tests"
step "TSan server tests" ctest --test-dir "$tsan" --output-on-failure -j"$jobs" --timeout 900 \
  -L server -E 'end_to_end|openapi|crash_consistency'

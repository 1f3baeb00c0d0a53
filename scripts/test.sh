#!/usr/bin/env bash
# Builds everything and runs every test: the README's test command and what CI runs.
# BUILD_DIR (default build) and SHEARCELL_WERROR=1 (warnings as errors) may be set.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
build=${BUILD_DIR:-build}
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DSHEARCELL_WERROR="${SHEARCELL_WERROR:-OFF}"
cmake --build "$build" -j"$(nproc)"
ctest --test-dir "$build" --output-on-failure -j"$(nproc)" --timeout 600

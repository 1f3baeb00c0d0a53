#!/usr/bin/env bash
# Runs Debian's clang-tidy with the root .clang-tidy over the core and server sources of a
# build's compile_commands.json, prints each finding once and fails on any.
# Usage: scripts/clang_tidy.sh [BUILD_DIR [DIR...]]   defaults: build, core server
# JOBS (default: the number of cores) files are checked at a time.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
shift || true
dirs=("$@")
[ ${#dirs[@]} -eq 0 ] && dirs=(core server)
db="$build/compile_commands.json"
[ -f "$db" ] || { echo "clang_tidy: no $db; configure the build first" >&2; exit 2; }
command -v clang-tidy >/dev/null || { echo "clang_tidy: clang-tidy missing (scripts/install-deps.sh)" >&2; exit 2; }

root=$(pwd)
mapfile -t files < <(/usr/bin/python3 - "$db" "$root" "${dirs[@]}" <<'PY'
import json, os, sys
db, root, dirs = sys.argv[1], sys.argv[2], sys.argv[3:]
prefixes = [os.path.join(root, d) + os.sep for d in dirs]
seen = set()
for entry in json.load(open(db)):
    path = os.path.normpath(os.path.join(entry["directory"], entry["file"]))
    if any(path.startswith(p) for p in prefixes) and path not in seen:
        seen.add(path)
        print(path)
PY
)
echo "clang_tidy: $(clang-tidy --version | grep -o 'version [0-9.]*'), ${#files[@]} files under ${dirs[*]}"
log=$(mktemp)
trap 'rm -f "$log"' EXIT
start=$(date +%s)
# Each file's output is collected whole (one clang-tidy per file), then findings are
# de-duplicated: a header's finding appears once per file that includes it.
printf '%s\n' "${files[@]}" |
  xargs -P "${JOBS:-$(nproc)}" -I{} sh -c 'out=$(clang-tidy -p "$1" --quiet "$2" 2>&1); printf "%s\n" "$out"' _ "$build" {} \
    >"$log" || true
findings=$(grep -E '^/[^ ]+:[0-9]+:[0-9]+: (warning|error): ' "$log" | sed "s|^$root/||" | sort -u || true)
count=0
[ -n "$findings" ] && count=$(printf '%s\n' "$findings" | wc -l)
echo "clang_tidy: $count finding(s) in $(( $(date +%s) - start )) s"
if [ "$count" -gt 0 ]; then
  printf '%s\n' "$findings"
  for d in "${dirs[@]}"; do
    echo "clang_tidy: $d: $(printf '%s\n' "$findings" | grep -c "^$d/" || true)"
  done
  exit 1
fi

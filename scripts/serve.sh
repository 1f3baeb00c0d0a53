#!/usr/bin/env bash
# The README's main command: installs what is missing, builds, and runs shearcelld in the
# foreground on its defaults (127.0.0.1:8080, ./data). Extra arguments go to the daemon,
# e.g. ./scripts/serve.sh --workers 2 --port 9000. Ctrl-C (SIGINT) or SIGTERM stops it;
# running jobs are checkpointed and resume on the next start.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
cmake -S . -B build
cmake --build build -j"$(nproc)"
port=8080
args=("$@")
for ((i = 0; i < ${#args[@]}; i++)); do
  case "${args[$i]}" in
    --port) port=${args[$((i + 1))]:-8080} ;;
    --port=*) port=${args[$i]#--port=} ;;
  esac
done
url=http://127.0.0.1:$port
cat <<MSG

shearcelld on $url (data in ./data). In another terminal:

  # submit the example scene (256 discs, ~10 s; prints the job, with its id)
  curl --json @api/examples/quick_shear.json $url/v1/jobs

  # or the paper's scene (1024 discs between rough walls, mu_c = 0.5, strain 1, ~2 min)
  curl --json @api/examples/paper_walls.json $url/v1/jobs

  # follow it live (one JSON event per line) until it ends
  curl -N $url/v1/jobs/<id>/events

  # its state and progress, the analysis, the trajectory
  curl $url/v1/jobs/<id>
  curl $url/v1/jobs/<id>/analysis
  curl -o trajectory.h5 $url/v1/jobs/<id>/trajectory

The API is api/openapi.yaml; docs/service.md explains it.
MSG
exec build/bin/shearcelld "$@"

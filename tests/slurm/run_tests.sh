#!/usr/bin/env bash
# The Slurm suite: starts the single-node cluster (start_cluster.sh), runs the client's job,
# sweep and resume tests against shearcelld --executor slurm, then the Slurm-only tests
# (test_slurm_executor.py), and stops the cluster. Exit 77 (ctest: skipped, with the reason
# printed) when Slurm is not installed or this is not root; CI runs as root with
# scripts/install-deps.sh, so there it runs.
# usage: run_tests.sh path/to/shearcelld
set -uo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
REPO=$(cd "$HERE/../.." && pwd)
export SHEARCELL_DAEMON=${1:?usage: run_tests.sh path/to/shearcelld}
export CLUSTER_DIR=${CLUSTER_DIR:-/tmp/shearcell-slurm-test-$$}
out=$("$HERE/start_cluster.sh")
rc=$?
if [ $rc -eq 77 ]; then
  echo "SKIPPED: the Slurm tests need slurm-wlm and munge (scripts/install-deps.sh) and root"
  exit 77
fi
if [ $rc -ne 0 ]; then
  echo "FAILED: the test cluster did not start"
  "$HERE/stop_cluster.sh"
  exit 1
fi
eval "$out"
trap '"$HERE/stop_cluster.sh"' EXIT
trap 'exit 1' INT TERM  # (ctest's timeout) the EXIT trap still stops the cluster
export SHEARCELL_EXECUTOR=slurm
status=0
/usr/bin/python3 -m pytest -q -p no:cacheprovider "$REPO/tests/client/test_jobs.py" \
  "$REPO/tests/client/test_resume.py" || status=1
/usr/bin/python3 -m pytest -q -p no:cacheprovider "$HERE" || status=1
exit $status

#!/usr/bin/env bash
# Starts the single-node test cluster (tests/slurm/start_cluster.sh), measures the Slurm
# executor against the local one (bench/slurm_overhead.py), stops the cluster.
# usage: bench/slurm_overhead.sh [build/bin] [runs]   (root; docs/cluster.md quotes it)
set -euo pipefail
cd "$(dirname "$0")/.."
export CLUSTER_DIR=${CLUSTER_DIR:-/tmp/shearcell-slurm-bench}
eval "$(tests/slurm/start_cluster.sh)"
trap 'tests/slurm/stop_cluster.sh' EXIT
/usr/bin/python3 bench/slurm_overhead.py "${1:-build/bin}" "${2:-5}"

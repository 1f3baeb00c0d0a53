#!/usr/bin/env bash
# Stops what start_cluster.sh started (by the pid files in CLUSTER_DIR) and removes the
# cluster's state, so the next start is fresh.
set -uo pipefail
CLUSTER_DIR=${CLUSTER_DIR:-/tmp/shearcell-slurm}
[ -d "$CLUSTER_DIR" ] || exit 0
stop_pid_file() {
  local f=$1
  [ -f "$f" ] || return 0
  local pid
  pid=$(cat "$f")
  kill "$pid" 2>/dev/null || return 0
  for _ in $(seq 1 50); do
    kill -0 "$pid" 2>/dev/null || return 0
    sleep 0.1
  done
  kill -9 "$pid" 2>/dev/null || true
}
# Jobs first: their slurmstepd processes outlive slurmd.
if [ -f "$CLUSTER_DIR/slurm.conf" ]; then
  SLURM_CONF="$CLUSTER_DIR/slurm.conf" timeout 10 scancel --me 2>/dev/null || true
  for _ in $(seq 1 50); do
    SLURM_CONF="$CLUSTER_DIR/slurm.conf" timeout 5 squeue --me -h -t R,CG,PD 2>/dev/null | grep -q . || break
    sleep 0.2
  done
fi
for f in "$CLUSTER_DIR"/slurmd-*.pid; do stop_pid_file "$f"; done
stop_pid_file "$CLUSTER_DIR/slurmctld.pid"
stop_pid_file "$CLUSTER_DIR/munge/munged.pid"
rm -rf "$CLUSTER_DIR"

#!/usr/bin/env bash
# Starts a private single-node Slurm cluster on this machine: munged, slurmctld and slurmd
# on localhost, with a generated munge key and slurm.conf in CLUSTER_DIR (default
# /tmp/shearcell-slurm). Nothing outside CLUSTER_DIR is written: the daemons use their own
# socket, spool, state and log files there, so a system Slurm or munge is not disturbed.
# Waits until `sinfo` shows the node idle. Needs root (slurmd runs jobs as their users).
# Prints `export SLURM_CONF=...` on success; exits 77 ("skip") when Slurm is not installed
# and 1 when it is installed but does not come up.
#
# The configuration choices (docs/cluster.md says why):
#   ProctrackType=proctrack/linuxproc, TaskPlugin=task/none: no cgroups, which a container
#     or CI machine may not delegate;
#   SelectType=select/cons_tres with CR_CPU: jobs are packed by CPU; the node claims
#     SLURM_TEST_CPUS (default 4) CPUs whatever the machine has (SlurmdParameters=
#     config_overrides), so the tests' tiny jobs run side by side on a 2-core machine;
#   AccountingStorageType=accounting_storage/none: sacct needs slurmdbd (and a MySQL);
#     shearcelld reads squeue/scontrol and the job directory's exit record instead;
#   KillWait=3: scancel and the time limit send SIGTERM, then SIGKILL 3 s later (the job
#     checkpoints in between);
#   MinJobAge=300: scontrol keeps a finished job for 5 minutes.
set -euo pipefail
CLUSTER_DIR=${CLUSTER_DIR:-/tmp/shearcell-slurm}
NODE=${SLURM_NODE_NAME:-scnode}

for exe in munged slurmctld slurmd sinfo sbatch; do
  if ! command -v "$exe" >/dev/null 2>&1; then
    echo "start_cluster: $exe not found: install slurm-wlm and munge (scripts/install-deps.sh)" >&2
    exit 77
  fi
done
if [ "$(id -u)" -ne 0 ]; then
  echo "start_cluster: must run as root (slurmd starts jobs as their users)" >&2
  exit 77
fi

if [ -f "$CLUSTER_DIR/slurm.conf" ] && SLURM_CONF="$CLUSTER_DIR/slurm.conf" \
   sinfo -h -n "$NODE" -o '%t' 2>/dev/null | grep -Eqx 'idle|mix|alloc'; then
  echo "export SLURM_CONF=$CLUSTER_DIR/slurm.conf"
  exit 0  # already up (started earlier with the same CLUSTER_DIR), maybe running jobs
fi

mkdir -p "$CLUSTER_DIR"/{munge,state,spool,log}
chmod 700 "$CLUSTER_DIR/munge"
if [ ! -f "$CLUSTER_DIR/munge/munge.key" ]; then
  dd if=/dev/urandom of="$CLUSTER_DIR/munge/munge.key" bs=1024 count=1 status=none
  chmod 400 "$CLUSTER_DIR/munge/munge.key"
fi
MUNGE_SOCKET="$CLUSTER_DIR/munge/munge.socket"
if ! [ -S "$MUNGE_SOCKET" ] || ! munge -n -S "$MUNGE_SOCKET" >/dev/null 2>&1; then
  munged --force --key-file="$CLUSTER_DIR/munge/munge.key" --socket="$MUNGE_SOCKET" \
    --pid-file="$CLUSTER_DIR/munge/munged.pid" --log-file="$CLUSTER_DIR/log/munged.log" \
    --seed-file="$CLUSTER_DIR/munge/munged.seed"
fi

# Free ports unless given: several clusters (other checkouts' test runs) may be up at once.
read -r free1 free2 < <(/usr/bin/python3 -c '
import socket
s = [socket.socket() for _ in range(2)]
for x in s: x.bind(("127.0.0.1", 0))
print(*(x.getsockname()[1] for x in s))')
CTLD_PORT=${SLURMCTLD_PORT:-$free1}
SLURMD_PORT=${SLURMD_PORT:-$free2}
cpus=${SLURM_TEST_CPUS:-4}
mem=$(awk '/MemTotal/ {print int($2 / 1024 / 2)}' /proc/meminfo)
cat > "$CLUSTER_DIR/slurm.conf" <<CONF
ClusterName=shearcell-test
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$CTLD_PORT
SlurmdPort=$SLURMD_PORT
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$MUNGE_SOCKET
StateSaveLocation=$CLUSTER_DIR/state
SlurmdSpoolDir=$CLUSTER_DIR/spool/%n
SlurmctldPidFile=$CLUSTER_DIR/slurmctld.pid
SlurmdPidFile=$CLUSTER_DIR/slurmd-%n.pid
SlurmctldLogFile=$CLUSTER_DIR/log/slurmctld.log
SlurmdLogFile=$CLUSTER_DIR/log/slurmd-%n.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
ReturnToService=2
KillWait=3
MinJobAge=300
InactiveLimit=0
Waittime=0
SlurmdTimeout=30
MaxArraySize=10001
SlurmdParameters=config_overrides
NodeName=$NODE NodeHostname=$(hostname) NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=$NODE Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$CLUSTER_DIR/slurm.conf"

if ! scontrol ping 2>/dev/null | grep -q UP; then
  slurmctld -f "$SLURM_CONF"
fi
if ! [ -f "$CLUSTER_DIR/slurmd-$NODE.pid" ] || ! kill -0 "$(cat "$CLUSTER_DIR/slurmd-$NODE.pid")" 2>/dev/null; then
  slurmd -f "$SLURM_CONF" -N "$NODE"
fi

for _ in $(seq 1 60); do
  state=$(sinfo -h -n "$NODE" -o '%t' 2>/dev/null || true)
  if [ "$state" = idle ]; then
    echo "export SLURM_CONF=$SLURM_CONF"
    exit 0
  fi
  # A node that registered DOWN (an earlier unclean stop) is returned to service.
  case "$state" in down*|drain*) scontrol update nodename="$NODE" state=resume 2>/dev/null || true ;; esac
  sleep 0.5
done
echo "start_cluster: node $NODE is not idle after 30 s (state '${state:-none}'); logs in $CLUSTER_DIR/log" >&2
tail -n 20 "$CLUSTER_DIR"/log/*.log >&2 || true
exit 1

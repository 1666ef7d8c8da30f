#!/usr/bin/env bash
# A private single-node Slurm cluster on this machine, for testing the
# workflow's Slurm profile (workflow/profiles/slurm, docs/workflow.md "On a
# cluster"; tests/workflow/test_workflow_slurm.py) against the real
# scheduler rather than a stand-in sbatch.
#
#   scripts/slurm_local.sh start DIR   # install (Debian's slurmctld, slurmd, munge), configure, start
#   scripts/slurm_local.sh stop DIR    # cancel its jobs, stop its daemons, remove DIR
#
# start writes into DIR (which must not exist or be empty): a fresh munge key
# and munged on its own socket; slurm.conf for one node (this machine, its
# CPUs and memory as `slurmd -C` reports them) with proctrack/linuxproc,
# task/none, select/cons_tres with CR_CPU (jobs share the node by CPU), no
# accounting (accounting_storage/none: job states come from squeue/scontrol,
# never sacct), free TCP ports on 127.0.0.1; then slurmctld and slurmd as
# root, and waits until the node is idle. DIR/env has the one line
# `export SLURM_CONF=DIR/slurm.conf` the clients (sbatch, squeue, scontrol)
# need. The daemons' logs are DIR/*.log.
#
# Needs root (the daemons run as root; the packages are installed with
# scripts/install_deps.sh). Exit status 77 when this machine cannot run it
# (not root, or the packages cannot be installed), with the reason on stderr:
# the test is then skipped with that message.
# stop ends only the daemons whose pid files are in DIR.
set -euo pipefail
cd "$(dirname "$0")/.."
SLURM_PACKAGES=(slurmctld slurmd slurm-client munge)
CANNOT_RUN=77
READY_TIMEOUT_S=30

usage() { echo "usage: $0 start|stop DIR" >&2; exit 2; }
[ $# -eq 2 ] || usage
action=$1
dir=$2

free_port() {
  /usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}

wait_for() {  # wait_for SECONDS WHAT CMD...: runs CMD until it succeeds
  local limit=$1 what=$2
  shift 2
  for _ in $(seq $((limit * 4))); do
    if "$@" > /dev/null 2>&1; then return 0; fi
    sleep 0.25
  done
  echo "slurm_local: $what not ready after $limit s; logs in $dir" >&2
  return 1
}

start() {
  if [ "$(id -u)" -ne 0 ]; then
    echo "slurm_local: needs root (slurmctld and slurmd run as root); this is uid $(id -u)" >&2
    exit $CANNOT_RUN
  fi
  if ! scripts/install_deps.sh "${SLURM_PACKAGES[@]}" >&2; then
    echo "slurm_local: cannot install ${SLURM_PACKAGES[*]} with apt-get" >&2
    exit $CANNOT_RUN
  fi
  if [ -e "$dir" ] && [ -n "$(ls -A "$dir")" ]; then
    echo "slurm_local: $dir exists and is not empty" >&2
    exit 2
  fi
  mkdir -p "$dir"/state "$dir"/spool
  chmod 755 "$dir"  # munged: its socket's folder must be searchable by all
  dir=$(cd "$dir" && pwd)

  # munge: a fresh key, its own socket, pid, log and seed files.
  /usr/sbin/mungekey --create --keyfile="$dir/munge.key"
  chmod 600 "$dir/munge.key"
  /usr/sbin/munged --force --key-file="$dir/munge.key" --socket="$dir/munge.socket" \
    --pid-file="$dir/munged.pid" --log-file="$dir/munged.log" --seed-file="$dir/munged.seed"
  wait_for 10 munged /usr/bin/munge --socket="$dir/munge.socket" --no-input

  # The node as slurmd sees it: NodeName=<host> CPUs=.. Boards=.. ... RealMemory=..
  local node
  node=$(/usr/sbin/slurmd -C | head -n 1)
  local name=${node%% *}
  name=${name#NodeName=}
  cat > "$dir/slurm.conf" <<EOF
# Written by scripts/slurm_local.sh: a private one-node cluster.
ClusterName=wheelins-local
SlurmctldHost=$name(127.0.0.1)
SlurmctldPort=$(free_port)
SlurmdPort=$(free_port)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$dir/munge.socket
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MpiDefault=none
ReturnToService=2
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
$node NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=local Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
  echo "export SLURM_CONF=$dir/slurm.conf" > "$dir/env"
  export SLURM_CONF="$dir/slurm.conf"
  /usr/sbin/slurmctld -f "$SLURM_CONF"
  wait_for 10 slurmctld /usr/bin/scontrol ping
  /usr/sbin/slurmd -f "$SLURM_CONF"
  wait_for $READY_TIMEOUT_S "node $name" \
    bash -c "/usr/bin/sinfo --noheader --nodes='$name' --format=%T | grep -qx idle"
  echo "slurm_local: node $name idle ($SLURM_CONF)" >&2
}

stop_pid() {  # stop_pid PIDFILE: TERM, then KILL after 10 s
  local f=$1 pid
  [ -f "$f" ] || return 0
  pid=$(cat "$f")
  if kill -0 "$pid" 2> /dev/null; then
    kill "$pid"
    for _ in $(seq 40); do kill -0 "$pid" 2> /dev/null || return 0; sleep 0.25; done
    kill -9 "$pid" 2> /dev/null || true
  fi
}

stop() {
  [ -d "$dir" ] || { echo "slurm_local: $dir: no such cluster" >&2; exit 0; }
  if [ -f "$dir/slurm.conf" ]; then
    SLURM_CONF="$dir/slurm.conf" /usr/bin/scancel --full --quiet --user="$(id -un)" 2> /dev/null || true
  fi
  stop_pid "$dir/slurmd.pid"
  stop_pid "$dir/slurmctld.pid"
  stop_pid "$dir/munged.pid"
  rm -rf "$dir"
}

case "$action" in
  start) start ;;
  stop) stop ;;
  *) usage ;;
esac

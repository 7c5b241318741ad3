#!/usr/bin/env bash
# A one-node Slurm cluster on this machine, from Debian's own packages (slurmctld, slurmd,
# slurm-client, munge: tools/setup.sh installs them), without systemd, for `doe sweep --engine slurm`
# and its tests.
#
#   bash tools/slurm_local.sh up   [DIR]   # start; prints the SLURM_CONF line to export
#   bash tools/slurm_local.sh down [DIR]   # cancel its jobs, stop its daemons
#   bash tools/slurm_local.sh status [DIR] # exit 0 when it is up
#
# DIR (default: /tmp/doe-slurm) holds slurm.conf, the daemons' state, pid and log files. `up` starts
# from an empty state folder every time (a state left from an earlier run makes slurmctld recover its
# jobs and keep the node allocated) and stops a cluster still running from DIR first. The controller
# and node ports are the first free ones from 6817 up, so that two clusters (say, a developer's and a CI
# run's) do not collide. munged is the machine's (its socket /run/munge/munge.socket.2): started if it
# is not running, and stopped by `down` only if `up` started it. Runs as root (SlurmUser=root).
# Clients find the cluster through SLURM_CONF=DIR/slurm.conf.
set -euo pipefail

action=${1:-}
dir=${2:-/tmp/doe-slurm}
case "$action" in up | down | status) ;; *)
  echo "usage: $0 up|down|status [DIR]" >&2
  exit 2
  ;;
esac
mkdir -p "$dir"
dir=$(cd "$dir" && pwd)
conf=$dir/slurm.conf
export SLURM_CONF=$conf

say() { echo "slurm_local: $*" >&2; }
alive() { [ -f "$1" ] && kill -0 "$(cat "$1")" 2>/dev/null; }

stop_pid() {  # pid file, name
  if alive "$1"; then
    local pid
    pid=$(cat "$1")
    kill -TERM "$pid" 2>/dev/null || true
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    if kill -0 "$pid" 2>/dev/null; then
      say "$2 (pid $pid) did not stop on SIGTERM; killing it"
      kill -KILL "$pid" 2>/dev/null || true
    fi
  fi
  rm -f "$1"
}

down() {
  if alive "$dir/slurmctld.pid"; then
    # Jobs first: stopping slurmd leaves running jobs' slurmstepd behind.
    local jobs
    jobs=$(squeue -h -o %A 2>/dev/null | sort -u || true)
    if [ -n "$jobs" ]; then
      # shellcheck disable=SC2086
      scancel $jobs 2>/dev/null || true
      for _ in $(seq 100); do [ -z "$(squeue -h -o %A 2>/dev/null)" ] && break; sleep 0.1; done
    fi
  fi
  stop_pid "$dir/slurmd.pid" slurmd
  stop_pid "$dir/slurmctld.pid" slurmctld
  if [ -f "$dir/munged.started" ]; then
    stop_pid /run/munge/munged.pid munged
    rm -f "$dir/munged.started"
  fi
}

port_free() {
  ! (exec 3<>"/dev/tcp/127.0.0.1/$1") 2>/dev/null
}

case "$action" in
status)
  if alive "$dir/slurmctld.pid" && alive "$dir/slurmd.pid" && sinfo -h -o %T >/dev/null 2>&1; then
    echo "SLURM_CONF=$conf"
    exit 0
  fi
  exit 1
  ;;
down)
  down
  say "stopped ($dir)"
  exit 0
  ;;
esac

# up
for tool in slurmctld slurmd sbatch squeue scancel sinfo munged munge unmunge; do
  if ! command -v "$tool" >/dev/null 2>&1 && [ ! -x "/usr/sbin/$tool" ]; then
    say "$tool is not installed (bash tools/setup.sh installs slurmctld, slurmd, slurm-client and munge)"
    exit 3
  fi
done
if [ "$(id -u)" -ne 0 ]; then
  say "needs root (the daemons run as SlurmUser=root)"
  exit 3
fi
start=$(date +%s.%N)
down  # a cluster left running from this folder

# munge: the machine's daemon, started if needed.
if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
  install -d -o munge -g munge -m 0755 /run/munge
  if [ ! -f /etc/munge/munge.key ]; then
    say "/etc/munge/munge.key is missing (reinstall the munge package)"
    exit 3
  fi
  runuser -u munge -- /usr/sbin/munged
  touch "$dir/munged.started"
  for _ in $(seq 100); do munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && break; sleep 0.05; done
  if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
    say "munged did not come up (see /var/log/munge/munged.log)"
    exit 1
  fi
fi

rm -rf "$dir/state" "$dir/spool"
mkdir -p "$dir/state" "$dir/spool"
ctl_port=6817
while ! port_free "$ctl_port"; do ctl_port=$((ctl_port + 1)); done
node_port=$((ctl_port + 1))
while ! port_free "$node_port"; do node_port=$((node_port + 1)); done
host=$(hostname -s)
node=$(/usr/sbin/slurmd -C | head -1)
cat >"$conf" <<EOF
# Written by tools/slurm_local.sh: a one-node cluster for doe's sweeps and tests.
ClusterName=doe-local
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctl_port
SlurmdPort=$node_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
# Start a task as soon as a CPU frees (the default batch_sched_delay of 3 s left the CPUs idle between
# a sweep's tasks).
SchedulerParameters=batch_sched_delay=0,sched_min_interval=0
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc=$dir/jobcomp.log
MailProg=/bin/true
ReturnToService=2
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
$node NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF

# -D: in the foreground of a background process (no systemd to supervise them); setsid so that they
# outlive this script and its terminal.
setsid /usr/sbin/slurmctld -D -f "$conf" >"$dir/slurmctld.out" 2>&1 </dev/null &
echo $! >"$dir/slurmctld.pid"
setsid /usr/sbin/slurmd -D -f "$conf" >"$dir/slurmd.out" 2>&1 </dev/null &
echo $! >"$dir/slurmd.pid"

for _ in $(seq 300); do
  for d in slurmctld slurmd; do
    if ! alive "$dir/$d.pid"; then
      say "$d exited while starting; its log ($dir/$d.out, $dir/$d.log):"
      tail -n 20 "$dir/$d.out" "$dir/$d.log" >&2 2>/dev/null || true
      down
      exit 1
    fi
  done
  state=$(sinfo -h -o %T 2>/dev/null | head -1 || true)
  if [ "$state" = idle ]; then
    elapsed=$(echo "$(date +%s.%N) - $start" | bc)
    say "up in ${elapsed} s: node $host ($(echo "$node" | grep -o 'CPUs=[0-9]*')), ports $ctl_port/$node_port, state in $dir"
    echo "SLURM_CONF=$conf"
    exit 0
  fi
  sleep 0.1
done
say "the node did not become idle within 30 s (sinfo: ${state:-no answer}); logs in $dir"
down
exit 1

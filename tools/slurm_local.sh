#!/usr/bin/env bash
# A one-node Slurm cluster on this machine, from Debian's slurm-wlm and munge
# (installed by make deps), to try liggfoam's cluster mode on a workstation
# and to test it. Everything it makes lives in DIR: its own munge key and
# socket, slurm.conf, state, spool, logs and job records; its own ports
# (asked of the kernel, so free); no systemd and no cgroups.
#
#   tools/slurm_local.sh up DIR      start it; prints the line to export
#   tools/slurm_local.sh down DIR    cancel its jobs, wait for them, stop it
#   tools/slurm_local.sh env DIR     print the export line again
#
# Then, in the shell that submits:  export SLURM_CONF=DIR/etc/slurm.conf
set -euo pipefail

die() { printf 'slurm_local: %s\n' "$*" >&2; exit 2; }
usage() { die "usage: $0 up|down|env DIR"; }

[ $# -eq 2 ] || usage
action=$1
dir=$2
case "$action" in up|down|env) ;; *) usage ;; esac
mkdir -p "$dir" 2>/dev/null || die "$dir: cannot make the folder"
dir=$(cd "$dir" && pwd)
conf="$dir/etc/slurm.conf"
export SLURM_CONF="$conf"

for tool in munged slurmctld slurmd sinfo squeue scancel; do
    command -v "$tool" >/dev/null || die "$tool not found: run 'make deps' (Debian's slurm-wlm and munge)"
done

# The PID in a pid file if that process is alive.
alive() { [ -f "$1" ] && kill -0 "$(cat "$1")" 2>/dev/null; }

# Two TCP ports nothing listens on (the kernel's choice, released at once).
free_ports() {
    python3 -c 'import socket
s = [socket.socket() for _ in range(2)]
for x in s: x.bind(("127.0.0.1", 0))
print(*(x.getsockname()[1] for x in s))'
}

write_conf() {
    local host ports cpus mem
    host=$(hostname -s)
    read -r -a ports <<<"$(free_ports)"
    cpus=$(nproc)
    mem=$(awk '/MemTotal/ { printf "%d", $2 / 1024 * 0.9 }' /proc/meminfo)
    mkdir -p "$dir/etc" "$dir/state" "$dir/spool" "$dir/log"
    cat >"$conf" <<EOF
# One-node cluster of tools/slurm_local.sh: generated, do not edit.
ClusterName=liggfoam-local
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=${ports[0]}
SlurmdPort=${ports[1]}
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$dir/munge/munge.socket
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
# no cgroups, no systemd: processes tracked by their parentage
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
# job records without a database (sacct needs one)
JobCompType=jobcomp/filetxt
JobCompLoc=$dir/jobcomp.txt
MpiDefault=none
SwitchType=switch/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
# jobs start about a second apart instead of at the scheduler's pace
SchedulerParameters=batch_sched_delay=0,sched_min_interval=0
ReturnToService=2
SlurmdTimeout=30
KillWait=10
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
}

start_munge() {
    mkdir -p "$dir/munge"
    chmod 700 "$dir/munge"
    if [ ! -f "$dir/munge/munge.key" ]; then
        dd if=/dev/urandom of="$dir/munge/munge.key" bs=1024 count=1 status=none
        chmod 400 "$dir/munge/munge.key"
    fi
    munged --force --socket="$dir/munge/munge.socket" --key-file="$dir/munge/munge.key" \
        --pid-file="$dir/munge/munged.pid" --seed-file="$dir/munge/munged.seed" \
        --log-file="$dir/log/munged.log"
}

wait_for() {  # wait_for SECONDS WHAT COMMAND...
    local limit=$1 what=$2
    shift 2
    local end=$((SECONDS + limit))
    until "$@"; do
        [ $SECONDS -lt $end ] || die "$what did not happen in $limit s (logs: $dir/log)"
        sleep 0.2
    done
}

node_idle() { [ "$(sinfo -h -o %T 2>/dev/null)" = "idle" ]; }
queue_empty() { [ -z "$(squeue -h -o %i 2>/dev/null)" ]; }

up() {
    if alive "$dir/slurmctld.pid"; then
        die "a cluster already runs from $dir (down first)"
    fi
    write_conf
    alive "$dir/munge/munged.pid" || start_munge
    slurmctld -f "$conf"
    slurmd -f "$conf" -N "$(hostname -s)"
    wait_for 30 "the node becoming idle" node_idle
    echo "export SLURM_CONF=$conf"
}

stop_pidfile() {  # stop_pidfile FILE: TERM, then KILL after 10 s
    local file=$1 pid
    alive "$file" || { rm -f "$file"; return 0; }
    pid=$(cat "$file")
    kill "$pid" 2>/dev/null || true
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.2; done
    kill -9 "$pid" 2>/dev/null || true
    rm -f "$file"
}

down() {
    if alive "$dir/slurmctld.pid"; then
        # The daemons go only after the queue is empty: stopped earlier,
        # slurmstepd and the job outlive them.
        scancel --full --quiet --user="$(id -un)" 2>/dev/null || true
        wait_for 60 "the queue emptying" queue_empty
    fi
    stop_pidfile "$dir/slurmd.pid"
    stop_pidfile "$dir/slurmctld.pid"
    stop_pidfile "$dir/munge/munged.pid"
    # a step daemon of this cluster left over (its spool folder is ours)
    pkill -9 -f "slurmstepd.*$dir" 2>/dev/null || true
}

case "$action" in
    up) up ;;
    down) down ;;
    env) echo "export SLURM_CONF=$conf" ;;
esac

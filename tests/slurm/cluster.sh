#!/usr/bin/env bash
# A single-node Slurm for the tests, all of its state under one folder, no systemd:
#   tests/slurm/cluster.sh start DIR   # munged, slurmctld and slurmd; waits for the node; prints
#                                      # the SLURM_CONF to export
#   tests/slurm/cluster.sh stop DIR    # stops what start started, by process id
# Needs Debian's slurmctld, slurmd, slurm-client and munge (tests/slurm/install.sh), and root
# (slurmd runs jobs as their submitting user; SlurmUser=root).
set -euo pipefail
cmd=${1:?usage: cluster.sh start|stop DIR}
dir=$(mkdir -p "${2:?usage: cluster.sh start|stop DIR}" && cd "$2" && pwd)

stop() {
    for p in slurmd slurmctld munged; do
        if [[ -f "$dir/$p.pid" ]]; then
            kill "$(cat "$dir/$p.pid")" 2>/dev/null || true
        fi
    done
    for p in slurmd slurmctld munged; do
        if [[ -f "$dir/$p.pid" ]]; then
            pid=$(cat "$dir/$p.pid")
            for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
            kill -9 "$pid" 2>/dev/null || true
            rm -f "$dir/$p.pid"
        fi
    done
}

if [[ $cmd == stop ]]; then
    stop
    exit 0
fi
[[ $cmd == start ]] || { echo "cluster.sh: unknown command $cmd (start or stop)" >&2; exit 2; }
for exe in munged slurmctld slurmd sbatch; do
    command -v "$exe" >/dev/null || PATH=$PATH:/usr/sbin:/sbin
    command -v "$exe" >/dev/null || { echo "cluster.sh: $exe not found (tests/slurm/install.sh installs Slurm)" >&2; exit 3; }
done

mkdir -p "$dir/munge" "$dir/state" "$dir/spool" "$dir/log"
# munge: its own key and socket in the folder, run as the munge user when there is one.
key="$dir/munge/munge.key"
[[ -f $key ]] || dd if=/dev/urandom of="$key" bs=1024 count=1 status=none
chmod 0700 "$dir/munge"; chmod 0400 "$key"
owner=root
if id munge >/dev/null 2>&1; then owner=munge; fi
chown -R "$owner" "$dir/munge"
socket="$dir/munge/munge.socket"
runuser -u "$owner" -- munged --key-file="$key" --socket="$socket" \
    --pid-file="$dir/munge/munged.pid" --log-file="$dir/munge/munged.log" \
    --seed-file="$dir/munge/munged.seed" --force
for _ in $(seq 50); do [[ -S $socket && -f $dir/munge/munged.pid ]] && break; sleep 0.1; done
cp "$dir/munge/munged.pid" "$dir/munged.pid"

cpus=$(nproc)
# A port pair of its own, so that two test clusters (or a real Slurm on 6817) do not meet.
port=$((20000 + RANDOM % 10000 * 2))
cat > "$dir/slurm.conf" <<CONF
ClusterName=imitate-test
SlurmctldHost=localhost
SlurmUser=root
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
MpiDefault=none
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
SlurmctldPort=$port
SlurmdPort=$((port + 1))
MaxArraySize=1001
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$dir/slurm.conf
slurmctld -D -c -f "$SLURM_CONF" > "$dir/log/slurmctld.out" 2>&1 &
echo $! > "$dir/slurmctld.pid.start"
slurmd -D -N localhost -f "$SLURM_CONF" > "$dir/log/slurmd.out" 2>&1 &
echo $! > "$dir/slurmd.pid.start"
mv "$dir/slurmctld.pid.start" "$dir/slurmctld.pid"
mv "$dir/slurmd.pid.start" "$dir/slurmd.pid"
for _ in $(seq 150); do
    if sinfo -h -N -o %T 2>/dev/null | grep -qx idle; then
        echo "$SLURM_CONF"
        exit 0
    fi
    sleep 0.2
done
echo "cluster.sh: the node did not become idle in 30 s; logs in $dir/log" >&2
tail -5 "$dir/log/"*.out "$dir/log/"*.log >&2 || true
stop
exit 1

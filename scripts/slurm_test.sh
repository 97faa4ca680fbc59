#!/usr/bin/env bash
# A real single-node Slurm cluster on this machine (as root): munged, slurmctld and slurmd on
# localhost with a minimal slurm.conf; submits the job array that `mobman sweep --slurm` writes,
# waits for the dependent merge job and checks the merged sweep.csv against a local sweep's,
# byte for byte. Needs the Debian packages slurm-wlm and munge (`apt-get install slurm-wlm munge`)
# and a build of mobman (`$MOBMAN`, default target/release/mobman, else target/debug/mobman).
# Stops the daemons it started.
set -euo pipefail
cd "$(dirname "$0")/.."
mobman="${MOBMAN:-$PWD/target/release/mobman}"
[ -x "$mobman" ] || mobman="$PWD/target/debug/mobman"
work="$(mktemp -d /tmp/mobman-slurm.XXXXXX)"
conf="$work/slurm.conf"
host="$(hostname)"

mkdir -p /run/munge "$work/state" "$work/spool" "$work/log"
chown munge:munge /run/munge
munged --force
cat > "$conf" <<CONF
ClusterName=mobman
SlurmctldHost=$host
SlurmUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
ReturnToService=2
NodeName=$host CPUs=2 State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$conf"
stop() {
    for pid in "$work/slurmd.pid" "$work/slurmctld.pid"; do
        [ -f "$pid" ] && kill "$(cat "$pid")" 2>/dev/null || true
    done
    pkill -x munged 2>/dev/null || true
}
trap stop EXIT
slurmctld -f "$conf"
slurmd -f "$conf"
for _ in $(seq 1 50); do sinfo -h -o %T 2>/dev/null | grep -qE "idle|mixed" && break; sleep 0.2; done
sinfo

# The sweep: the Chapter 5 run cut to 2 s, two plants, four floors (8 runs, 4 shards).
sed "s#../urdf/#$PWD/urdf/#; s/duration = 12.0/duration = 2.0/" scenarios/ch5_sim1.toml > "$work/ch5.toml"
cat > "$work/sweep.toml" <<SWEEP
scenario = "$work/ch5.toml"
metric = "rms_error"
[grid]
plant = ["slip", "rapier"]
mu = [0.1, 0.2, 0.4, 0.8]
SWEEP
"$mobman" sweep "$work/sweep.toml" --out "$work/local" --threads 1 > /dev/null
"$mobman" sweep "$work/sweep.toml" --slurm --shards 4 --out "$work/cluster"
bash "$work/cluster/slurm/submit.sh"
for _ in $(seq 1 600); do
    [ -z "$(squeue -h 2>/dev/null)" ] && break
    sleep 0.5
done
squeue -h | (! grep .) || { echo "jobs still queued"; exit 1; }
cmp "$work/local/sweep.csv" "$work/cluster/sweep.csv"
echo "slurm: 4 shards merged into $work/cluster/sweep.csv, byte-identical to the local sweep"

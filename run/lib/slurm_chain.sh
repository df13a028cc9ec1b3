#!/usr/bin/env bash
# run/bench slurm: jobs/slurm.sh on a real Slurm. Starts a one-node cluster on this machine
# (Debian's slurm-wlm: slurmctld and slurmd on private ports, state in OUT_DIR, no munge:
# auth/none), submits the chain with a one-minute time limit and its SIGUSR1 30 s before it
# (Slurm may send it up to 60 s earlier: each link runs up to 30 s), and waits until the chain
# reaches time.end. Checked: at least three links ran, every link but the
# last stopped with a checkpoint and submitted the next, and the last snapshot and
# timeseries.csv equal those of the same run never stopped, bit for bit.
# Usage: slurm_chain.sh TIDESPH OUT_DIR. Exit 0 passed, 1 failed, 77 Slurm cannot start here.
set -u
tidesph=$1
work=$2
root=$(cd "$(dirname "$0")/../.." && pwd)
for tool in slurmctld slurmd sbatch squeue sinfo scancel; do
  command -v "$tool" >/dev/null || { echo "SKIP: $tool is missing (apt-get install slurm-wlm)"; exit 77; }
done
rm -rf "$work"
mkdir -p "$work/state" "$work/spool"
host=$(hostname -s)
cat >"$work/slurm.conf" <<EOF
ClusterName=tidesph-test
SlurmctldHost=$host
AuthType=auth/none
CredType=cred/none
SlurmUser=root
SlurmctldPort=16817
SlurmdPort=16818
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
KillWait=30
NodeName=$host CPUs=$(nproc) State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$work/slurm.conf
stop_cluster() {
  scancel --user="$(id -un)" >/dev/null 2>&1
  for pidfile in "$work/slurmd.pid" "$work/slurmctld.pid"; do
    [ -f "$pidfile" ] && kill "$(cat "$pidfile")" 2>/dev/null
  done
}
trap stop_cluster EXIT
slurmctld -f "$SLURM_CONF" || { echo "SKIP: slurmctld does not start here: $(tail -3 "$work/slurmctld.log")"; exit 77; }
slurmd -f "$SLURM_CONF" || { echo "SKIP: slurmd does not start here: $(tail -3 "$work/slurmd.log")"; exit 77; }
for _ in $(seq 60); do
  state=$(sinfo -h -o %t 2>/dev/null)
  [ "$state" = idle ] && break
  sleep 1
done
[ "$state" = idle ] || { echo "SKIP: the node is not idle after 60 s ($state): $(tail -3 "$work/slurmctld.log")"; exit 77; }

# About 90 s of work on 2 ranks (8000 particles to t = 3.4: ~260 steps of 0.3 s): at least
# three links of up to 30 s each.
scene=("$root/run/scenes/collision-sph.yaml" --set bodies.0.count=4000 --set bodies.1.count=4000
  --set time.end=3.4 --set output.snapshot_every=1 --set output.checkpoint_every=0)
mpirun -np 2 "$tidesph" "${scene[@]}" -q --set output.dir="$work/never-stopped" >"$work/never-stopped.log" 2>&1 \
  || { echo "FAIL: the run never stopped: $(cat "$work/never-stopped.log")"; exit 1; }

# Every link is submitted with the same options (TIDESPH_SBATCH_OPTIONS, which jobs/slurm.sh
# passes on), its log appended to one file.
export TIDESPH_SBATCH_OPTIONS="--nodes=1 --ntasks-per-node=2 --time=1 --signal=B:USR1@30 --output=$work/chain.log"
export TIDESPH_LAUNCHER=mpirun TIDESPH_BINARY=$tidesph
began=$(date +%s)
cd "$root" || exit 1
# shellcheck disable=SC2086  # the options split on spaces, as sbatch takes them
sbatch $TIDESPH_SBATCH_OPTIONS --export=ALL jobs/slurm.sh "${scene[@]}" --set output.dir="$work/chain" >/dev/null \
  || { echo "FAIL: sbatch refused the first link"; exit 1; }
# Wait for the chain: no job queued or running for 10 s in a row (between links the next one is
# queued before the last ends), at most 15 minutes.
idle=0
while [ "$idle" -lt 10 ] && [ $(($(date +%s) - began)) -lt 900 ]; do
  if [ -n "$(squeue -h -o %i 2>/dev/null)" ]; then idle=0; else idle=$((idle + 1)); fi
  sleep 1
done
took=$(($(date +%s) - began))
links=$(grep -c "^tidesph job " "$work/chain.log")
handed_on=$(grep -c "submitting the next link" "$work/chain.log")
echo "slurm chain: $links links, $handed_on handed on, $took s"
failures=0
[ "$links" -ge 3 ] || { echo "FAIL: only $links links (wanted at least 3)"; failures=$((failures + 1)); }
[ "$handed_on" -eq $((links - 1)) ] || { echo "FAIL: $handed_on of $links links handed on"; failures=$((failures + 1)); }
last=$(ls "$work"/never-stopped/snapshot_*.h5 | tail -1)
if h5diff --exclude-path /Code "$last" "$work/chain/$(basename "$last")" >/dev/null 2>&1 \
  && cmp -s "$work/never-stopped/timeseries.csv" "$work/chain/timeseries.csv"; then
  echo "the chain's last snapshot and time series equal the run never stopped"
else
  echo "FAIL: the chain's end differs from the run never stopped"
  failures=$((failures + 1))
fi
[ "$failures" -eq 0 ] || { echo "chain log:"; cat "$work/chain.log"; exit 1; }

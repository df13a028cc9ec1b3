#!/usr/bin/env bash
# tidesph on a Slurm cluster: runs until the job's time limit is near, checkpoints, and
# resubmits itself until the run reaches time.end. Submit from the repository's top folder:
#   sbatch jobs/slurm.sh SCENE.yaml [--set key=value ...]
# The first job starts the scene; every later one finds the checkpoints in the scene's
# output.dir and goes on with `tidesph --restart` (the checkpoint holds the scene and its --set
# overrides, so later jobs are given nothing else).
#
# The header, line by line (edit for your site; `sbatch --time=...` on the command line holds
# for the first link only, TIDESPH_SBATCH_OPTIONS below for every link):
#SBATCH --job-name=tidesph
#   One node, one MPI rank per core. More nodes: raise --nodes and --ntasks together. Threads
#   inside each rank: raise --cpus-per-task to T and lower --ntasks-per-node to match (8 x 4 on
#   32 cores); OMP_NUM_THREADS follows --cpus-per-task (below), and srun gives each rank its T cores.
#SBATCH --nodes=1
#SBATCH --ntasks-per-node=32
#SBATCH --cpus-per-task=1
#   The wall-clock limit of one link of the chain; the chain goes on past it.
#SBATCH --time=24:00:00
#   10 minutes before the limit Slurm sends SIGUSR1 to this script (B: the batch shell only);
#   the trap below passes it to the launcher, which passes it to every rank. tidesph then
#   finishes its step, writes a checkpoint and exits 0. Leave more than one step's time plus a
#   checkpoint's write time (both are in the progress line and docs/benchmarks.md's I/O table).
#SBATCH --signal=B:USR1@600
#   One log for the whole chain: every link appends to it.
#SBATCH --output=tidesph-%x.log
#SBATCH --open-mode=append
#
# Environment it reads (export before sbatch, or sbatch --export=ALL,NAME=value):
#   TIDESPH_BINARY    the executable (default: build/tidesph under the submit directory)
#   TIDESPH_LAUNCHER  "srun" (default) or "mpirun"; both forward SIGUSR1 to the ranks
#   TIDESPH_CHAIN     links still allowed (default 100): a guard against a run that never ends
#   TIDESPH_SBATCH_OPTIONS  sbatch options every link is submitted with (options given to the
#                     first sbatch on its command line are not inherited by the next links):
#                     TIDESPH_SBATCH_OPTIONS="--time=2:00:00 --ntasks-per-node=16" \
#                       sbatch $TIDESPH_SBATCH_OPTIONS --export=ALL jobs/slurm.sh SCENE.yaml
set -uo pipefail
cd "${SLURM_SUBMIT_DIR:-.}"
binary=${TIDESPH_BINARY:-$PWD/build/tidesph}
launcher=${TIDESPH_LAUNCHER:-srun}
chain=${TIDESPH_CHAIN:-100}
scene=${1:?usage: sbatch jobs/slurm.sh SCENE.yaml [--set key=value ...]}
shift

# output.dir as tidesph resolves it (one process, no launcher, nothing written).
outdir=$("$binary" "$scene" "$@" --print-scene | awk '/^output:/ {o = 1; next} o && /^  dir:/ {print $2; exit}')
[ -n "$outdir" ] || { echo "tidesph job: cannot resolve output.dir of $scene" >&2; exit 2; }
if ls "$outdir"/checkpoint_*.h5 >/dev/null 2>&1; then
  arguments=(--restart "$outdir")
else
  arguments=("$scene" "$@")
fi
echo "tidesph job ${SLURM_JOB_ID:-?} on $(hostname), $(date -Is): $launcher $binary ${arguments[*]}"

export OMP_NUM_THREADS=${OMP_NUM_THREADS:-${SLURM_CPUS_PER_TASK:-1}}
log=$(mktemp)
"$launcher" "$binary" "${arguments[@]}" -q >"$log" 2>&1 &
pid=$!
trap 'echo "tidesph job: SIGUSR1: asking the run to checkpoint"; kill -USR1 "$pid"' USR1
# `wait` returns early when the trap fires; wait again until the launcher has really ended.
while true; do
  wait "$pid"
  status=$?
  kill -0 "$pid" 2>/dev/null || break
done
cat "$log"

if [ "$status" -eq 0 ] && grep -q "stopped at t = .* with checkpoint" "$log"; then
  if [ "$chain" -gt 1 ]; then
    echo "tidesph job: not at time.end yet; submitting the next link ($((chain - 1)) left)"
    # shellcheck disable=SC2086  # the options split on spaces, as sbatch takes them
    TIDESPH_CHAIN=$((chain - 1)) sbatch ${TIDESPH_SBATCH_OPTIONS:-} --export=ALL "$PWD/jobs/slurm.sh" "$scene" "$@"
  else
    echo "tidesph job: TIDESPH_CHAIN is spent; resume with: sbatch ${TIDESPH_SBATCH_OPTIONS:-}${TIDESPH_SBATCH_OPTIONS:+ }--export=ALL jobs/slurm.sh $scene $*"
  fi
fi
rm -f "$log"
exit "$status"

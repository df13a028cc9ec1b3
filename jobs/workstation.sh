#!/usr/bin/env bash
# Run a scene on a workstation with plain mpirun.
#   jobs/workstation.sh SCENE.yaml [RANKS] [--set key=value ...]
#   jobs/workstation.sh --restart OUTPUT_DIR [RANKS]     go on from the newest checkpoint
# RANKS defaults to the number of cores. Build first (run/sim does it, or cmake as in docs/getting-started.md).
# Ctrl-C kills the run (the last checkpoint stays); `kill -USR1 <mpirun's pid>` makes it
# checkpoint at the end of the step and exit cleanly.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
scene=${1:?usage: jobs/workstation.sh SCENE.yaml [RANKS] [--set key=value ...]}
shift
run=("$scene")
if [ "$scene" = --restart ]; then
  run=(--restart "${1:?usage: jobs/workstation.sh --restart OUTPUT_DIR [RANKS]}")
  shift
fi
ranks=$(nproc)
if [ $# -gt 0 ] && [[ "$1" =~ ^[0-9]+$ ]]; then
  ranks=$1
  shift
fi
# Open MPI refuses to run as root unless told.
if [ "$(id -u)" -eq 0 ]; then export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1; fi
exec mpirun -np "$ranks" "$here/build/tidesph" "${run[@]}" "$@"

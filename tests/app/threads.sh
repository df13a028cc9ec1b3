#!/usr/bin/env bash
# Threads inside a rank give the same run bit for bit: each scene on R ranks with 1, 2 and 3
# OpenMP threads, timeseries.csv byte for byte and the last snapshot with h5diff (/Code aside,
# which records nothing of the thread count). The scenes cover every threaded loop: the SPH
# sums of the seed's and the conservative formulation, the direct sum, the tree walk, individual
# time steps (few active targets), the point mass. A thread that summed another particle's
# neighbours, or a bucket's sums in another order, changes the last bits.
# Usage: threads.sh TIDESPH "MPIRUN -n P" SCENES
set -u
tidesph=$1
read -r -a mpirun <<<"$2"
scenes=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
check() {  # NAME SCENE SETTINGS...
  local name=$1 scene=$2
  shift 2
  for t in 1 2 3; do
    OMP_NUM_THREADS=$t "${mpirun[@]}" -x OMP_NUM_THREADS "$tidesph" "$scenes/$scene.yaml" -q \
      --set output.dir="$work/$name-$t" "$@" >"$work/$name-$t.log" 2>&1 ||
      { echo "FAIL $name: $t threads: $(tail -1 "$work/$name-$t.log")"; failures=$((failures + 1)); return; }
  done
  local last same=1
  last=$(basename "$(ls "$work/$name-1"/snapshot_*.h5 | tail -1)")
  for t in 2 3; do
    if ! cmp -s "$work/$name-1/timeseries.csv" "$work/$name-$t/timeseries.csv" ||
      ! h5diff -q --exclude-path /Code "$work/$name-1/$last" "$work/$name-$t/$last"; then
      echo "FAIL $name: $t threads differ from 1"
      failures=$((failures + 1))
      same=0
    fi
  done
  [ "$same" -eq 1 ] && echo "ok   $name: 1, 2 and 3 threads bit-identical ($last)"
}
check seed collision-sph time.end=0.6
check tree-individual evrard bodies.0.count=3000 time.end=0.1
check point-mass tidal-v3 time.end=0.3
check conservative-tree tde time.end=0.02
[ "$failures" -eq 0 ] || exit 1

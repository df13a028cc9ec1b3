#!/usr/bin/env bash
# One rank that throws inside an exchange (the test hook TIDESPH_FAULT_THROW_IN_EXCHANGE) while
# the other waits in it ends the whole job: every rank exits within 10 seconds, non-zero, with
# one line naming the rank and the cause, never a hang.
# Usage: injected_fault.sh TIDESPH "MPIRUN -n 2" SCENES
set -u
tidesph=$1
read -r -a mpirun <<<"$2"
scenes=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
start=$(date +%s%N)
TIDESPH_FAULT_THROW_IN_EXCHANGE=1 timeout 60 "${mpirun[@]}" "$tidesph" "$scenes/collision-sph.yaml" -q \
  --set time.end=0.1 output.dir="$work/run" >"$work/out" 2>"$work/err"
status=$?
elapsed_ms=$((($(date +%s%N) - start) / 1000000))
lines=$(grep -c '^tidesph:' "$work/err")
echo "exit $status after $elapsed_ms ms; stderr: $(cat "$work/err")"
[ "$status" -ne 0 ] && [ "$status" -ne 124 ] || { echo "FAIL: exit $status (124: killed by timeout, a hang)"; exit 1; }
[ "$elapsed_ms" -lt 10000 ] || { echo "FAIL: took $elapsed_ms ms"; exit 1; }
[ "$lines" -eq 1 ] && grep -q '^tidesph: .*rank 1: injected fault' "$work/err" \
  || { echo "FAIL: wanted one line naming rank 1 and the cause"; exit 1; }
echo "passed"

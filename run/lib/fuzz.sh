#!/usr/bin/env bash
# run/bench fuzz SECONDS: the two libFuzzer targets of tests/fuzz/ (the scene text with --set
# overrides; a restart file), each for SECONDS (default 60), side by side on two cores. Builds
# build-fuzz/ with Clang (Debian: clang-14, libfuzzer-14-dev; installed here when missing),
# makes the seed corpus from run/scenes and from checkpoints of short runs, and prints each
# target's executions and findings. A finding (a crash, a hang over 10 s, an uncaught
# exception, an error of more than one line) is left in OUT/findings/ and the script exits 1;
# each one fixed becomes an input in tests/fuzz/regressions/, replayed by run/tests.
#   usage: fuzz.sh TIDESPH_BINARY OUT SECONDS
set -euo pipefail
tidesph=$1 out=$2 seconds=${3:-60}
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${TIDESPH_FUZZ_BUILD:-$root/build-fuzz}

need=()
for p in clang-14 libfuzzer-14-dev; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || need+=("$p")
done
if [ ${#need[@]} -gt 0 ]; then
  if [ "$(id -u)" -ne 0 ]; then
    echo "fuzz: needs ${need[*]}: sudo apt-get install -y ${need[*]}" >&2
    exit 1
  fi
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${need[@]}" >&2
fi
if [ ! -f "$build/CMakeCache.txt" ]; then
  CC=clang-14 CXX=clang++-14 cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DTIDESPH_FUZZ=ON -DTIDESPH_BUILD_TESTS=OFF >&2
fi
cmake --build "$build" -j "$(nproc)" --target fuzz_scene fuzz_checkpoint >&2

rm -rf "$out"
mkdir -p "$out/seeds/scene" "$out/seeds/checkpoint" "$out/corpus/scene" "$out/corpus/checkpoint" \
  "$out/findings" "$out/runs"
cp "$root"/run/scenes/*.yaml "$root"/tests/fuzz/regressions/scene/* "$out/seeds/scene/" 2>/dev/null || true
# The overrides follow a NUL byte, one a line (fuzz_scene.cpp).
printf 'name: x\nbodies:\n  - {count: 10, radius: 1, mass: 1}\n\0time.end=2\nbodies.0.count=20\nhydro.eos=adiabatic' \
  > "$out/seeds/scene/overrides"
cp "$root"/tests/fuzz/regressions/checkpoint/* "$out/seeds/checkpoint/" 2>/dev/null || true
# Real checkpoints, small: two polytropic stars (rk4), an adiabatic collapse (leapfrog), with
# individual steps, a star about an absorbing point mass.
seed_run() {
  local name=$1 scene=$2
  shift 2
  OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 "$tidesph" "$root/run/scenes/$scene" -q \
    --set output.dir="$out/runs/$name" --set output.snapshot_every=0 "$@" >/dev/null
  cp "$(ls "$out/runs/$name"/checkpoint_*.h5 | tail -1)" "$out/seeds/checkpoint/$name.h5"
}
seed_run collision collision-sph.yaml --set bodies.0.count=8 --set bodies.1.count=8 --set time.end=0.05
seed_run evrard evrard.yaml --set bodies.0.count=24 --set time.end=0.02
seed_run individual evrard.yaml --set bodies.0.count=24 --set time.end=0.02 --set time.step_levels=3
seed_run tidal tidal-v0.yaml --set bodies.0.count=16 --set time.end=0.05
ls -l "$out/seeds/checkpoint" >&2

run_target() {
  local target=$1
  TIDESPH_FUZZ_SCRATCH=$out/runs ASAN_OPTIONS=detect_leaks=0 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
    "$build/fuzz_$target" "$out/corpus/$target" "$out/seeds/$target" -max_total_time="$seconds" \
    -timeout=10 -rss_limit_mb=4096 -print_final_stats=1 -artifact_prefix="$out/findings/$target-" \
    > "$out/$target.log" 2>&1 || true
}
run_target scene &
run_target checkpoint &
wait

status=0
printf '%-11s %-12s %-10s %-8s\n' target executions corpus findings
for target in scene checkpoint; do
  runs=$(sed -nE 's/^stat::number_of_executed_units: ([0-9]+)/\1/p' "$out/$target.log" | tail -1)
  found=$(find "$out/findings" -name "$target-*" | wc -l)
  printf '%-11s %-12s %-10s %-8s\n' "$target" "${runs:-?}" "$(ls "$out/corpus/$target" | wc -l)" "$found"
  [ "$found" -eq 0 ] && [ -n "$runs" ] || status=1
done
[ "$status" -eq 0 ] || echo "fuzz: findings (or a target that did not run) in $out; logs $out/*.log" >&2
exit "$status"

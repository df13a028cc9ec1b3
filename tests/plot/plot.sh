#!/usr/bin/env bash
# run/plot on a small real run: every picture it promises is written, is a PNG (or GIF) of the
# size its figure is drawn at, and is not blank (a blank figure compresses to a few kB).
# Usage: plot.sh TIDESPH "MPIRUN -n P" ROOT
set -eu
tidesph=$1
read -r -a mpirun <<<"$2"
root=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# tidal-v0 with 100 particles to t = 1: the star falls in and the hole absorbs part of it, so
# every picture has something to show (M(t) included).
"${mpirun[@]}" "$tidesph" "$root/run/scenes/tidal-v0.yaml" -q --set bodies.0.count=100 time.end=1 \
  output.snapshot_every=0.25 output.dir="$work/run" >/dev/null
"$root/run/plot" "$work/run" --animate >"$work/plot.log"
/usr/bin/python3 - "$work/run" <<'PY'
import os, struct, sys
d = sys.argv[1]
# Figure sizes in pixels at the style's 110 dpi (python/tidesph/plot.py): width x height.
want = {"particles_0000.png": (1540, 539), "particles_0004.png": (1540, 539), "r80.png": (704, 462),
        "energy.png": (704, 704), "timestep.png": (704, 462), "mass.png": (704, 462)}
for name, (w, h) in want.items():
    data = open(os.path.join(d, name), "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", name + " is not a PNG"
    size = struct.unpack(">II", data[16:24])
    assert size == (w, h), (name, size, (w, h))
    assert len(data) > 15000, (name, len(data), "looks blank")
gif = open(os.path.join(d, "animation.gif"), "rb").read()
assert gif[:6] in (b"GIF87a", b"GIF89a") and len(gif) > 20000, "animation.gif"
print("run/plot wrote", len(want) + 1, "pictures of the expected sizes")
PY

#!/usr/bin/python3
"""How two runs of one scene part: the distance between their particles, matched by id, at each
snapshot the two have in common (docs/accuracy.md, tidal-v3 at 3990).

Usage: divergence.py RUN_A RUN_B    (two output folders, written with the same output.snapshot_every)

A snapshot is written at the first step end at or after each multiple of output.snapshot_every,
so two runs with different steps write it at slightly different times: B's positions are moved
to A's time along their velocities first (an error of a dt^2 / 2, under 1e-3 R0 for the
black-hole scenes' steps of ~1e-3; the row prints both times). "only one" counts the particles
that one run holds and the other does not (the point mass absorbed them in one run only).
"""
import glob
import os
import sys

import numpy as np

if len(sys.argv) != 3:
    sys.exit(__doc__.strip())
try:
    import h5py  # noqa: F401  (tde.read_snapshot needs it)
except ImportError:
    sys.exit("divergence.py: needs h5py (apt-get install python3-h5py; run it with /usr/bin/python3)")
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import tde  # read_snapshot, distances_by_id: shared with the accuracy bench


def read(path):
    """Time, ids, positions and velocities of one snapshot, sorted by id."""
    snap = tde.read_snapshot(path)
    order = np.argsort(snap["ids"])
    return snap["time"], snap["ids"][order], snap["x"][order], snap["v"][order]


run_a, run_b = sys.argv[1], sys.argv[2]
snapshots = sorted(glob.glob(os.path.join(run_a, "snapshot_*.h5")))
if not snapshots:
    sys.exit(f"divergence.py: no snapshot_*.h5 in {run_a}")
print("time A | time B | median distance | 90th percentile | largest | only one")
for path_a in snapshots:
    path_b = os.path.join(run_b, os.path.basename(path_a))
    if not os.path.exists(path_b):
        break
    ta, ids_a, xa, _ = read(path_a)
    tb, ids_b, xb, vb = read(path_b)
    xb = xb + vb * (ta - tb)
    d, both = tde.distances_by_id(ids_a, xa, ids_b, xb)
    print(f"{ta:.4f} | {tb:.4f} | {np.median(d):.2e} | {np.percentile(d, 90):.2e} | {d.max():.2e} | "
          f"{len(ids_a) + len(ids_b) - 2 * both}")

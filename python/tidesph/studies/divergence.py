"""How two runs of one scene part: the distance between their particles, matched by id, at each
snapshot the two have in common (docs/accuracy.md, tidal-v3 at 3990).

Usage: python3 -m tidesph.studies.divergence RUN_A RUN_B    (two output folders, written with the same output.snapshot_every)

A snapshot is written at the first step end at or after each multiple of output.snapshot_every,
so two runs with different steps write it at slightly different times: B's positions are moved
to A's time along their velocities first (an error of a dt^2 / 2, under 1e-3 R0 for the
black-hole scenes' steps of ~1e-3; the row prints both times). "only one" counts the particles
that one run holds and the other does not (the point mass absorbed them in one run only).
"""
import argparse
import os

import numpy as np

from tidesph import io
from tidesph.analysis import distances_by_id


def read(path):
    """Time, ids, positions and velocities of one snapshot, sorted by id."""
    snap = io.read_snapshot(path)
    order = np.argsort(snap["ids"])
    return snap["time"], snap["ids"][order], snap["x"][order], snap["v"][order]


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python3 -m tidesph.studies.divergence", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("run_a")
    parser.add_argument("run_b")
    args = parser.parse_args(argv)
    snapshots = io.snapshot_files(args.run_a)
    if not snapshots:
        parser.error(f"no snapshot_*.h5 in {args.run_a}")
    print("time A | time B | median distance | 90th percentile | largest | only one")
    for path_a in snapshots:
        path_b = os.path.join(args.run_b, os.path.basename(path_a))
        if not os.path.exists(path_b):
            break
        ta, ids_a, xa, _ = read(path_a)
        tb, ids_b, xb, vb = read(path_b)
        xb = xb + vb * (ta - tb)
        d, both = distances_by_id(ids_a, xa, ids_b, xb)
        print(f"{ta:.4f} | {tb:.4f} | {np.median(d):.2e} | {np.percentile(d, 90):.2e} | {d.max():.2e} | "
              f"{len(ids_a) + len(ids_b) - 2 * both}")


if __name__ == "__main__":
    main()

"""run/bench behaviour: does a build behave as another one does?

Runs every scene of run/scenes (or those named) with two tidesph binaries, on 1 and 2 ranks, to
a short end time, and compares what the runs wrote:
  - timeseries.csv, byte for byte;
  - the last snapshot's particles (by ID): the largest distance between the two runs'
    positions, relative to the spread of the particles.
A scene with direct gravity (or none) must come out bit-identical: both builds do the same
arithmetic in the same order. A tree-gravity scene must too unless a change touched the tree's
arithmetic; where it did, the position difference says how far apart the runs ended.

Usage: python3 -m tidesph.studies.behaviour BASE_TIDESPH NEW_TIDESPH OUT_DIR [--scenes a,b] [--end T]
                                            [--large-end T] [--ranks 1,2]
Exit status: 0 when every comparison is bit-identical, 1 otherwise, 2 on bad arguments.
"""
import argparse
import glob
import os
import shutil
import sys

import numpy as np

from tidesph import io
from tidesph import run as launch
from tidesph.analysis import distances_by_id

SCENES = os.path.join(launch.repository(), "run", "scenes")


def run(binary, scene, ranks, out, end):
    shutil.rmtree(out, ignore_errors=True)
    done = launch.run_scene(scene, out, ["time.end=%r" % end], ranks=ranks, tidesph=binary)
    if not done.ok:
        return "exit %s: %s" % (done.returncode, done.message())
    return ""


def last_positions(out):
    snapshots = io.snapshot_files(out)
    if not snapshots:
        return None
    snap = io.read_snapshot(snapshots[-1])
    order = np.argsort(snap["ids"])
    return snap["ids"][order], snap["x"][order]


def compare(base_out, new_out):
    with open(os.path.join(base_out, "timeseries.csv"), "rb") as f:
        a = f.read()
    with open(os.path.join(new_out, "timeseries.csv"), "rb") as f:
        b = f.read()
    same = a == b
    pa, pb = last_positions(base_out), last_positions(new_out)
    dx = float("nan")
    if pa is not None and pb is not None and np.array_equal(pa[0], pb[0]) and len(pa[0]) > 0:
        spread = max(float(np.ptp(pa[1], axis=0).max()), 1e-300)
        d, _ = distances_by_id(pa[0], pa[1], pb[0], pb[1])
        dx = float(np.abs(d).max()) / spread
    return same, dx


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python3 -m tidesph.studies.behaviour", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("base")
    parser.add_argument("new")
    parser.add_argument("out")
    parser.add_argument("--scenes", help="comma-separated scene names (default: all of run/scenes)")
    parser.add_argument("--end", type=float, default=1.0, help="end time of the N <= 4000 scenes")
    parser.add_argument("--large-end", type=float, default=0.05,
                        help="end time of the scenes of 10^4 particles and more")
    parser.add_argument("--ranks", default="1,2")
    args = parser.parse_args(argv)
    for b in (args.base, args.new):
        if not os.access(b, os.X_OK):
            print("behaviour.py: %s is not an executable" % b, file=sys.stderr)
            return 2
    names = args.scenes.split(",") if args.scenes else sorted(
        os.path.splitext(os.path.basename(p))[0] for p in glob.glob(os.path.join(SCENES, "*.yaml")))
    large = {"evrard", "relax-polytrope", "sedov", "star-isolated", "tde"}
    failures = 0
    print("%-18s %-5s %-6s %-10s %s" % ("scene", "ranks", "end", "timeseries", "max |dx| / spread"))
    for name in names:
        scene = os.path.join(SCENES, name + ".yaml")
        if not os.path.isfile(scene):
            print("behaviour.py: no scene %s in run/scenes" % name, file=sys.stderr)
            return 2
        end = args.large_end if name in large else args.end
        for ranks in [int(r) for r in args.ranks.split(",")]:
            outs = [os.path.join(args.out, "%s-%s-np%d" % (name, tag, ranks)) for tag in ("base", "new")]
            problems = [run(b, scene, ranks, o, end) for b, o in zip((args.base, args.new), outs)]
            if any(problems):
                print("%-18s %-5d %-6g %s" % (name, ranks, end, " / ".join(p or "ok" for p in problems)))
                failures += 1
                continue
            same, dx = compare(*outs)
            failures += 0 if same else 1
            print("%-18s %-5d %-6g %-10s %s" % (name, ranks, end, "identical" if same else "DIFFERENT",
                                               "%.3g" % dx if dx == dx else "- (no particles left)"))
    print("behaviour: %d of the comparisons differ" % failures)
    return 1 if failures else 0


if __name__ == "__main__":
    raise SystemExit(main())

"""Run time against error: a work-precision study.

For each scene (and particle count) it runs the scene's own settings, then one knob at a time:
kernel.q_max, gravity (direct; tree at four opening angles), the four time-step constants
scaled together, the integrator and the formulation. Each run is compared with a reference run
of the same scene (the smallest step, the largest q_max, direct gravity; for collision-sph and
tidal-v3 one fixed step, FIXED_REFERENCE_STEP), and the reference with a finer one to show it is converged; with
--ladder 1,0.5 the reference's own error and order are worked out and printed under its table.
Measured per run: wall time; the particle position error at the end, or at POSITIONS_AT
(median and 90th percentile over particles matched by id, in the scene's length unit); the largest error of the
r80(t) and M(t) curves; the drift of total energy and of angular momentum L_z. Writes
accuracy.csv, one PNG per scene (error against wall time, one curve per knob, the Pareto front
marked) and, with --doc, docs/accuracy.md.

With a point mass it also compares the debris's distributions of specific orbital energy.
--model KEY=VALUE studies another model than the scene's; --ladder S1,S2 adds the reference's
own settings at those scales of the step (docs/accuracy.md, tidal-v3 at 3990).

Usage: python3 -m tidesph.studies.accuracy OUTDIR [--quick] [--doc PATH] [--scenes a,b] [--model K=V]
       [--ladder S1,S2] (the rest: --help); run/bench accuracy.
"""
import argparse
import csv
import glob
import os
import re
import sys

import numpy as np

from tidesph import io
from tidesph import run as launch
from tidesph.analysis import distances_by_id, orbital_energy

parser = argparse.ArgumentParser(prog="python3 -m tidesph.studies.accuracy", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
parser.add_argument("outdir")
parser.add_argument("--tidesph", help="the binary (default: the build's)")
parser.add_argument("--ranks", type=int, default=2)
parser.add_argument("--quick", action="store_true", help="a tenth of the end times, to try the pipeline")
parser.add_argument("--doc", help="write the markdown report here")
parser.add_argument("--scenes", default="collision-sph,tidal-v3,evrard")
parser.add_argument("--count", action="append", default=[], metavar="SCENE=N",
                    help="run SCENE at N particles in place of its counts (repeatable)")
parser.add_argument("--end", action="append", default=[], metavar="SCENE=T",
                    help="run SCENE to T in place of its end time (repeatable); positions are compared at the "
                         "scene's positions time or at T, whichever comes first")
parser.add_argument("--knobs", help="only these knobs (comma-separated: q_max, gravity, time step, step levels, integrator, "
                                      "formulation) or runs (their labels: \"steps x2\", \"tree 0.5\")")
parser.add_argument("--report", nargs="+", metavar="CSV",
                    help="no runs: redraw the plots and tables from these accuracy.csv files")
parser.add_argument("--no-finer", action="store_true",
                    help="skip the finer reference (its convergence check): for the large sizes")
parser.add_argument("--reuse", action="store_true",
                    help="take runs already complete in OUTDIR (their wall time from wall.txt) instead of running them")
parser.add_argument("--model", action="append", default=[], metavar="KEY=VALUE",
                    help="a setting added to every run of the study, the references included, over the knob's "
                         "own (a key the model sets is not varied): another model than the scene's, e.g. "
                         "--model hydro.formulation=conservative --model hydro.viscosity=monaghan")
parser.add_argument("--ladder", metavar="S1,S2,...",
                    help="also the reference's own settings at these scales of the step constants, each compared "
                         "with the reference: how fast the reference's settings converge")
parser.add_argument("--full", action="store_true",
                    help="also ten times the particles (hours on 2 cores: the references are RK4 at a small step)")
# scene -> (particle counts, with --full, end time, count override keys). collision-sph ends at
# t = 2, through the stars' first contact (t ~ 1.5): later the merged star's particles mix
# chaotically and any two runs' positions differ by ~0.1 R0 whatever their accuracy (measured to
# t = 5: the reference and its finer twin too). tidal-v3 ends at t = 2, one
# orbital period in, past its pericentre (t ~ 1) and the disruption: later the returning
# debris multiplies small differences a thousandfold (docs/accuracy.md), so that
# neither the positions nor the absorbed mass converge with any affordable step; its point-mass
# criterion makes every t_ff cost ~300 steps.
SCENES = {
    "collision-sph": ([400], [4000], 2.0, lambda n: [f"bodies.0.count={n // 2}", f"bodies.1.count={n // 2}"]),
    "tidal-v3": ([399], [3990], 2.0, lambda n: [f"bodies.0.count={n}"]),
    "evrard": ([10000], [100000], 0.8, lambda n: [f"bodies.0.count={n}"]),
}
END = {}  # --end: scene -> its runs' end time (set by main)

# scene -> the time at which the particles' positions are compared, where not at the end: with
# --end past it, tidal-v3's stay at t = 2, one orbit after the start and before the debris
# returns past the point mass: from there to t = 3 the returning debris multiplies a small
# difference between two runs a thousandfold (docs/accuracy.md), so that the
# positions at t = 3 converge with no affordable step, while at t = 2 they do, at about first
# order. The curves and the debris's energy distribution are compared to the end.
POSITIONS_AT = {"tidal-v3": 2.0}


def step_scale(scale, scene):
    """The four constants of dT1..dT4 scaled together, and with a point mass time.fext too (it
    sets nearly every step of the black-hole scenes, so scaling the four alone changes nothing
    there)."""
    c = 0.3 * scale
    sets = [f"time.fffl={c}", f"time.fhcc={c}", f"time.frcv={c}", f"time.fhcv={c}"]
    if scene.startswith(("tidal", "pw")):
        sets.append(f"time.fext={0.05 * scale}")
    return sets


def knobs(scene, n):
    """(knob, label, --set list) of every run of one scene at n particles; the reference last."""
    out = [("default", "scene's settings", [])]
    for q in (2, 2.5, 3, 5):
        out.append(("q_max", f"q_max {q:g}", [f"kernel.q_max={q}"]))
    if n <= 10000:  # above, the O(N^2) sum costs hours and the reference itself takes the tree
        out.append(("gravity", "direct", ["gravity.self=direct"]))
    for angle in (0.3, 0.5, 0.7, 1.0):
        out.append(("gravity", f"tree {angle:g}", ["gravity.self=tree", f"gravity.opening_angle={angle}"]))
    for s in (4, 2, 0.5, 0.25):
        out.append(("time step", f"steps x{s:g}", step_scale(s, scene)))
    if scene == "evrard":  # the step-level knob is the evrard study's
        for levels in (0, 3, 5, 8):
            out.append(("step levels", f"levels {levels}", [f"time.step_levels={levels}"]))
    # With a point mass, the pull in the kicks, as docs/accuracy.md measured it (its substeps,
    # time.external_substep, are run/bench orbit's study).
    out.append(("integrator", "leapfrog", ["time.integrator=leapfrog", "time.external_substep=0"]))
    out.append(("integrator", "rk4", ["time.integrator=rk4", "time.step_levels=0"]))
    if scene != "evrard":  # the adiabatic Evrard gas has no seed formulation (scene.cpp)
        out.append(("formulation", "conservative + monaghan",
                    ["hydro.formulation=conservative", "hydro.viscosity=monaghan"]))
    return out


# scene -> the reference's one fixed step (time.dt_fixed) at steps x1/4; its finer twin and the
# --ladder levels scale it as they scale the constants (x1/8: half of it). A scene not listed
# has an adaptive reference. tidal-v3's adaptive reference does not converge: its levels' distances
# stop at a floor (in collision-sph docs/physics.md §6's growth cap's, which makes each step depend on the
# run's history; in tidal-v3 lifting the cap alone does not remove it), while one fixed step
# converges at about first order (p = 0.7 to 1; docs/accuracy.md). 1e-4 is under
# the smallest step the adaptive reference took at 3990 (1.8e-4, at the pericentre).
# collision-sph's, for the same reason: its adaptive levels stop at the growth
# cap's floor (the cap sets 42 of the scene's 52 steps), while one fixed step converges at about
# first order (with conservative + Monaghan, and with the seed's model: order 0.84 to 1.03). 1e-3 is 2000 steps to t = 2, and its own error is a 40th to a 49th of the scene's at 400
# and a 17th to a 22nd at 4000; at 2e-3 it was a seventh at 4000, too near steps x0.25.
FIXED_REFERENCE_STEP = {"tidal-v3": 1e-4, "collision-sph": 1e-3}


def reference_step(scene, scale):
    """The fixed step of the reference's settings at `scale`, or None where they are adaptive."""
    base = FIXED_REFERENCE_STEP.get(scene)
    return None if base is None else base * scale / 0.25


def reference_sets(scene, n, scale):
    """The reference: RK4 at `scale` of the default step (or at that scale of the scene's fixed
    reference step), q_max 5, direct gravity up to 10^4 particles (10^3 with a fixed step) and
    the tree at opening angle 0.2 above (the direct sum's cost is O(N^2)).
    Above 10^4, evrard's reference is leapfrog with 8 levels of individual steps at that scale
    instead: RK4 with one global step there takes hours. Measured at 10^4 (docs/accuracy.md): the
    two references end 5.9e-5 apart, a ninth of the scene's error, at a
    thirteenth of the cost."""
    dt = reference_step(scene, scale)
    # A fixed step that resolves the point mass's pericentre takes 20000 steps to tidal-v3's
    # t = 2: about 70 minutes with the direct sum at 3990 particles (2 cores of an AMD
    # EPYC), 20 with the tree.
    # So there the tree at 0.2 too: at dt 4e-4 it ends 6.5e-4 from the direct sum at t = 2
    # (median), a seventh to a tenth of the reference's own error (docs/accuracy.md).
    direct = n <= (1000 if dt is not None else 10000)
    gravity = ["gravity.self=direct"] if direct else ["gravity.self=tree", "gravity.opening_angle=0.2"]
    if scene == "evrard" and n > 10000:
        integrator = ["time.integrator=leapfrog", "time.step_levels=8"]
    else:
        integrator = ["time.integrator=rk4", "time.step_levels=0"]
    step = step_scale(scale, scene) if dt is None else [f"time.dt_fixed={dt:g}"]
    return ["kernel.q_max=5"] + integrator + gravity + step


def reference_label(scene, scale):
    """How a table names the reference's settings at `scale`."""
    dt = reference_step(scene, scale)
    return f"steps x{scale:g}" if dt is None else f"dt {dt:g}"


def model_slug(sets):
    """The model's settings in a file name: hydro.viscosity=monaghan -> -viscosity-monaghan."""
    pieces = [s.split("=", 1) + [""] for s in sets]
    return "".join(re.sub(r"[^\w.+-]", "_", f"-{key.split('.')[-1]}-{value}") for key, value, *_ in pieces)


def study_name(scene, n):
    """The folder of one scene at one size; with --model, the model is in its name, and with
    --end another end time (so that a study to another end never takes or overwrites these runs)."""
    end = scene_end(scene)
    other_end = f"-end{end:g}" if end != SCENES[scene][2] else ""
    return f"{scene}-{n}{other_end}{model_slug(args.model)}"


def scene_end(scene):
    """The end time of a scene's runs: its own, or --end's."""
    return END.get(scene, SCENES[scene][2])


def positions_time(scene, end):
    """When the particles' positions are compared: the scene's positions time or the end,
    whichever comes first (both scaled under --quick)."""
    if scene not in POSITIONS_AT:
        return end
    return min(POSITIONS_AT[scene] * end / scene_end(scene), end)


def run(scene, n, end, count_sets, tag, sets):
    d = os.path.join(args.outdir, study_name(scene, n), tag)
    # A snapshot at the start, at the time the positions are compared and at the end. A
    # checkpoint every 10 wall minutes, so a long run that is stopped (the machine taken away)
    # loses at most that much: --reuse goes on from it.
    at = positions_time(scene, end)
    every = at if at < end else 0
    settings = [f"time.end={end}", f"output.dir={d}", f"output.snapshot_every={every:.17g}",
                "output.checkpoint_wall=600"] + count_sets + sets + args.model  # the model's keys win
    cmd = launch.command(scene, settings, ranks=args.ranks, tidesph=args.tidesph)
    pieces_file = os.path.join(d, "wall_pieces.txt")
    wall_file = os.path.join(d, "wall.txt")  # written only once a run has ended well

    def reached_end():
        try:
            ts = io.read_timeseries(d)
        except (FileNotFoundError, ValueError):
            return None
        return ts if abs(ts["time"][-1] - end) < 1e-12 * end else None

    rows = reached_end() if args.reuse and os.path.exists(wall_file) else None
    if rows is not None:
        wall = float(open(wall_file).read())
    else:
        if os.path.exists(wall_file):
            os.remove(wall_file)
        if args.reuse and glob.glob(os.path.join(d, "checkpoint_*.h5")):
            # A run stopped part way goes on from its newest checkpoint, bit for bit as if never
            # stopped (docs/output.md), given the same scene and settings (tidesph refuses a
            # scene whose initial conditions differ from the checkpoint's). Its wall time is the
            # sum of the pieces timed here; a piece stopped with this script is not counted, so
            # the figure is marked as resumed and kept off the Pareto front.
            cmd = launch.command(scene, settings, ranks=args.ranks, tidesph=args.tidesph, restart=d)
            print(f"  {tag}: going on from its last checkpoint", flush=True)
            with open(os.path.join(d, "resumed"), "w") as f:
                f.write("resumed from a checkpoint: wall time is the sum of the timed pieces\n")
        else:
            for stale in (pieces_file, os.path.join(d, "resumed")):
                if os.path.exists(stale):
                    os.remove(stale)
        done = launch.run_command(cmd)
        with open(pieces_file, "a") as f:
            f.write(f"{done.wall!r}\n")
        if not done.ok:
            print(f"  {tag}: exit {done.returncode}: {done.message()}", file=sys.stderr)
            return None
        if "changed keys" in done.stdout + done.stderr:
            print(f"  {tag}: its settings differ from the stopped run's; remove {d} to start afresh",
                  file=sys.stderr)
            return None
        rows = reached_end()
        if rows is None:
            print(f"  {tag}: stopped before t = {end:g} (resume with --reuse)", file=sys.stderr)
            return None
        wall = sum(float(w) for w in open(pieces_file).read().split())
        with open(wall_file, "w") as f:
            f.write(repr(wall))
    paths = io.snapshot_files(d)
    snap = io.read_snapshot(paths[-1])
    # Each particle's specific orbital energy about the point mass, the star's self-gravity
    # left out, as in a disruption's dM/d(eps), whose distribution sets the fallback rate.
    eps = orbital_energy(snap) if snap["hole_mass"] > 0 else None
    ids, order = snap["ids"], np.argsort(snap["ids"])
    # The positions at `at`: the first snapshot at or after it (written at the first step end
    # there), moved back to `at` along its velocities, an error of a dt^2 / 2 (under 1e-3 R0
    # for tidal-v3's steps of ~1e-3 at the debris's accelerations, ~1e3 only at the pericentre).
    # (read in order up to it, not all: at 10^5 particles each snapshot is megabytes)
    seen = snap if at >= end else next(
        s for s in map(io.read_snapshot, paths) if s["time"] >= at * (1 - 1e-12))
    largest_step = float(rows["dt"][1:].max()) if len(rows["dt"]) > 1 else 0.0
    if seen["time"] - at > 1.01 * largest_step + 1e-12 * max(at, 1.0):
        # a run written by an older study without snapshots at that time (--reuse): no snapshot
        # within a step of `at`, so its positions there cannot be had
        print(f"  {tag}: no snapshot within a step of t = {at:g} (the nearest after is at t = "
              f"{seen['time']:g}): written with other settings; remove {d} to run it again", file=sys.stderr)
        return None
    seen_order = np.argsort(seen["ids"])
    x_at = (seen["x"] - seen["v"] * (seen["time"] - at))[seen_order]
    return dict(tag=tag, wall=wall, resumed=os.path.exists(os.path.join(d, "resumed")),
                steps=len(rows["time"]) - 1, t=rows["time"], r80=rows["r80"],
                mass=rows["mass_gas"], e=rows["e_tot"] + rows["e_absorbed"], lz=rows["lz"] + rows["lz_absorbed"],
                # the energy scale: |W(0)|, or |E(0)| without self-gravity
                e_grav0=abs(float(rows["e_grav"][0])) or abs(float(rows["e_tot"][0])) or 1.0,
                ids=ids[order], eps=None if eps is None else eps[order],
                ids_at=seen["ids"][seen_order], x=x_at)


def compare(r, ref):
    """Errors of run r against the reference run."""
    dx, both = distances_by_id(r["ids_at"], r["x"], ref["ids_at"], ref["x"])
    if not both:
        dx = np.array([np.nan])
    end = min(r["t"][-1], ref["t"][-1])
    grid = np.linspace(0.0, end, 201)
    r80 = np.max(np.abs(np.interp(grid, r["t"], r["r80"]) - np.interp(grid, ref["t"], ref["r80"])))
    m0 = ref["mass"][0]
    mass = np.max(np.abs(np.interp(grid, r["t"], r["mass"]) - np.interp(grid, ref["t"], ref["mass"]))) / m0
    lz_scale = max(abs(r["lz"][0]), 1e-300)
    # The debris's energy distribution: the mean distance between the two runs' quantile
    # functions of eps (the 1-Wasserstein distance, over the 1st to 99th percentiles), in units
    # of the reference's interquartile range. It needs no particle to be matched, so it can
    # converge where single particles' positions do not.
    eps_dist = float("nan")
    if r.get("eps") is not None and ref.get("eps") is not None:
        p = np.linspace(0.01, 0.99, 99)
        spread = np.subtract(*np.percentile(ref["eps"], [75, 25]))
        eps_dist = float(np.mean(np.abs(np.quantile(r["eps"], p) - np.quantile(ref["eps"], p))) / spread)
    return dict(eps_distribution=eps_dist, median_dx=float(np.median(dx)), p90_dx=float(np.percentile(dx, 90)), r80_error=float(r80),
                mass_error=float(mass), energy_drift=float(abs(r["e"][-1] - r["e"][0]) / r["e_grav0"]),
                lz_drift=float(abs(r["lz"][-1] - r["lz"][0]) / lz_scale) if abs(r["lz"][0]) > 1e-12 else float("nan"),
                lost=int(len(ref["ids_at"]) - both))


def pareto(points):
    """Indices of the points no other point beats in both wall time and error."""
    front = []
    for i, (w, e) in enumerate(points):
        if not np.isfinite(e):
            continue
        if not any((w2 <= w and e2 <= e) and (w2 < w or e2 < e) for j, (w2, e2) in enumerate(points) if j != i and np.isfinite(e2)):
            front.append(i)
    return front


def main(argv=None):
    global args
    args = parser.parse_args(argv)
    if args.ladder and {float(x) for x in args.ladder.split(",")} & {0.25, 0.125}:
        parser.error("--ladder: 0.25 is the reference and 0.125 its finer twin, run already")

    for e in args.end:
        name, _, value = e.partition("=")
        try:
            END[name] = float(value)
            ok = name in SCENES and np.isfinite(END[name]) and END[name] > 0.0
        except ValueError:
            ok = False
        if not ok:
            parser.error(f"--end {e}: expected SCENE=T, SCENE one of {', '.join(SCENES)}, T > 0")

    os.makedirs(args.outdir, exist_ok=True)
    table = []
    model = " ".join(args.model)
    if not args.report:
        for scene in args.scenes.split(","):
            counts, more, _, count_sets = SCENES[scene]
            end = scene_end(scene)
            if args.full:
                counts = counts + more
            given = [int(c.split("=")[1]) for c in args.count if c.split("=")[0] == scene]
            if given:
                counts = given
            if args.quick:
                end /= 10
            at = positions_time(scene, end)
            for n in counts:
                print(f"{study_name(scene, n)}: {scene} N = {n} to t = {end:g}, positions at t = {at:g}", flush=True)
                ref = run(scene, n, end, count_sets(n), "reference", reference_sets(scene, n, 0.25))
                if ref is None:
                    sys.exit(f"accuracy.py: the reference run of {scene} at N = {n} failed: no errors to measure")
                results = []
                scales = {}  # the reference's own settings at other scales of its step: label -> scale
                if not args.no_finer:
                    finer = run(scene, n, end, count_sets(n), "finer", reference_sets(scene, n, 0.125))
                    results.append(("reference", f"finer reference ({reference_label(scene, 0.125)})", finer))
                    scales[results[-1][1]] = 0.125
                for scale in ([float(s) for s in args.ladder.split(",")] if args.ladder else []):
                    label = f"reference at {reference_label(scene, scale)}"
                    scales[label] = scale
                    results.append(("ladder", label, run(scene, n, end, count_sets(n), f"ladder_x{scale:g}",
                                                         reference_sets(scene, n, scale))))
                chosen = args.knobs.split(",") if args.knobs else None
                for knob, label, sets in knobs(scene, n):
                    if chosen and knob not in chosen and label not in chosen and knob != "default":
                        continue
                    results.append((knob, label, run(scene, n, end, count_sets(n), label.replace(" ", "_"), sets)))
                for knob, label, r in results:
                    if r is None:
                        table.append(dict(scene=scene, n=n, model=model, end=end, positions_at=at, knob=knob, label=label, failed=True))
                        continue
                    row = dict(scene=scene, n=n, model=model, end=end, positions_at=at, knob=knob, label=label, scale=scales.get(label, ""),
                               wall=r["wall"], steps=r["steps"],
                               resumed=r["resumed"], failed=False, **compare(r, ref))
                    table.append(row)
                    print(f"  {label:28s} wall {r['wall']:7.2f} s  median dx {row['median_dx']:.2e}  "
                          f"p90 {row['p90_dx']:.2e}  r80 {row['r80_error']:.2e}  dE {row['energy_drift']:.2e}  "
                          f"eps distribution {row['eps_distribution']:.2e}", flush=True)
                table.append(dict(scene=scene, n=n, model=model, end=end, positions_at=at, knob="reference",
                                  label=f"reference ({reference_label(scene, 0.25)})",
                                  wall=ref["wall"], steps=ref["steps"], resumed=ref["resumed"], failed=False,
                                  **compare(ref, ref)))

    else:
        # Rows of earlier runs' CSVs, merged: redraws the plots and tables without running.
        numeric = {"n": int, "end": float, "positions_at": float, "scale": float, "wall": float, "steps": int, "median_dx": float, "p90_dx": float,
                   "r80_error": float, "mass_error": float, "energy_drift": float, "lz_drift": float, "lost": int,
                   "eps_distribution": float}
        for path in args.report:
            with open(path) as f:
                for row in csv.DictReader(f):
                    row["failed"] = row["failed"] == "True"
                    row["resumed"] = row.get("resumed", "") == "True"
                    row.pop("pareto", None)
                    row["model"] = row.get("model") or ""  # CSVs before --model: the scene's own
                    row["positions_at"] = row.get("positions_at") or row["end"]  # older studies: the end
                    for k, conv in numeric.items():
                        if row.get(k, "") != "":
                            row[k] = conv(row[k])
                    table.append(row)

    fields = ["scene", "n", "model", "end", "positions_at", "knob", "label", "scale", "wall", "steps", "median_dx", "p90_dx", "r80_error",
              "mass_error", "eps_distribution", "energy_drift", "lz_drift", "lost", "failed", "resumed", "pareto"]
    groups = {}
    for row in table:
        groups.setdefault((row["scene"], row["n"], row["model"]), []).append(row)
    for (scene, n, model), rows in groups.items():
        if len({float(r["positions_at"]) for r in rows}) > 1:
            print(f"accuracy.py: {scene} at N = {n}: the CSVs compare positions at different times "
                  f"({sorted({float(r['positions_at']) for r in rows})}); one table mixes them", file=sys.stderr)
    for rows in groups.values():
        # A resumed run's wall time is not a measurement of one run: it stays off the front.
        live = [r for r in rows if not r["failed"] and not r.get("resumed") and r["knob"] not in ("reference", "ladder")]
        for i in pareto([(r["wall"], r["median_dx"]) for r in live]):
            live[i]["pareto"] = True

    MEASURES = (("median_dx", "median dx"), ("p90_dx", "p90 dx"), ("r80_error", "max d r80"),
                ("mass_error", "max dM/M"), ("eps_distribution", "eps distribution"))


    def reference_error(rows):
        """The reference's own error in each measure, from its settings at other scales of the step
        (--ladder 1,0.5; the finer twin at 0.125 checks it). With d(s) the distance of the level at
        scale s from the reference (0.25), an error C h^p gives d(0.5) / d(1) = 1 / (2^p + 1): so p,
        and the reference's own error C h^p = d(0.5) / (2^p - 1), or from the twin d(0.125) /
        (1 - 2^-p). {key: (p, from the ladder, from the twin, d(0.5) / d(1), the twin and x0.5's own
        order, the own error at it)}; p is nan where d(0.5) / d(1) >= 1/2, a ladder that does not
        converge. Empty without the levels."""
        by_scale = {float(r["scale"]): r for r in rows if r.get("scale", "") != "" and not r["failed"]}
        out = {}
        for key, _ in MEASURES:
            d = {s: float(r[key]) for s, r in by_scale.items() if r.get(key, "") != "" and np.isfinite(float(r[key]))}
            if 1.0 not in d or 0.5 not in d or d[1.0] <= 0.0:
                continue
            ratio = d[0.5] / d[1.0]
            p = float(np.log2(1.0 / ratio - 1.0)) if 0.0 < ratio < 0.5 else float("nan")
            converging = np.isfinite(p) and p > 0.0
            from_ladder = d[0.5] / (2.0 ** p - 1.0) if converging else float("nan")
            from_twin = d[0.125] / (1.0 - 2.0 ** -p) if converging and 0.125 in d else float("nan")
            # The twin and the x0.5 level alone: d(0.125) / d(0.5) = 2^-p, an order of their own
            # (the order need not be one constant), and the own error it gives, d(0.5) / (2^p - 1).
            p_fine = float(-np.log2(d[0.125] / d[0.5])) if 0.125 in d and 0.0 < d[0.125] < d[0.5] else float("nan")
            from_fine = d[0.5] / (2.0 ** p_fine - 1.0) if np.isfinite(p_fine) and p_fine > 0.0 else float("nan")
            out[key] = (p, from_ladder, from_twin, ratio, p_fine, from_fine)
        return out


    def convergence_note(rows):
        """One paragraph on how converged the reference is, or "" without its ladder."""
        errors = reference_error(rows)
        if not errors:
            return ""
        default = next((r for r in rows if r["knob"] == "default" and not r["failed"]), None)
        parts = []
        for key, name in MEASURES:
            if key not in errors:
                continue
            p, ladder, twin, ratio, p_fine, fine = errors[key]
            if ratio == 0.0:
                parts.append(f"{name}: the x0.5 level equals the reference (d2 = 0): no order")
                continue
            if not np.isfinite(p):
                parts.append(f"{name}: the ladder does not converge (d2 / d4 = {ratio:.2f} >= 1/2)")
                continue
            text = f"{name}: order {p:.2f}, own error {ladder:.1e}"
            if np.isfinite(twin):
                text += f" ({twin:.1e} from the finer twin at that order"
                text += f"; the twin and x0.5 alone: order {p_fine:.2f}, {fine:.1e})" if np.isfinite(fine) else ")"
            scene_error = default.get(key, "") if default is not None else ""
            if scene_error != "" and np.isfinite(float(scene_error)) and float(scene_error) > 0.0:
                times = float(scene_error) / ladder
                text += (f", {times:.2g} times under the scene's" if times >= 1.0
                         else f", {1.0 / times:.2g} times over the scene's")
            parts.append(text)
        return ("The reference's own error, estimated from its ladder (its settings at 4 and 2 times its step, "
                "each against it: for an error C h^p the distances d4 and d2 give d2 / d4 = 1 / (2^p + 1), "
                "and the reference's own error C h^p = d2 / (2^p - 1)): " + "; ".join(parts) + ".")


    csv_path = os.path.join(args.outdir, "accuracy.csv" if not args.report else "accuracy-merged.csv")
    with open(csv_path, "w") as f:
        w = csv.DictWriter(f, fieldnames=fields, extrasaction="ignore")
        w.writeheader()
        for row in table:
            w.writerow({k: row.get(k, "") for k in fields})

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    pngs = []
    def title(scene, n, model):
        return f"{scene}, N = {n}" + (f", {model}" if model else "")


    def png_name(scene, n, model):
        return f"accuracy-{scene}-{n}{model_slug(model.split())}.png"


    for (scene, n, model), rows in groups.items():
        fig, ax = plt.subplots(figsize=(7.5, 5))
        live = [r for r in rows if not r["failed"] and r["knob"] != "reference"]
        default = next((r for r in live if r["knob"] == "default"), None)
        for knob in ("q_max", "gravity", "time step", "step levels", "integrator", "formulation", "ladder"):
            pts = [r for r in live if r["knob"] == knob]
            if default is not None and knob not in ("formulation", "ladder"):
                pts = pts + [default]
            pts.sort(key=lambda r: r["wall"])
            if pts:
                ax.plot([r["wall"] for r in pts], [max(r["median_dx"], 1e-12) for r in pts], "o-", label=knob)
                for r in pts:
                    if r is not default:
                        ax.annotate(r["label"], (r["wall"], max(r["median_dx"], 1e-12)), fontsize=7,
                                    xytext=(3, 3), textcoords="offset points")
        front = sorted([r for r in live if r.get("pareto")], key=lambda r: r["wall"])
        ax.plot([r["wall"] for r in front], [max(r["median_dx"], 1e-12) for r in front], "k--", lw=1, label="Pareto front")
        ax.scatter([r["wall"] for r in front], [max(r["median_dx"], 1e-12) for r in front], s=90,
                   facecolors="none", edgecolors="k")
        if default is not None:
            ax.scatter([default["wall"]], [max(default["median_dx"], 1e-12)], marker="*", s=200, c="red",
                       zorder=5, label="scene's settings")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(f"wall time of the run [s] ({args.ranks} ranks)")
        ax.set_ylabel(f"median particle position error at t = {float(rows[0]['positions_at']):g} [R]")
        ax.set_title(f"{title(scene, n, model)}, to t = {rows[0]['end']:g}", fontsize=10)
        ax.legend(fontsize=8)
        fig.tight_layout()
        png = os.path.join(args.outdir, png_name(scene, n, model))
        fig.savefig(png, dpi=110)
        plt.close(fig)
        pngs.append(png)
    for (scene, n, model), rows in groups.items():
        note = convergence_note(rows)
        if note:
            print(f"{title(scene, n, model)}: {note}")
    print("wrote", csv_path, *pngs)

    def eps_cell(r):
        """The energy distribution's distance: blank without a point mass and in CSVs before it."""
        value = r.get("eps_distribution", "")
        return "" if value == "" or not np.isfinite(float(value)) else f"{float(value):.1e}"


    if args.doc:
        import shutil
        docdir = os.path.join(os.path.dirname(args.doc), "accuracy")
        os.makedirs(docdir, exist_ok=True)
        for p in pngs:
            if not (os.path.exists(os.path.join(docdir, os.path.basename(p))) and
                    os.path.samefile(p, os.path.join(docdir, os.path.basename(p)))):
                shutil.copy(p, docdir)
        with open(args.doc + ".table", "w") as f:
            for (scene, n, model), rows in groups.items():
                at = float(rows[0]["positions_at"])
                when = f", positions at t = {at:g}" if at != float(rows[0]["end"]) else ""
                f.write(f"\n### {title(scene, n, model)}, to t = {rows[0]['end']:g}{when}\n\n")
                f.write("| run | wall s | steps | median dx | p90 dx | max d r80 | max dM/M | eps distribution "
                        "| dE/\\|W0\\| | dLz/Lz | Pareto |\n")
                f.write("|---|---|---|---|---|---|---|---|---|---|---|\n")
                for r in rows:
                    if r["failed"]:
                        f.write(f"| {r['label']} | failed | | | | | | | | | |\n")
                        continue
                    wall = f"{r['wall']:.2f}" + (" (resumed)" if r.get("resumed") else "")
                    f.write(f"| {r['label']} | {wall} | {r['steps']} | {r['median_dx']:.2e} | {r['p90_dx']:.2e} | "
                            f"{r['r80_error']:.2e} | {r['mass_error']:.1e} | {eps_cell(r)} | {r['energy_drift']:.1e} | "
                            f"{r['lz_drift']:.1e} | "
                            f"{'yes' if r.get('pareto') else ''} |\n")
                note = convergence_note(rows)
                if note:
                    f.write(f"\n{note}\n")
                f.write(f"\n![{scene}](accuracy/{png_name(scene, n, model)})\n")
        print("wrote", args.doc + ".table")


if __name__ == "__main__":
    main()

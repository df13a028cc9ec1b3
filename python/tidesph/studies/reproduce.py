"""The whole thesis in one command: run/reproduce [--reuse] [--quick] [--scan [--jobs J]].

Runs the twelve experiments of docs/physics.md §8 on 2 ranks (TIDESPH_RANKS to change), then the
supplementary runs two at a time on one rank each (the collisions with two more random seeds,
for the spread; tidal-v10 for longer and at N = 4000; the gas collisions with an adiabatic gas;
pw-v3 on two more seeds, with and without viscosity, with the conservative formulation, and with
a finer step; collision-nbody with its softening floor halved and doubled; each star alone at
t = 0, its forces' virial), measures what each of the thesis's claims says, draws the
counterparts of its figures into docs/reproduction/ and writes docs/reproduction.md.
--reuse keeps runs already complete in output/reproduce (to redraw without rerunning);
--quick runs every experiment to a tenth of its time, for trying the pipeline (its report says
so and is not the reproduction). --scan runs the verdicts over a grid of the open parameters
instead (scan.py), which the next report shows.
"""
import argparse
import concurrent.futures
import datetime
import os
import platform
import shlex
import subprocess
import sys
import time

import h5py
import numpy as np

from tidesph import io, plot
from tidesph import run as launch
from tidesph.analysis import (axis_ratio, bound_fraction, gas_energy, kepler_ring, self_bound, specific_energy,
                              virial_of_forces)

ROOT = launch.repository()
FIGURES = os.path.join(ROOT, "docs", "reproduction")
REPORT = os.path.join(ROOT, "docs", "reproduction.md")

# id, thesis section and figures, end time (docs/physics.md §8), times to draw, the thesis's claim.
EXPERIMENTS = [
    ("collision-sph", "4.1-4.2, fig. 4.2.1", 15, [0, 3, 6, 15], "the stars merge into one that keeps a roughly constant size (r80 flat)"),
    ("collision-nbody", "4.2, fig. 4.2.2", 15, [0, 3, 6, 15], "after the collision the particles fly apart; r80 grows without bound"),
    ("collision-gamma1", "4.3.1, fig. 4.3.1.1", 15, [0, 4, 15], "collapses to a tiny, point-like clump"),
    ("collision-gamma5-3", "4.3.1, fig. 4.3.1.2", 15, [0, 4, 15], "merges, less tightly bound than gamma = 4/3"),
    ("collision-gamma2", "4.3.1, fig. 4.3.1.3", 15, [0, 4, 15], "both stars and the merger loosely bound, many particles escape"),
    ("tidal-v0", "5.1", 3, [0, 0.5, 0.8, 3], "the whole star is swallowed, stretched on the way in"),
    ("tidal-v3", "5.2", 25, [0, 2, 10, 20], "disrupted; the debris keeps orbiting; after 20 t_ff an elliptical ring"),
    ("tidal-v6", "5.2", 25, [0, 5, 15, 25], "disrupted on a wider orbit; the debris orbits"),
    ("tidal-v10", "5.2", 10, [0, 1, 5, 10], "distorted, not disrupted; recedes and becomes round again"),
    ("pw-v0", "6.2, fig. 6.2.2-6.2.4", 3, [0, 0.5, 0.8, 3], "swallowed faster than with the Newtonian potential"),
    ("pw-v3", "6.3, fig. 6.3.1-6.3.4", 10, [0, 0.5, 1.0, 10], "the whole star is swallowed while being stretched (Newtonian: a ring)"),
    ("pw-v6", "6.3, fig. 6.3.5-6.3.9", 45, [0, 10, 25, 40], "disrupted; after 40 t_ff a circular (not elliptical) ring"),
]
COLLISIONS = [e[0] for e in EXPERIMENTS if e[0].startswith("collision")]
SPREAD_SEEDS = [2, 3]
LONG_END = 40  # tidal-v10's longer run (the differences section)
# tidal-v10 again at N = 4000 on seeds 1 to 3, to LONG_END: at N = 400 the random spheres start
# with core axis ratios of 0.85 to 0.92 by sampling alone, as far from round as the claim's
# "round again" margin, so the claim is also judged where the spheres start at 0.95 to 0.97,
# at t = 10 as the scene's run and at LONG_END, the time its core needs to round.
LARGE_N = 3999
LARGE = ["bodies.0.count=%d" % LARGE_N]
# pw-v3 on seeds 2 and 3, with the seed's viscosity and without it: what keeps the particles
# the point mass does not take from falling in.
INVISCID = ["hydro.viscosity=none"]
# pw-v3 on seeds 2 and 3 with the momentum-conserving formulation and its viscosity in place of
# the seed's: whether the escape belongs to the seed's force forms or to any viscosity.
CONSERVATIVE = ["hydro.formulation=conservative", "hydro.viscosity=monaghan"]
# pw-v3 on seeds 2 and 3 again with time.fext a quarter of the scene's: whether the particles
# that escape are a time-step error.
FINER_STEP = 0.25
# collision-nbody on seeds 1 to 3 with its softening floor halved and doubled: how many particles
# the collapse frees as the floor changes, and what the integration's energy does meanwhile.
FLOORS = (0.025, 0.1)
# The stars whose c_s0 the code's own forces are checked against (discrete_virial): one of the
# collisions for each gamma, and the tidal scenes' star (tidal-v0's stands for all six).
VIRIAL_STARS = ["collision-gamma1", "collision-sph", "collision-gamma5-3", "collision-gamma2", "tidal-v0"]
VIRIAL_SEEDS = (1, 2, 3, 4, 5)
ADIABATIC = ["collision-sph", "collision-gamma5-3", "collision-gamma2"]
ADIABATIC_GAS = ["hydro.eos=adiabatic", "hydro.formulation=conservative", "hydro.viscosity=monaghan"]
RANKS = int(os.environ.get("TIDESPH_RANKS", "2"))  # the report says 2


def git_describe():
    try:
        return subprocess.run(["git", "describe", "--always", "--dirty", "--tags"], cwd=ROOT,
                              capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def run_name(scene, seed, variant=""):
    """A run's directory in output/reproduce and its key in the wall times: the scene, the
    variant ("-long", "-adiabatic", "-n4000", "-inviscid", "-conservative", "-finer", "-floor0.025"), and the
    seed where it is not 1."""
    return scene + variant + ("" if seed == 1 else "-seed%d" % seed)


def core_shapes(directory):
    """(time, core axis ratio) of every snapshot of a run (tidesph.analysis.axis_ratio)."""
    shots = [io.read_snapshot(f) for f in io.snapshot_files(directory)]
    return [(x["time"], axis_ratio(x["x"])) for x in shots]


def run(binary, out_root, scene, end, seed, reuse, variant="", extra=(), ranks=RANKS):
    """One run (`ranks` 1: one of the supplementary runs, two of which go side by side)."""
    name = run_name(scene, seed, variant)
    directory = os.path.join(out_root, name)
    sets = ["time.end=%g" % end, "particles.seed=%d" % seed, "output.checkpoint_wall=0"] + list(extra)
    command = launch.command(scene, sets, directory, ranks=ranks, tidesph=binary)
    if not (reuse and launch.recorded(directory)):
        print("run/reproduce: " + name + " to t = %g ..." % end, flush=True)
    ok, wall, message = launch.run_recorded(command, directory, reuse,
                                            env=launch.side_by_side() if ranks == 1 else None)
    if not ok:
        sys.exit("run/reproduce: %s failed: %s" % (name, message))
    return directory, wall, command


def discrete_virial(binary, out_root, reuse):
    """{ident: [c_s0 factor per seed]}: the c_s0, over the scene's, at which the code's own forces
    on the scene's first star, alone and at rest, balance at t = 0 (virial_of_forces zero). The
    pressure's part of that sum goes as c_s0^2 and gravity's not at all, so one run with the
    scene's c_s0 and one with c_s0 near zero give the factor sqrt(-gravity's / pressure's)."""
    import yaml
    factors = {}
    folder = os.path.join(out_root, "virial")
    os.makedirs(folder, exist_ok=True)
    for ident in VIRIAL_STARS:
        with open(launch.scene_path(ident)) as f:
            scene = yaml.safe_load(f)
        star = dict(scene["bodies"][0], center=[0, 0, 0], velocity=[0, 0, 0])
        scene.update(name=ident + "-star", bodies=[star])
        scene.pop("black_hole", None)
        path = os.path.join(folder, ident + ".yaml")
        with open(path, "w") as f:
            yaml.safe_dump(scene, f)
        c = scene["hydro"]["sound_speed"]
        factors[ident] = []
        for seed in VIRIAL_SEEDS:
            sums = []
            for tag, speed in (("gravity", 1e-9 * c), ("both", c)):
                directory = os.path.join(folder, "%s-%s-seed%d" % (ident, tag, seed))
                sets = ["time.end=1e-3", "particles.seed=%d" % seed, "hydro.sound_speed=%.9g" % speed,
                        "output.checkpoint_wall=0"]
                ok, _, message = launch.run_recorded(launch.command(path, sets, directory, ranks=1, tidesph=binary),
                                                     directory, reuse, env=launch.side_by_side())
                if not ok:
                    sys.exit("run/reproduce: %s failed: %s" % (directory, message))
                sums.append(virial_of_forces(io.read_snapshot(io.snapshot_files(directory)[0])))
            gravity, both = sums
            if not (gravity < 0 < both - gravity):
                sys.exit("run/reproduce: %s seed %d: no c_s0 balances its forces (gravity's part %g, pressure's %g)"
                         % (ident, seed, gravity, both - gravity))
            factors[ident].append(float(np.sqrt(-gravity / (both - gravity))))
    return factors


def final_snapshot(directory):
    return io.read_snapshot(io.snapshot_files(directory)[-1])


def measure(ident, directory):
    ts = io.read_timeseries(directory)
    s = final_snapshot(directory)
    m = {"t_end": float(ts["time"][-1]), "r80_0": float(ts["r80"][0]), "r80_end": float(ts["r80"][-1])}
    m["energy_0"] = float(ts["e_tot"][0])
    m["steps"], m["n_0"] = int(ts["step"][-1]), int(ts["n_gas"][0])
    m["largest_momentum"] = float(np.sqrt(ts["px"] ** 2 + ts["py"] ** 2 + ts["pz"] ** 2).max())
    conserved = ts["e_tot"] + ts["e_absorbed"]
    m["energy_change"] = float((conserved[-1] - conserved[0]) / abs(ts["e_grav"][0]))
    # How bound the gas is at the end: e_kin + e_int + e_grav per unit mass (no point mass here).
    m["binding"] = float((ts["e_kin"][-1] + ts["e_int"][-1] + ts["e_grav"][-1]) / ts["mass_gas"][-1]) if ts["mass_gas"][-1] else float("nan")
    m["r80_min"], m["t_r80_min"] = float(ts["r80"].min()), float(ts["time"][int(np.argmin(ts["r80"]))])
    gas0 = ts["mass_gas"][0]
    absorbed = (ts["mass_bh"] - ts["mass_bh"][0]) / gas0 if ts["mass_bh"][0] else np.zeros_like(ts["time"])
    m["absorbed"] = float(absorbed[-1])
    half = np.nonzero(absorbed >= 0.5)[0]
    m["t_half"] = float(ts["time"][half[0]]) if len(half) else float("nan")
    late = ts["time"] >= 0.5 * ts["time"][-1]
    m["r80_late_min"], m["r80_late_max"] = float(ts["r80"][late].min()), float(ts["r80"][late].max())
    m["bound"] = bound_fraction(s)
    e = specific_energy(s)
    m["n_left"], m["n_bound"] = len(s["x"]), int(np.sum(e < 0))
    if s["hole_mass"] > 0:  # the debris ring about the point mass (NaN where too few are left)
        ring = kepler_ring(s["x"] - s["hole_x"], s["v"] - s["hole_v"], e < 0, s["G"] * s["hole_mass"])
        m.update({"ring_" + k: v for k, v in ring.items()})
    if len(s["x"]):
        densest = s["x"][np.argmax(s["rho"])]
        m["core"] = float(np.mean(np.linalg.norm(s["x"] - densest, axis=1) < 0.5))
        m["axis_ratio"] = axis_ratio(s["x"])
        m["remnant"] = float(np.mean(np.linalg.norm(s["x"] - np.median(s["x"], axis=0), axis=1) < 2.0))
        if ident == "tidal-v10":  # "distorted, then round again": the core's shape over time
            ratios = [ratio for _, ratio in core_shapes(directory)]
            m["axis_ratio_0"], m["axis_ratio_min"] = ratios[0], min(ratios)
            # and whether it still holds together: its self-bound part, and how far it spreads
            m["self_bound"] = float(np.mean(self_bound(s)[0]))
            m["r80_median"] = float(np.percentile(np.linalg.norm(s["x"] - np.median(s["x"], axis=0), axis=1), 80))
        m["median_x"] = float(np.median(s["x"][:, 0]))
        centre = s["x"].mean(axis=0)
        m["distance"] = float(np.linalg.norm(centre))
        m["radial_velocity"] = float(np.dot(s["v"].mean(axis=0), centre) / max(np.linalg.norm(centre), 1e-300))
    return m, ts


def large_star(directory, verdict_time):
    """tidal-v10's run at N = 4000 measured at its end (measure), with its self-bound fraction
    also at the snapshot nearest `verdict_time` (the scene's own end), and the gas's own energy
    K + U + W (tidesph.analysis.gas_energy) at the start and at the end, in units of |W(0)|."""
    m, _ = measure("tidal-v10", directory)
    first, at_verdict = io.nearest_snapshots(directory, [0.0, verdict_time])
    m["self_bound_verdict"], m["t_verdict"] = float(np.mean(self_bound(at_verdict)[0])), float(at_verdict["time"])
    k0, u0, w0 = gas_energy(first)
    m["gas_energy_0"] = (k0 + u0 + w0) / abs(w0)
    m["gas_energy_end"] = sum(gas_energy(final_snapshot(directory))) / abs(w0)
    return m


def status(*parts):
    """"yes" where every part of a claim holds, "partly" where some do, else "no"."""
    return "yes" if all(parts) else ("partly" if any(parts) else "no")


def receding_star(a):
    """tidal-v10's claim, (text, verdict). "Not disrupted": the star still holds together, over
    0.7 of it self-bound by the energy criterion (tidesph.analysis.self_bound); how far it has
    swollen (the particles within 2 R0 of its median) is reported beside it, not judged: a bound
    star puffed up by the tidal heating of its passage is distorted, not disrupted. "Round
    again": the core's axis ratio at the end back to over 0.9 of its starting one."""
    return ("absorbed %.3f; %.2f of the star self-bound at t = %.3g (%.2f of the particles within 2 R0 of its "
            "median); at r = %.1f, moving out at %.2f; core axis ratio %.2f at t = 0, %.2f at its most "
            "distorted, %.2f at the end"
            % (a["absorbed"], a["self_bound"], a["t_end"], a["remnant"], a["distance"], a["radial_velocity"],
               a["axis_ratio_0"], a["axis_ratio_min"], a["axis_ratio"]),
            status(a["absorbed"] == 0 and a["self_bound"] > 0.7 and a["radial_velocity"] > 0,
                   a["axis_ratio"] > 0.9 * a["axis_ratio_0"]))


def verdicts(m, spread):
    """The measured figure that tests each claim, and whether it holds: "yes", "partly" (the
    claim has two parts and one holds) or "no"."""
    r = {}
    a = m["collision-sph"]
    flat = (a["r80_late_max"] - a["r80_late_min"]) / a["r80_late_max"]
    r["collision-sph"] = ("r80 at t = %.3g: %.2f (from %.2f); over its second half between %.2f and %.2f (%.0f %% variation)"
                          % (a["t_end"], a["r80_end"], a["r80_0"], a["r80_late_min"], a["r80_late_max"], 100 * flat),
                          status(a["r80_late_max"] < 1.5, flat < 0.3))
    a = m["collision-nbody"]
    # "Without bound" needs the particles unbound: r80 cannot grow for ever while over 80 % are bound.
    r["collision-nbody"] = ("r80 %.2f -> %.2f; energy change %.3f |W(0)|; %.2f of the particles bound (unbound "
                            "needed over 0.2 for r80 to grow without bound)"
                            % (a["r80_0"], a["r80_end"], a["energy_change"], a["bound"]),
                            status(a["r80_end"] > 2 * a["r80_0"], a["bound"] < 0.8))
    a = m["collision-gamma1"]
    r["collision-gamma1"] = ("r80 at t = %.3g: %.2f; fraction within 0.5 R0 of the densest particle %.2f "
                             "(point-like: over half)" % (a["t_end"], a["r80_end"], a["core"]), status(a["core"] > 0.5))
    a, b = m["collision-gamma5-3"], m["collision-sph"]
    r["collision-gamma5-3"] = ("r80 at t = %.3g: %.2f (gamma 4/3: %.2f); bound %.2f; energy per unit mass %.3f "
                               "(gamma 4/3: %.3f; less negative is less tightly bound)"
                               % (a["t_end"], a["r80_end"], b["r80_end"], a["bound"], a["binding"], b["binding"]),
                               status(a["r80_end"] < 1.5 and a["bound"] > 0.9, a["binding"] > b["binding"]))
    a = m["collision-gamma2"]
    r["collision-gamma2"] = ("r80 at t = %.3g: %.2f (gamma 4/3: %.2f); unbound fraction %.2f (many escape: over 0.2); "
                             "energy per unit mass %.3f (gamma 4/3: %.3f)"
                             % (a["t_end"], a["r80_end"], b["r80_end"], 1 - a["bound"], a["binding"], b["binding"]),
                             status(a["binding"] > b["binding"], 1 - a["bound"] > 0.2))
    a = m["tidal-v0"]
    r["tidal-v0"] = ("absorbed %.3f by t = %.2f; half by t = %.3f" % (a["absorbed"], a["t_end"], a["t_half"]), status(a["absorbed"] > 0.99))
    # A debris ring (tidesph.analysis.kepler_ring): closed where the bound debris fills over 0.8 of
    # its mean orbit's mean anomaly (a stream not yet wrapped round fills its own share of it);
    # elliptical where its centroid sits farther from the point mass than the same particles' would
    # at random azimuths (95th percentile), circular where not.
    def ring(a):
        return ("debris ring of e %.2f from its centroid (offset %.2f of its mean radius; the same particles at random "
                "azimuths read up to %.2f), filling %.0f %% of its mean orbit (e %.2f)"
                % (a["ring_eccentricity"], a["ring_offset"], a["ring_floor"], 100 * a["ring_coverage"],
                   a["ring_orbit_eccentricity"]))

    a = m["tidal-v3"]
    r["tidal-v3"] = ("absorbed %.3f; of the rest %.2f bound; %s" % (a["absorbed"], a["bound"], ring(a)),
                     status(a["absorbed"] < 0.99 and a["bound"] > 0.5,
                            a["ring_coverage"] > 0.8 and a["ring_offset"] > a["ring_floor"]))
    a = m["tidal-v6"]
    r["tidal-v6"] = ("absorbed %.3f; r80 at t = %.3g: %.2f; of the rest %.2f bound; %s"
                     % (a["absorbed"], a["t_end"], a["r80_end"], a["bound"], ring(a)),
                     status(a["r80_end"] > 3, a["bound"] > 0.5))
    r["tidal-v10"] = receding_star(m["tidal-v10"])
    a, b = m["pw-v0"], m["tidal-v0"]
    r["pw-v0"] = ("half absorbed at t = %.3f (Newtonian %.3f); all (%.3f) by t = %.2f (Newtonian %.2f)"
                  % (a["t_half"], b["t_half"], a["absorbed"], a["t_end"], b["t_end"]), status(a["t_half"] < b["t_half"]))
    a = m["pw-v3"]
    r["pw-v3"] = ("absorbed %.3f by t = %.2f (Newtonian tidal-v3: %.3f by t = %.3g)" % (a["absorbed"], a["t_end"], m["tidal-v3"]["absorbed"], m["tidal-v3"]["t_end"]),
                  status(a["absorbed"] > 0.99))
    a, b = m["pw-v6"], m["tidal-v6"]
    # Circular "not elliptical" is decided only if the Newtonian ring of the same orbit reads
    # elliptical beyond the noise while this one does not.
    decided = b["ring_offset"] > b["ring_floor"]
    r["pw-v6"] = ("absorbed %.3f; of the rest %.2f bound; %s; Newtonian tidal-v6 reads offset %.2f (floor %.2f, "
                  "e %.2f)%s" % (a["absorbed"], a["bound"], ring(a), b["ring_offset"], b["ring_floor"],
                                 b["ring_eccentricity"], "" if decided else ": the two cannot be told apart"),
                  status(a["ring_coverage"] > 0.8, decided and a["ring_offset"] <= a["ring_floor"]))
    for ident in COLLISIONS:
        values = [spread[ident][s]["r80_end"] for s in sorted(spread[ident])]
        text, ok = r[ident]
        r[ident] = (text + "; r80 at the end over seeds 1-3: " + ", ".join("%.2f" % v for v in values), ok)
    return r


# Why a result differs from the thesis, where it does (written from the measurements above).
def freed_with_energy(floors, scene_runs, scene_floor):
    """collision-nbody over its softening floors (FLOORS' runs and the scene's own, seeds 1 to 3):
    the mean unbound fraction and the largest energy change at each, and the most any run frees."""
    runs = {scene_floor: list(scene_runs)}
    for (floor, _), m in floors.items():
        runs.setdefault(floor, []).append(m)
    order = sorted(runs)
    most = max(1 - m["bound"] for ms in runs.values() for m in ms)
    return (" Over the floors %s (the scene's %g) the mean unbound fraction is %s and the largest energy change "
            "%s |W(0)|: %s." % (
                ", ".join("%g" % f for f in order), scene_floor,
                ", ".join("%.2f" % np.mean([1 - m["bound"] for m in runs[f]]) for f in order),
                ", ".join("%.3f" % max(abs(m["energy_change"]) for m in runs[f]) for f in order),
                "none of these runs frees over 0.2 (the most, %.3f)" % most if most <= 0.2 else
                "the most, %.3f, is over 0.2" % most))


def differences(m, spread, long_shapes, long_end, long_from, adiabatic, large, plunges, floors, nbody_floor):
    """Why each result that differs from the thesis does, built from the measurements."""
    shapes = "; ".join("seed %d: %.2f at t = 0, %.2f to %.2f after t = %g" % (seed, first, min(late), max(late), long_from)
                       for seed, (late, first) in sorted(long_shapes.items()))
    seeds = {i: ", ".join("%.2f" % spread[i][k]["r80_end"] for k in sorted(spread[i])) for i in COLLISIONS}
    sph, nb, g1, g53, g2 = (m[i] for i in COLLISIONS)
    gammas = {"collision-sph": "4/3", "collision-gamma5-3": "5/3", "collision-gamma2": "2"}
    stiff = [adiabatic[i]["binding"] for i in ("collision-gamma5-3", "collision-gamma2")]
    order = ("the stiffer gases stay more tightly bound than gamma = 4/3: heating alone does not give the thesis's order"
             if max(stiff) < adiabatic["collision-sph"]["binding"] else
             "heated, the stiffer gases are the less tightly bound, as the thesis has them"
             if min(stiff) > adiabatic["collision-sph"]["binding"] else
             "one stiffer gas is more tightly bound than gamma = 4/3 and one less")
    heated = (" With an adiabatic gas instead (`--set %s`, seed 1: the EOS, which the collision's shocks heat, with "
              "the formulation and viscosity it needs, changed together), the energy per unit mass is %s, with %s of "
              "the particles unbound: %s." % (
                  " ".join(ADIABATIC_GAS), ", ".join("%.3f at gamma %s" % (adiabatic[i]["binding"], gammas[i]) for i in ADIABATIC),
                  ", ".join("%.2f" % (1 - adiabatic[i]["bound"]) for i in ADIABATIC), order))
    t3, t6, t10, p6 = m["tidal-v3"], m["tidal-v6"], m["tidal-v10"], m["pw-v6"]
    return {
        "collision-sph": "The stars merge (r80 from %.2f to %s at t = 15 over seeds 1-3), but the merger is not of constant "
        "size: it falls into a dense core (r80 %.2f at t = %.1f) and re-expands for the rest of the run, still growing at "
        "t = 15 (fig. r80-gamma). A gamma = 4/3 star in equilibrium has E = (3 gamma - 4) W / (3 (gamma - 1)) = 0 "
        "whatever its radius, so a gamma = 4/3 gas of negative energy has no equilibrium to settle into: each star "
        "starts in the continuum sphere's virial equilibrium (c_s0 by docs/physics.md's principle), with E = 0, and the pair, bound to each "
        "other, with E = %.2f, from which the seed's viscosity takes %.2f |W(0)| more by t = 15 without heating the "
        "barotropic gas. The merger collapses until the kernel's resolution halts it and rebounds. The merged star "
        "also drifts (its median to x = %.1f by t = 15, so the figure follows it): the seed's force forms do not "
        "conserve momentum (|P| reaches %.2f; `hydro.formulation: conservative` conserves it)." % (
            sph["r80_0"], seeds["collision-sph"], sph["r80_min"], sph["t_r80_min"], sph["energy_0"],
            -sph["energy_change"], sph["median_x"], sph["largest_momentum"]),
        "collision-nbody": "r80 grows (to %.2f, and %s over seeds 1-3) with the energy kept to %.3f |W(0)|, but %.0f %% of the "
        "particles are bound at t = 15: what docs/physics.md §8's note expects of an exact integration, a bound, virialising merger "
        "that loses some particles. r80 keeps growing over the run because the bound halo is still moving out and the "
        "unbound %.0f %% leave; it cannot grow without bound. (With `kernel.h_min` = 0.05: without it the cold collapse is "
        "singular, docs/physics.md §8.) %s.%s" % (
            nb["r80_end"], seeds["collision-nbody"], nb["energy_change"], 100 * nb["bound"], 100 * (1 - nb["bound"]),
            "; ".join("%s at %g (`--set kernel.h_min=%g`, seeds 1-3) %s of the particles are unbound and the "
                      "energy changes by %s |W(0)|" % (
                          "With the floor" if floor == FLOORS[0] else "with it", floor, floor,
                          ", ".join("%.2f" % (1 - floors[(floor, k)]["bound"]) for k in [1] + SPREAD_SEEDS),
                          ", ".join("%.3f" % floors[(floor, k)]["energy_change"] for k in [1] + SPREAD_SEEDS))
                      for floor in FLOORS),
            freed_with_energy(floors, spread["collision-nbody"].values(), nbody_floor)),
        "collision-gamma1": "Its scene differs from the other gammas besides gamma: the stars approach at vx = -+0.5, "
        "`kernel.h_min` = 0.05 (without a floor the isothermal clump's dT1 falls to 1e-6 by t = 3) and half the default "
        "step constants (with the defaults, seeds 2 and 3 stop on the energy guard at t = 2.1-2.2 as the clump's pairs "
        "meet at the floor). An isothermal gas's pressure does not stiffen as it is compressed, so the merger collapses "
        "(r80 %s over seeds 1-3) and the floor keeps the core finite: %.0f %% of the particles lie within 0.5 R0 of the "
        "densest one at t = 15." % (seeds["collision-gamma1"], 100 * g1["core"]),
        "collision-gamma5-3": "The merger is bound, but more tightly than at gamma = 4/3 (energy per unit mass %.3f against "
        "%.3f; r80 %s against %s over seeds 1-3). Both start in the continuum sphere's virial equilibrium for their own gamma, so the stiffer "
        "stars hold less internal energy (3 M c_s^2 / gamma, the same pressure support) and the merger falls less deep "
        "(smallest r80 %.2f against %.2f) and does not rebound: the gamma = 4/3 merger re-expands after its deeper "
        "collapse while this one settles. Its run loses %.2f |W(0)| of energy to the seed's viscosity, which with a "
        "barotropic EOS heats nothing (gamma 4/3: %.2f). The three seeds agree, so the order is not chance."
        % (g53["binding"], sph["binding"], seeds["collision-gamma5-3"], seeds["collision-sph"], g53["r80_min"],
           sph["r80_min"], -g53["energy_change"], -sph["energy_change"]) + heated,
        "collision-gamma2": "As for gamma = 5/3: energy per unit mass %.3f (gamma 4/3: %.3f), r80 %s over seeds 1-3, "
        "smallest r80 %.2f, %.2f |W(0)| of energy lost to the seed's viscosity, and %.0f %% unbound: the merger is "
        "compact and nothing escapes. The claim's \"many escape\" needs energy the stars do not have: a star at rest "
        "in virial equilibrium has E = (3 gamma - 4) W / (3 (gamma - 1)), 2 W / 3 at gamma = 2, and the two, also "
        "bound to each other, start with E = %.2f, before the viscosity takes any."
        % (g2["binding"], sph["binding"], seeds["collision-gamma2"], g2["r80_min"], -g2["energy_change"],
           100 * (1 - g2["bound"]), g2["energy_0"]) + heated,
        "tidal-v3": "The star is disrupted and %.0f %% of what the point mass does not take stays bound to it; at "
        "t = %.3g the bound debris fills %.0f %% of its mean orbit (e %.2f), its ring's centroid %.2f of its mean radius "
        "from the point mass (at random azimuths: up to %.2f)." % (
            100 * t3["bound"], t3["t_end"], 100 * t3["ring_coverage"], t3["ring_orbit_eccentricity"], t3["ring_offset"], t3["ring_floor"]),
        "tidal-v10": "The star passes, is stretched (core axis ratio %.2f -> %.2f) and recedes (moving out at %.2f), "
        "its core %s by t = %.3g (%.2f); %.0f %% of it is self-bound, and it has swollen (%.2f of the particles within "
        "2 R0 of its median, r80 about it %.1f R0 against 0.9 at the start)."
        % (t10["axis_ratio_0"], t10["axis_ratio_min"], t10["radial_velocity"],
           "round again" if t10["axis_ratio"] > 0.9 * t10["axis_ratio_0"] else "still flattened", t10["t_end"],
           t10["axis_ratio"],
           100 * t10["self_bound"], t10["remnant"], t10["r80_median"]) +
        " Run on to t = %g (the core axis ratio, as above; %s), it climbs back to its starting ratio on %s. "
        "The random spheres themselves start between %.2f and %.2f, so at N = 400 the rule's 0.9 of the starting "
        "ratio is decided by the seed's starting shape as much as by the star."
        % (long_end, shapes, ", ".join("seed %d" % k for k, (late, first) in sorted(long_shapes.items())
                                       if max(late) >= first) or "no seed",
           min(first for _, first in long_shapes.values()), max(first for _, first in long_shapes.values())) +
        " At N = %d (`--set %s`, seeds %s, run to t = %.3g), where the spheres start at core axis ratios %s: "
        "%s of the star self-bound at t = %.3g (the snapshot nearest the scene's end; N = 400, seed 1: %.2f) and %s "
        "at t = %.3g, core axis ratio %s at the end: %s by the same rule at t = %.3g. The core rounds, but the star "
        "comes apart: the gas's own energy (K + U + W about its centre of mass) is about 0 at the start (%s |W(0)|, "
        "the sampled spheres) and %s |W(0)| at the end, after the passage; a gamma = 4/3 gas in equilibrium has "
        "E = -T by the virial theorem (2 T + U + W = 0, T the kinetic energy of its spin: 0 at rest), never above "
        "0, so the excess leaves with the gas that is no longer bound." % (
            LARGE_N + 1, " ".join(LARGE), ", ".join(str(k) for k in sorted(large)), large[1]["t_end"],
            ", ".join("%.2f" % large[k]["axis_ratio_0"] for k in sorted(large)),
            ", ".join("%.2f" % large[k]["self_bound_verdict"] for k in sorted(large)), large[1]["t_verdict"],
            t10["self_bound"],
            ", ".join("%.2f" % large[k]["self_bound"] for k in sorted(large)), large[1]["t_end"],
            ", ".join("%.2f" % large[k]["axis_ratio"] for k in sorted(large)),
            ", ".join(receding_star(large[k])[1] for k in sorted(large)), large[1]["t_end"],
            ", ".join("%+.2f" % large[k]["gas_energy_0"] for k in sorted(large)),
            ", ".join("%+.2f" % large[k]["gas_energy_end"] for k in sorted(large))),
        "pw-v3": "On seeds %s the point mass takes %s of the gas (the runs end at t = %s); of the %s particles it "
        "leaves, %s are bound (to the point mass and the gas). Without viscosity (`--set %s`, the same seeds) it takes "
        "%s%s" % (
            ", ".join(str(k) for k in SPREAD_SEEDS),
            ", ".join("%.3f" % plunges[(k, "")]["absorbed"] for k in SPREAD_SEEDS),
            ", ".join("%.3g" % plunges[(k, "")]["t_end"] for k in SPREAD_SEEDS),
            ", ".join("%d" % plunges[(k, "")]["n_left"] for k in SPREAD_SEEDS),
            ", ".join("%d" % plunges[(k, "")]["n_bound"] for k in SPREAD_SEEDS), " ".join(INVISCID),
            ", ".join("%.3f" % plunges[(k, "-inviscid")]["absorbed"] for k in SPREAD_SEEDS),
            ", and with the viscosity and time.fext %g times the scene's (`--set %s`, %s times the steps) "
            "%s: %s" % (
                FINER_STEP, plunges[(SPREAD_SEEDS[0], "-finer")]["sets"],
                ", ".join("%.1f" % (plunges[(k, "-finer")]["steps"] / plunges[(k, "")]["steps"]) for k in SPREAD_SEEDS),
                ", ".join("%.3f" % plunges[(k, "-finer")]["absorbed"] for k in SPREAD_SEEDS),
                "the escape does not depend on the step" if all(
                    abs(plunges[(k, "-finer")]["absorbed"] - plunges[(k, "")]["absorbed"]) < 0.5 / plunges[(k, "")]["n_0"]
                    for k in SPREAD_SEEDS) else "the step changes how many escape") +
            ". It is the viscosity that flings them out. The seed's (docs/physics.md §4) has neither mass nor density "
            "in it, so a particle left alone in the thin stream near the hole (its h at `kernel.h_max`, its density "
            "near 0) is still pushed by about v^2 / r by particles up to 4 h away that close on it at orbital speed, "
            "and the push, one-sided where the other's flow expands, can add orbital energy instead of taking it. "
            "With the momentum-conserving formulation and Monaghan's viscosity, with its Balsara switch (on by "
            "default), in their place (`--set %s`, the same seeds), which weigh each neighbour's push by its mass "
            "and density, it takes %s (the claim's rule: over 0.99)." % (" ".join(CONSERVATIVE),
                        ", ".join("%.3f" % plunges[(k, "-conservative")]["absorbed"] for k in SPREAD_SEEDS))
            if all(plunges[(k, "-inviscid")]["absorbed"] > plunges[(k, "")]["absorbed"] for k in SPREAD_SEEDS)
            else ": no more, so the viscosity is not what keeps them out."),
        "pw-v6": "The debris fills %.0f %% of its mean orbit, its centroid %.2f of its mean radius from the point "
        "mass (at random azimuths: up to %.2f); the Newtonian tidal-v6's, on the orbit of e = 0.17 "
        "(docs/physics.md §7), %.2f (up to %.2f). Measured at t = %.3g, the run's end (the thesis: 40 t_ff)."
        % (100 * p6["ring_coverage"], p6["ring_offset"], p6["ring_floor"], t6["ring_offset"], t6["ring_floor"], p6["t_end"]),
    }


def line_figure(curves, ylabel, title, out, ylim_bottom=None):
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for t, y, label, style in curves:
        ax.plot(t, y, label=label, **style)
    ax.set_xlabel(plot.T)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    if ylim_bottom is not None:
        ax.set_ylim(bottom=ylim_bottom)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=90)
    plt.close(fig)


def main(argv=None):
    argv = sys.argv[1:] if argv is None else list(argv)
    if "--scan" in argv:  # the verdicts over a grid of the open parameters (scan.py)
        from tidesph.studies import scan
        return scan.main([a for a in argv if a != "--scan"])
    parser = argparse.ArgumentParser(prog="run/reproduce", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--tidesph", help="the binary (default: the build's, tidesph.run.binary())")
    parser.add_argument("--reuse", action="store_true", help="keep runs already complete in output/reproduce")
    parser.add_argument("--quick", action="store_true", help="every run to a tenth of its time (not the reproduction)")
    args = parser.parse_args(argv)
    binary = args.tidesph or launch.binary()
    import matplotlib.pyplot as plt
    plt.rcParams.update(plot.STYLE)
    version = git_describe()  # before this run rewrites the figures in the work tree
    out_root = os.path.join(ROOT, "output", "reproduce-quick" if args.quick else "reproduce")
    scale = 0.1 if args.quick else 1.0
    dirs, walls, commands, measured, series = {}, {}, {}, {}, {}
    for ident, _, end, _, _ in EXPERIMENTS:
        d, w, c = run(binary, out_root, ident, end * scale, 1, args.reuse)
        dirs[ident], walls[ident], commands[ident] = d, w, c
        measured[ident], series[ident] = measure(ident, d)
    # The supplementary runs, two at a time on one rank each (the same bits as on RANKS: the
    # direct sums at N = 400): the collisions on seeds 2 and 3, for the spread; tidal-v10 on to
    # LONG_END on seeds 1 to 3, its "round again" over a longer run than its verdict's (its
    # shape after t = 10: whether the passage's distortion relaxes at all); and the gas
    # collisions with an adiabatic gas, which the collision heats where the seed's barotropic
    # gas is not: whether heating, not the starting energy, decides how bound the mergers are;
    # tidal-v10 at N = 4000; pw-v3 on seeds 2 and 3, also without viscosity, with the conservative
    # formulation and with a finer step;
    # collision-nbody at two other softening floors. Then each star alone at t = 0: the c_s0 at
    # which the code's forces on it balance.
    pw_fext = launch.resolved_scene("pw-v3", binary)["time"]["fext"]
    nbody_floor = launch.resolved_scene("collision-nbody", binary)["kernel"]["h_min"]
    supplementary = ([(ident, 15, seed, "", ()) for ident in COLLISIONS for seed in SPREAD_SEEDS]
                     + [("tidal-v10", LONG_END, seed, "-long", ()) for seed in [1] + SPREAD_SEEDS]
                     + [(ident, 15, 1, "-adiabatic", tuple(ADIABATIC_GAS)) for ident in ADIABATIC]
                     + [("tidal-v10", LONG_END, seed, "-n%d" % (LARGE_N + 1), tuple(LARGE)) for seed in [1] + SPREAD_SEEDS]
                     + [("pw-v3", 10, seed, variant, sets) for seed in SPREAD_SEEDS
                        for variant, sets in (("", ()), ("-inviscid", tuple(INVISCID)), ("-conservative", tuple(CONSERVATIVE)),
                                              ("-finer", ("time.fext=%g" % (FINER_STEP * pw_fext),)))]
                     + [("collision-nbody", 15, seed, "-floor%g" % floor, ("kernel.h_min=%g" % floor,))
                        for seed in [1] + SPREAD_SEEDS for floor in FLOORS])
    stamp = os.path.join(out_root, "supplementary-wall.txt")  # a redraw reports the real cost
    all_reused = args.reuse and os.path.exists(stamp) and all(
        launch.recorded(os.path.join(out_root, run_name(i, k, v))) for i, _, k, v, _ in supplementary)
    began = time.monotonic()
    with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
        done = {key: pool.submit(run, binary, out_root, key[0], key[1] * scale, key[2], args.reuse, key[3], key[4], 1)
                for key in supplementary}
        try:
            done = {key: future.result() for key, future in done.items()}
        except SystemExit:  # a run failed: the queued ones are not started
            pool.shutdown(wait=False, cancel_futures=True)
            raise
    virial = discrete_virial(binary, out_root, args.reuse)
    supplementary_wall = time.monotonic() - began
    if all_reused:
        supplementary_wall = float(open(stamp).read())
    else:  # (with some runs reused, the time of those made)
        with open(stamp, "w") as f:
            f.write("%.1f" % supplementary_wall)
    spread = {ident: {1: measured[ident]} for ident in COLLISIONS}
    spread_series = {ident: {} for ident in COLLISIONS}
    long_shapes, adiabatic, large, plunges, floors = {}, {}, {}, {}, {}
    for (ident, _, seed, variant, sets), (d, w, c) in done.items():
        walls[run_name(ident, seed, variant)] = w
        if ident == "pw-v3":
            plunges[(seed, variant)], _ = measure(ident, d)
            plunges[(seed, variant)]["sets"] = " ".join(sets)
        elif variant.startswith("-floor"):
            floors[(float(variant[len("-floor"):]), seed)], _ = measure(ident, d)
        elif ident == "tidal-v10" and variant.startswith("-n"):
            large[seed] = large_star(d, 10 * scale)
        elif variant == "":
            spread[ident][seed], spread_series[ident][seed] = measure(ident, d)
        elif variant == "-long":
            shapes = core_shapes(d)
            long_shapes[seed] = ([ratio for t, ratio in shapes if t >= 10 * scale], shapes[0][1])
        else:
            adiabatic[ident], _ = measure(ident, d)
    # The runs' own wall times (read back with --reuse), so a redraw reports the real cost.
    total = sum(walls[ident] for ident, *_ in EXPERIMENTS)
    results = verdicts(measured, spread)

    figures = FIGURES if not args.quick else os.path.join(out_root, "figures")
    os.makedirs(figures, exist_ok=True)
    images = {}
    for ident, _, end, times, _ in EXPERIMENTS:
        wanted = [t * scale for t in times]
        if measured[ident]["absorbed"] > 0.99:  # all gone by the end: show the half-way moment instead
            wanted = sorted([t for t in wanted if t < measured[ident]["t_half"]] + [measured[ident]["t_half"]])
        shots = io.nearest_snapshots(dirs[ident], wanted)
        path = os.path.join(figures, ident + ".png")
        if ident == "tidal-v10":  # the star recedes to r ~ 70: follow it
            plot.draw_sequence(shots, ident + " (each row centred on the star)", 4.0, path, follow=True)
        elif ident == "collision-sph":  # the merger drifts to x ~ -4.5 (the seed forms do not conserve momentum): follow it
            plot.draw_sequence(shots, ident + " (each row centred on the gas)", 3.5, path, follow=True)
        else:
            # 80 %: the long tails of the debris would shrink the star to a dot (they are counted
            # in each row's title).
            # The whole initial state is always in the box.
            box = max(plot.half_width(shots, 80), 1.1 * float(np.abs(shots[0]["x"]).max()))
            plot.draw_sequence(shots, ident, box, path)
        images[ident] = path
    colours = {"collision-sph": "tab:blue", "collision-nbody": "tab:red", "collision-gamma1": "tab:purple",
               "collision-gamma5-3": "tab:green", "collision-gamma2": "tab:orange"}
    curves = [(series[i]["time"], series[i]["r80"], label, {"color": colours[i]})
              for i, label in (("collision-sph", "SPH (gamma 4/3)"), ("collision-nbody", "N-body"))]
    line_figure(curves, "r80 [R0]", "r80: SPH vs N-body (thesis fig. 4.2.3)", os.path.join(figures, "r80-sph-vs-nbody.png"), 0)
    curves = []
    for ident, label in (("collision-gamma2", "gamma 2"), ("collision-gamma5-3", "gamma 5/3"),
                         ("collision-sph", "gamma 4/3"), ("collision-gamma1", "gamma 1")):
        curves.append((series[ident]["time"], series[ident]["r80"], label + " (seed 1)", {"color": colours[ident]}))
        for seed in SPREAD_SEEDS:
            ts = spread_series[ident][seed]
            curves.append((ts["time"], ts["r80"], "_", {"color": colours[ident], "alpha": 0.6, "linewidth": 1.0,
                                                         "linestyle": ":"}))
    line_figure(curves, "r80 [R0]", "r80 over the gamma sweep; dotted: seeds 2, 3 (thesis fig. 4.3.1.4)",
                os.path.join(figures, "r80-gamma.png"), 0)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for k, ax in enumerate(axes):
        for ident, label, style in (("tidal-v0", "Newtonian, vy = 0", {"color": "tab:blue"}),
                                    ("pw-v0", "Paczynski-Wiita, vy = 0", {"color": "tab:red"}),
                                    ("tidal-v3", "Newtonian, vy = 3", {"color": "tab:blue", "linestyle": "--"}),
                                    ("pw-v3", "Paczynski-Wiita, vy = 3", {"color": "tab:red", "linestyle": "--"}),
                                    ("tidal-v6", "Newtonian, vy = 6", {"color": "tab:blue", "linestyle": ":"}),
                                    ("pw-v6", "Paczynski-Wiita, vy = 6", {"color": "tab:red", "linestyle": ":"})):
            ts = series[ident]
            ax.plot(ts["time"], (ts["mass_bh"] - ts["mass_bh"][0]) / ts["mass_gas"][0], label=label, **style)
        ax.set_ylim(-0.02, 1.02)
        ax.set_xlabel(plot.T + (" (log)" if k else ""))
        ax.set_ylabel("absorbed / gas mass at t = 0")
        ax.legend(fontsize=7, loc="upper left" if k == 0 else "lower right")
    axes[0].set_xlim(0, 1.6 * (1 if scale == 1 else scale))
    axes[1].set_xscale("log")
    axes[1].set_xlim(0.3 * scale, 45 * scale)
    axes[0].set_title("to t = 1.6: the plunges and pw-v3")
    axes[1].set_title("the whole runs, log time")
    fig.suptitle("mass taken by the point mass (thesis fig. 6.2.5)")
    fig.tight_layout()
    fig.savefig(os.path.join(figures, "mass-newton-vs-pw.png"), dpi=90)
    plt.close(fig)
    curves = [(series[i]["time"], series[i]["r80"], i, style)
              for i, style in (("tidal-v6", {"color": "tab:blue"}), ("pw-v6", {"color": "tab:red"}),
                               ("tidal-v3", {"color": "tab:blue", "linestyle": "--"}))]
    line_figure(curves, "r80 [R0]", "r80 of the debris: Newtonian and PW at vy = 6, and tidal-v3",
                os.path.join(figures, "r80-rings.png"))

    write_report(args, results, walls, commands, total, supplementary_wall, figures, dirs, differences(measured, spread, long_shapes, LONG_END * scale, 10 * scale, adiabatic, large, plunges, floors, nbody_floor), virial, version)
    count = {k: sum(v == k for _, v in results.values()) for k in ("yes", "partly", "no")}
    print("run/reproduce: of %d claims %d hold, %d partly, %d do not; report %s (runs %.0f s + %.0f s)" % (
        len(results), count["yes"], count["partly"], count["no"], REPORT if not args.quick else figures, total,
        supplementary_wall))


def run_version(directory):
    """The tidesph version that made a run: the Version its first snapshot records."""
    with h5py.File(io.snapshot_files(directory)[0], "r") as f:
        return f["Code"].attrs["Version"].decode()


def shown(command):
    """A command as a reader would type it from the repository's top folder."""
    return " ".join(shlex.quote(part.replace(ROOT + os.sep, "")) for part in command)


def scan_section(rel):
    """The verdicts over the grid of open parameters (run/reproduce --scan), from the CSV it
    wrote into docs/reproduction/; nothing where it has not been run."""
    from tidesph.studies import scan
    if not os.path.exists(scan.CSV):
        return []
    rows = scan.read_rows()
    wall = open(os.path.join(FIGURES, "scan-wall.txt")).read().strip() if os.path.exists(
        os.path.join(FIGURES, "scan-wall.txt")) else "wall time not recorded"
    lines = ["", "## The verdicts over the open parameters", "",
             "`run/reproduce --scan` runs every experiment with c_s0 at 0.7 to 1.4 times its scene's "
             "(the virial value, docs/physics.md, choices) and the point-mass scenes also with a = 0.24 and "
             "0.36 R0 (the scenes' 0.3 in the middle), on seeds 1 to 3, N = 400, and judges each grid point "
             "by the rules above (%s). A claim that holds across a row is robust to that parameter; one that "
             "holds only in a window depends on it; \"stop\" is a run ended by a numerical failure. N = 4000 is "
             "not in the grid: there a run of the ring and plunge scenes takes from a quarter of an hour to an hour "
             "on this machine (with `--set bodies.0.count=3999 gravity.self=tree`, one rank, at commit e1ee994, four "
             "runs sharing the 2 cores: tidal-v3 reached t = 2.5 of its 25 in 201 s, pw-v3 t = 1 of its 10 in 579 s), "
             "so the grid would take days; tidal-v10, whose claim the sampling of 400 particles blurs, runs at 4000 "
             "in the report above." % wall, "",
             "| experiment | the scenes' values, seeds %s | holds (of its grid points) | partly | no | stopped |"
             % ", ".join(str(s) for s in scan.SEEDS),
             "|---|---|---|---|---|---|"]
    robust = 0
    for ident, *_ in EXPERIMENTS:
        mine = [r["verdict"] for r in rows if r["experiment"] == ident and (r["parameter"] == "c_s0" or ident in scan.POINT_MASS)]
        principled = [next((r["verdict"] for r in rows if r["experiment"] == ident and r["parameter"] == "c_s0"
                            and r["value"] == 1.0 and r["seed"] == seed), "not run") for seed in scan.SEEDS]
        robust += all(v == "yes" for v in principled)
        lines.append("| %s | %s | %d of %d | %d | %d | %d |" % (ident, ", ".join(principled), mine.count("yes"), len(mine),
                                                            mine.count("partly"), mine.count("no"), mine.count("stopped")))
    lines += ["", "At the scenes' own values %d of the %d claims hold on every seed." % (robust, len(EXPERIMENTS))]
    lines += [""] + ["![%s](%s/scan-%s.png)" % (ident, rel, ident) for ident, *_ in EXPERIMENTS] + [""]
    return lines


def virial_section(virial):
    """The scenes' c_s0 (the continuum sphere's virial value) against the one at which the code's
    own forces on their random spheres balance (discrete_virial), and what the verdict maps say
    at that c_s0 where the scan has been run."""
    from tidesph.studies import scan
    lines = ["", "## The virial c_s0 against the code's own forces", "",
             "The scenes' c_s0 puts a uniform sphere in virial equilibrium. The code's own forces on the random "
             "spheres (each scene's first star alone, at rest, at t = 0; `tidesph.analysis.virial_of_forces`, "
             "sum m (x - x_cm) . a, zero in equilibrium; seeds %s) balance at c_s0 %s times the scenes' (%s), "
             "each within %.3f of its mean over the seeds. The kernel spreads the spheres' surfaces (their edge "
             "particles read a lower density, and the fewer the particles the wider the kernel) and softens their "
             "gravity, and the two do not cancel%s."
             % (", ".join(str(k) for k in VIRIAL_SEEDS),
                ", ".join("%.3f" % np.mean(virial[i]) for i in VIRIAL_STARS),
                ", ".join("the %s star" % ("tidal" if i.startswith("tidal") else i) for i in VIRIAL_STARS),
                max(abs(f - np.mean(seeds)) for seeds in virial.values() for f in seeds),
                ": by the code's own forces every one of these stars starts with less pressure than its weight needs"
                if all(np.mean(seeds) > 1 for seeds in virial.values()) else "")]
    if os.path.exists(scan.CSV):
        rows = scan.read_rows()

        def star(ident):  # the star whose factor applies to an experiment (None: no pressure)
            return ident if ident in virial else "tidal-v0" if ident.startswith(("tidal", "pw")) else None

        def holds(ident, factor):  # on every seed of the scan (none missing)
            found = [r["verdict"] for r in rows if r["experiment"] == ident and r["parameter"] == "c_s0"
                     and abs(r["value"] - factor) < 1e-9]
            return len(found) == len(scan.SEEDS) and all(v == "yes" for v in found)
        # Each experiment at the grid's column nearest its own star's factor (the grid ends at 1.4).
        column = {i: min(scan.FACTORS, key=lambda f: abs(f - np.mean(virial[star(i)]))) if star(i) else 1.0
                  for i, *_ in EXPERIMENTS}
        there = [i for i, *_ in EXPERIMENTS if holds(i, column[i])]
        lines[-1] += (" Read at the column of the verdict maps below nearest each experiment's own factor (the grid ends at 1.4: %s), "
                      "%d claims hold on every seed (%s), against %d at the scenes' values."
                      % (", ".join("%s %g" % (i, column[i]) for i, *_ in EXPERIMENTS if star(i)), len(there),
                         ", ".join(there), sum(holds(i, 1.0) for i, *_ in EXPERIMENTS)))
    return lines


def write_report(args, results, walls, commands, total, supplementary_wall, figures, dirs, notes, virial, version):
    rel = os.path.relpath(figures, os.path.dirname(REPORT))
    versions = sorted({run_version(d) for d in dirs.values()})
    lines = ["# Reproduction of the thesis (docs/physics.md §8)", ""]
    if args.quick:
        lines += ["**--quick: every run cut to a tenth of its time; this is not the reproduction.**", ""]
    lines += [
        "Written by `run/reproduce` (after `run/sim` or `run/tests` has built `build/tidesph`, Release) on %s: the "
        "report drawn at version `%s`, the runs made by tidesph `%s` (the `Version` attribute their snapshots record; "
        "a `-dirty` there came from uncommitted Python files, the C++ was as committed), on %s, %s, %d cores, "
        "Python %s, numpy %s. Every experiment runs on %d ranks with its shipped scene (`run/scenes/ID.yaml`: N = 400 "
        "for the collisions, 399 for the tidal runs, as in the thesis, where the heavy star was the 400th body), "
        "seed 1; the collisions again with `particles.seed=2` and `3` (same commands otherwise, on one rank each, "
        "two at a time, as are the comparison runs below; at N = 400 the direct sums give the same bits as on %d "
        "ranks). The twelve took %.0f s of "
        "wall time, the supplementary runs %.0f s. Each claim is tested by the numbers in the column \"measured\"; the rules are in "
        "`python/tidesph/studies/reproduce.py` (`verdicts`): \"partly\" where a claim has two parts and one holds. The particle "
        "figures are coloured by log10 density."
        % (datetime.date.today().isoformat(), version, ", ".join(versions), platform.node(), platform.machine(),
           os.cpu_count() or 0, platform.python_version(), np.__version__, RANKS, RANKS, total, supplementary_wall),
        "",
        "| experiment | thesis | claim | measured | holds | wall |",
        "|---|---|---|---|---|---|",
    ]
    for ident, section, end, _, claim in EXPERIMENTS:
        text, ok = results[ident]
        wall = walls[ident]
        text = text.replace("|", "\\|")  # a table cell: |W(0)| must not end it
        lines.append("| [%s](#%s) | %s | %s | %s | %s | %.0f s |" % (ident, ident, section, claim, text,
                                                                 ok if ok == "yes" else "**%s**" % ok, wall))
    main_runs = {ident for ident, *_ in EXPERIMENTS}
    lines += ["", "The supplementary runs took " + ", ".join("%s %.0f s" % (k, v) for k, v in walls.items()
                                                          if k not in main_runs) + " (one rank each).", ""]
    lines += ["## Where the result differs, and why", ""]
    # Also the claims that hold on seed 1 but not on every seed at the scenes' values (the scan).
    from tidesph.studies import scan
    seed_dependent = set()
    if os.path.exists(scan.CSV):
        seed_dependent = {r["experiment"] for r in scan.read_rows()
                          if r["parameter"] == "c_s0" and r["value"] == 1.0 and r["verdict"] != "yes"}
    for ident, _, _, _, _ in EXPERIMENTS:
        if ident in notes and results[ident][1] != "yes":
            lines += ["- **%s**: %s" % (ident, notes[ident])]
        elif ident in seed_dependent:
            lines += ["- **%s** (holds on seed 1, not on every seed: the scan below)%s" % (
                ident, ": " + notes[ident] if ident in notes else "; its verdict map there shows the seeds and the "
                "parameters where it holds.")]
    lines += virial_section(virial)
    lines += scan_section(rel)
    lines += ["", "## Figures", ""]
    lines += ["![r80 SPH vs N-body](%s/r80-sph-vs-nbody.png) ![r80 gamma sweep](%s/r80-gamma.png)" % (rel, rel), "",
              "![M(t) Newtonian vs PW](%s/mass-newton-vs-pw.png) ![r80 of the rings](%s/r80-rings.png)" % (rel, rel), ""]
    for ident, section, end, times, claim in EXPERIMENTS:
        lines += ["### %s" % ident, "",
                  "Thesis %s: %s. Command: `%s`." % (section, claim, shown(commands[ident])),
                  "", "![%s](%s/%s.png)" % (ident, rel, ident), ""]
    target = REPORT if not args.quick else os.path.join(figures, "reproduction.md")
    with open(target, "w") as f:
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()

"""run/bench stress: the code where it breaks easily.

Every case must end either correct (it reaches time.end with finite output) or with a clean,
diagnosed stop (exit 3, one line naming the cause, the last good state in
failed_checkpoint_*.h5), never with NaN in its output, a crash or a hang (each case has a
wall-clock limit). Writes stress.csv in OUT_DIR and the table of docs/stress.md to stdout.
Usage: python3 -m tidesph.studies.stress OUT_DIR [--quick] [--cases ID,ID,...] [--tidesph BINARY]
"""
import argparse
import csv
import glob
import math
import os
import shutil

import h5py
import numpy as np

from tidesph import io
from tidesph import run as launch

# A test particle around a point mass with G M = 1 (G = 3 pi / 32, so mass_ratio = 1 / (G m)).
G = 3 * math.pi / 32
KEPLER = ("particles: {mass: 1e-6}\nbodies:\n  - {count: 1, radius: 1e-3, center: [1, 0, 0], "
          "velocity: [0, 0.8, 0]}\nhydro: {model: none}\ngravity: {self: none}\n"
          "black_hole: {potential: newtonian, mass_ratio: %r, schwarzschild_radius: 0.01, absorb: false}\n"
          % (1.0 / (G * 1e-6)))
PERIOD = 2 * math.pi * (1.0 / (2.0 - 0.64)) ** 1.5
# The same point mass, the particle at rest at r = 1: it falls straight through the centre at
# t = pi / (2 sqrt 2) = 1.11, where a fixed step lands it close to r = 0 and one kick flings it
# out far faster than it fell in (the energy guard's case).
RADIAL = KEPLER.replace(", velocity: [0, 0.8, 0]", "")
# At v = 0.05 instead: an orbit of e = 0.9975 whose pericentre, 1.25e-3, is 800 times closer.
PLUNGE = KEPLER.replace("velocity: [0, 0.8, 0]", "velocity: [0, 0.05, 0]")


CONSERVATIVE = ["hydro.formulation=conservative", "hydro.viscosity=monaghan"]


def case(ident, what, expect, scene=None, text=None, sets=(), ranks=2, limit=600, quick=True):
    return dict(ident=ident, what=what, expect=expect, scene=scene, text=text, sets=list(sets),
                ranks=ranks, limit=limit, quick=quick)


# The leapfrog cases with a point mass kick its pull with the other forces, as docs/stress.md
# measured them (time.external_substep: the orbit's own substeps are run/bench orbit's study).
NO_SUBSTEPS = "time.external_substep=0"

CASES = [
    case("tidal-v3-100", "tidal-v3 to t = 100 (4x the seed's run)", "completes",
         scene="tidal-v3", sets=["time.end=100"], quick=False, limit=1800),
    case("kepler-leapfrog", "test particle, 1000 Kepler orbits, leapfrog, dt = T/64", "completes",
         text=KEPLER, sets=["time.integrator=leapfrog", NO_SUBSTEPS, "time.fext=0", "time.dt_fixed=%r" % (PERIOD / 64),
                            "time.end=%r" % (1000 * PERIOD), "output.snapshot_every=0"], ranks=1),
    case("kepler-rk4", "test particle, 1000 Kepler orbits, rk4, dt = T/64", "completes",
         text=KEPLER, sets=["time.fext=0", "time.dt_fixed=%r" % (PERIOD / 64),
                            "time.end=%r" % (1000 * PERIOD), "output.snapshot_every=0"], ranks=1),
    case("gamma-1", "collision-sph with gamma = 1 (isothermal) to t = 5", "completes or stops",
         scene="collision-sph", sets=["hydro.gamma=1", "time.end=5"]),
    case("gamma-2", "collision-sph with gamma = 2 to t = 5", "completes",
         scene="collision-sph", sets=["hydro.gamma=2", "time.end=5"]),
    case("gamma-3", "collision-sph with gamma = 3 to t = 5", "completes",
         scene="collision-sph", sets=["hydro.gamma=3", "time.end=5"]),
    # Without pressure the clumps collapse without limit (as collision-nbody without its h floor):
    # at the default time.dt_min = 1e-9 the run crawls on at dT1 ~ 1e-7 (13770 steps by t = 1.19,
    # measured); a dt_min of 1e-6 turns that into the diagnosed stop a user would want.
    case("cs0-zero", "collision-sph with c_s0 = 0 (no pressure) to t = 3, dt_min 1e-6", "completes or stops",
         scene="collision-sph", sets=["hydro.sound_speed=0", "time.end=3", "time.dt_min=1e-6"]),
    case("cs0-x10", "collision-sph with c_s0 = 4.5 (10x) to t = 1", "completes",
         scene="collision-sph", sets=["hydro.sound_speed=4.5", "time.end=1"]),
    case("coincident", "two particles at one position (SPH, gravity)", "completes or stops",
         text="bodies:\n  - {count: 1, radius: 1e-200}\n  - {count: 1, radius: 1e-200}\n",
         sets=["time.end=1"]),
    case("n1", "N = 1 (SPH and gravity on)", "completes", text="bodies:\n  - {count: 1}\n",
         sets=["time.end=1"]),
    case("n2", "N = 2 (SPH and gravity on)", "completes", text="bodies:\n  - {count: 2}\n",
         sets=["time.end=1"]),
    case("cold-collapse", "cold clump (N-body, no h floor) collapsing far below its h, dt_min 1e-6",
         "completes or stops", text="bodies:\n  - {count: 200, radius: 0.3}\nhydro: {model: none}\n",
         sets=["time.end=2", "time.dt_min=1e-6"]),
    case("pw-plunge", "pw-v0: a star plunging through the Paczynski-Wiita singularity", "completes",
         scene="pw-v0"),
    case("pw-grazing", "test particle on a circular orbit at r = 1.05 a (PW, a = 0.3)", "completes or stops",
         text=("particles: {mass: 1e-6}\nbodies:\n  - {count: 1, radius: 1e-3, center: [0.315, 0, 0], "
               "velocity: [0, %r, 0]}\nhydro: {model: none}\ngravity: {self: none}\n"
               "black_hole: {potential: paczynski_wiita, mass_ratio: %r, schwarzschild_radius: 0.3, absorb: true}\n"
               % (math.sqrt(0.315) / (0.315 - 0.3), 1.0 / (G * 1e-6))),
         sets=["time.end=0.5"]),
    case("huge-velocity", "tidal-v3 with the star at v = 300 (100x)", "completes",
         scene="tidal-v3", sets=["bodies.0.velocity=[0,300,0]", "time.end=0.2"]),
    case("migrating-1", "two stars crossing at relative speed 20, 1 rank", "completes",
         scene="collision-sph", sets=["bodies.0.velocity=[-10,0,0]", "bodies.1.velocity=[10,0,0]", "time.end=0.4"],
         ranks=1),
    case("migrating-2", "the same on 2 ranks (particles cross the cut every step)", "completes",
         scene="collision-sph", sets=["bodies.0.velocity=[-10,0,0]", "bodies.1.velocity=[10,0,0]", "time.end=0.4"],
         ranks=2),
    # The adiabatic EOS and the conservative forms.
    case("sedov-fixed-step", "sedov (5000) with dt_fixed = 0.02, ~8x the criteria's step at the blast",
         "completes or stops", scene="sedov", sets=["bodies.0.count=5000", "time.dt_fixed=0.02", "time.end=0.2"]),
    case("adiabatic-gamma-3", "collision-sph, conservative + monaghan + adiabatic, gamma = 3, to t = 5",
         "completes", scene="collision-sph",
         sets=CONSERVATIVE + ["hydro.eos=adiabatic", "hydro.gamma=3", "time.end=5"]),
    case("adiabatic-coincident", "two particles at one position, conservative + adiabatic",
         "completes or stops",
         text="bodies:\n  - {count: 1, radius: 1e-200}\n  - {count: 1, radius: 1e-200}\n",
         sets=CONSERVATIVE + ["hydro.eos=adiabatic", "time.end=1"]),
    case("evrard-bounce", "evrard (2000) through the bounce to t = 3", "completes",
         scene="evrard", sets=["bodies.0.count=2000", "time.end=3"]),
    # Runaways that stay finite: the energy guard (time.energy_guard) must stop them.
    case("radial-fixed-step", "test particle falling radially through the point mass, leapfrog, dt = 0.01",
         "stops", text=RADIAL, sets=["time.integrator=leapfrog", NO_SUBSTEPS, "time.fext=0", "time.dt_fixed=0.01",
                                     "time.end=2"], ranks=1),
    case("plunge-rk4", "test particle, e = 0.9975 (r_p = 1.25e-3), rk4, adaptive step, two pericentres",
         "completes", text=PLUNGE, sets=["time.end=5"], ranks=1),
    case("plunge-leapfrog", "the same with leapfrog (its adaptive step is not time-symmetric)", "completes or stops",
         text=PLUNGE, sets=["time.integrator=leapfrog", NO_SUBSTEPS, "time.end=5"], ranks=1),
    case("tidal-3990-leapfrog", "tidal-v3 at 3990 with leapfrog to t = 1 (the seed viscosity's runaway)",
         "stops", scene="tidal-v3", sets=["bodies.0.count=3990", "time.integrator=leapfrog", NO_SUBSTEPS, "time.end=1"]),
    case("tidal-3990-steps-x4", "tidal-v3 at 3990, rk4, the four step constants and fext x4, to t = 1",
         "stops", scene="tidal-v3", sets=["bodies.0.count=3990", "time.fffl=1.2", "time.fhcc=1.2",
                                          "time.frcv=1.2", "time.fhcv=1.2", "time.fext=0.2", "time.end=1"]),
    case("tidal-3990-monaghan", "the same with hydro.viscosity = monaghan", "completes",
         scene="tidal-v3", sets=["bodies.0.count=3990", "time.integrator=leapfrog", NO_SUBSTEPS,
                                 "hydro.viscosity=monaghan", "time.end=1"]),
]


def guard_ratio(rows):
    """The largest rise of E = e_tot + e_absorbed over its lowest value, in units of the larger
    of the energy scales S = e_kin + |e_int| + |e_grav| + |e_ext| at that lowest state and at the
    state before: the figure that time.energy_guard bounds (diagnostics/energy_guard.hpp),
    worked out again from timeseries.csv."""
    largest, low, low_scale, previous = 0.0, None, 0.0, 0.0
    energies = rows["e_tot"] + rows["e_absorbed"]
    scales = rows["e_kin"] + np.abs(rows["e_int"]) + np.abs(rows["e_grav"]) + np.abs(rows["e_ext"])
    for energy, scale in zip(energies, scales):
        if low is None or energy < low or not low_scale > 0.0:
            low, low_scale = energy, scale
        else:
            largest = max(largest, (energy - low) / max(low_scale, previous))
        previous = scale
    return largest


def finite_snapshots(directory):
    """True when every floating-point dataset of every snapshot is finite."""
    for name in io.snapshot_files(directory):
        with h5py.File(name, "r") as f:
            bad = []
            f.visititems(lambda n, o: bad.append(n) if isinstance(o, h5py.Dataset)
                         and o.dtype.kind == "f" and not np.all(np.isfinite(o[()])) else None)
            if bad:
                return False
    return True


def run_case(c, tidesph, out_dir):
    work = os.path.join(out_dir, c["ident"])
    shutil.rmtree(os.path.join(work, "run"), ignore_errors=True)  # nothing of an earlier try
    os.makedirs(work, exist_ok=True)
    if c["scene"]:
        scene = c["scene"]
    else:
        scene = os.path.join(work, "scene.yaml")
        with open(scene, "w") as f:
            f.write(c["text"])
    done = launch.run_scene(scene, os.path.join(work, "run"), c["sets"], ranks=c["ranks"], tidesph=tidesph,
                            timeout=c["limit"])
    if done.returncode is None:
        status, err = "hang", ["killed after %d s" % c["limit"]]
    else:
        status, err = done.returncode, done.tidesph_lines()
    try:
        rows = io.read_timeseries(os.path.join(work, "run"))
    except (FileNotFoundError, ValueError, TypeError):  # TypeError: a half-written last row
        rows = None
    finite_rows = rows is not None and all(np.all(np.isfinite(v)) for k, v in rows.items() if k not in io.TEXT_COLUMNS)
    result = dict(ident=c["ident"], what=c["what"], expect=c["expect"], ranks=c["ranks"],
                  status=status, wall=round(done.wall, 1), message=err[-1] if err else "")
    if rows is not None:
        w0 = abs(rows["e_grav"][0]) or abs(rows["e_ext"][0]) or 1.0
        energy = rows["e_tot"] + rows["e_absorbed"]
        dts = [dt for dt, limiter in zip(rows["dt"][1:], rows["dt_limiter"][1:]) if limiter != "end"]
        result.update(t_end=float(rows["time"][-1]), steps=int(rows["step"][-1]),
                      energy_change=float((energy[-1] - energy[0]) / w0), rise=guard_ratio(rows),
                      smallest_dt=min(dts) if dts else float("nan"),
                      limiter=rows["dt_limiter"][-1], n_gas=int(rows["n_gas"][-1]))
    result["finite"] = finite_rows and finite_snapshots(os.path.join(work, "run"))
    result["failed_checkpoint"] = bool(glob.glob(os.path.join(work, "run", "failed_checkpoint_*.h5")))
    # Correct: the end time reached (or every particle absorbed), everything finite.
    end = next((float(s.split("=", 1)[1]) for s in c["sets"] if s.startswith("time.end=")), None)
    reached = rows is not None and (result.get("n_gas") == 0 or end is None or
                        abs(result["t_end"] - end) <= 1e-9 * max(1.0, end))
    correct = status == 0 and result["finite"] and reached
    clean_stop = status == 3 and result["finite"] and result["failed_checkpoint"] and len(err) == 1
    result["verdict"] = "correct end" if correct else ("clean stop" if clean_stop else "PROBLEM")
    if c["expect"] == "stops":  # a runaway: only the guard's diagnosed stop will do
        ok = clean_stop and "total energy" in result["message"]
    else:
        ok = correct or (clean_stop and "completes or stops" in c["expect"])
    result["as_expected"] = ok
    return result


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python3 -m tidesph.studies.stress", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("out_dir")
    parser.add_argument("--quick", action="store_true", help="leave out the long cases")
    parser.add_argument("--cases", help="only these cases (comma-separated ids)")
    parser.add_argument("--tidesph", help="the binary (default: the build's)")
    args = parser.parse_args(argv)
    out_dir = args.out_dir
    only = args.cases.split(",") if args.cases else None
    unknown = [i for i in (only or []) if i not in {c["ident"] for c in CASES}]
    if unknown:
        parser.error("unknown case " + ", ".join(unknown))
    os.makedirs(out_dir, exist_ok=True)
    results = []
    for c in CASES:
        if (args.quick and not c["quick"]) or (only and c["ident"] not in only):
            continue
        r = run_case(c, args.tidesph, out_dir)
        results.append(r)
        print("%-16s %-12s exit %-5s t %-8s %s" % (r["ident"], r["verdict"], r["status"],
                                                  "%.4g" % r.get("t_end", float("nan")), r["message"][:120]),
              flush=True)
    keys = sorted({k for r in results for k in r})
    with open(os.path.join(out_dir, "stress.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        w.writerows(results)
    print("\n| case | what | ranks | outcome | exit | reached t | steps | (E - E0) / \\|W0\\| | largest rise / S | smallest dt | last limiter | N left | wall s | what stopped it |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in results:
        stop = r["message"].replace(os.path.join(out_dir, r["ident"], "run") + "/", "") if r["status"] != 0 else ""
        print("| %s | %s | %d | %s | %s | %s | %s | %s | %s | %s | %s | %s | %.1f | %s |" % (
            r["ident"], r["what"], r["ranks"], r["verdict"], r["status"],
            "%.4g" % r["t_end"] if "t_end" in r else "", r.get("steps", ""),
            "%.2e" % r["energy_change"] if "energy_change" in r else "",
            "%.2g" % r["rise"] if "rise" in r else "",
            "%.2e" % r["smallest_dt"] if "smallest_dt" in r else "", r.get("limiter", ""),
            r.get("n_gas", ""), r["wall"], stop.replace("|", "/")))
    problems = [r["ident"] for r in results if not r["as_expected"]]
    print("\n%d cases, %d not as expected%s" % (len(results), len(problems),
                                                 (": " + ", ".join(problems)) if problems else ""))
    return 1 if problems else 0


if __name__ == "__main__":
    raise SystemExit(main())

#!/usr/bin/python3
"""Time-step convergence study for the defaults of time.fffl/fhcc/frcv/fhcv and the docs/physics.md §6
regularisation (time.pair_separation_floor, hydro.viscosity_softening).

Runs collision-sph at N = 400 to t = END with the four constants scaled together, and with
the pair floor varied, and compares each run's r80(t) with the finest run's. Prints a table
and writes it as CSV. Usage: convergence.py TIDESPH OUTDIR [END]
"""
import csv
import os
import subprocess
import sys
import time

import numpy as np

tidesph, outdir = sys.argv[1], sys.argv[2]
end = float(sys.argv[3]) if len(sys.argv) > 3 else 5.0
scene = os.path.join(os.path.dirname(__file__), "..", "scenes", "collision-sph.yaml")
mpirun = os.environ.get("TIDESPH_MPIRUN", "mpirun -np 2").split()


def run(tag, sets):
    d = os.path.join(outdir, tag)
    cmd = mpirun + [tidesph, scene, "-q", "--set", f"time.end={end}", "--set", f"output.dir={d}"]
    for s in sets:
        cmd += ["--set", s]
    t0 = time.time()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    wall = time.time() - t0
    with open(os.path.join(d, "timeseries.csv")) as f:
        rows = list(csv.DictReader(f))
    t = np.array([float(r["time"]) for r in rows])
    r80 = np.array([float(r["r80"]) for r in rows])
    e = np.array([float(r["e_tot"]) for r in rows])
    dts = np.array([float(r["dt"]) for r in rows[1:-1]])
    # Relative to the energy scale |e_grav(0)|: e_tot itself is a small difference of large terms.
    e_grav0 = abs(float(rows[0]["e_grav"]))
    return dict(tag=tag, t=t, r80=r80, energy_error=abs(e[-1] - e[0]) / e_grav0,
                steps=len(rows) - 1, wall=wall, smallest_dt=dts.min() if len(dts) else 0.0)


def constants(scale, floor=1.0, softening=0.1):
    c = 0.3 * scale
    return [f"time.fffl={c}", f"time.fhcc={c}", f"time.frcv={c}", f"time.fhcv={c}",
            f"time.pair_separation_floor={floor}", f"hydro.viscosity_softening={softening}"]


cases = [(f"scale{s:g}", constants(s)) for s in (4, 2, 1, 0.5, 0.25)]
cases += [(f"floor{f:g}", constants(1, floor=f)) for f in (0.0, 0.1, 0.3)]
cases += [("seed-exact", constants(1, floor=0.0, softening=0.0))]
results = [run(tag, sets) for tag, sets in cases]
reference = next(r for r in results if r["tag"] == "scale0.25")
grid = np.linspace(0.0, end, 201)
ref_r80 = np.interp(grid, reference["t"], reference["r80"])
with open(os.path.join(outdir, "convergence.csv"), "w") as f:
    w = csv.writer(f)
    w.writerow(["case", "steps", "smallest_dt", "wall_s", "max_r80_deviation", "final_r80",
                "energy_change_over_e_grav0"])
    print(f"{'case':12s} {'steps':>6s} {'min dt':>9s} {'wall s':>7s} {'max|dr80|':>9s} "
          f"{'r80(end)':>8s} {'|dE|/|Wg0|':>10s}")
    for r in results:
        dev = np.max(np.abs(np.interp(grid, r["t"], r["r80"]) - ref_r80))
        row = [r["tag"], r["steps"], f"{r['smallest_dt']:.3e}", f"{r['wall']:.1f}", f"{dev:.4f}",
               f"{r['r80'][-1]:.4f}", f"{r['energy_error']:.4f}"]
        w.writerow(row)
        print(f"{row[0]:12s} {row[1]:6d} {row[2]:>9s} {row[3]:>7s} {row[4]:>9s} {row[5]:>8s} "
              f"{row[6]:>8s}")

"""Time-step convergence study for the defaults of time.fffl/fhcc/frcv/fhcv and the docs/physics.md §6
regularisation (time.pair_separation_floor, hydro.viscosity_softening).

Runs collision-sph at N = 400 to t = END with the four constants scaled together, and with
the pair floor varied, and compares each run's r80(t) with the finest run's. Prints a table
and writes it as CSV. Usage: python3 -m tidesph.studies.convergence OUTDIR [END] (run/bench convergence)
"""
import argparse
import csv
import os

import numpy as np

from tidesph import io
from tidesph import run as launch


def run(outdir, end, tag, sets):
    d = os.path.join(outdir, tag)
    done = launch.run_scene("collision-sph", d, [f"time.end={end}"] + sets, ranks=RANKS)
    if not done.ok:
        raise SystemExit(f"convergence: {tag} failed: {done.message()}")
    ts = io.read_timeseries(d)
    dts = ts["dt"][1:-1]
    # Relative to the energy scale |e_grav(0)|: e_tot itself is a small difference of large terms.
    return dict(tag=tag, t=ts["time"], r80=ts["r80"], energy_error=abs(ts["e_tot"][-1] - ts["e_tot"][0]) / abs(ts["e_grav"][0]),
                steps=len(ts["time"]) - 1, wall=done.wall, smallest_dt=dts.min() if len(dts) else 0.0)


RANKS = int(os.environ.get("TIDESPH_RANKS", "2"))


def constants(scale, floor=1.0, softening=0.1):
    c = 0.3 * scale
    return [f"time.fffl={c}", f"time.fhcc={c}", f"time.frcv={c}", f"time.fhcv={c}",
            f"time.pair_separation_floor={floor}", f"hydro.viscosity_softening={softening}"]


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python3 -m tidesph.studies.convergence", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("outdir")
    parser.add_argument("end", nargs="?", type=float, default=5.0)
    args = parser.parse_args(argv)
    outdir, end = args.outdir, args.end
    cases = [(f"scale{s:g}", constants(s)) for s in (4, 2, 1, 0.5, 0.25)]
    cases += [(f"floor{f:g}", constants(1, floor=f)) for f in (0.0, 0.1, 0.3)]
    cases += [("seed-exact", constants(1, floor=0.0, softening=0.0))]
    results = [run(outdir, end, tag, sets) for tag, sets in cases]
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


if __name__ == "__main__":
    main()

"""Tidal-disruption diagnostics and the beta sweep of docs/tde.md.

Diagnostics of one snapshot (python3 run/lib/tde.py analyse SNAPSHOT.h5 [--json]):
  - the self-bound remnant, by the iterative energy criterion: start from the 10 % densest
    particles; the remnant's centre of mass and velocity are those of its members; a particle
    belongs if its kinetic energy relative to that velocity plus its potential energy in the
    members' own gravity is negative, 1/2 |v - v_c|^2 + phi_c < 0 (internal energy left out, as
    in Guillochon & Ramirez-Ruiz 2013); repeat until the membership no longer changes;
  - of the rest, the mass bound to the point mass (specific orbital energy
    eps = v^2 / 2 - G M_bh / r < 0, with r - a for a Paczynski-Wiita point mass) and the
    unbound mass;
  - dM/deps of the debris (everything outside the remnant), in units of the spread
    Delta eps = G M_bh R / r_t^2 that the frozen-in approximation predicts;
  - the fall-back rate: each bound debris particle returns to pericentre one Kepler period,
    2 pi G M_bh / (-2 eps)^(3/2), after the star's pericentre passage.
phi_c is Plummer-softened with each member's smoothing length (the code's erf softening has the
same reach; this diagnostic needs only the sign of the energy).

The sweep (run/bench tde, or python3 run/lib/tde.py sweep TIDESPH OUT MPIRUN [options]):
runs run/scenes/tde.yaml for each gamma and beta, writes tde.csv (mass stripped, bound, unbound,
wall time), tde-stripped.png (mass stripped against beta beside the published points),
tde-dmde.png and tde-fallback.png.
"""
import argparse
import csv
import json
import math
import os
import re
import subprocess
import sys
import time

import numpy as np

from snapshot import read_snapshot  # noqa: F401  (the reader every script shares; tde.read_snapshot)

HERE = os.path.dirname(os.path.abspath(__file__))
SCENES = os.path.join(HERE, "..", "scenes")

# The penetration factors of full disruption that Guillochon & Ramirez-Ruiz 2013 (ApJ 767, 25;
# grid hydrodynamics, FLASH) and Mainetti et al. 2017 (A&A 600, A124; SPH and others) give.
FULL_DISRUPTION = {"5/3": {"GRR13": 0.90, "M17": 0.92}, "4/3": {"GRR13": 1.85, "M17": 2.01}}


def distances_by_id(ids_a, x_a, ids_b, x_b):
    """The distance between two runs' positions of each particle both still have (each run's ids
    sorted ascending), and how many those are: how the accuracy bench and divergence.py compare
    runs whose point mass may have absorbed different particles."""
    common = np.intersect1d(ids_a, ids_b)
    d = np.linalg.norm(x_a[np.searchsorted(ids_a, common)] - x_b[np.searchsorted(ids_b, common)], axis=1)
    return d, len(common)


def member_potential(x, members, m, h, G):
    """phi_i = -G sum_{j in members, j != i} m_j / sqrt(r_ij^2 + h_j^2), for every particle i."""
    xs, ms, hs = x[members], m[members], h[members]
    phi = np.zeros(len(x))
    chunk = max(1, 2_000_000 // max(1, len(members)))  # ~50 MB of separations at a time
    for start in range(0, len(x), chunk):
        d = x[start:start + chunk, None, :] - xs[None, :, :]
        r2 = np.einsum("ijk,ijk->ij", d, d)
        phi[start:start + chunk] = -G * np.sum(ms[None, :] / np.sqrt(r2 + hs[None, :] ** 2), axis=1)
    # each member's own term, -G m_i / h_i, is not a pull on itself
    phi[members] += G * ms / hs
    return phi


def self_bound(snap, max_iterations=100):
    x, v, m, h, G = snap["x"], snap["v"], snap["m"], snap["h"], snap["G"]
    members = np.argsort(-snap["rho"])[: max(1, len(m) // 10)]
    for _ in range(max_iterations):
        mass = m[members].sum()
        centre = (m[members, None] * x[members]).sum(0) / mass
        velocity = (m[members, None] * v[members]).sum(0) / mass
        energy = 0.5 * ((v - velocity) ** 2).sum(1) + member_potential(x, members, m, h, G)
        new = np.flatnonzero(energy < 0.0)
        if len(new) < 2:  # nothing holds together: a full disruption
            return np.zeros(len(m), bool), centre, velocity
        if np.array_equal(new, members):
            break
        members = new
    mask = np.zeros(len(m), bool)
    mask[members] = True
    return mask, centre, velocity


def orbital_energy(snap):
    r = np.linalg.norm(snap["x"] - snap["hole_x"], axis=1) - snap.get("hole_pw_radius", 0.0)
    w = snap["v"] - snap["hole_v"]
    return 0.5 * (w ** 2).sum(1) - snap["G"] * snap["hole_mass"] / r


def return_period(gm, eps):
    """The Kepler period of specific orbital energy eps < 0 about G M = gm: a bound debris
    particle, at pericentre with the star, is back one period later."""
    return 2 * math.pi * gm / (-2 * eps) ** 1.5


def analyse(path, star_mass=1.0, star_radius=1.0, pericentre_time=None, bins=60):
    snap = read_snapshot(path)
    remnant, centre, velocity = self_bound(snap)
    eps = orbital_energy(snap)
    m = snap["m"]
    debris = ~remnant
    total = m.sum()
    out = dict(time=snap["time"], n=int(len(m)), remnant=float(m[remnant].sum() / total),
               bound=float(m[debris & (eps < 0)].sum() / total),
               unbound=float(m[debris & (eps >= 0)].sum() / total))
    out["stripped"] = 1.0 - out["remnant"]
    # Whether a compact core survives: the peak density against the star's central density at
    # the start, and the mass within one stellar radius of the peak. Near and beyond full
    # disruption the energy criterion still finds a diffuse, elongated self-bound piece of the
    # stream, which the peak density tells from a star.
    peak = int(np.argmax(snap["rho"]))
    out["peak_density"] = float(snap["rho"][peak])
    near = np.linalg.norm(snap["x"] - snap["x"][peak], axis=1) < star_radius
    out["core_mass"] = float(m[near].sum() / total)
    hole = snap["hole_mass"]
    if hole > 0:
        tidal = star_radius * (hole / star_mass) ** (1.0 / 3.0)
        spread = snap["G"] * hole * star_radius / tidal ** 2
        # dM/deps of the debris, eps in units of the spread
        e = eps[debris] / spread
        if len(e):
            counts, edges = np.histogram(e, bins=bins, range=(-3, 3), weights=m[debris] / total)
            width = edges[1] - edges[0]
            out["dmde_edges"] = edges.tolist()
            out["dmde"] = (counts / width).tolist()
        # fall-back: bound debris returns one period after pericentre
        bound = debris & (eps < 0)
        if bound.any() and pericentre_time is not None:
            t = pericentre_time + return_period(snap["G"] * hole, eps[bound])
            # from the first return to 300 times later (the sparse tail beyond is a few particles)
            edges = np.logspace(np.log10(t.min() * 0.99), np.log10(t.min() * 300), 40)
            counts, _ = np.histogram(t, bins=edges, weights=m[bound])
            out["fallback_edges"] = edges.tolist()
            out["fallback"] = (counts / np.diff(edges)).tolist()
        out["spread"] = spread
        out["tidal_radius"] = tidal
    return out


def scene_sets(gamma, beta, star, end, out_dir, gas_gamma):
    """gamma names the star's structure (the relaxed polytrope of that gamma); gas_gamma the
    adiabatic gas it is made of (5/3 for both by default: docs/tde.md says why)."""
    star = star or "../stars/" + {"5/3": "polytrope-g5_3-n10000.h5", "4/3": "polytrope-g4_3-n10000.h5"}[gamma]
    sets = ["hydro.gamma=" + gas_gamma, "bodies.0.file=" + star, "bodies.0.orbit.beta=%r" % beta,
            "time.end=%r" % end, "output.dir=" + out_dir, "output.snapshot_every=0"]
    return sets


def sweep(args):
    os.makedirs(args.out, exist_ok=True)
    rows = []
    csv_path = os.path.join(args.out, "tde.csv")
    for gamma in args.gammas.split(","):
        betas = [float(b) for b in (args.betas_53 if gamma == "5/3" else args.betas_43).split(",")]
        for beta in betas:
            run_dir = os.path.join(args.out, "g%s-b%.3f" % (gamma.replace("/", "_"), beta))
            cmd = args.mpirun.split() + [args.tidesph, os.path.join(SCENES, "tde.yaml"), "-q", "--set"] + \
                scene_sets(gamma, beta, args.star, args.end, run_dir, args.gas_gamma)
            started = time.time()
            done = subprocess.run(cmd, capture_output=True, text=True)
            wall = time.time() - started
            if done.returncode != 0:
                print("gamma %s beta %g failed: %s" % (gamma, beta, done.stdout[-500:] + done.stderr[-500:]))
                continue
            match = re.search(r"pericentre at t = ([0-9.e+-]+)", done.stdout)
            t_p = float(match.group(1)) if match else None
            last = sorted(f for f in os.listdir(run_dir) if f.startswith("snapshot_") and f.endswith(".h5"))[-1]
            result = analyse(os.path.join(run_dir, last), pericentre_time=t_p)
            result["initial_peak_density"] = float(read_snapshot(os.path.join(run_dir, "snapshot_0000.h5"))["rho"].max())
            result.update(gamma=gamma, gas_gamma=args.gas_gamma, beta=beta, wall=wall, pericentre_time=t_p)
            with open(os.path.join(run_dir, "analysis.json"), "w") as f:
                json.dump(result, f)
            rows.append(result)
            print("star gamma %s (gas %s) beta %5.3f: stripped %.4f (bound %.4f, unbound %.4f), remnant %.4f, t = %.2f, wall %.0f s"
                  % (gamma, args.gas_gamma, beta, result["stripped"], result["bound"], result["unbound"], result["remnant"],
                     result["time"], wall), flush=True)
            write_csv(csv_path, rows)
    plot(args.out, rows)


def write_csv(path, rows):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["gamma", "gas_gamma", "beta", "stripped", "bound", "unbound", "remnant", "peak_density_ratio",
                    "core_mass", "time", "wall_s", "n"])
        for r in sorted(rows, key=lambda r: (r["gamma"], r["beta"])):
            w.writerow([r["gamma"], r.get("gas_gamma", r["gamma"]), r["beta"], round(r["stripped"], 4),
                        round(r["bound"], 4), round(r["unbound"], 4), round(r["remnant"], 4),
                        "%.3g" % (r["peak_density"] / r["initial_peak_density"]) if "initial_peak_density" in r else "",
                        round(r["core_mass"], 4) if "core_mass" in r else "", r["time"],
                        round(r["wall"], 1), r["n"]])


def plot(out, rows):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    colours = {"5/3": "tab:blue", "4/3": "tab:red"}
    for gamma in ("5/3", "4/3"):
        mine = sorted((r for r in rows if r["gamma"] == gamma), key=lambda r: r["beta"])
        if not mine:
            continue
        ax.plot([r["beta"] for r in mine], [r["stripped"] for r in mine], "o-", color=colours[gamma],
                label="tidesph, gamma = %s" % gamma)
        for source, marker in (("GRR13", "v"), ("M17", "^")):
            b = FULL_DISRUPTION[gamma][source]
            ax.plot([b], [1.0], marker, color=colours[gamma], markersize=9, markerfacecolor="none",
                    label="full disruption, %s (%s)" % ("Guillochon & Ramirez-Ruiz 2013" if source == "GRR13"
                                                        else "Mainetti et al. 2017", gamma))
    ax.set_xlabel("penetration factor beta = r_t / r_p")
    ax.set_ylabel("mass stripped Delta M / M (energy criterion)")
    core = ax.twinx()
    for gamma in ("5/3", "4/3"):
        mine = sorted((r for r in rows if r["gamma"] == gamma), key=lambda r: r["beta"])
        if mine:
            mine = [r for r in mine if "peak_density" in r and "initial_peak_density" in r]
            core.semilogy([r["beta"] for r in mine], [r["peak_density"] / r["initial_peak_density"] for r in mine],
                          "s:", color=colours[gamma], alpha=0.6, label="peak density / initial (%s)" % gamma)
    core.set_ylabel("peak density: end / start (dotted)")
    core.legend(fontsize=7, loc="center right")
    ax.set_ylim(-0.02, 1.05)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "tde-stripped.png"), dpi=110)
    plt.close(fig)

    # dM/deps and the fall-back rate of three encounters of each star: partial, near full and
    # past full disruption (every run's curves are in its analysis.json).
    shown = {"5/3": (0.7, 0.9, 1.2), "4/3": (1.2, 1.6, 2.4)}
    picked = [r for r in sorted(rows, key=lambda r: (r["gamma"], r["beta"]))
              if any(abs(r["beta"] - b) < 1e-9 for b in shown.get(r["gamma"], ()))]
    for key, name, xlabel, ylabel, logx in (
            ("dmde", "tde-dmde.png", "specific orbital energy / (G M_bh R / r_t^2)",
             "dM/deps of the debris (M per unit)", False),
            ("fallback", "tde-fallback.png", "time (dynamical times of the star, sqrt(R^3 / G M))",
             "fall-back rate (M per dynamical time)", True)):
        fig, ax = plt.subplots(figsize=(6.4, 4.4))
        reference = None
        for r in picked:
            if key not in r:
                continue
            edges = np.array(r[key + "_edges"])
            centres = np.sqrt(edges[1:] * edges[:-1]) if logx else 0.5 * (edges[1:] + edges[:-1])
            values = np.array(r[key])
            # log axes: bins of a few particles (under 1e-3 of the peak rate) are noise
            keep = values > 1e-3 * values.max() if logx else np.ones(len(values), bool)
            ax.plot(centres[keep], values[keep], "-" if r["gamma"] == "5/3" else "--", lw=1.2,
                    label="gamma %s star, beta %.2f" % (r["gamma"], r["beta"]))
            if logx and (reference is None or r["beta"] > reference[0]):
                peak = int(np.argmax(values))
                reference = (r["beta"], centres[peak], values[peak])
        if logx and reference:
            ax.set_xscale("log")
            ax.set_yscale("log")
            t = np.logspace(np.log10(reference[1]), np.log10(reference[1] * 100), 10)
            ax.plot(t, reference[2] * (t / t[0]) ** (-5.0 / 3.0), "k:", lw=1, label="t^(-5/3)")
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
        fig.tight_layout()
        fig.savefig(os.path.join(out, name), dpi=110)
        plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    a = sub.add_parser("analyse", help="diagnostics of one snapshot")
    a.add_argument("snapshot")
    a.add_argument("--pericentre-time", type=float)
    a.add_argument("--json", action="store_true")
    s = sub.add_parser("sweep", help="the beta sweep")
    s.add_argument("tidesph")
    s.add_argument("out")
    s.add_argument("mpirun")
    s.add_argument("--gammas", default="5/3,4/3")
    s.add_argument("--betas-53", default="0.5,0.6,0.7,0.8,0.85,0.9,1.0,1.2")
    s.add_argument("--betas-43", default="0.8,1.2,1.6,1.8,2.0,2.4")
    s.add_argument("--end", type=float, default=20.0)
    s.add_argument("--star", default=None, help="the star file for every gamma (a convergence run)")
    s.add_argument("--gas-gamma", default="5/3", help="the adiabatic gas's gamma (default 5/3 for both stars)")
    p = sub.add_parser("plot", help="redraw the figures from a sweep's analysis.json files")
    p.add_argument("out")
    args = parser.parse_args()
    if args.command == "analyse":
        r = analyse(args.snapshot, pericentre_time=args.pericentre_time)
        if args.json:
            print(json.dumps(r))
        else:
            print("t = %.3f: remnant %.4f, stripped %.4f (bound to the hole %.4f, unbound %.4f) of %d particles"
                  % (r["time"], r["remnant"], r["stripped"], r["bound"], r["unbound"], r["n"]))
    elif args.command == "sweep":
        sweep(args)
    else:
        rows = []
        for d in sorted(os.listdir(args.out)):
            f = os.path.join(args.out, d, "analysis.json")
            if os.path.exists(f):
                rows.append(json.load(open(f)))
        write_csv(os.path.join(args.out, "tde.csv"), rows)
        plot(args.out, rows)


if __name__ == "__main__":
    main()

"""The whole thesis in one command: run/reproduce [--reuse] [--quick].

Runs the twelve experiments of SPEC section 8 on 2 ranks (and the collisions again with two
more random seeds, for the spread), measures what each of the thesis's claims says, draws the
counterparts of its figures into docs/reproduction/ and writes docs/reproduction.md.
--reuse keeps runs already complete in output/reproduce (to redraw without rerunning);
--quick runs every experiment to a tenth of its time, for trying the pipeline (its report says
so and is not the reproduction).
"""
import argparse
import csv
import datetime
import glob
import math
import os
import platform
import shlex
import subprocess
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plot  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCENES = os.path.join(ROOT, "run", "scenes")
FIGURES = os.path.join(ROOT, "docs", "reproduction")
REPORT = os.path.join(ROOT, "docs", "reproduction.md")

# id, thesis section and figures, end time (SPEC 8), times to draw, the thesis's claim.
EXPERIMENTS = [
    ("collision-sph", "4.1-4.2, fig. 4.2.1", 15, [0, 3, 6, 15], "the stars merge into one that keeps a roughly constant size (r80 flat)"),
    ("collision-nbody", "4.2, fig. 4.2.2", 15, [0, 3, 6, 15], "after the collision the particles fly apart; r80 grows without bound"),
    ("collision-gamma1", "4.3.1, fig. 4.3.1.1", 15, [0, 4, 15], "collapses to a tiny, point-like clump"),
    ("collision-gamma5-3", "4.3.1, fig. 4.3.1.2", 15, [0, 4, 15], "merges, less tightly bound than gamma = 4/3"),
    ("collision-gamma2", "4.3.1, fig. 4.3.1.3", 15, [0, 4, 15], "both stars and the merger loosely bound, many particles escape"),
    ("tidal-v0", "5.1, fig. 5.1.2-5.1.x", 3, [0, 0.5, 0.8, 3], "the whole star is swallowed, stretched on the way in"),
    ("tidal-v3", "5.2, fig. 5.2.1.x", 25, [0, 2, 10, 20], "disrupted; the debris keeps orbiting; after 20 t_ff an elliptical ring"),
    ("tidal-v6", "5.2, fig. 5.2.1.x", 25, [0, 5, 15, 25], "disrupted on a wider orbit; the debris orbits"),
    ("tidal-v10", "5.2, fig. 5.2.1.15", 10, [0, 1, 5, 10], "distorted, not disrupted; recedes and becomes round again"),
    ("pw-v0", "6.2, fig. 6.2.2-6.2.4", 3, [0, 0.5, 0.8, 3], "swallowed faster than with the Newtonian potential"),
    ("pw-v3", "6.3, fig. 6.3.1-6.3.4", 10, [0, 0.5, 1.0, 10], "the whole star is swallowed while being stretched (Newtonian: a ring)"),
    ("pw-v6", "6.3, fig. 6.3.5-6.3.9", 45, [0, 10, 25, 40], "disrupted; after 40 t_ff a circular (not elliptical) ring"),
]
COLLISIONS = [e[0] for e in EXPERIMENTS if e[0].startswith("collision")]
SPREAD_SEEDS = [2, 3]


def git_describe():
    try:
        return subprocess.run(["git", "describe", "--always", "--dirty", "--tags"], cwd=ROOT,
                              capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def run(binary, mpirun, out_root, scene, end, seed, reuse):
    name = scene + ("" if seed == 1 else "-seed%d" % seed)
    directory = os.path.join(out_root, name)
    sets = ["time.end=%g" % end, "output.dir=" + directory, "particles.seed=%d" % seed,
            "output.checkpoint_wall=0"]
    command = mpirun + [binary, os.path.join(SCENES, scene + ".yaml"), "-q", "--set"] + sets
    stamp = os.path.join(directory, "reproduce-wall.txt")
    if reuse and os.path.exists(stamp):
        return directory, float(open(stamp).read()), command
    print("run/reproduce: " + name + " to t = %g ..." % end, flush=True)
    start = time.time()
    done = subprocess.run(command, capture_output=True, text=True)
    wall = time.time() - start
    if done.returncode != 0:
        sys.exit("run/reproduce: %s failed (exit %d):\n%s" % (name, done.returncode, done.stderr))
    with open(stamp, "w") as f:
        f.write("%.1f" % wall)
    return directory, wall, command


def final_snapshot(directory):
    import h5py
    path = plot.snapshot_files(directory)[-1]
    with h5py.File(path, "r") as f:
        gas = f["PartType0"]
        s = {"x": gas["Coordinates"][:], "v": gas["Velocities"][:], "phi": gas["Potential"][:],
             "rho": gas["Density"][:], "m": gas["Masses"][:], "time": float(f["Header"].attrs["Time"])}
    return s


def bound_fraction(s):
    """Gas with negative total specific energy v^2/2 + phi (self-gravity and point mass)."""
    if len(s["m"]) == 0:
        return float("nan")
    e = 0.5 * np.sum(s["v"] ** 2, axis=1) + s["phi"]
    return float(np.sum(s["m"][e < 0]) / np.sum(s["m"]))


def ring_eccentricity(x, bound):
    """Ellipticity of the debris in the orbital (x-y) plane from its second moments:
    sqrt(1 - lambda_min / lambda_max) of the covariance of the bound particles' x, y. A circular
    ring or annulus gives 0; points spread evenly in eccentric anomaly along an ellipse of
    eccentricity e give e exactly (var x = a^2 / 2, var y = b^2 / 2)."""
    xy = x[bound][:, :2]
    if len(xy) < 10:
        return float("nan")
    w = np.linalg.eigvalsh(np.cov(xy.T))
    return float(math.sqrt(max(0.0, 1.0 - w[0] / w[1])))


def circle_noise(n):
    """What a perfectly circular ring of n particles at random azimuths reads as ellipticity,
    95th percentile (sampling alone: 0.43 for 257 particles, 0.27 for 2000). An ellipticity
    under it cannot be told from a circle."""
    rng = np.random.default_rng(12345)
    values = []
    for _ in range(400):
        phi = rng.uniform(0, 2 * math.pi, n)
        values.append(ring_eccentricity(np.stack([np.cos(phi), np.sin(phi), 0 * phi], axis=1), np.ones(n, bool)))
    return float(np.percentile(values, 95))


def ring_coverage(x, bound):
    """How evenly the debris goes round the point mass: the fraction of 36 sectors of azimuth
    holding at least a quarter of the mean count (1 for a closed ring, ~0.3 for an arc)."""
    phi = np.arctan2(x[bound][:, 1], x[bound][:, 0])
    if len(phi) < 36:
        return float("nan")
    counts, _ = np.histogram(phi, bins=36, range=(-math.pi, math.pi))
    return float(np.mean(counts >= 0.25 * len(phi) / 36))


def axis_ratio(x):
    """Shortest over longest axis of the star's core: the half of the particles nearest their
    median position (without the halo and tails a passage throws out), from its second
    moments. The spherical selection reads a flattened core rounder than it is (a 1 : 1 : 0.3
    ellipsoid reads 0.5), so the claims compare it with itself over time, not with a number."""
    c = np.median(x, axis=0)
    d = np.linalg.norm(x - c, axis=1)
    inner = x[d <= np.percentile(d, 50)] - c
    w = np.linalg.eigvalsh(inner.T @ inner / len(inner))
    return float(math.sqrt(max(w[0], 0) / w[-1]))


def measure(ident, directory):
    ts = plot.read_timeseries(directory)
    s = final_snapshot(directory)
    m = {"t_end": float(ts["time"][-1]), "r80_0": float(ts["r80"][0]), "r80_end": float(ts["r80"][-1])}
    conserved = ts["e_tot"] + ts["e_absorbed"]
    m["energy_change"] = float((conserved[-1] - conserved[0]) / abs(ts["e_grav"][0]))
    gas0 = ts["mass_gas"][0]
    absorbed = (ts["mass_bh"] - ts["mass_bh"][0]) / gas0 if ts["mass_bh"][0] else np.zeros_like(ts["time"])
    m["absorbed"] = float(absorbed[-1])
    half = np.nonzero(absorbed >= 0.5)[0]
    m["t_half"] = float(ts["time"][half[0]]) if len(half) else float("nan")
    late = ts["time"] >= 0.5 * ts["time"][-1]
    m["r80_late_min"], m["r80_late_max"] = float(ts["r80"][late].min()), float(ts["r80"][late].max())
    m["bound"] = bound_fraction(s)
    if len(s["x"]):
        e = 0.5 * np.sum(s["v"] ** 2, axis=1) + s["phi"]
        m["ring_e"] = ring_eccentricity(s["x"], e < 0)
        m["ring_cover"] = ring_coverage(s["x"], e < 0)
        m["ring_floor"] = circle_noise(int(np.sum(e < 0))) if np.sum(e < 0) >= 10 else float("nan")
        densest = s["x"][np.argmax(s["rho"])]
        m["core"] = float(np.mean(np.linalg.norm(s["x"] - densest, axis=1) < 0.5))
        m["axis_ratio"] = axis_ratio(s["x"])
        m["remnant"] = float(np.mean(np.linalg.norm(s["x"] - np.median(s["x"], axis=0), axis=1) < 2.0))
        if ident == "tidal-v10":  # "distorted, then round again": the core's shape over time
            ratios = [axis_ratio(plot.read_snapshot(f)["x"]) for f in plot.snapshot_files(directory)]
            m["axis_ratio_0"], m["axis_ratio_min"] = ratios[0], min(ratios)
        centre = s["x"].mean(axis=0)
        m["distance"] = float(np.linalg.norm(centre))
        m["radial_velocity"] = float(np.dot(s["v"].mean(axis=0), centre) / max(np.linalg.norm(centre), 1e-300))
    return m, ts


def verdicts(m, spread):
    """The measured figure that tests each claim, and whether it holds: "yes", "partly" (the
    claim has two parts and one holds) or "no"."""
    def status(*parts):
        return "yes" if all(parts) else ("partly" if any(parts) else "no")

    r = {}
    a = m["collision-sph"]
    flat = (a["r80_late_max"] - a["r80_late_min"]) / a["r80_late_max"]
    r["collision-sph"] = ("r80 at t = %.3g: %.2f (from %.2f); over its second half between %.2f and %.2f (%.0f %% variation)"
                          % (a["t_end"], a["r80_end"], a["r80_0"], a["r80_late_min"], a["r80_late_max"], 100 * flat),
                          status(a["r80_late_max"] < 1.5, flat < 0.3))
    a = m["collision-nbody"]
    r["collision-nbody"] = ("r80 %.2f -> %.2f; energy change %.3f |W(0)|; bound %.2f"
                            % (a["r80_0"], a["r80_end"], a["energy_change"], a["bound"]),
                            status(a["r80_end"] > 2 * a["r80_0"]))
    a = m["collision-gamma1"]
    r["collision-gamma1"] = ("r80 at t = %.3g: %.2f; fraction within 0.5 R0 of the densest particle %.2f"
                             % (a["t_end"], a["r80_end"], a["core"]), status(a["core"] > 0.5))
    a, b = m["collision-gamma5-3"], m["collision-sph"]
    r["collision-gamma5-3"] = ("r80 at t = %.3g: %.2f (gamma 4/3: %.2f); bound %.2f" % (a["t_end"], a["r80_end"], b["r80_end"], a["bound"]),
                               status(a["r80_end"] < 1.5, a["r80_end"] > b["r80_end"]))
    a = m["collision-gamma2"]
    r["collision-gamma2"] = ("r80 at t = %.3g: %.2f (gamma 4/3: %.2f); unbound fraction %.2f" % (a["t_end"], a["r80_end"], b["r80_end"], 1 - a["bound"]),
                             status(a["r80_end"] > b["r80_end"] or 1 - a["bound"] > 0.2))
    a = m["tidal-v0"]
    r["tidal-v0"] = ("absorbed %.3f by t = %.2f; half by t = %.3f" % (a["absorbed"], a["t_end"], a["t_half"]), status(a["absorbed"] > 0.99))
    def ring(a):
        return ("debris ellipticity %.2f (a circle of as many random particles reads up to %.2f), "
                "round %.0f %% of the azimuths" % (a["ring_e"], a["ring_floor"], 100 * a["ring_cover"]))

    a = m["tidal-v3"]
    r["tidal-v3"] = ("absorbed %.3f; of the rest %.2f bound; %s" % (a["absorbed"], a["bound"], ring(a)),
                     status(a["absorbed"] < 0.99 and a["bound"] > 0.5,
                            a["ring_cover"] > 0.8 and a["ring_e"] > a["ring_floor"]))
    a = m["tidal-v6"]
    r["tidal-v6"] = ("absorbed %.3f; r80 at t = %.3g: %.2f; of the rest %.2f bound; %s"
                     % (a["absorbed"], a["t_end"], a["r80_end"], a["bound"], ring(a)),
                     status(a["r80_end"] > 3, a["bound"] > 0.5))
    a = m["tidal-v10"]
    r["tidal-v10"] = ("absorbed %.3f; %.2f of the particles within 2 R0 of the star's median at t = %.3g; at r = %.1f, "
                      "moving out at %.2f; core axis ratio %.2f at t = 0, %.2f at its most distorted, %.2f at the end"
                      % (a["absorbed"], a["remnant"], a["t_end"], a["distance"], a["radial_velocity"],
                         a["axis_ratio_0"], a["axis_ratio_min"], a["axis_ratio"]),
                      status(a["absorbed"] == 0 and a["remnant"] > 0.7 and a["radial_velocity"] > 0,
                             a["axis_ratio"] > 0.9 * a["axis_ratio_0"]))
    a, b = m["pw-v0"], m["tidal-v0"]
    r["pw-v0"] = ("half absorbed at t = %.3f (Newtonian %.3f); all (%.3f) by t = %.2f (Newtonian %.2f)"
                  % (a["t_half"], b["t_half"], a["absorbed"], a["t_end"], b["t_end"]), status(a["t_half"] < b["t_half"]))
    a = m["pw-v3"]
    r["pw-v3"] = ("absorbed %.3f by t = %.2f (Newtonian tidal-v3: %.3f by t = %.3g)" % (a["absorbed"], a["t_end"], m["tidal-v3"]["absorbed"], m["tidal-v3"]["t_end"]),
                  status(a["absorbed"] > 0.99))
    a = m["pw-v6"]
    r["pw-v6"] = ("absorbed %.3f; of the rest %.2f bound; %s" % (a["absorbed"], a["bound"], ring(a)),
                  status(a["ring_cover"] > 0.8, a["ring_e"] <= a["ring_floor"]))
    for ident in COLLISIONS:
        values = [spread[ident][s]["r80_end"] for s in sorted(spread[ident])]
        text, ok = r[ident]
        r[ident] = (text + "; r80 at the end over seeds 1-3: " + ", ".join("%.2f" % v for v in values), ok)
    return r


# Why a result differs from the thesis, where it does (written from the measurements above).
DIFFERENCES = {
    "collision-sph": "The stars merge (r80 falls from 2.04 to about 1.3 and stays there on every seed), but the "
    "merger is not of constant size: it overshoots into a dense core at t ~ 5.5 (r80 0.1-0.5) and re-expands over the "
    "next 10 t_ff (fig. r80-gamma). With c_s0 = 0.45, chosen to put each star in virial equilibrium (README; the thesis "
    "does not give c_s0), the pressure of the merged star at density ~1 is too weak to stop the infall at once, and "
    "the seed's viscosity, with the barotropic EOS, removes the infall's energy without heating the gas. The merged "
    "star also drifts, to x ~ -4.5 by t = 15: the seed's force forms do not conserve momentum (|P| reaches ~1.1; "
    "the conservative formulation is issue 7).",
    "collision-gamma1": "An isothermal gas (gamma = 1) has a pressure that does not stiffen as it is compressed, so the "
    "merger collapses; with c_s0 = 0.45 (the thesis never gives c_s0) the collision throws out about half the particles "
    "(r80 ~ 6 on all three seeds) before the rest collapse, and `kernel.h_min` = 0.05 (without a floor the clump's dT1 "
    "falls to 1e-6 by t = 3) keeps the core at a finite size: 36 % of the particles lie within 0.5 R0 of the densest one.",
    "collision-gamma5-3": "The merger is bound, but more compact than gamma = 4/3 (r80 0.41 against ~1.2 on every seed), "
    "against the thesis. With one c_s0 for every gamma (0.45 at rho0 = 1), c_s^2 = c_s0^2 rho^(gamma-1) is lower below "
    "rho0 for a stiffer gas: the stars, at density 1/2, start with less pressure support at gamma = 5/3 than at 4/3 and "
    "fall further. The three seeds agree to 0.01, so the order is not chance; a c_s0 chosen per gamma for the same "
    "initial support would be the fair comparison, and SPEC.md leaves c_s0 open.",
    "collision-gamma2": "As for gamma = 5/3, and more so: at density 1/2 the gamma = 2 gas with the same c_s0 has the "
    "least pressure of the sweep, so the merger is compact (r80 0.61 on all seeds) and nothing escapes.",
    "collision-nbody": "The growth is real but not for the seed's reason: the energy is conserved to the figure shown, "
    "so the growing r80 is particles escaping through close encounters in the collapsed core (with h_min = 0.05), not an "
    "energy error (SPEC 8's note).",
    "tidal-v3": "The star is disrupted and 77 % of what the point mass does not take stays bound to it, but at t = 25 "
    "the debris is a long eccentric stream (ellipticity 0.93) filling 28 % of the azimuths, not yet a closed ring: its "
    "orbits reach r ~ 30, and their periods are longer than the run. The thesis's ring at 20 t_ff needs the debris more "
    "bound than ours; the energy the seed's viscosity removes (README: e_tot + e_absorbed falls by ~46 |W(0)|) and the "
    "unspecified a and c_s0 both change how bound it is.",
    "tidal-v10": "The star passes, is stretched (core axis ratio 0.85 -> 0.44) and recedes intact, but its core is "
    "still flattened at t = 10 (0.59): it has not become round again by then. A tidal passage spins a star up and a "
    "rotating star settles flattened; whether that or a slow relaxation is what we see, a longer run or a measurement "
    "of the remnant's spin would tell.",
}


def nearest_snapshots(directory, times):
    import h5py
    files = plot.snapshot_files(directory)
    stamps = []
    for f in files:
        with h5py.File(f, "r") as h:
            stamps.append(float(h["Header"].attrs["Time"]))
    picked = []
    for t in times:
        k = int(np.argmin([abs(s - t) for s in stamps]))
        if files[k] not in picked:
            picked.append(files[k])
    return [plot.read_snapshot(f) for f in picked]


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


def main():
    parser = argparse.ArgumentParser(prog="run/reproduce")
    parser.add_argument("binary")
    parser.add_argument("--reuse", action="store_true")
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args()
    import matplotlib.pyplot as plt
    plt.rcParams.update(plot.STYLE)
    mpirun = shlex.split(os.environ.get("TIDESPH_MPIRUN", "mpirun -np 2"))
    out_root = os.path.join(ROOT, "output", "reproduce-quick" if args.quick else "reproduce")
    scale = 0.1 if args.quick else 1.0
    dirs, walls, commands, measured, series = {}, {}, {}, {}, {}
    for ident, _, end, _, _ in EXPERIMENTS:
        d, w, c = run(args.binary, mpirun, out_root, ident, end * scale, 1, args.reuse)
        dirs[ident], walls[ident], commands[ident] = d, w, c
        measured[ident], series[ident] = measure(ident, d)
    spread = {ident: {1: measured[ident]} for ident in COLLISIONS}
    spread_series = {ident: {} for ident in COLLISIONS}
    for ident in COLLISIONS:
        for seed in SPREAD_SEEDS:
            d, w, c = run(args.binary, mpirun, out_root, ident, 15 * scale, seed, args.reuse)
            walls[ident + "-seed%d" % seed] = w
            spread[ident][seed], spread_series[ident][seed] = measure(ident, d)
    # The runs' own wall times (read back with --reuse), so a redraw reports the real cost.
    total = sum(walls.values())
    results = verdicts(measured, spread)

    figures = FIGURES if not args.quick else os.path.join(out_root, "figures")
    os.makedirs(figures, exist_ok=True)
    images = {}
    for ident, _, end, times, _ in EXPERIMENTS:
        shots = nearest_snapshots(dirs[ident], [t * scale for t in times])
        path = os.path.join(figures, ident + ".png")
        if ident == "tidal-v10":  # the star recedes to r ~ 70: follow it
            plot.draw_sequence(shots, ident + " (each row centred on the star)", 4.0, path, follow=True)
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
            curves.append((ts["time"], ts["r80"], "_", {"color": colours[ident], "alpha": 0.35, "linewidth": 0.8}))
    line_figure(curves, "r80 [R0]", "r80 over the gamma sweep; thin: seeds 2, 3 (thesis fig. 4.3.1.4)",
                os.path.join(figures, "r80-gamma.png"), 0)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for ax, (lo, hi) in zip(axes, ((0, 1.6), (0, 25))):
        for ident, label, style in (("tidal-v0", "Newtonian, vy = 0", {"color": "tab:blue"}),
                                    ("pw-v0", "Paczynski-Wiita, vy = 0", {"color": "tab:red"}),
                                    ("tidal-v3", "Newtonian, vy = 3", {"color": "tab:blue", "linestyle": "--"}),
                                    ("pw-v3", "Paczynski-Wiita, vy = 3", {"color": "tab:red", "linestyle": "--"})):
            ts = series[ident]
            ax.plot(ts["time"], (ts["mass_bh"] - ts["mass_bh"][0]) / ts["mass_gas"][0], label=label, **style)
        ax.set_xlim(lo, hi * scale if hi > 2 else hi)
        ax.set_ylim(-0.02, 1.02)
        ax.set_xlabel(plot.T)
        ax.set_ylabel("absorbed / gas mass at t = 0")
    axes[0].set_title("the plunges (vy = 0) and pw-v3, to t = 1.6")
    axes[1].set_title("the whole runs")
    axes[1].legend(fontsize=8)
    fig.suptitle("mass taken by the point mass (thesis fig. 6.2.5)")
    fig.tight_layout()
    fig.savefig(os.path.join(figures, "mass-newton-vs-pw.png"), dpi=90)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for ident, style in (("tidal-v3", {"color": "tab:blue"}), ("pw-v6", {"color": "tab:red"})):
        ts = series[ident]
        ax.plot(ts["time"], ts["r80"], label=ident, **style)
    ax.set_xlabel(plot.T)
    ax.set_ylabel("r80 [R0]")
    ax.set_title("r80 of the debris: the rings of tidal-v3 and pw-v6")
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(figures, "r80-rings.png"), dpi=90)
    plt.close(fig)

    write_report(args, results, walls, commands, total, figures, dirs)
    count = {k: sum(v == k for _, v in results.values()) for k in ("yes", "partly", "no")}
    print("run/reproduce: of %d claims %d hold, %d partly, %d do not; report %s (%.0f s)" % (
        len(results), count["yes"], count["partly"], count["no"], REPORT if not args.quick else figures, total))


def run_version(directory):
    """The tidesph version that made a run: the Version its first snapshot records."""
    import h5py
    with h5py.File(plot.snapshot_files(directory)[0], "r") as f:
        return f["Code"].attrs["Version"].decode()


def shown(command):
    """A command as a reader would type it from the repository's top folder."""
    return " ".join(shlex.quote(part.replace(ROOT + os.sep, "")) for part in command)


def write_report(args, results, walls, commands, total, figures, dirs):
    rel = os.path.relpath(figures, os.path.dirname(REPORT))
    versions = sorted({run_version(d) for d in dirs.values()})
    lines = ["# Reproduction of the thesis (SPEC.md section 8)", ""]
    if args.quick:
        lines += ["**--quick: every run cut to a tenth of its time; this is not the reproduction.**", ""]
    lines += [
        "Written by `run/reproduce` on %s (report drawn at version `%s`; the runs by tidesph `%s`, the Version their "
        "snapshots record) on %s, %s, %d cores: every experiment on 2 ranks with the shipped scene "
        "(`run/scenes/ID.yaml`, N = 400 or 399), seed 1; the collisions again with seeds 2 and 3. The runs took %.0f s "
        "of wall time in all. Each claim is tested by the figure in the column \"measured\"; the rules are in "
        "`run/lib/reproduce.py` (`verdicts`): \"partly\" where a claim has two parts and one holds."
        % (datetime.date.today().isoformat(), git_describe(), ", ".join(versions), platform.node(),
           platform.machine(), os.cpu_count() or 0, total),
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
    lines += ["", "The seeds' runs took " + ", ".join("%s %.0f s" % (k, v) for k, v in walls.items() if "-seed" in k) + ".", ""]
    lines += ["## Where the result differs, and why", ""]
    for ident, _, _, _, _ in EXPERIMENTS:
        if ident in DIFFERENCES and (results[ident][1] != "yes" or ident == "collision-nbody"):
            lines += ["- **%s**: %s" % (ident, DIFFERENCES[ident])]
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

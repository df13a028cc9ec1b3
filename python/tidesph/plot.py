"""Pictures of one tidesph run (run/plot OUTPUT_DIR [--snapshots LIST] [--animate], or
python3 -m tidesph.plot), and the drawing functions the studies use.

Reads OUTPUT_DIR/timeseries.csv, scene.yaml and snapshot_*.h5 and writes PNG files next to
them (one consistent style, code units on every axis):
  particles_NNNN.png  3-D view, X-Y and X-Z projections of snapshot NNNN (the seed's three
                      panels), coloured by density; the point mass drawn at its
                      Schwarzschild radius, to scale
  r80.png             r80(t), the radius about the centre of mass holding 80 % of the gas
  energy.png          the energies, and the error of e_tot + e_absorbed against t = 0
  timestep.png        dt(t), coloured by the criterion that set it
  mass.png            the point mass's M(t) and the particles it absorbed (with a point mass)
  animation.gif       with --animate: the X-Y projection through every snapshot
Needs Debian's python3-numpy, python3-h5py and python3-matplotlib (run/setup.sh installs them).
"""
import argparse
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402

from tidesph import io  # noqa: E402

STYLE = {
    "figure.dpi": 110,
    "savefig.dpi": 110,
    "font.size": 10,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "axes.spines.top": False,
    "axes.spines.right": False,
}
T = "t [t_ff]"
R = "[R0]"
ENERGY = "E [rho0 R0^5 / t_ff^2]"
MASS = "M [rho0 R0^3]"
LIMITER_COLOURS = {"initial": "tab:gray", "dT1": "tab:blue", "dT2": "tab:orange", "dT3": "tab:green",
                   "dT4": "tab:red", "ext": "tab:purple", "cap": "tab:brown", "end": "black",
                   "fixed": "tab:olive"}


def fail(message):
    print("run/plot: " + message, file=sys.stderr)
    sys.exit(2)


def chosen(files, spec):
    """The snapshots to draw: 'all', a list of numbers '0,5,9', or by default the first, the
    last and two between them."""
    if spec == "all":
        return files
    if spec:
        wanted = {int(k) for k in spec.split(",")}
        picked = [f for f in files if int(re.search(r"snapshot_(\d+)\.h5$", f).group(1)) in wanted]
        if len(picked) != len(wanted):
            fail("--snapshots " + spec + ": some of these snapshots do not exist")
        return picked
    if len(files) <= 4:
        return files
    return [files[round(k * (len(files) - 1) / 3)] for k in range(4)]


def half_width(snapshots, percent=95):
    """One box for every picture of a run, about the origin (where the point mass sits and the
    collisions meet): what holds `percent` of the particles of the widest snapshot drawn (the
    title counts those outside)."""
    widest = 2.0
    for s in snapshots:
        if len(s["x"]):
            widest = max(widest, 1.1 * float(np.percentile(np.abs(s["x"]).max(axis=1), percent)))
    return widest


def draw_panels(fig, cells, s, box, centre=None, small=False):
    """The seed's three panels of one snapshot into three grid cells: a 3-D view and the X-Y and
    X-Z projections, coloured by log density, the point mass a black sphere and disc of radius
    a, to scale. `centre` (default the origin) is subtracted from every position and named in
    the axis labels. Returns the 3-D axes, the scatter (for a colour bar; None when empty) and
    how many particles fall outside the box."""
    follow = centre is not None
    centre = np.zeros(3) if centre is None else centre
    x = s["x"] - centre
    colour = np.log10(np.maximum(s["rho"], 1e-300)) if len(x) else []
    dot, label_size, tick_size = (2, 8, 7) if small else (3, None, None)
    ax3 = fig.add_subplot(cells[0], projection="3d")
    scatter = None
    if len(x):
        scatter = ax3.scatter(x[:, 0], x[:, 1], x[:, 2], c=colour, s=dot, cmap="viridis", depthshade=False)
    for set_limit in (ax3.set_xlim, ax3.set_ylim, ax3.set_zlim):
        set_limit(-box, box)
    ax3.set_box_aspect((1, 1, 1))
    ax3.tick_params(labelsize=6 if small else 7, pad=0)
    for set_label, axis in ((ax3.set_xlabel, "x"), (ax3.set_ylabel, "y"), (ax3.set_zlabel, "z")):
        set_label(axis + " " + R, labelpad=-4 if small else -2, fontsize=label_size)
    if s.hole and np.all(np.abs(centre) < box):  # 3-D surfaces are not clipped to the box
        u, v = np.mgrid[0:2 * np.pi:24j, 0:np.pi:12j]
        a = s.hole[1]
        ax3.plot_surface(a * np.cos(u) * np.sin(v) - centre[0], a * np.sin(u) * np.sin(v) - centre[1],
                         a * np.cos(v) - centre[2], color="black")

    def shifted(axis):
        if not follow:
            return "xyz"[axis]
        return "%s %s %.1f" % ("xyz"[axis], "-" if centre[axis] >= 0 else "+", abs(centre[axis]))

    for k, (i, j) in enumerate(((0, 1), (0, 2))):
        ax = fig.add_subplot(cells[k + 1])
        if len(x):
            ax.scatter(x[:, i], x[:, j], c=colour, s=dot, cmap="viridis", linewidths=0)
        if s.hole:
            ax.add_patch(Circle((-centre[i], -centre[j]), s.hole[1], color="black", zorder=3))
        ax.set_xlim(-box, box)
        ax.set_ylim(-box, box)
        ax.set_aspect("equal")
        ax.set_xlabel(shifted(i) + " " + R, fontsize=label_size)
        ax.set_ylabel(shifted(j) + " " + R, fontsize=label_size)
        if tick_size:
            ax.tick_params(labelsize=tick_size)
        ax.set_title(("X-Y" if k == 0 else "X-Z") + " projection" +
                     (" (black: r < a)" if small and s.hole and k == 0 else ""), fontsize=9 if small else None)
    outside = int(np.sum(np.abs(x).max(axis=1) > box)) if len(x) else 0
    return ax3, scatter, outside


def draw_particles(s, name, box, out):
    fig = plt.figure(figsize=(14, 4.9))
    grid = fig.add_gridspec(1, 4, width_ratios=[1.15, 1, 1, 0.05], left=0.01, right=0.95,
                            bottom=0.12, top=0.86, wspace=0.36)
    ax3, scatter, outside = draw_panels(fig, [grid[0], grid[1], grid[2]], s, box)
    ax3.set_title("3-D view")
    title = "%s   t = %.3f t_ff   %d particles" % (name, s["time"], len(s["x"]))
    if outside:
        title += " (%d outside the box)" % outside
    if s.hole:
        title += "   point mass M = %.4g, black: r < a = %.3g R0" % s.hole
    fig.suptitle(title)
    if scatter is not None:
        bar_axes = fig.add_subplot(grid[3])
        bar_axes.grid(False)
        bar = fig.colorbar(scatter, cax=bar_axes)
        bar.set_label("log10 density [rho0]")
    fig.savefig(out)
    plt.close(fig)


def draw_sequence(snapshots, name, box, out, dpi=80, follow=False):
    """The seed's three panels (3-D, X-Y, X-Z) for several times, one row each: the
    reproduction's figures. With `follow`, each row is centred on the gas's median position
    (a star that travels far), else on the origin."""
    rows = len(snapshots)
    height = 3.4 * rows + 0.5
    fig = plt.figure(figsize=(11, height))
    fig.suptitle(name, y=1 - 0.12 / height, fontsize=12)
    grid = fig.add_gridspec(rows, 3, left=0.02, right=0.98, bottom=0.6 / height, top=1 - 0.55 / height,
                            wspace=0.3, hspace=0.35)
    for r, s in enumerate(snapshots):
        centre = np.median(s["x"], axis=0) if follow and len(s["x"]) else None
        ax3, _, outside = draw_panels(fig, [grid[r, 0], grid[r, 1], grid[r, 2]], s, box, centre, small=True)
        ax3.set_title("t = %.2f t_ff, %d particles%s" % (s["time"], len(s["x"]), " (%d outside)" % outside if outside else ""),
                      fontsize=9)
    fig.savefig(out, dpi=dpi)
    plt.close(fig)


def draw_r80(ts, name, out):
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    ax.plot(ts["time"], ts["r80"], color="tab:blue")
    ax.set_xlabel(T)
    ax.set_ylabel("r80 " + R)
    ax.set_title(name + ": radius holding 80 % of the gas")
    ax.set_ylim(bottom=0)
    fig.tight_layout()
    fig.savefig(out)
    plt.close(fig)


def draw_energy(ts, name, out):
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(6.4, 6.4), sharex=True)
    t = ts["time"]
    conserved = ts["e_tot"] + ts["e_absorbed"]
    for key, label, colour in (("e_kin", "kinetic", "tab:red"), ("e_int", "internal", "tab:orange"),
                               ("e_grav", "self-gravity", "tab:blue"), ("e_ext", "point mass", "tab:purple")):
        if np.any(ts[key] != 0):
            top.plot(t, ts[key], label=label, color=colour)
    top.plot(t, ts["e_tot"], label="total", color="black")
    if np.any(ts["e_absorbed"] != 0):
        top.plot(t, conserved, label="total + absorbed", color="black", linestyle="--")
    top.set_ylabel(ENERGY)
    top.legend(fontsize=8, ncol=2)
    top.set_title(name + ": energies")
    scale = abs(ts["e_grav"][0]) or abs(conserved[0]) or 1.0
    bottom.plot(t, (conserved - conserved[0]) / scale, color="black")
    bottom.set_xlabel(T)
    bottom.set_ylabel("(E - E(0)) / |W(0)|")
    bottom.set_title("change of total + absorbed, over the initial self-gravity |W(0)|", fontsize=9)
    fig.tight_layout()
    fig.savefig(out)
    plt.close(fig)


def draw_timestep(ts, name, out):
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    t, dt, limiter = ts["time"][1:], ts["dt"][1:], ts["dt_limiter"][1:]
    for key, colour in LIMITER_COLOURS.items():
        mask = np.array([l == key for l in limiter])
        if mask.any():
            ax.scatter(t[mask], dt[mask], s=4, color=colour, label="%s (%d)" % (key, mask.sum()))
    ax.set_yscale("log")
    ax.set_xlabel(T)
    ax.set_ylabel("dt [t_ff]")
    ax.set_title("%s: %d steps, limiter of each" % (name, len(t)))
    ax.legend(fontsize=8, markerscale=3)
    fig.tight_layout()
    fig.savefig(out)
    plt.close(fig)


def draw_mass(ts, name, out):
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    gas0 = ts["mass_gas"][0]
    absorbed = (ts["mass_bh"] - ts["mass_bh"][0]) / gas0
    ax.plot(ts["time"], absorbed, color="tab:purple")
    ax.set_xlabel(T)
    ax.set_ylabel("(M - M(0)) / gas mass at t = 0")
    ax.set_ylim(-0.02, 1.02)
    ax.set_title("%s: mass absorbed by the point mass (M(0) = %.4g)" % (name, ts["mass_bh"][0]))
    fig.tight_layout()
    fig.savefig(out)
    plt.close(fig)


def animate(snapshots, name, box, out):
    from matplotlib.animation import FuncAnimation, PillowWriter
    fig, ax = plt.subplots(figsize=(5, 5))
    ax.set_xlim(-box, box)
    ax.set_ylim(-box, box)
    ax.set_aspect("equal")
    ax.set_xlabel("x " + R)
    ax.set_ylabel("y " + R)
    dots = ax.scatter([], [], s=3, color="tab:blue")
    if snapshots[0].hole:
        ax.add_patch(Circle((0, 0), snapshots[0].hole[1], color="black", zorder=3))
    title = ax.set_title("")

    def frame(k):
        s = snapshots[k]
        dots.set_offsets(s["x"][:, :2] if len(s["x"]) else np.zeros((0, 2)))
        title.set_text("%s   t = %.2f t_ff" % (name, s["time"]))
        return dots, title

    FuncAnimation(fig, frame, frames=len(snapshots), blit=False).save(out, writer=PillowWriter(fps=8))
    plt.close(fig)


def main(argv=None):
    parser = argparse.ArgumentParser(prog="run/plot", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("directory", help="a run's output directory")
    parser.add_argument("--snapshots", default="", help="'all', or numbers '0,4,9' (default: 4 spread over the run)")
    parser.add_argument("--animate", action="store_true", help="also write animation.gif")
    args = parser.parse_args(argv)
    plt.rcParams.update(STYLE)
    d = args.directory
    if not os.path.isdir(d):
        fail(d + ": not a directory")
    try:
        ts = io.read_timeseries(d)
    except FileNotFoundError:
        fail(os.path.join(d, "timeseries.csv") + ": not found (is this a tidesph output directory?)")
    except ValueError as e:
        fail(str(e))
    name = io.scene_name(d)
    written = []

    def out(file):
        path = os.path.join(d, file)
        written.append(path)
        return path

    files = io.snapshot_files(d)
    if files:
        drawn = [io.read_snapshot(f) for f in chosen(files, args.snapshots)]
        box = half_width(drawn)
        for s in drawn:
            draw_particles(s, name, box, out("particles_%04d.png" % s["number"]))
    draw_r80(ts, name, out("r80.png"))
    draw_energy(ts, name, out("energy.png"))
    draw_timestep(ts, name, out("timestep.png"))
    if np.any(ts["mass_bh"] != 0):
        draw_mass(ts, name, out("mass.png"))
    if args.animate:
        if not files:
            fail("--animate: no snapshots in " + d)
        every = [io.read_snapshot(f) for f in files]
        animate(every, name, half_width(every), out("animation.gif"))
    print("run/plot: wrote " + ", ".join(os.path.basename(p) for p in written) + " in " + d)


if __name__ == "__main__":
    main()

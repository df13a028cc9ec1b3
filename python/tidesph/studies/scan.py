"""The reproduction's verdicts over a grid of the parameters the thesis leaves open
(run/reproduce --scan).

Every experiment of docs/physics.md §8 at N = 400 is run with its scene's c_s0 (the virial
principle, docs/reproduction.md) times 0.7, 0.85, 1, 1.2 and 1.4, and the point-mass scenes
also with the Schwarzschild radius a at 0.24 and 0.36 (the scenes' 0.3 is the middle of that
row), each on seeds 1 to 3; the report's own verdict rules (reproduce.verdicts) judge every
grid point from the runs at that point (a claim that compares two experiments compares them at
the same point). Writes docs/reproduction/scan.csv and one verdict map per experiment,
docs/reproduction/scan-ID.png, which run/reproduce's report shows. The runs go two at a time on
one rank each, left unbound to cores so that each gets one (tidesph.run.side_by_side; the
direct sums at N = 400 give the same bits on any rank count), in output/reproduce-scan;
--reuse keeps those already complete.
"""
import argparse
import concurrent.futures
import csv
import os
import time

from tidesph import run as launch
from tidesph.studies import reproduce

FACTORS = (0.7, 0.85, 1.0, 1.2, 1.4)
RADII = (0.24, 0.3, 0.36)
SEEDS = (1, 2, 3)
POINT_MASS = [e[0] for e in reproduce.EXPERIMENTS if e[0].startswith(("tidal", "pw"))]
STATUS = {"yes": 2, "partly": 1, "no": 0, "stopped": -1}
CSV = os.path.join(reproduce.FIGURES, "scan.csv")


def run_directory(out_root, ident, tag, seed):
    return os.path.join(out_root, f"{ident}-{tag}-seed{seed}")


def run_one(binary, out_root, ident, end, seed, tag, sets, reuse):
    """One run of the grid: (its directory, whether it ended well, wall seconds, its message)."""
    directory = run_directory(out_root, ident, tag, seed)
    settings = [f"time.end={end:g}", f"particles.seed={seed}", "output.checkpoint_wall=0"] + sets
    command = launch.command(ident, settings, directory, ranks=1, tidesph=binary)
    # A run stopped by a numerical failure is a result of the grid: kept with --reuse.
    return (directory,) + launch.run_recorded(command, directory, reuse, stops=True, env=launch.side_by_side())


def main(argv=None):
    parser = argparse.ArgumentParser(prog="run/reproduce --scan", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--tidesph", help="the binary (default: the build's)")
    parser.add_argument("--reuse", action="store_true", help="keep runs already complete in output/reproduce-scan")
    parser.add_argument("--jobs", type=int, default=2, help="runs at a time, one rank each (default 2)")
    parser.add_argument("--quick", action="store_true",
                        help="every run to a twentieth of its time, into output/ only: for trying the pipeline")
    args = parser.parse_args(argv)
    binary = args.tidesph or launch.binary()
    out_root = os.path.join(reproduce.ROOT, "output", "reproduce-scan-quick" if args.quick else "reproduce-scan")
    figures = os.path.join(out_root, "figures") if args.quick else reproduce.FIGURES
    ends = {e[0]: e[2] * (0.05 if args.quick else 1.0) for e in reproduce.EXPERIMENTS}
    scenes = {i: launch.resolved_scene(i, binary) for i in ends}

    def point(i, parameter, value):
        """(tag, settings) of experiment i's run at one grid point: its scene's own run ("c1")
        where the point is the scene's value or the parameter does not apply to it (c_s0
        without gas, a without a point mass)."""
        if parameter == "c_s0" and value != 1.0 and scenes[i]["hydro"]["model"] == "sph":
            return f"c{value:g}", [f"hydro.sound_speed={value * scenes[i]['hydro']['sound_speed']:.6g}"]
        if parameter == "a" and i in POINT_MASS and value != scenes[i]["black_hole"]["schwarzschild_radius"]:
            return f"a{value:g}", [f"black_hole.schwarzschild_radius={value:g}"]
        return "c1", []

    # (parameter, value, seed) -> {ident: (tag, sets)}
    grid = {(parameter, value, seed): {i: point(i, parameter, value) for i in ends}
            for seed in SEEDS for parameter, values in (("c_s0", FACTORS), ("a", RADII)) for value in values}
    tasks = sorted({(i, seed, tag, tuple(sets)) for (_, _, seed), runs in grid.items() for i, (tag, sets) in runs.items()})
    # The scan's wall time is recorded only where it made every run (not a redraw's).
    made_all = not args.reuse or not any(launch.recorded(run_directory(out_root, i, tag, seed), stops=True)
                                         for i, seed, tag, _ in tasks)
    started = time.time()
    results = {}
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        futures = {pool.submit(run_one, binary, out_root, i, ends[i], seed, tag, list(sets), args.reuse): (i, seed, tag)
                   for i, seed, tag, sets in tasks}
        for k, future in enumerate(concurrent.futures.as_completed(futures), 1):
            results[futures[future]] = future.result()
            i, seed, tag = futures[future]
            print(f"run/reproduce --scan: {k}/{len(tasks)} {i} {tag} seed {seed}: "
                  f"{'ok' if results[futures[future]][1] else 'STOPPED: ' + results[futures[future]][3]}", flush=True)
    wall = time.time() - started

    rows = []
    for (parameter, value, seed), runs in sorted(grid.items()):
        measured, stopped = {}, set()
        for i, (tag, _) in runs.items():
            directory, ok, _, _ = results[(i, seed, tag)]
            if not ok:
                stopped.add(i)
            measured[i], _ = reproduce.measure(i, directory)
        spread = {i: {seed: measured[i]} for i in reproduce.COLLISIONS}
        verdict = reproduce.verdicts(measured, spread)
        for i in ends:
            rows.append({"parameter": parameter, "value": value, "seed": seed, "experiment": i,
                         "verdict": "stopped" if i in stopped else verdict[i][1]})
    os.makedirs(figures, exist_ok=True)
    with open(os.path.join(figures, "scan.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=["parameter", "value", "seed", "experiment", "verdict"])
        w.writeheader()
        w.writerows(rows)
    draw(rows, figures)
    runs_wall = sum(r[2] for r in results.values())
    print(f"run/reproduce --scan: {len(tasks)} runs, {wall:.0f} s wall ({runs_wall:.0f} s of runs, {args.jobs} at a time); "
          f"scan.csv and the verdict maps in {figures}")
    if made_all:
        with open(os.path.join(figures, "scan-wall.txt"), "w") as f:
            f.write(f"{len(tasks)} runs, {wall:.0f} s wall, {args.jobs} at a time on one rank each\n")


def read_rows(path=CSV):
    with open(path, newline="") as f:
        return [dict(r, value=float(r["value"]), seed=int(r["seed"])) for r in csv.DictReader(f)]


def draw(rows, figures):
    """One verdict map per experiment: c_s0 / the scene's (and a, for the point-mass scenes)
    against the seed, each cell coloured by its verdict."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap
    colours = ListedColormap(["#bbbbbb", "#d62728", "#ff9f1c", "#2ca02c"])  # stopped, no, partly, yes
    for ident, _, _, _, claim in reproduce.EXPERIMENTS:
        panels = [("c_s0", FACTORS, "c_s0 / the scene's (virial)")]
        if ident in POINT_MASS:
            panels.append(("a", RADII, "Schwarzschild radius a [R0]"))
        fig, axes = plt.subplots(1, len(panels), figsize=(3.6 * len(panels) + 0.4, 2.6), squeeze=False)
        for ax, (parameter, values, label) in zip(axes[0], panels):
            cells = [[STATUS[next(r["verdict"] for r in rows if r["experiment"] == ident and r["parameter"] == parameter
                                  and abs(r["value"] - v) < 1e-9 and r["seed"] == s)] for v in values] for s in SEEDS]
            ax.imshow(cells, cmap=colours, vmin=-1.5, vmax=2.5, aspect="auto", origin="lower")
            for y, s in enumerate(SEEDS):
                for x, v in enumerate(values):
                    word = {2: "yes", 1: "partly", 0: "no", -1: "stop"}[cells[y][x]]
                    ax.text(x, y, word, ha="center", va="center", fontsize=8)
            ax.set_xticks(range(len(values)), [f"{v:g}" for v in values])
            ax.set_yticks(range(len(SEEDS)), [f"seed {s}" for s in SEEDS])
            ax.set_xlabel(label, fontsize=8)
            ax.grid(False)
        fig.suptitle(f"{ident}: {claim}", fontsize=8)
        fig.tight_layout()
        fig.savefig(os.path.join(figures, f"scan-{ident}.png"), dpi=90)
        plt.close(fig)


if __name__ == "__main__":
    main()

"""run/bench scaling: cost of one force evaluation against N, ranks and threads, from tidesph_force_bench.

An evaluation's cost is the mean over the four of an RK4 step (the first also computes the step
bounds and potentials); the first alone is reported beside it.

Runs the benchmark binary for N = 10^3 .. 10^6 as 1 rank x 1 thread, 2 ranks x 1 thread and
1 rank x 2 threads (OMP_NUM_THREADS; tidal-v3's physics, tree gravity at opening angle 0.5),
writes scaling.csv, and prints the table with the exponent of a least-squares fit t = c N^alpha
over the 1 x 1 points (N log N over 10^3..10^6 gives 1.10), each layout's speed-up over 1 x 1,
the bytes each rank sends and receives per evaluation and the peak memory per particle.
Usage: python3 -m tidesph.studies.scaling OUT_DIR [N ...] [--bench BINARY]
"""
import argparse
import csv
import math
import os
import re
import sys

from tidesph import run as launch

LINE = re.compile(
    r"N (?P<n>\d+) ranks (?P<ranks>\d+) threads (?P<threads>\d+) gravity \S+ angle \S+: "
    r"(?P<s>[0-9.e+-]+) s/evaluation "
    r"\(median (?P<median>[0-9.e+-]+)\), (?P<us>[0-9.e+-]+) us/particle/evaluation per core, "
    r"(?P<inter>\d+) interactions/particle, sent (?P<sent>[0-9.e+-]+) B received "
    r"(?P<received>[0-9.e+-]+) B per rank per evaluation, peak (?P<peak>\d+) B/particle; "
    r"first evaluation of a step (?P<first>[0-9.e+-]+) s")


LAYOUTS = [(1, 1), (2, 1), (1, 2)]  # (ranks, threads)


def run(binary, n, ranks, threads, repeats):
    cmd = launch.mpirun(ranks, threads=threads) + [binary, str(n), str(repeats)]
    done = launch.run_command(cmd, env=dict(os.environ, OMP_NUM_THREADS=str(threads)))
    m = LINE.search(done.stdout)
    if not done.ok or not m:
        sys.exit(f"run/bench scaling: unexpected output from {' '.join(cmd)}:\n{done.stdout}{done.stderr}")
    return {k: float(v) for k, v in m.groupdict().items()}


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python3 -m tidesph.studies.scaling", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("out_dir")
    parser.add_argument("sizes", nargs="*", type=lambda a: int(float(a)), help="N (default 1e3 1e4 1e5 1e6)")
    parser.add_argument("--bench", help="the force benchmark binary (default: the build's tidesph_force_bench)")
    args = parser.parse_args(argv)
    binary, out_dir = args.bench or launch.binary("tidesph_force_bench"), args.out_dir
    sizes = args.sizes or [1000, 10000, 100000, 1000000]
    os.makedirs(out_dir, exist_ok=True)
    rows = []
    for n in sizes:
        repeats = 5 if n <= 100000 else 2
        for ranks, threads in LAYOUTS:
            rows.append(run(binary, n, ranks, threads, repeats))
            r = rows[-1]
            print(f"N {n:>8} {ranks} rank(s) x {threads} thread(s): {r['s']:.4g} s/evaluation, "
                  f"{r['us']:.2f} us/particle per core, {r['inter']:.0f} interactions/particle, "
                  f"received {r['received']:.3g} B, peak {r['peak']:.0f} B/particle", flush=True)
    with open(os.path.join(out_dir, "scaling.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    one = [r for r in rows if r["ranks"] == 1 and r["threads"] == 1]
    fit = None
    if len(one) >= 2:
        xs = [math.log(r["n"]) for r in one]
        ys = [math.log(r["s"]) for r in one]
        mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
        alpha = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)
        nlogn = [math.log(r["n"] * math.log(r["n"])) for r in one]
        mz = sum(nlogn) / len(nlogn)
        ref = sum((x - mx) * (z - mz) for x, z in zip(xs, nlogn)) / sum((x - mx) ** 2 for x in xs)
        fit = (alpha, ref)
    print("\n| N | ranks x threads | s/evaluation | us/particle/evaluation per core | first of a step, s "
          "| interactions/particle | speed-up over 1 x 1 | bytes received per rank | peak B/particle |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        speed = ""
        if r["ranks"] * r["threads"] > 1:
            base = next(o for o in one if o["n"] == r["n"])
            speed = f"{base['s'] / r['s']:.2f}"
        print(f"| {r['n']:.0f} | {r['ranks']:.0f} x {r['threads']:.0f} | {r['s']:.4g} | {r['us']:.2f} | "
              f"{r['first']:.4g} | {r['inter']:.0f} | {speed} | {r['received']:.3g} | {r['peak']:.0f} |")
    if fit:
        print(f"\nfit t ~ N^alpha over 1 x 1: alpha = {fit[0]:.3f} (N log N over the same N: {fit[1]:.3f})")


if __name__ == "__main__":
    main()

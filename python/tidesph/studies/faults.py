"""run/bench faults: a run killed with SIGKILL at random moments and restarted, ending as the run
never killed does.

A small run on 2 ranks (collision-sph, 2000 particles to t = 1: 37 steps, a checkpoint every
0.05 t_ff, about 2 s) is run
once uninterrupted, then again with every rank killed by SIGKILL (as a lost node, the OOM
killer or a job over its limit kill it: no signal handler runs) at K random moments, each time
restarted with --restart DIR. KILLS_IN_WRITE of the kills land inside a checkpoint write: that
segment runs with TIDESPH_FAULT_CHECKPOINT_PAUSE, which holds each write with its temporary file
written but not renamed, and the kill is sent once the temporary file is there. Every other
kill is at a moment drawn uniformly from the run's wall time once its first checkpoint exists.

Checked after each kill: --restart DIR takes the newest checkpoint without skipping a damaged
one; at each end the killed run reaches (the last, and any a segment reached before its kill
came, after which the killed run starts anew): the last snapshot equals the uninterrupted run's
bit for bit (h5diff, /Code aside), and so does timeseries.csv. Printed: each kill's moment, whether it was inside a write,
the step restarted from and the steps lost (those since that checkpoint), and the verdict.
Usage: python3 -m tidesph.studies.faults OUT_DIR [--kills K] [--in-write M] [--seed S] [--tidesph BINARY]
Exit status: 0 when every check holds, 1 otherwise, 2 on bad arguments.
"""
import argparse
import glob
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import time

from tidesph import io
from tidesph import run as launch

SCENE = "collision-sph"
SETTINGS = ["bodies.0.count=1000", "bodies.1.count=1000", "time.end=1", "output.snapshot_every=0.25",
            "output.checkpoint_every=0.05", "output.checkpoint_keep=2"]


def newest_checkpoint_step(directory):
    try:
        names = os.listdir(directory)
    except FileNotFoundError:  # not made yet
        return None
    steps = [int(m.group(1)) for f in names if (m := re.fullmatch(r"checkpoint_(\d{10})\.h5", f))]
    return max(steps) if steps else None


def last_step(directory):
    """The step of the last row of timeseries.csv (-1 without rows, or while a row is half
    written)."""
    try:
        return int(io.read_timeseries(directory)["step"][-1])
    except (OSError, ValueError, TypeError):
        return -1


def descendants(pid):
    """Every process below pid (from /proc: the ranks, whatever process group they took)."""
    children = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as f:
                    ppid = int(f.read().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                continue
            children.setdefault(ppid, []).append(int(entry))
    out, todo = [], [pid]
    while todo:
        for child in children.get(todo.pop(), []):
            out.append(child)
            todo.append(child)
    return out


def written_since(path, moment):
    """Whether the file at path was written after `moment` (time.time())."""
    try:
        return os.stat(path).st_mtime > moment
    except FileNotFoundError:
        return False


def kill_all(process):
    """SIGKILL to every rank and to mpirun at once (no handler runs), then reaped."""
    for pid in descendants(process.pid) + [process.pid]:
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    process.wait()


def compare_end(full, killed):
    """What differs between the killed run's end and the uninterrupted one's (empty: nothing)."""
    last = lambda d: io.snapshot_files(d)[-1]
    problems = []
    same = subprocess.run(["h5diff", "--exclude-path", "/Code", last(full), last(killed)],
                          capture_output=True, text=True)
    if same.returncode != 0:
        problems.append(f"{last(killed)} differs from {last(full)}: {same.stdout[:300]}")
    with open(os.path.join(full, "timeseries.csv"), "rb") as a, \
            open(os.path.join(killed, "timeseries.csv"), "rb") as b:
        if a.read() != b.read():
            problems.append("timeseries.csv differs from the uninterrupted run's")
    return problems


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python3 -m tidesph.studies.faults", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("out")
    parser.add_argument("--tidesph", help="the binary (default: the build's)")
    parser.add_argument("--kills", type=int, default=20)
    parser.add_argument("--in-write", type=int, default=3)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args(argv)
    if args.kills < 1 or not 0 <= args.in_write <= args.kills:
        parser.error("--kills must be at least 1 and --in-write between 0 and --kills")
    rng = random.Random(args.seed)
    shutil.rmtree(args.out, ignore_errors=True)
    os.makedirs(args.out)
    full, killed = os.path.join(args.out, "full"), os.path.join(args.out, "killed")
    env = dict(os.environ)

    done = launch.run_scene(SCENE, full, SETTINGS, ranks=2, tidesph=args.tidesph, env=env)
    wall = done.wall
    if not done.ok:
        sys.exit("faults: the uninterrupted run failed: " + done.stderr.strip())
    stepping = float(re.search(r"wall ([0-9.]+) s", done.stdout).group(1))
    print(f"uninterrupted run: {wall:.1f} s ({stepping:.1f} s stepping), {last_step(full)} steps")

    in_write = set(rng.sample(range(args.kills), args.in_write))
    failures = []
    print(f"{'kill':>4} {'at s':>6} {'in write':>8} {'restart step':>12} {'steps lost':>10}")
    kills = 0
    restarting = False
    while True:
        cmd = launch.command(restart=killed, ranks=2, tidesph=args.tidesph) if restarting else \
            launch.command(SCENE, SETTINGS, killed, ranks=2, tidesph=args.tidesph)
        if kills == args.kills:  # the last segment runs to the end
            done = launch.run_command(cmd, env)
            if not done.ok:
                failures.append("the last restart failed: " + done.stderr.strip())
            if "skipping" in done.stderr:
                failures.append("the last restart skipped a damaged checkpoint: " + done.stderr)
            break
        inside = kills in in_write
        segment_env = dict(env, TIDESPH_FAULT_CHECKPOINT_PAUSE="0.5") if inside else env
        segment_start, started_at = time.monotonic(), time.time()
        process = launch.start(cmd, segment_env)
        # Every kill comes once a checkpoint exists, so that a restart has one to take.
        while newest_checkpoint_step(killed) is None and process.poll() is None:
            time.sleep(0.005)
        before = newest_checkpoint_step(killed)
        if inside:
            # after 0 to 2 more checkpoints, a moment inside the next one's held write (its
            # temporary file, written by this segment, there)
            for _ in range(rng.randint(0, 2)):
                seen = newest_checkpoint_step(killed)
                while newest_checkpoint_step(killed) == seen and process.poll() is None:
                    time.sleep(0.002)
            writing = lambda: any(written_since(f, started_at) for f in
                                  glob.glob(os.path.join(killed, "checkpoint_*.h5.tmp")))
            while not writing() and process.poll() is None:
                time.sleep(0.002)
            time.sleep(rng.uniform(0.0, 0.4))
            inside = writing()
        else:  # once the segment steps, uniform over what is left of the run's stepping time
            while (not written_since(os.path.join(killed, "timeseries.csv"), started_at)
                   and process.poll() is None):
                time.sleep(0.002)
            left = 1.0 - (before or 0) / max(last_step(full), 1)
            time.sleep(rng.uniform(0.0, max(left, 0.05) * stepping))
        if process.poll() is not None:  # the run ended before the moment came
            if process.returncode != 0:
                failures.append(f"segment {kills}: exit {process.returncode}: "
                                + process.stderr.read().strip())
                break
            # the kills so far are checked at this end, then the killed run starts anew
            ended = compare_end(full, killed)
            failures += ended
            print("     (the run reached its end before the kill came: "
                  f"{'bit-identical' if not ended else 'DIFFERS'}; it starts anew)")
            shutil.rmtree(killed)
            restarting = False
            continue
        moment = time.monotonic() - segment_start
        kill_all(process)
        if "skipping" in process.stderr.read():
            failures.append(f"kill {kills}: the restart before it skipped a damaged checkpoint")
        reached = last_step(killed)
        step = newest_checkpoint_step(killed)
        kills += 1
        restarting = True
        if step is None:
            failures.append(f"kill {kills}: no checkpoint left in {killed} (one was there: {before})")
            break
        print(f"{kills:>4} {moment:>6.2f} {'yes' if inside else 'no':>8} {step:>12} "
              f"{max(reached - step, 0):>10}", flush=True)

    # The killed run's end against the uninterrupted one's.
    if not failures:
        failures += compare_end(full, killed)
    print(f"faults: {kills} kills ({sum(1 for k in in_write if k < kills)} drawn inside a checkpoint "
          f"write), {len(failures)} failures")
    for f in failures:
        print("FAIL: " + f)
    return 1 if failures else 0


if __name__ == "__main__":
    raise SystemExit(main())

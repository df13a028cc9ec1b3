"""Launching tidesph: the one place that builds a command line and runs a scene.

    >>> import tidesph.run
    >>> r = tidesph.run.run_scene("collision-sph", "output/try", ["time.end=1"], ranks=2)
    >>> r.returncode, r.wall, r.done

Where things are found:
- the repository: TIDESPH_ROOT, else the folder above this package's python/ folder;
- the binaries: TIDESPH_BUILD (run/setup.sh's build folder), else ROOT/build;
- the MPI launcher: the words of TIDESPH_MPIRUN (default "mpirun"); `ranks` adds -np R, with
  --oversubscribe where the machine has fewer cores than ranks;
- a scene: a path to a YAML file, or the name of one in run/scenes.
"""
import os
import shlex
import signal
import subprocess
import time


def repository():
    """The tidesph checkout: TIDESPH_ROOT, or the folder that holds python/tidesph. An installed
    copy of the package (pip install ./python) lies outside any checkout: it needs TIDESPH_ROOT
    to find the scenes, the stars and the build."""
    if os.environ.get("TIDESPH_ROOT"):
        root = os.environ["TIDESPH_ROOT"]
        if not os.path.isdir(os.path.join(root, "run", "scenes")):
            raise FileNotFoundError(f"TIDESPH_ROOT={root}: not a tidesph checkout (no run/scenes)")
        return root
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    if not os.path.isdir(os.path.join(root, "run", "scenes")):
        raise FileNotFoundError("this tidesph package is installed outside a checkout: set TIDESPH_ROOT "
                                "to the checkout whose scenes and build it should use")
    return root


def scene_path(scene):
    """A scene file: `scene` itself where it is a file, else run/scenes/SCENE.yaml."""
    if os.path.isfile(scene):
        return scene
    path = os.path.join(repository(), "run", "scenes", scene + ".yaml")
    if not os.path.isfile(path):
        raise FileNotFoundError(f"{scene}: neither a file nor a scene of run/scenes")
    return path


def resolved_scene(scene, tidesph=None):
    """A scene as tidesph resolves it (`tidesph --print-scene`: every key, defaults filled in),
    as a dictionary (needs python3-yaml)."""
    import yaml

    done = run_command([tidesph or binary(), scene_path(scene), "--print-scene"])
    if not done.ok:
        raise ValueError(f"{scene}: {done.message()}")
    return yaml.safe_load(done.stdout)


def binary(name="tidesph"):
    """A built program (tidesph, tidesph_force_bench, ...) in TIDESPH_BUILD or ROOT/build."""
    folder = os.environ.get("TIDESPH_BUILD") or os.path.join(repository(), "build")
    path = os.path.join(folder, name)
    if not os.access(path, os.X_OK):
        raise FileNotFoundError(f"{path}: not built (run/sim or run/tests builds it)")
    return path


def built(name="tidesph"):
    """binary(name), or None where it is not built (what tests that run it skip on)."""
    try:
        return binary(name)
    except FileNotFoundError:
        return None


def mpirun(ranks=None, launcher=None, threads=1):
    """The launcher's words (`launcher`, else TIDESPH_MPIRUN, else "mpirun"), with -np `ranks`
    when given. With threads > 1, each rank gets that many cores (Open MPI binds a rank to one
    core by default, where its threads would share it) and OMP_NUM_THREADS is passed on (set it
    in the environment the command runs with)."""
    words = shlex.split(launcher if launcher is not None else os.environ.get("TIDESPH_MPIRUN", "mpirun"))
    if ranks is None:
        return words
    if (os.cpu_count() or 1) < ranks * threads and "--oversubscribe" not in words:
        words.append("--oversubscribe")
    if threads > 1:
        words += ["--map-by", f"slot:PE={threads}", "-x", "OMP_NUM_THREADS"]
    return words + ["-np", str(ranks)]


def command(scene=None, sets=(), out_dir=None, ranks=None, launcher=None, tidesph=None, restart=None,
            quiet=True):
    """tidesph's command line: the launcher, the binary, --restart DIR, the scene, -q, and one
    --set per setting (output.dir=OUT_DIR last, so that it wins)."""
    cmd = mpirun(ranks, launcher) + [tidesph or binary()]
    if restart:
        cmd += ["--restart", restart]
    if scene:
        cmd.append(scene_path(scene))
    if quiet:
        cmd.append("-q")
    settings = list(sets) + ([f"output.dir={out_dir}"] if out_dir else [])
    for s in settings:
        cmd += ["--set", s]
    return cmd


class Result:
    """How a run ended: returncode (None where it was killed at its time limit), stdout,
    stderr, wall (seconds), the command, and `done`: the program's closing line
    ("tidesph: done ...") or None."""

    def __init__(self, cmd, returncode, stdout, stderr, wall):
        self.command, self.returncode, self.stdout, self.stderr, self.wall = cmd, returncode, stdout, stderr, wall
        self.done = next((line for line in stdout.splitlines() if line.startswith("tidesph: done")), None)

    @property
    def ok(self):
        return self.returncode == 0

    def tidesph_lines(self):
        """What tidesph itself wrote to stderr (its lines begin "tidesph"), without what the
        launcher added (Open MPI's banner when a rank exits with an error)."""
        return [line for line in self.stderr.splitlines() if line.startswith("tidesph")]

    def message(self):
        """tidesph's last line on stderr (its one-line error), else stderr's last line, or ''."""
        lines = self.tidesph_lines() or self.stderr.strip().splitlines()
        return lines[-1] if lines else ""


def environment(env=None):
    """`env` (default: this process's), with Open MPI's consent to run as root where this is
    root (as run/setup.sh gives it: containers and CI machines run as root)."""
    env = dict(os.environ if env is None else env)
    if os.geteuid() == 0:
        env.setdefault("OMPI_ALLOW_RUN_AS_ROOT", "1")
        env.setdefault("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
    return env


def side_by_side(env=None):
    """`env` (default: this process's) for runs started side by side on one machine: Open MPI
    binds the first rank of every mpirun to the first core, so two one-rank runs would share one
    core while the other idles. Unbound, the kernel spreads them (other launchers ignore it)."""
    return dict(os.environ if env is None else env, OMPI_MCA_hwloc_base_binding_policy="none")


def start(cmd, env=None, stdout=subprocess.DEVNULL):
    """The command started in a process group of its own (so that every rank can be signalled
    with mpirun), stderr piped."""
    env = environment(env)
    return subprocess.Popen(cmd, stdout=stdout, stderr=subprocess.PIPE, text=True, start_new_session=True,
                            env=env)


def run_command(cmd, env=None, timeout=None):
    """Run a command to its end (or kill its whole process group after `timeout` seconds) and
    return its Result."""
    began = time.monotonic()
    process = start(cmd, env, stdout=subprocess.PIPE)
    try:
        stdout, stderr = process.communicate(timeout=timeout)
        code = process.returncode
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        stdout, stderr = process.communicate()
        code = None
    return Result(cmd, code, stdout, stderr, time.monotonic() - began)


RECORD = "run-record.txt"  # in a run's directory: how it ended, its wall seconds, its message


def recorded(directory, stops=False):
    """A run's record in `directory` as (ok, wall seconds, message), or None where there is none
    (with stops=False also where the run did not end well: it is to be made again)."""
    path = os.path.join(directory, RECORD)
    if not os.path.exists(path):
        return None
    ok, wall, message = open(path).read().split("\t", 2)
    return (ok == "ok", float(wall), message) if ok == "ok" or stops else None


def run_recorded(cmd, directory, reuse=False, stops=False, env=None):
    """Run a command whose output is `directory`, and record how it ended there (RECORD); with
    `reuse`, a run already recorded (see `recorded`) is not made again. (ok, wall, message)."""
    if reuse and (done := recorded(directory, stops)) is not None:
        return done
    done = run_command(cmd, env)
    os.makedirs(directory, exist_ok=True)
    with open(os.path.join(directory, RECORD), "w") as f:
        f.write("%s\t%.1f\t%s" % ("ok" if done.ok else "stopped", done.wall, done.message()))
    return done.ok, done.wall, done.message()


def run_scene(scene, out_dir=None, sets=(), ranks=None, launcher=None, tidesph=None, restart=None, env=None,
              timeout=None, quiet=True):
    """Run a scene (or go on from a checkpoint with restart=DIR or FILE) and return its
    Result."""
    cmd = command(scene, sets, out_dir, ranks, launcher, tidesph, restart, quiet)
    return run_command(cmd, env, timeout)

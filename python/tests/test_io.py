"""tidesph.io and tidesph.run on real runs of the built binary (skipped where it is not built).

Each check compares what the package reads with the same figure got another way: the HDF5
datasets read directly, the C++ time series' own columns, the checkpoint's header against the
time series, the units against the scene."""
import math
import os
import re

import h5py
import numpy as np
import pytest

import tidesph
from tidesph import analysis, io
from tidesph import run as launch


pytestmark = pytest.mark.skipif(launch.built() is None, reason="tidesph is not built (run/tests builds it)")


@pytest.fixture(scope="module")
def tidal_run(tmp_path_factory):
    """tidal-v3 with 200 particles to t = 0.1 on 1 rank: snapshots at 0, 0.05, 0.1, checkpoints."""
    out = str(tmp_path_factory.mktemp("tidal") / "run")
    done = launch.run_scene("tidal-v3", out, ["bodies.0.count=200", "time.end=0.1", "output.snapshot_every=0.05",
                                              "output.checkpoint_every=0.05"], ranks=1)
    assert done.ok, done.stderr
    return out


def test_the_snapshot_reader_reads_every_dataset_the_code_writes(tidal_run):
    # GAS_FIELDS names each PartType0 dataset, and each reads back unchanged: a field the C++
    # adds or renames fails here until the package names it.
    files = io.snapshot_files(tidal_run)
    assert len(files) == 3
    for path in files:
        s = io.read_snapshot(path)
        with h5py.File(path, "r") as f:
            gas = f["PartType0"]
            assert sorted(gas.keys()) == sorted(io.GAS_FIELDS.values())
            for key, name in io.GAS_FIELDS.items():
                assert np.array_equal(s[key], gas[name][:]), name
            assert s.time == float(f["Header"].attrs["Time"])
            assert s.hole_mass == float(f["PartType5/Masses"][0]) and s.hole_radius > 0
        assert s.number == int(re.search(r"snapshot_(\d+)", path).group(1))


def test_the_time_series_agrees_with_the_snapshots(tidal_run):
    ts = io.read_timeseries(tidal_run)
    with open(os.path.join(tidal_run, "timeseries.csv")) as f:
        assert list(ts) == f.readline().strip().split(",")  # every column, by the file's own names
    assert all(isinstance(v, str) for v in ts["dt_limiter"])
    for path in io.snapshot_files(tidal_run):
        s = io.read_snapshot(path)
        row = int(np.flatnonzero(ts["step"] == s.header["Step"])[0])
        assert ts["time"][row] == s.time
        assert math.isclose(ts["mass_gas"][row], s.m.sum(), rel_tol=1e-12)
        # r80 computed here from the positions, by tidesph.analysis, against the C++'s bisection
        # over bit patterns: a centre or a count off by one particle moves it by ~1e-2.
        assert math.isclose(ts["r80"][row], analysis.r80(s.x, s.m), rel_tol=1e-12)


def test_a_checkpoint_header_names_its_state(tidal_run):
    ts = io.read_timeseries(tidal_run)
    paths = sorted(p for p in os.listdir(tidal_run) if re.fullmatch(r"checkpoint_\d{10}\.h5", p))
    assert paths
    c = io.Checkpoint(os.path.join(tidal_run, paths[-1]))
    row = int(np.flatnonzero(ts["step"] == c.step)[0])
    assert c.time == ts["time"][row]
    assert c.count == int(ts["n_gas"][row])
    assert c.format_version >= 5 and c.attrs["Format"].startswith("tidesph")
    assert "name: tidal-v3" in c.scene


def test_units_are_none_in_dimensionless_runs_and_grams_in_physical_ones(tidal_run, tmp_path):
    assert io.read_snapshot(io.snapshot_files(tidal_run)[0]).units is None
    out = str(tmp_path / "tde")
    done = launch.run_scene("tde", out, ["time.end=1e-3"], ranks=1)
    assert done.ok, done.stderr
    s = io.read_snapshot(io.snapshot_files(out)[0])
    # The tde scene's star is the Sun: 1 code mass of 1.989e33 g (its particles' masses sum to 1
    # to round-off), 1 code length of R_sun = 6.957e10 cm; with G = 1 the velocity unit is
    # sqrt(G_cgs M / L).
    assert abs(s.m.sum() * s.units["UnitMass_in_g"] / 1.989e33 - 1) < 1e-12
    assert s.units["UnitLength_in_cm"] == 6.957e10
    assert abs(s.units["UnitVelocity_in_cm_per_s"] / math.sqrt(6.6743e-8 * 1.989e33 / 6.957e10) - 1) < 1e-12


def test_bad_input_comes_back_as_one_line_and_exit_2(tmp_path, monkeypatch):
    monkeypatch.setenv("TIDESPH_MPIRUN", "mpirun -q")  # without mpirun's own banner about the exit
    done = launch.run_scene("collision-sph", str(tmp_path / "bad"), ["kernel.q_max=-1"], ranks=1)
    assert done.returncode == 2
    assert "kernel.q_max" in done.message() and len(done.stderr.strip().splitlines()) == 1


def test_the_command_line(monkeypatch):
    monkeypatch.setenv("TIDESPH_MPIRUN", "mpirun -q")
    cmd = launch.command("collision-sph", ["time.end=1"], "out", ranks=2, tidesph="/bin/tidesph")
    assert cmd[:2] == ["mpirun", "-q"] and cmd[-5:] == ["-q", "--set", "time.end=1", "--set", "output.dir=out"]
    assert cmd[cmd.index("-np") + 1] == "2" and cmd[cmd.index("/bin/tidesph") + 1].endswith("collision-sph.yaml")
    assert launch.command(restart="out", tidesph="/bin/tidesph")[-3:] == ["--restart", "out", "-q"]


def test_the_package_version_is_the_projects():
    with open(os.path.join(launch.repository(), "CMakeLists.txt")) as f:
        version = re.search(r"project\(tidesph VERSION (\S+)", f.read()).group(1)
    assert tidesph.__version__ == version


def test_the_seed_scenes_carry_their_virial_sound_speed():
    # Each scene of the thesis with gas has hydro.sound_speed = the virial c_s0 of its first
    # star (tidesph.analysis.virial_sound_speed), to the 4 decimals the scene gives: a scene
    # edited by hand, or a formula changed without the scenes, fails here.
    from tidesph.studies.reproduce import EXPERIMENTS

    for ident, *_ in EXPERIMENTS:
        scene = launch.resolved_scene(ident)
        if scene["hydro"]["model"] != "sph":
            continue
        body = scene["bodies"][0]
        gamma = scene["hydro"]["gamma"]
        gamma = float(gamma) if not isinstance(gamma, str) else float(gamma.split("/")[0]) / float(gamma.split("/")[1])
        mass = body["count"] * scene["particles"]["mass"]
        want = analysis.virial_sound_speed(gamma, scene["units"]["G"], mass, body["radius"])
        assert abs(scene["hydro"]["sound_speed"] - want) < 5e-5, ident

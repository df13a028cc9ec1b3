"""The thesis's debris rings (docs/reproduction.md: tidal-v3, tidal-v6, pw-v6) from the shipped
scenes on seed 1, judged by the measure the report's rules use (tidesph.analysis.kepler_ring).
The direct sums at N = 400 give the same bits on one rank as on two, so these are the report's
runs. Skipped where tidesph is not built."""
import concurrent.futures

import numpy as np
import pytest

from tidesph import analysis, io
from tidesph import run as launch


pytestmark = pytest.mark.skipif(launch.built() is None, reason="tidesph is not built (run/tests builds it)")


@pytest.fixture(scope="module")
def rings(tmp_path_factory):
    """Each scene's last snapshot and its kepler_ring, the bound debris its particles of negative
    specific energy, as the report counts them. Two runs at a time, one rank each."""
    root = tmp_path_factory.mktemp("rings")

    def one(scene):
        out = str(root / scene)
        done = launch.run_scene(scene, out, ["output.snapshot_every=0", "output.checkpoint_wall=0"], ranks=1,
                                env=launch.side_by_side())
        assert done.ok, done.stderr
        snap = io.read_snapshot(io.snapshot_files(out)[-1])
        bound = analysis.specific_energy(snap) < 0
        ring = analysis.kepler_ring(snap["x"] - snap["hole_x"], snap["v"] - snap["hole_v"], bound,
                                    snap["G"] * snap["hole_mass"])
        return scene, dict(ring, time=snap["time"])

    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        return dict(pool.map(one, ["pw-v6", "tidal-v3", "tidal-v6"]))


def test_tidal_v3_debris_closes_into_an_elliptical_ring(rings):
    # At t = 25 the bound debris fills its mean orbit (seeds 1-3: 0.94, 0.92, 0.94 of its mean
    # anomaly; the star itself at t = 0 fills 0.17, a stream of it a fraction) on orbits of e ~0.9.
    # The ring's own shape, read from its centroid alone, must give the same e as the particles'
    # velocities do: a Kepler ellipse filled evenly in time does (to ~0.01 here), a stream still
    # bunched along part of the orbit does not (its centroid sits where it is bunched).
    r = rings["tidal-v3"]
    assert r["time"] == 25
    assert r["coverage"] > 0.8
    assert r["offset"] > r["floor"]
    assert abs(r["eccentricity"] - r["orbit_eccentricity"]) < 0.05
    assert 0.8 < r["orbit_eccentricity"] < 0.97


def test_the_newtonian_ring_at_vy_6_is_elliptical_and_the_paczynski_wiita_one_circular(rings):
    # The star's centre at vy = 6 is on a Newtonian orbit of e = 0.167 (docs/physics.md §7). Its
    # debris ring reads e 0.19, 0.20, 0.22 over seeds 1-3 (the debris spread about the star's own
    # orbit): 0.167 within 0.08 (seed 3 inside it by 0.027), where a circle of its particles reads
    # under 0.07 (offset floor ~0.10). The Paczynski-Wiita orbit precesses, and the ring it
    # leaves is circular: its offset (seeds 1-3: 0.04, 0.07, 0.08) under that floor (~0.11),
    # where a Newtonian one reads three times the floor.
    newton, pw = rings["tidal-v6"], rings["pw-v6"]
    assert newton["time"] == 25 and pw["time"] == 45
    assert newton["offset"] > newton["floor"]
    assert abs(newton["eccentricity"] - 0.167) < 0.08
    assert pw["offset"] <= pw["floor"]
    assert newton["coverage"] > 0.8 and pw["coverage"] > 0.8

#!/usr/bin/env bash
# A snapshot read with h5py as a GADGET-format HDF5 file is read (Header counts, MassTable,
# PartTypeN groups, unit attributes), cross-checked against the time series, and its XDMF file
# resolved against the HDF5 file. Usage: gadget_reader.sh TIDESPH "MPIRUN -n P" SCENES PYTHON
set -eu
tidesph=$1
read -r -a mpirun <<<"$2"
scenes=$3
python=$4
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# pw-v3 with 100 particles, scaled to the Sun: the star (radius 1, mass 4 pi / 3 in code
# units) becomes R_sun and M_sun.
"${mpirun[@]}" "$tidesph" "$scenes/pw-v3.yaml" -q --set bodies.0.count=100 time.end=0.9 \
  output.snapshot_every=0.2 output.dir="$work/run" units.length_in_cm=6.957e10 \
  units.mass_in_g=4.7483e32 >/dev/null
"$python" - "$work/run" <<'PY'
import csv, glob, math, os, sys
import xml.etree.ElementTree as ET
import h5py, numpy as np

run = sys.argv[1]
rows = {int(r["step"]): r for r in csv.DictReader(open(os.path.join(run, "timeseries.csv")))}
files = sorted(glob.glob(os.path.join(run, "snapshot_*.h5")))
assert len(files) == 6, files  # t = 0, 0.2, 0.4, 0.6, 0.8 and the end at 0.9
G_cgs = 6.67430e-8
times = []
for path in files:
    f = h5py.File(path, "r")
    hd = f["Header"].attrs
    n = [int(lo) + (int(hi) << 32) for lo, hi in zip(hd["NumPart_Total"], hd["NumPart_Total_HighWord"])]
    assert list(hd["NumPart_ThisFile"]) == n and hd["NumFilesPerSnapshot"] == 1, path
    assert hd["Redshift"] == 0 and hd["BoxSize"] == 0 and hd["Flag_DoublePrecision"] == 1
    gas = f["PartType0"]
    assert gas["Coordinates"].shape == (n[0], 3) and gas["Coordinates"].dtype == np.float64
    assert gas["ParticleIDs"].shape == (n[0],) and len(np.unique(gas["ParticleIDs"][:])) == n[0]
    for name in ("Velocities", "Masses", "Density", "SmoothingLength", "InternalEnergy", "Acceleration"):
        assert gas[name].shape[0] == n[0], name
    # MassTable[0] == 0: the masses are per particle, in Masses.
    assert hd["MassTable"][0] == 0
    row = rows[int(hd["Step"])]
    t = float(hd["Time"])
    assert t == float(row["time"]), (path, t, row["time"])
    assert math.isclose(gas["Masses"][:].sum(), float(row["mass_gas"]), rel_tol=1e-12)
    assert n[5] == 1 and math.isclose(float(f["PartType5/Masses"][0]), float(row["mass_bh"]), rel_tol=1e-15)
    # Units: G in code units is G_cgs M T^2 / L^3, for the scale the scene set.
    L, M, T, V = (float(hd[k]) for k in ("UnitLength_in_cm", "UnitMass_in_g", "UnitTime_in_s", "UnitVelocity_in_cm_per_s"))
    assert L == 6.957e10 and M == 4.7483e32
    assert math.isclose(G_cgs * M * T * T / L**3, float(f["Units"].attrs["GravitationalConstant"]), rel_tol=1e-12)
    assert math.isclose(V, L / T, rel_tol=1e-12)
    assert f["Units"].attrs["Unit length in cgs (U_L)"] == L and f["Parameters"].attrs["UnitMass_in_g"] == M
    # XDMF: every DataItem names a dataset of this file with the stated dimensions.
    xmf = ET.parse(path[:-3] + ".xmf").getroot()
    grids = xmf.findall("./Domain/Grid")
    assert [g.get("Name") for g in grids] == ["gas", "point_mass"]
    assert float(grids[0].find("Time").get("Value")) == t
    assert int(grids[0].find("Topology").get("NumberOfElements")) == n[0]
    for item in xmf.iter("DataItem"):
        name, dataset = item.text.split(":")
        assert name == os.path.basename(path)
        dims = tuple(int(d) for d in item.get("Dimensions").split())
        assert f[dataset].shape == dims, (dataset, f[dataset].shape, dims)
    times.append(t)
# Snapshot k is at the first step end at or after 0.2 k; the last lands on time.end.
assert times[0] == 0 and all(b > a for a, b in zip(times, times[1:])) and times[-1] == 0.9
for k, t in enumerate(times[1:-1], start=1):
    assert 0.2 * k <= t < 0.2 * k + 0.1, (k, t)
print("read", len(files), "snapshots as GADGET files; star mass now",
      "%.4g g" % (gas["Masses"][:].sum() * M))
PY

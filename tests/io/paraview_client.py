"""ParaView, the real client: the XDMF file beside a snapshot opens in ParaView's Xdmf3 reader
(pvbatch, as a user's script would), and what ParaView reads is the snapshot's: the gas block
has every particle as a point, its Masses sum to the snapshot's total and its Density's range
is the snapshot's, each to the last bit (both read the same doubles through HDF5; a wrong
dimension, type or path in the XDMF gives another count, garbage or an error), and the point
mass's block holds its one point.

Usage: paraview_client.py TIDESPH SCENES (with the system python3, which has h5py): runs a
short collision-sph with a point mass, then itself under pvbatch. Exit 77 (skipped) where
pvbatch is not installed (Debian: apt-get install paraview python3-paraview).
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile


def inside_pvbatch(xmf, expected_path):
    from paraview import servermanager
    from paraview.simple import Xdmf3ReaderS
    from vtkmodules.util.numpy_support import vtk_to_numpy

    want = json.load(open(expected_path))
    reader = Xdmf3ReaderS(FileName=[xmf])
    reader.UpdatePipeline()

    # The Domain's two grids come as pieces of one block (or, with one grid, as the grid itself):
    # the gas is the piece with a Density, the point mass the one with a SchwarzschildRadius.
    def leaves(d):
        if d is None:
            return []
        if d.IsA("vtkMultiBlockDataSet"):
            return [x for k in range(d.GetNumberOfBlocks()) for x in leaves(d.GetBlock(k))]
        if d.IsA("vtkMultiPieceDataSet"):
            return [x for k in range(d.GetNumberOfPieces()) for x in leaves(d.GetPiece(k))]
        return [d]

    parts = leaves(servermanager.Fetch(reader))
    blocks = {}
    for part in parts:
        arrays = part.GetPointData()
        if arrays.GetArray("Density") is not None:
            blocks["gas"] = part
        elif arrays.GetArray("SchwarzschildRadius") is not None:
            blocks["point_mass"] = part
    failures = []
    gas = blocks.get("gas")
    if gas is None:
        print(f"FAIL: no gas (a part with Density) among the {len(parts)} parts ParaView read")
        return 1
    if gas.GetNumberOfPoints() != want["n"]:
        failures.append(f"gas: {gas.GetNumberOfPoints()} points, the snapshot has {want['n']}")
    masses = vtk_to_numpy(gas.GetPointData().GetArray("Masses"))
    density = vtk_to_numpy(gas.GetPointData().GetArray("Density"))
    got = {"mass": float(masses.sum()), "rho_min": float(density.min()),
           "rho_max": float(density.max())}
    for key, value in got.items():
        if value != want[key]:
            failures.append(f"gas {key}: ParaView {value!r}, the snapshot {want[key]!r}")
    hole = blocks.get("point_mass")
    if hole is None or hole.GetNumberOfPoints() != 1:
        failures.append("no point_mass block of one point")
    print(f"ParaView read {gas.GetNumberOfPoints()} gas points, mass {got['mass']!r}, "
          f"density {got['rho_min']!r} to {got['rho_max']!r}")
    for f in failures:
        print("FAIL: " + f)
    return 1 if failures else 0


def main():
    if len(sys.argv) == 4 and sys.argv[1] == "--inside":
        sys.exit(inside_pvbatch(sys.argv[2], sys.argv[3]))
    pvbatch = shutil.which("pvbatch")
    if not pvbatch:
        print("SKIP: pvbatch is not installed (Debian: apt-get install paraview python3-paraview)")
        sys.exit(77)
    from tidesph import io
    from tidesph import run as launch

    tidesph, scenes = sys.argv[1], sys.argv[2]
    with tempfile.TemporaryDirectory() as work:
        done = launch.run_scene(os.path.join(scenes, "tidal-v3.yaml"), work, ["time.end=0.05"], ranks=1,
                                tidesph=tidesph)
        if not done.ok:
            print("FAIL: the tidal-v3 run: " + done.message())
            sys.exit(1)
        snapshot = io.read_snapshot(os.path.join(work, "snapshot_0000.h5"))
        m, rho = snapshot.m, snapshot.rho
        expected = os.path.join(work, "expected.json")
        json.dump({"n": int(m.size), "mass": float(m.sum()), "rho_min": float(rho.min()),
                   "rho_max": float(rho.max())}, open(expected, "w"))
        # pvbatch starts its own MPI (a singleton): keep mpirun's variables away from it.
        clean = {k: v for k, v in launch.environment().items() if not k.startswith(("OMPI_COMM", "PMIX"))}
        done = subprocess.run([pvbatch, os.path.abspath(__file__), "--inside",
                               os.path.join(work, "snapshot_0000.xmf"), expected], env=clean,
                              capture_output=True, text=True, timeout=300)
        print(done.stdout.strip())
        if done.returncode != 0:
            print(done.stderr.strip()[-2000:])
        sys.exit(done.returncode)


if __name__ == "__main__":
    main()

"""The one snapshot reader of tidesph's scripts: a snapshot's gas (PartType0) and point mass
(PartType5) as numpy arrays.

GAS_FIELDS names each gas dataset as tidesph writes it (its HDF5 name, the table gas_fields in
include/tidesph/io/snapshot.hpp) and the short key the scripts use for it; tests/io/gadget_reader.sh
checks that the two tables list the same datasets, so a field added to one is read by the other.
"""
import re

import h5py
import numpy as np

# short key -> HDF5 dataset of PartType0, in gas_fields' order
GAS_FIELDS = {
    "x": "Coordinates",
    "v": "Velocities",
    "a": "Acceleration",
    "ids": "ParticleIDs",
    "m": "Masses",
    "rho": "Density",
    "h": "SmoothingLength",
    "u": "InternalEnergy",
    "c": "SoundSpeed",
    "P": "Pressure",
    "phi": "Potential",
}


def read_snapshot(path):
    """Every gas dataset present under its short key (a star file of run/stars holds fewer), the
    header's time and G, the snapshot's number, and the point mass: hole_mass, hole_x, hole_v
    (0 and zeros without one), hole_radius (its Schwarzschild radius a) and, for the
    Paczynski-Wiita potential -G M / (r - a), hole_pw_radius = a."""
    with h5py.File(path, "r") as f:
        gas = f["PartType0"]
        out = {"path": path, "time": float(f["Header"].attrs["Time"])}
        number = re.search(r"snapshot_(\d+)\.h5$", path)
        out["number"] = int(number.group(1)) if number else None
        if "Units" in f:
            out["G"] = float(f["Units"].attrs["GravitationalConstant"])
        for key, name in GAS_FIELDS.items():
            if name in gas:
                out[key] = gas[name][:]
        if "x" in out and out["x"].shape[0] == 0:
            out["x"] = np.zeros((0, 3))
        # a star file (run/stars) keeps no h: docs/physics.md §2's eta = 1 gives it from the density
        if "h" not in out:
            out["h"] = np.cbrt(out["m"] / out["rho"])
        out["hole_mass"], out["hole_x"], out["hole_v"] = 0.0, np.zeros(3), np.zeros(3)
        out["hole_radius"] = None
        if "PartType5" in f:
            hole = f["PartType5"]
            out["hole_mass"] = float(hole["Masses"][0])
            out["hole_x"] = hole["Coordinates"][0]
            out["hole_v"] = hole["Velocities"][0]
            out["hole_radius"] = float(hole["SchwarzschildRadius"][0])
            potential = f["Header"].attrs.get("ExternalPotential", b"newtonian")
            potential = potential.decode() if isinstance(potential, bytes) else str(potential)
            if potential == "paczynski_wiita":
                out["hole_pw_radius"] = out["hole_radius"]
    return out

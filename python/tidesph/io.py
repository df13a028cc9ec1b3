"""Reading what tidesph writes: snapshots, the time series, the accretion log and checkpoints.

One schema: the snapshot's gas datasets are named in GAS_FIELDS exactly as the C++ writes them
(the table gas_fields in include/tidesph/io/snapshot.hpp; a test checks that the two list the
same datasets), the CSV files are read by the names in their own header row, and a checkpoint's
scalars by the names of its root attributes.

    >>> import tidesph.io
    >>> s = tidesph.io.read_snapshot("output/collision-sph/snapshot_0010.h5")
    >>> s.time, s.x.shape, s.rho.max()
    >>> ts = tidesph.io.read_timeseries("output/collision-sph")
    >>> ts["time"], ts["r80"], ts["dt_limiter"]
"""
import csv
import glob
import os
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

# The columns of the CSV files that hold words, not numbers.
TEXT_COLUMNS = {"dt_limiter"}


class Snapshot(dict):
    """One snapshot: the gas arrays under GAS_FIELDS' short keys, and

    - time, G (the gravitational constant in code units), number (NNNN of snapshot_NNNN.h5, or
      None), path;
    - the point mass: hole_mass, hole_x, hole_v (0 and zeros without one), hole_radius (its
      Schwarzschild radius a, or None without one) and hole_pw_radius (a for the
      Paczynski-Wiita potential -G M / (r - a), 0 otherwise);
    - header: the Header group's attributes, with units (the unit_base yt takes, or None for a
      run in dimensionless units).

    Fields read as keys (s["x"]) or attributes (s.x)."""

    def __getattr__(self, name):
        try:
            return self[name]
        except KeyError:
            raise AttributeError(name) from None

    @property
    def hole(self):
        """(M, a) of the point mass, or None without one."""
        return (self["hole_mass"], self["hole_radius"]) if self["hole_radius"] is not None else None


def _text(value):
    return value.decode() if isinstance(value, bytes) else str(value)


def unit_base(header):
    """The units a snapshot's Header gives, as yt.load(path, unit_base=...) takes them; None
    where the Header says the run is in dimensionless units (no units section in its scene)."""
    system = _text(header.get("UnitSystem", "dimensionless"))
    if not system.startswith("physical"):
        return None
    return {key: float(header[key]) for key in ("UnitLength_in_cm", "UnitMass_in_g", "UnitVelocity_in_cm_per_s")}


def read_snapshot(path):
    """The Snapshot at `path` (a snapshot_NNNN.h5, or a star file of run/stars, which holds
    fewer gas fields and no smoothing length: then h = (m / rho)^(1/3), eta = 1 of
    docs/physics.md §2)."""
    path = os.fspath(path)
    with h5py.File(path, "r") as f:
        gas = f["PartType0"]
        header = dict(f["Header"].attrs)
        out = Snapshot(path=path, time=float(header["Time"]), header=header, units=unit_base(header))
        number = re.search(r"snapshot_(\d+)\.h5$", path)
        out["number"] = int(number.group(1)) if number else None
        if "Units" in f:
            out["G"] = float(f["Units"].attrs["GravitationalConstant"])
        for key, name in GAS_FIELDS.items():
            if name in gas:
                out[key] = gas[name][:]
        if "x" in out and out["x"].shape[0] == 0:
            out["x"] = np.zeros((0, 3))
        if "h" not in out:
            out["h"] = np.cbrt(out["m"] / out["rho"])
        out["hole_mass"], out["hole_x"], out["hole_v"] = 0.0, np.zeros(3), np.zeros(3)
        out["hole_radius"], out["hole_pw_radius"] = None, 0.0
        out["hole_potential"] = _text(header.get("ExternalPotential", "none"))
        if "PartType5" in f:
            hole = f["PartType5"]
            out["hole_mass"] = float(hole["Masses"][0])
            out["hole_x"] = hole["Coordinates"][0]
            out["hole_v"] = hole["Velocities"][0]
            out["hole_radius"] = float(hole["SchwarzschildRadius"][0])
            if _text(header.get("ExternalPotential", "newtonian")) == "paczynski_wiita":
                out["hole_pw_radius"] = out["hole_radius"]
    return out


def snapshot_files(directory):
    """A run's snapshot files, in order."""
    return sorted(glob.glob(os.path.join(directory, "snapshot_[0-9]*.h5")))


def snapshot_time(path):
    """A snapshot's time, read from its Header alone."""
    with h5py.File(path, "r") as f:
        return float(f["Header"].attrs["Time"])


def nearest_snapshots(directory, times):
    """The snapshots nearest to each of `times` (each file once), read."""
    files = snapshot_files(directory)
    stamps = np.array([snapshot_time(f) for f in files])
    picked = []
    for t in times:
        path = files[int(np.argmin(np.abs(stamps - t)))]
        if path not in picked:
            picked.append(path)
    return [read_snapshot(f) for f in picked]


class NoRows(ValueError):
    """A CSV file with its header row and nothing else (a run that has written no row yet)."""


def read_csv_columns(path):
    """A tidesph CSV file (timeseries.csv, accretion.csv) as columns named by its header row:
    numpy arrays of floats, and lists of strings for TEXT_COLUMNS. Raises FileNotFoundError,
    NoRows for a file without rows, ValueError for a value that is not a number."""
    path = os.fspath(path)
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise NoRows(path + ": no rows")
    return {k: [r[k] for r in rows] if k in TEXT_COLUMNS else np.array([float(r[k]) for r in rows])
            for k in rows[0]}


def read_timeseries(directory):
    """A run's timeseries.csv (one row per step: step, time, dt and its limiter, the totals;
    docs/output.md lists the columns)."""
    return read_csv_columns(os.path.join(os.fspath(directory), "timeseries.csv"))


def read_accretions(directory):
    """A run's accretion.csv (one row per particle the point mass absorbed), or None where the
    run absorbed none."""
    path = os.path.join(os.fspath(directory), "accretion.csv")
    if not os.path.exists(path):
        return None
    try:
        return read_csv_columns(path)
    except NoRows:
        return None


def scene_name(directory):
    """The `name` of the scene a run's output directory holds (scene.yaml), or the directory's
    own name."""
    path = os.path.join(directory, "scene.yaml")
    if os.path.exists(path):
        with open(path) as f:
            for line in f:
                if line.startswith("name:"):
                    return line.split(":", 1)[1].strip()
    return os.path.basename(os.path.normpath(directory))


class Checkpoint:
    """A checkpoint's header, read without its particles: the root attributes (Format,
    FormatVersion, Version, Time, Step, Ranks, ...) in `attrs`, the scene it was run with in
    `scene` (YAML text) and the particle count in `count`. HDF5 finds the file's data past the
    512-byte seal that tidesph writes first, so h5py opens a checkpoint as any HDF5 file."""

    def __init__(self, path):
        self.path = path = os.fspath(path)
        with h5py.File(path, "r") as f:
            self.attrs = {k: (_text(v) if isinstance(v, (bytes, str)) else v) for k, v in f.attrs.items()}
            self.scene = _text(f["Code/Scene"][()])
            self.count = int(f["Particles/ID"].shape[0])

    @property
    def time(self):
        return float(self.attrs["Time"])

    @property
    def step(self):
        return int(self.attrs["Step"])

    @property
    def format_version(self):
        return int(self.attrs["FormatVersion"])

"""tidesph's Python side: read what the code writes, measure it, draw it, and launch runs.

    tidesph.io        Snapshot, read_timeseries, read_accretions, Checkpoint (one schema, the
                      names the C++ writes)
    tidesph.analysis  r80, bound fraction, self-bound remnant, dM/dE and fall-back rate, ring
                      and shape measures
    tidesph.plot      the pictures of run/plot (needs matplotlib)
    tidesph.run       building command lines and running scenes
    tidesph.studies   the studies behind run/reproduce and run/bench

Needs numpy and h5py (Debian: python3-numpy, python3-h5py); tidesph.plot also matplotlib.
"""
from tidesph import analysis, io  # noqa: F401  (the two a user reaches for first)

__version__ = "0.1.0"

"""yt, the real client: a snapshot of the tde scene loads in yt with the physical units its
Header gives (tidesph.io's unit_base, as docs/analysis.md shows), and yt's figures agree with
the snapshot's own.

- the gas particle count, exactly;
- the gas mass in grams: the star is 1 code mass, the Sun's 1.989e33 g, to 1e-12 (a yt that took
  the code units for GADGET's default 10^10 solar masses would be off by 10^10);
- a projection's total: yt deposits each particle's mass with its own SPH kernel, so the
  column density summed over an image that holds the whole star, times a pixel's area, is the
  star's mass again. Within 2 %: the image samples each projected kernel at pixel centres, and
  the relaxed star's smallest h spans ~10 pixels here; a lost unit (cm against R_sun) would be
  off by a factor 5e21.

Usage: yt_client.py TIDESPH SCENES. Exit 77 (skipped) where yt is not installed.
"""
import os
import sys
import tempfile

from tidesph import io
from tidesph import run as launch

try:
    import yt
except ImportError:
    print("SKIP: yt is not installed (Debian: apt-get install python3-yt)")
    sys.exit(77)


def main():
    tidesph, scenes = sys.argv[1], sys.argv[2]
    with tempfile.TemporaryDirectory() as work:
        done = launch.run_scene(os.path.join(scenes, "tde.yaml"), work, ["time.end=1e-3"], ranks=1, tidesph=tidesph)
        if not done.ok:
            print("FAIL: the tde run: " + done.message())
            sys.exit(1)
        path = os.path.join(work, "snapshot_0000.h5")
        snapshot = io.read_snapshot(path)
        x, m, unit_base = snapshot.x, snapshot.m, snapshot.units
        if unit_base is None:
            print("FAIL: the tde scene's Header does not say its units are physical: "
                  + str(snapshot.header["UnitSystem"]))
            sys.exit(1)
        centre = x.mean(axis=0)
        half = 4.0  # code lengths: the star (R = 1) and its h, whole
        box = [[c - 2 * half, c + 2 * half] for c in centre]
        yt.set_log_level(40)
        ds = yt.load(path, unit_base=unit_base, bounding_box=box)
        ad = ds.all_data()
        failures = []

        count = ad[("PartType0", "Masses")].size
        if count != m.size:
            failures.append(f"yt sees {count} gas particles, the snapshot holds {m.size}")

        mass_g = float(ad[("PartType0", "Masses")].sum().in_units("g"))
        want_g = float(m.sum()) * unit_base["UnitMass_in_g"]
        print(f"gas mass: yt {mass_g:.6e} g, the snapshot {want_g:.6e} g")
        if abs(mass_g / want_g - 1) > 1e-12 or abs(want_g / 1.989e33 - 1) > 1e-3:
            failures.append(f"gas mass {mass_g:.6e} g, expected {want_g:.6e} g (the Sun's 1.989e33)")

        width = ds.quan(2 * half, "code_length")
        resolution = 800
        proj = yt.ProjectionPlot(ds, "z", ("gas", "density"), center=ds.arr(centre, "code_length"),
                                 width=width, buff_size=(resolution, resolution))
        image = proj.frb[("gas", "density")].in_units("g/cm**2")
        pixel = (width.in_units("cm") / resolution) ** 2
        projected_g = float((image * pixel).sum())
        print(f"projection: {projected_g:.6e} g over the image, {projected_g / want_g:.5f} of the mass")
        if abs(projected_g / want_g - 1) > 0.02:
            failures.append(f"the projection holds {projected_g:.6e} g, the star {want_g:.6e} g")

    for f in failures:
        print("FAIL: " + f)
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()

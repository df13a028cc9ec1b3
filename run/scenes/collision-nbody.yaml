# SPEC 8 collision-nbody (thesis 4.2): collision-sph with gravity only (no pressure, no
# viscosity). Thesis: after the collision the particles fly apart and r80 grows without bound.
# SPEC's note and README say what that growth is (energy error, not physics).
name: collision-nbody
particles:
  seed: 1
bodies:
  - {count: 200, radius: 1.0, center: [1.5, 0, 0], velocity: [0, 0, 0]}
  - {count: 200, radius: 1.0, center: [-1.5, 0, 0], velocity: [0, 0, 0]}
hydro:
  model: none
time:
  end: 15

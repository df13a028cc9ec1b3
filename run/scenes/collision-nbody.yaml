# docs/physics.md §8 collision-nbody (thesis 4.2): collision-sph with gravity only (no pressure, no
# viscosity). Thesis: after the collision the particles fly apart and r80 grows without bound.
# docs/physics.md §8 says what that growth is: the energy is kept; a bound merger ejects ~18 % of its particles.
name: collision-nbody
particles:
  seed: 1
bodies:
  - {count: 200, radius: 1.0, center: [1.5, 0, 0], velocity: [0, 0, 0]}
  - {count: 200, radius: 1.0, center: [-1.5, 0, 0], velocity: [0, 0, 0]}
hydro:
  model: none
kernel:
  # Without pressure a cold clump's softening follows its density and it collapses without
  # limit (docs/physics.md §8's note): dt fell to 5e-6 by t = 3.8. A floor at a quarter of the starting
  # h (0.22) ends that; 0 restores the seed's form (docs/physics.md).
  h_min: 0.05
time:
  end: 15

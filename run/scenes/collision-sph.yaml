# docs/physics.md §8 collision-sph (thesis 4.1-4.2): two stars of 200 particles each, the halves of a
# radius-1 sphere's 400 (mean density 1/2), at rest 3 R0 apart. Thesis: they merge into one
# star whose size stays roughly constant (r80 flat).
name: collision-sph
particles:
  seed: 1
bodies:
  - {count: 200, radius: 1.0, center: [1.5, 0, 0], velocity: [0, 0, 0]}
  - {count: 200, radius: 1.0, center: [-1.5, 0, 0], velocity: [0, 0, 0]}
hydro:
  model: sph
  gamma: 4/3
  sound_speed: 0.4552  # virial equilibrium for this gamma at the star's own density (docs/physics.md, choices)
  viscosity: seed
time:
  end: 15

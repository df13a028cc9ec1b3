# docs/physics.md §8 collision-gamma2 (thesis 4.3.1): collision-sph with gamma = 2. Thesis: both stars and the merger loosely bound; many particles escape.
name: collision-gamma2
particles:
  seed: 1
bodies:
  - {count: 200, radius: 1.0, center: [1.5, 0, 0], velocity: [0, 0, 0]}
  - {count: 200, radius: 1.0, center: [-1.5, 0, 0], velocity: [0, 0, 0]}
hydro:
  model: sph
  gamma: 2
  sound_speed: 0.7025  # virial equilibrium for this gamma at the star's own density (docs/physics.md, choices)
  viscosity: seed
time:
  end: 15

# docs/physics.md §8 collision-gamma5-3 (thesis 4.3.1): collision-sph with gamma = 5/3. Thesis: merges, less tightly bound than gamma = 4/3.
name: collision-gamma5-3
particles:
  seed: 1
bodies:
  - {count: 200, radius: 1.0, center: [1.5, 0, 0], velocity: [0, 0, 0]}
  - {count: 200, radius: 1.0, center: [-1.5, 0, 0], velocity: [0, 0, 0]}
hydro:
  model: sph
  gamma: 5/3
  sound_speed: 0.5713  # virial equilibrium for this gamma at the star's own density (docs/physics.md, choices)
  viscosity: seed
time:
  end: 15

# docs/physics.md §8 collision-gamma1 (thesis 4.3.1): isothermal (gamma = 1). The thesis gives these stars
# vx = -+0.5 towards each other, since at rest they often missed head-on. Thesis: they collapse
# into a tiny, point-like clump.
name: collision-gamma1
particles:
  seed: 1
bodies:
  - {count: 200, radius: 1.0, center: [1.5, 0, 0], velocity: [-0.5, 0, 0]}
  - {count: 200, radius: 1.0, center: [-1.5, 0, 0], velocity: [0.5, 0, 0]}
kernel:
  # Isothermal pressure cannot halt the clump's collapse once h follows its density: with the
  # seed's form dT1 fell to 9e-7 by t = 2.9 (rho_max ~ 1e11). The floor, as in collision-nbody,
  # sets the size of the point-like clump; 0 restores the seed's form (docs/physics.md).
  h_min: 0.05
hydro:
  model: sph
  gamma: 1
  sound_speed: 0.45
  viscosity: seed
time:
  end: 15

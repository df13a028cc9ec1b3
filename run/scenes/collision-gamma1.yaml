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
  sound_speed: 0.3512  # virial equilibrium for this gamma at the star's own density (docs/physics.md, choices)
  viscosity: seed
time:
  end: 15
  # Half the default step constants: the clump's pairs at h = h_min close faster than the
  # default steps resolve (seed 2 stopped at t = 2.2 on time.energy_guard with 0.3; with 0.15
  # seeds 1 to 3 run to t = 15). The physics is unchanged, only resolved in time.
  fffl: 0.15
  fhcc: 0.15
  frcv: 0.15
  fhcv: 0.15

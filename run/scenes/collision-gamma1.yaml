# SPEC 8 collision-gamma1 (thesis 4.3.1): isothermal (gamma = 1). The thesis gives these stars
# vx = -+0.5 towards each other, since at rest they often missed head-on. Thesis: they collapse
# into a tiny, point-like clump.
name: collision-gamma1
particles:
  seed: 1
bodies:
  - {count: 200, radius: 1.0, center: [1.5, 0, 0], velocity: [-0.5, 0, 0]}
  - {count: 200, radius: 1.0, center: [-1.5, 0, 0], velocity: [0.5, 0, 0]}
hydro:
  model: sph
  gamma: 1
  sound_speed: 0.45
  viscosity: seed
time:
  end: 15

# docs/physics.md §8 pw-v3 (thesis 6.2-6.3): a star of 399 particles (radius 1, mean density 1) at x = 4 with
# vy = 3, around a point mass 100 times heavier at the origin, paczynski_wiita potential, drawn and
# absorbing at a = 0.3 R0 (docs/physics.md §7). Thesis: the whole star is swallowed while being stretched (Newtonian: a ring).
name: pw-v3
particles:
  seed: 1
bodies:
  - {count: 399, radius: 1.0, center: [4, 0, 0], velocity: [0, 3, 0]}
hydro:
  model: sph
  gamma: 4/3
  sound_speed: 0.5736  # virial equilibrium for this gamma at the star's own density (docs/physics.md, choices)
  viscosity: seed
black_hole:
  potential: paczynski_wiita
  mass_ratio: 100
  schwarzschild_radius: 0.3
  absorb: true
time:
  end: 10
  fext: 0.05    # the external-force criterion (ours; 0 is the seed's choice)

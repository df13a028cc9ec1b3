# The Evrard (1988) collapse, the standard test of SPH with self-gravity: a cold gas sphere of
# mass M = 1, radius R = 1, rho = M / (2 pi R^2 r), u = 0.05 G M / R, gamma = 5/3, at rest, in
# G = M = R = 1. It falls in, bounces at t ~ 0.8-1 and sends a shock outwards. Reference at
# t = 0.8 (a converged 1-D calculation): kinetic 0.411, thermal 0.465, potential -1.493, total
# -0.617. The seed's options do not apply here (the seed viscosity is defined only in the
# seed's units, SPEC 4): the conservative formulation, Monaghan's viscosity and the adiabatic
# EOS, with the choices README recommends for new work.
name: evrard
units:
  G: 1
particles:
  seed: 1
bodies:
  - {count: 10000, radius: 1.0, mass: 1.0, profile: inverse_r, internal_energy: 0.05}
hydro:
  model: sph
  gamma: 5/3
  eos: adiabatic
  formulation: conservative
  viscosity: monaghan
kernel:
  q_max: 3      # on the Pareto front of docs/accuracy.md: q_max 4's error at 0.65 of its time
gravity:
  self: tree
time:
  end: 3
  integrator: leapfrog
  # Individual time steps: the dense centre needs steps ~100 times shorter than the edge. At
  # 10^4 to t = 0.8 (docs/accuracy.md, session 8's binary): 3.8-4.8 s against 13.3-15.2 s for
  # one global step on its own (4.7-5.6 s against 15.2 s in the study), at twice the global
  # step's position error against the reference; step_levels 0 is the global step (SPEC 6).
  step_levels: 5
output:
  snapshot_every: 0.1

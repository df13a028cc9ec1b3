# The Evrard (1988) collapse, the standard test of SPH with self-gravity: a cold gas sphere of
# mass M = 1, radius R = 1, rho = M / (2 pi R^2 r), u = 0.05 G M / R, gamma = 5/3, at rest, in
# G = M = R = 1. It falls in, bounces at t ~ 0.8-1 and sends a shock outwards. Reference at
# t = 0.8 (a converged 1-D calculation): kinetic 0.411, thermal 0.465, potential -1.493, total
# -0.617. The seed's options do not apply here (the seed viscosity is defined only in the
# seed's units, docs/physics.md §4): the conservative formulation, Monaghan's viscosity and the adiabatic
# EOS, with the choices docs/physics.md recommends for new work.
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
  # 0.7, not the code's 0.5: on the Pareto front of docs/accuracy.md at 10^4 (its position error
  # against the reference is the 0.5 run's: the tree's force error, p99 2.6e-3 of |a| at 0.7,
  # is not what limits this run), and with 8 levels a sixth faster at 10^5 (median of six
  # runs 69 s against 83 s).
  opening_angle: 0.7
time:
  end: 3
  integrator: leapfrog
  # Individual time steps: the dense centre needs steps ~100 times shorter than the edge. At
  # 10^4 to t = 0.8 on 2 ranks (docs/accuracy.md; commit 42b767e, `mpirun -np 2 build/tidesph
  # run/scenes/evrard.yaml --set time.end=0.8 bodies.0.count=10000 gravity.opening_angle=0.5
  # time.step_levels=5`, or 0): 5 levels took 3.8-4.8 s against 13.3-15.2 s for one global step
  # on its own, at twice the global step's position error against the reference; 3, 5 and 8
  # levels lie within the timing noise there, and at 10^5 (bodies.0.count=100000, opening angle
  # 0.5, commit 8d64953) 8 levels are the faster (75 s against 83 s). step_levels 0 is the
  # global step
  # (docs/physics.md §6).
  step_levels: 8
output:
  snapshot_every: 0.1

# A relaxed n = 1.5 polytrope (gamma = 5/3, M = R = G = 1: one dynamical time sqrt(R^3 / G M)
# is 1) left alone for 10 dynamical times: it should keep its Lane-Emden profile and its size.
# The star comes from run/stars/make 5/3 (run/scenes/relax-polytrope.yaml); the options are the
# ones docs/physics.md recommends for new work. For the n = 1 star: --set hydro.gamma=2
# bodies.0.file=../stars/polytrope-g2-n10000.h5
units:
  G: 1
bodies:
  - layout: file
    file: ../stars/polytrope-g5_3-n10000.h5
hydro:
  gamma: 5/3
  eos: adiabatic
  formulation: conservative
  viscosity: monaghan
kernel:
  q_max: 3
gravity:
  self: tree
time:
  integrator: leapfrog
  step_levels: 8
  end: 10
output:
  snapshot_every: 1

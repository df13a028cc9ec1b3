# Relaxes a star built from a tabulated profile (bodies.0.file: a MESA profile, or r, rho, P in
# code units; run/stars/README.md) to hydrostatic equilibrium: the gas (gamma = 5/3, adiabatic)
# starts on the profile's own entropy, u = P / ((gamma - 1) rho), and every particle is damped by
# -v / 0.1 for 5 dynamical times. With these units (the Sun, G = 1) a 1 M_sun, 1 R_sun model's
# dynamical time is 1. run/stars/make profile FILE makes a star file of its last snapshot, with
# the end and the damping time scaled to the model's own sqrt(R^3 / G M); the
# default file is written by run/stars/lane_emden_profile.py.
units:
  G: 1
  length_in_cm: 6.957e10  # R_sun (MESA's)
  mass_in_g: 1.9884e33    # M_sun (MESA's)
bodies:
  - layout: profile
    file: ../stars/polytrope-n3.profile.data  # the n = 3 polytrope of the Sun, in MESA's format
    count: 10000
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
  end: 5
relaxation:
  damping_time: 0.1
output:
  snapshot_every: 0

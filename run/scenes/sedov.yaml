# A Sedov-Taylor blast: thermal energy E = 1 put into the 32 particles nearest the centre of a
# cold (u = 1e-6) uniform sphere of density 1 and radius 1, self-gravity off, gamma = 5/3. The
# shock runs out as R(t) = 1.15 (E t^2 / rho)^(1/5) (Sedov 1959; 1.15 is xi_0 for gamma = 5/3)
# until it nears the edge (R = 1 at t ~ 0.7).
name: sedov
particles:
  seed: 1
bodies:
  - {count: 20000, radius: 1.0, internal_energy: 1e-6, blast_energy: 1.0, blast_particles: 32}
hydro:
  model: sph
  gamma: 5/3
  eos: adiabatic
  formulation: conservative
  viscosity: monaghan
gravity:
  self: none
time:
  end: 0.4
  integrator: leapfrog
output:
  snapshot_every: 0.1

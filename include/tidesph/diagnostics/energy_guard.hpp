#pragma once
// A runaway that stays finite: a step too long for a force that grows within it (the seed's
// viscosity on a particle whose h is capped, a fixed step through a pericentre) can fling a few
// particles out at thousands of times their speed in one step. Nothing is NaN and dt may stay
// at its cap, so neither the finite checks nor time.dt_min see it, and the run would end with
// exit 0 and garbage in its snapshots. The code's forces are meant to put no energy in:
// viscosity and damping take it out, absorption is booked in e_absorbed, and the seed's
// non-symmetric forms conserve it only approximately (the seed viscosity, neither
// mass-weighted nor pairwise, can do work of either sign; docs/stress.md measures rises of
// 0.029 of the scale below at most in the runs that end correct). So a rise of the conserved
// figure E = e_tot + e_absorbed far above its lowest value so far is a numerical failure,
// whatever the model.
//
// The test (time.energy_guard = f; 0 turns it off): stop when
//   E - E_low > f * max(S_low, S_prev),   S = e_kin + |e_int| + |e_grav| + |e_ext|,
// E_low the lowest E seen so far, S_low the energy scale of that state and S_prev that of the
// state before this one. S is the size of every energy term, so the bound is blind to the sign
// and the zero of each (E itself may be near zero; an isothermal gas's e_int is negative where
// rho < rho0). S_prev lets the honest error of a close passage grow with the energies in play
// there (a test particle fallen from rest to a tenth of its starting distance has some twenty
// times the scale), yet a runaway is caught: the energy it gains is soon most of S_prev, so the
// ratio passes 1. It sees failures of the whole system's size only: a few particles must gain
// half of S between them, and S holds any bulk motion. Pure arithmetic: the caller feeds it
// the global totals of each state.

#include <optional>
#include <string>

namespace tidesph::diagnostics {

// What the guard remembers from one state to the next; a checkpoint keeps it, so a restarted
// run judges as the uninterrupted one would.
struct EnergyGuardMemory {
  bool seen = false;
  double low_energy = 0.0;
  double low_scale = 0.0;
  double low_time = 0.0;
  double previous_scale = 0.0;
  double largest_ratio = 0.0;  // the largest rise so far in units of the scale above
};

class EnergyGuard {
 public:
  explicit EnergyGuard(double factor, const EnergyGuardMemory& memory = {})
      : factor_(factor), memory_(memory) {}

  // One state's conserved energy and energy scale at `time`, states in order. Returns the
  // diagnosis when the rise over the lowest state so far exceeds factor * the scale above, or
  // when the energy is not finite (nothing when off).
  std::optional<std::string> observe(double time, double energy, double scale);

  const EnergyGuardMemory& memory() const { return memory_; }
  double largest_ratio() const { return memory_.largest_ratio; }

 private:
  double factor_;
  EnergyGuardMemory memory_;
};

}  // namespace tidesph::diagnostics

#pragma once
// A runaway that stays finite: a step too long for a force that grows within it (the seed's
// viscosity on a particle whose h is capped, a fixed step through a pericentre) can fling a few
// particles out at thousands of times their speed in one step. Nothing is NaN and dt may stay
// at its cap, so neither the finite checks nor time.dt_min see it, and the run would end with
// exit 0 and garbage in its snapshots. No force in the code puts energy in: viscosity and
// damping take it out, absorption is booked in e_absorbed, and the seed's non-symmetric forms
// conserve it only approximately (rises of 1e-2 |W0| at most in docs/stress.md). So a rise of
// the conserved figure E = e_tot + e_absorbed far above its lowest value so far is a numerical
// failure, whatever the model.
//
// The test (time.energy_guard = f; 0 turns it off): stop when
//   E - E_low > f * max(S_low, S_prev),   S = e_kin + e_int + |e_grav| + |e_ext|,
// E_low the lowest E seen so far, S_low the energy scale of that state and S_prev that of the
// state before this one. S is the size of every energy term, so the bound is blind to the sign
// and the zero of each (E itself may be near zero). S_prev lets the honest error of a close
// passage grow with the energies in play there (a test particle at a tenth of its starting
// distance has ten times the scale), yet a runaway is caught: the energy it gains is soon most
// of S_prev, so the ratio passes 1. Pure arithmetic: the caller feeds it the global totals of
// each state.

#include <optional>
#include <string>

namespace tidesph::diagnostics {

class EnergyGuard {
 public:
  explicit EnergyGuard(double factor) : factor_(factor) {}

  // One state's conserved energy and energy scale at `time`, states in order. Returns the
  // diagnosis when the rise over the lowest state so far exceeds factor * the scale above
  // (nothing when off).
  std::optional<std::string> observe(double time, double energy, double scale);

  // The largest rise so far in units of the scale above (for reports and tests).
  double largest_ratio() const { return largest_ratio_; }

 private:
  double factor_;
  bool seen_ = false;
  double low_energy_ = 0.0;
  double low_scale_ = 0.0;
  double low_time_ = 0.0;
  double previous_scale_ = 0.0;
  double largest_ratio_ = 0.0;
};

}  // namespace tidesph::diagnostics

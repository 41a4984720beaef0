// Owns: the fill protocol (fill.protocol) as a schedule over fill steps: the gravity and contact parameters the
// pile settles under before each step, the step from which it may be called settled, the expected length of a
// fill, and the fill's progress estimate. Not here: the initial placement (engine/insertion.cpp), the fill loop
// (run_driver.cpp).
//
// "dense" (the default): grains start on a jittered hexagonal lattice (2/sqrt(3) denser than square boxes), fall
// under boosted gravity G g with inelastic contacts (e_p = e_w = fill.restitution), gravity then ramps linearly
// back to g while velocities decay at fill.damping (from the end of the boost on: a drag during the fall would
// slow it), and the fill ends once the mean kinetic energy is below fill.ke_threshold. "drop": the square-box
// lattice under plain gravity and the run's contacts (the protocol before the dense one). Either way the pile is
// random (every member draws its own), overlap-free at the start and at rest at the end; the contact
// parameters of the run apply from the opening on.
#pragma once
#include <cstdint>

#include "core/config.hpp"
#include "engine/contact_model.hpp"
#include "engine/particles.hpp"

namespace dem {

struct FillSchedule {
  bool dense = false;       // fill.protocol == "dense"
  double boost = 1.0;       // gravity factor while the grains fall
  int64_t boost_steps = 0;  // steps at boost x g: fill.boost_steps, or (0) 1.3 x the free-fall time of the fall height
  int64_t ramp_steps = 0;   // then a linear ramp to g over this many steps
  double damping_factor = 1.0;  // velocities are multiplied by this after each step from boost_steps on

  static FillSchedule of(const SimConfig& cfg);
  double gravity_factor(int64_t k) const;  // before fill step k (0-based): a function of k alone (resume-safe)
  int64_t settled_from() const { return boost_steps + ramp_steps; }  // earliest step the pile may count as settled
  bool damped_after(int64_t k) const { return dense && damping_factor != 1.0 && k > boost_steps; }  // k: steps done
};

// Multiplies every grain's velocity and spin by factor (the fill's damping; a pass over three arrays).
void damp_velocities(ParticleArrays& p, double factor);

// Contact parameters during the fill: the run's, with e_p = e_w = fill.restitution under the dense protocol.
ContactParams fill_contact_params(const SimConfig& cfg);

// Fill steps a member is expected to take (the projection of `silodem study --plan`): dense: 1.35 x the schedule's
// steps (at least fill.min_steps); drop: the measured D = 14, H = 250 fill scaled by sqrt(N/10920).
int64_t expected_fill_steps(const SimConfig& cfg);

// The fill's progress. Steps to go = the largest of (a) the steps before the schedule lets the pile count as
// settled (fill.min_steps, the gravity ramp), (b) the steps left of the protocol's expected length
// (expected_fill_steps: the calibrated drop or dense fill, scaled to N), and (c), once the pile has landed (its
// mean kinetic energy E 100x below its peak E_p at check k_p), the steps E needs to reach fill.ke_threshold at
// the mean decay rate since the peak, ln(E_p / E) / (k - k_p); a fill past its expected length that has not
// landed gets as many steps again as done. The progress line shows done / (done + to go), so it moves steadily
// through the expected length, and only a fill longer than expected is paced by its energy.
class FillEstimate {
 public:
  explicit FillEstimate(const SimConfig& cfg);
  void observe(int64_t k, double mean_ke);  // at a settling check (k a multiple of fill.check_every)
  int64_t to_go(int64_t k) const;

 private:
  int64_t must_reach_, expected_;
  double threshold_;
  int64_t k_land_ = -1, k_min_ = -1, k_last_ = -1;
  double e_peak_ = 0, e_land_ = 0, e_min_ = 0, e_last_ = 0;
};

}  // namespace dem

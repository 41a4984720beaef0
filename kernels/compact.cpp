// Owns: the portable stages of the two-pass pipeline (no intrinsics, no ISA flags): a branch-free compaction
// of touching candidates, then contact_force() per contact, or contact_force_history() with the springs.
// Not here: blocks, threads, accumulation (pair_pipeline.cpp).
//
// Changes relative to the reference (scalar.cpp): candidates of a block are tested in one stream and the
// touching ones appended without a branch (write always, advance by the test), so the ~40 % contact rate of
// a dense pile costs no mispredictions; the force law is contact_model.hpp's, called as the reference calls it.
#include <cmath>

#include "kernels/kernel_list.hpp"
#include "kernels/pair_pipeline.hpp"

namespace dem::kernels::compact {
namespace {

// With a law that keeps state: also writes each contact's list entry ck, and zeroes the spring of every
// candidate that does not touch (a select, not a branch: the spring of a touching one is rewritten with itself).
template <ContactLaw kLaw>
uint32_t find_contacts(const PairInputs& in, uint32_t k0, uint32_t k1, ContactBlock& b) {
  constexpr bool kHistory = has_contact_state(kLaw);
  uint32_t nc = 0;
  for (uint32_t k = k0; k < k1; ++k) {
    const uint32_t i = in.pair_i[k], j = in.pair_j[k];
    const double dx = in.x[i] - in.x[j];
    const double dy = in.y[i] - in.y[j];
    const double rsum = in.radius[i] + in.radius[j];
    const double rsq = dx * dx + dy * dy;
    const bool touching = rsq < rsum * rsum;
    b.ci[nc] = i;
    b.cj[nc] = j;
    if constexpr (kHistory) b.ck[nc] = k;
    b.dx[nc] = dx;
    b.dy[nc] = dy;
    b.rsq[nc] = rsq;
    if constexpr (kHistory) {
      in.shear_x[k] = touching ? in.shear_x[k] : 0.0;
      in.shear_y[k] = touching ? in.shear_y[k] : 0.0;
    }
    nc += touching ? 1u : 0u;
  }
  return nc;
}

// kSpring: contact_force_history with the spring of list entry ck; kViscous: contact_force.
template <ContactLaw kLaw>
void contact_forces(const ForceInputs& in, const ContactParams& cp, ContactBlock& b, uint32_t nc) {
  for (uint32_t c = 0; c < nc; ++c) {
    const uint32_t i = b.ci[c], j = b.cj[c];
    const double dist = std::sqrt(b.rsq[c]);
    const double nx = b.dx[c] / dist, ny = b.dy[c] / dist;
    const double m_eff = reduced_mass(in.mass[i], in.mass[j]);
    const double w_sum = in.omega[i] * in.radius[i] + in.omega[j] * in.radius[j];
    // (assigned in each branch rather than returned from a lambda: the lambda cost the k_t = 0 loop 2.5 % more
    // instructions under callgrind)
    ContactForce f;
    if constexpr (kLaw == ContactLaw::kSpring)
      f = contact_force_history(in.radius[i] + in.radius[j] - dist, nx, ny, in.vx[i] - in.vx[j], in.vy[i] - in.vy[j],
                                w_sum, m_eff, cp.beta_p, cp.mu_p, cp, in.dt, in.shear_x[b.ck[c]], in.shear_y[b.ck[c]]);
    else {
      static_assert(kLaw == ContactLaw::kViscous, "compact.cpp: a contact law without its branch");
      f = contact_force(in.radius[i] + in.radius[j] - dist, nx, ny, in.vx[i] - in.vx[j], in.vy[i] - in.vy[j], w_sum,
                        m_eff, cp.beta_p, cp.mu_p, cp);
    }
    b.fx[c] = f.fx;
    b.fy[c] = f.fy;
    b.ti[c] = -in.radius[i] * f.t_cross;
    b.tj[c] = -in.radius[j] * f.t_cross;
  }
}

}  // namespace

template <ContactLaw kLaw>
void compute(ParticleArrays& p, const NeighborList& nl, const ContactParams& cp, PairState state,
             std::vector<PairContact>* log, int threads, KernelScratch& scratch) {
  const PairStages stages{&find_contacts<kLaw>, &contact_forces<kLaw>};
  if constexpr (has_contact_state(kLaw)) {
    const PairShear shear{state.shear_x, state.shear_y, state.dt};  // the pipeline's spelling of the state
    run_pair_pipeline(p, nl, cp, log, threads, scratch, stages, &shear);
  } else {
    run_pair_pipeline(p, nl, cp, log, threads, scratch, stages);
  }
}

template void compute<ContactLaw::kViscous>(ParticleArrays&, const NeighborList&, const ContactParams&, PairState,
                                            std::vector<PairContact>*, int, KernelScratch&);
template void compute<ContactLaw::kSpring>(ParticleArrays&, const NeighborList&, const ContactParams&, PairState,
                                           std::vector<PairContact>*, int, KernelScratch&);

}  // namespace dem::kernels::compact

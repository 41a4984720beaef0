// Owns: the scalar reference contact kernel: the plainest correct loop over the half neighbour list, one
// instantiation per contact law. Not here: anything clever. Every other kernel is tested against this one; keep it
// short and obvious.
#include <cmath>

#include "kernels/contact_kernel.hpp"
#include "kernels/kernel_list.hpp"

namespace dem::kernels::scalar {

// One thread whatever `threads` says; no scratch. kLaw: the law of contact_model.hpp it applies, with its state.
template <ContactLaw kLaw>
void compute(ParticleArrays& p, const NeighborList& nl, const ContactParams& cp, PairState s,
             std::vector<PairContact>* log, int /*threads*/, KernelScratch& /*scratch*/) {
  const std::size_t n = p.size();
  for (std::size_t i = 0; i < n; ++i) {
    for (uint32_t k = nl.offsets[i]; k < nl.offsets[i + 1]; ++k) {
      const uint32_t j = nl.neighbors[k];
      const double dx = p.x[i] - p.x[j];
      const double dy = p.y[i] - p.y[j];
      const double rsum = p.radius[i] + p.radius[j];
      const double rsq = dx * dx + dy * dy;
      if (rsq >= rsum * rsum) {
        if constexpr (has_shear_spring(kLaw)) s.shear_x[k] = s.shear_y[k] = 0.0;  // the contact opened
        if constexpr (has_rolling(kLaw)) s.roll[k] = 0.0;
        continue;
      }
      const double dist = std::sqrt(rsq);
      const double nx = dx / dist, ny = dy / dist;
      const double m_eff = reduced_mass(p.mass[i], p.mass[j]);
      const double w_sum = p.omega[i] * p.radius[i] + p.omega[j] * p.radius[j];
      const double delta = rsum - dist, vrx = p.vx[i] - p.vx[j], vry = p.vy[i] - p.vy[j];
      ContactForce f;
      if constexpr (has_shear_spring(kLaw))
        f = contact_force_history(delta, nx, ny, vrx, vry, w_sum, m_eff, cp.beta_p, cp.mu_p, cp, s.dt, s.shear_x[k],
                                  s.shear_y[k]);
      else {
        static_assert(kLaw == ContactLaw::kViscous || kLaw == ContactLaw::kViscousRolling,
                      "scalar.cpp: a contact law without its branch");
        f = contact_force(delta, nx, ny, vrx, vry, w_sum, m_eff, cp.beta_p, cp.mu_p, cp);
      }
      if constexpr (has_rolling(kLaw)) {  // the rolling torque: + on i, - on j
        const double t_roll = rolling_resistance(rolling_radius(p.radius[i], p.radius[j]), p.omega[i] - p.omega[j],
                                                 f.f_n, cp, s.dt, s.roll[k]);
        p.torque[i] += t_roll;
        p.torque[j] -= t_roll;
      }
      p.fx[i] += f.fx;
      p.fy[i] += f.fy;
      p.fx[j] -= f.fx;
      p.fy[j] -= f.fy;
      p.torque[i] += -p.radius[i] * f.t_cross;
      p.torque[j] += -p.radius[j] * f.t_cross;
      if (log) log->push_back({static_cast<uint32_t>(i), j, f.fx, f.fy});
    }
  }
}

template void compute<ContactLaw::kViscous>(ParticleArrays&, const NeighborList&, const ContactParams&, PairState,
                                            std::vector<PairContact>*, int, KernelScratch&);
template void compute<ContactLaw::kSpring>(ParticleArrays&, const NeighborList&, const ContactParams&, PairState,
                                           std::vector<PairContact>*, int, KernelScratch&);
template void compute<ContactLaw::kViscousRolling>(ParticleArrays&, const NeighborList&, const ContactParams&,
                                                   PairState, std::vector<PairContact>*, int, KernelScratch&);
template void compute<ContactLaw::kSpringRolling>(ParticleArrays&, const NeighborList&, const ContactParams&,
                                                  PairState, std::vector<PairContact>*, int, KernelScratch&);

}  // namespace dem::kernels::scalar

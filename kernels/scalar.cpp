// Owns: the scalar reference contact kernel: the plainest correct loop over the half neighbour list, with and
// without contact history. Not here: anything clever. Every other kernel is tested against this one; keep it
// short and obvious.
#include <cmath>

#include "kernels/contact_kernel.hpp"
#include "kernels/kernel_list.hpp"

namespace dem::kernels::scalar {
namespace {

// The loop both laws share. law(k, delta, nx, ny, vrx, vry, w_sum, m_eff) returns the ContactForce of list
// entry k; apart(k) is called for an entry whose pair does not touch.
template <class Law, class Apart>
void each_contact(ParticleArrays& p, const NeighborList& nl, std::vector<PairContact>* log, Law&& law,
                  Apart&& apart) {
  const std::size_t n = p.size();
  for (std::size_t i = 0; i < n; ++i) {
    for (uint32_t k = nl.offsets[i]; k < nl.offsets[i + 1]; ++k) {
      const uint32_t j = nl.neighbors[k];
      const double dx = p.x[i] - p.x[j];
      const double dy = p.y[i] - p.y[j];
      const double rsum = p.radius[i] + p.radius[j];
      const double rsq = dx * dx + dy * dy;
      if (rsq >= rsum * rsum) {
        apart(k);
        continue;
      }
      const double dist = std::sqrt(rsq);
      const double nx = dx / dist, ny = dy / dist;
      const double m_eff = reduced_mass(p.mass[i], p.mass[j]);
      const double w_sum = p.omega[i] * p.radius[i] + p.omega[j] * p.radius[j];
      const ContactForce f = law(k, rsum - dist, nx, ny, p.vx[i] - p.vx[j], p.vy[i] - p.vy[j], w_sum, m_eff);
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

}  // namespace

// One thread whatever `threads` says; no scratch.
void compute(ParticleArrays& p, const NeighborList& nl, const ContactParams& cp, std::vector<PairContact>* log,
             int /*threads*/, KernelScratch& /*scratch*/) {
  each_contact(
      p, nl, log,
      [&cp](uint32_t, double delta, double nx, double ny, double vrx, double vry, double w_sum, double m_eff) {
        return contact_force(delta, nx, ny, vrx, vry, w_sum, m_eff, cp.beta_p, cp.mu_p, cp);
      },
      [](uint32_t) {});
}

void compute_history(ParticleArrays& p, const NeighborList& nl, const ContactParams& cp, PairShear s,
                     std::vector<PairContact>* log, int /*threads*/, KernelScratch& /*scratch*/) {
  each_contact(
      p, nl, log,
      [&cp, s](uint32_t k, double delta, double nx, double ny, double vrx, double vry, double w_sum, double m_eff) {
        return contact_force_history(delta, nx, ny, vrx, vry, w_sum, m_eff, cp.beta_p, cp.mu_p, cp, s.dt, s.x[k],
                                     s.y[k]);
      },
      [s](uint32_t k) { s.x[k] = s.y[k] = 0.0; });
}

}  // namespace dem::kernels::scalar

// Owns: resizing, appending and permuting the SoA particle arrays.
// Not here: the ordering itself (cell_list.cpp).
#include "engine/particles.hpp"
#include <numbers>

namespace dem {

void ParticleArrays::resize(std::size_t n) {
  for_each_array([n](auto& a) { a.resize(n); });
}

void ParticleArrays::set_mass_properties(std::size_t i, double rho) {
  const double d = 2.0 * radius[i];
  mass[i] = rho * std::numbers::pi * d * d / 4.0;  // disk: per unit thickness
  inv_mass[i] = 1.0 / mass[i];
  inv_inertia[i] = 8.0 / (mass[i] * d * d);  // J = m d^2 / 8
}

std::size_t ParticleArrays::add(double x0, double y0, double diameter, double rho, int32_t grain_id) {
  const std::size_t i = size();
  resize(i + 1);
  x[i] = x0; y[i] = y0;
  vx[i] = vy[i] = omega[i] = fx[i] = fy[i] = torque[i] = fx_old[i] = fy_old[i] = torque_old[i] = 0.0;
  radius[i] = 0.5 * diameter;
  set_mass_properties(i, rho);
  id[i] = grain_id;
  reinserted[i] = 0;
  return i;
}

void ParticleArrays::permute(const std::vector<uint32_t>& order) {
  for_each_array([&order](auto& a) {
    auto tmp = a;
    for (std::size_t k = 0; k < order.size(); ++k) a[k] = tmp[order[k]];
  });
}

}  // namespace dem

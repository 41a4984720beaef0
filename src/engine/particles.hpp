// Owns: ParticleArrays, the structure-of-arrays particle state (one contiguous aligned array per field).
// Not here: how particles are created (insertion.hpp) or ordered (cell_list.hpp).
#pragma once
#include <cstdint>
#include <cstddef>
#include "core/aligned.hpp"

namespace dem {

struct ParticleArrays {
  // Units: d = rho = g = 1 (docs/MODEL.md). Lengths [d], velocities [sqrt(g d)], masses [rho d^2].
  AlignedVector<double> x, y;          // centre [d]
  AlignedVector<double> vx, vy;        // velocity [sqrt(g d)]
  AlignedVector<double> omega;         // angular velocity [sqrt(g/d)], counter-clockwise positive
  AlignedVector<double> fx, fy;        // accumulated force [rho g d^2]
  AlignedVector<double> torque;        // accumulated torque [rho g d^3]
  AlignedVector<double> fx_old, fy_old, torque_old;  // previous step's forces (velocity predictor)
  AlignedVector<double> radius;        // [d]
  AlignedVector<double> mass;          // m = rho pi d_i^2 / 4
  AlignedVector<double> inv_mass;      // 1/m
  AlignedVector<double> inv_inertia;   // 1/J, J = m d_i^2 / 8
  AlignedVector<int32_t> id;           // stable identity; arrays are permuted by the cell sort
  AlignedVector<uint8_t> reinserted;   // 1 once a grain has been reinserted at the top (for pictures)

  std::size_t size() const { return x.size(); }
  void resize(std::size_t n);
  // Appends a grain at rest with diameter d_i and density rho; returns its index.
  std::size_t add(double x0, double y0, double diameter, double rho, int32_t grain_id);
  // Sets mass, inverse mass and inverse inertia of grain i from its radius.
  void set_mass_properties(std::size_t i, double rho);
  // Applies new_index -> old_index permutation `order` to every array (all of them, so none is forgotten).
  void permute(const std::vector<uint32_t>& order);

  // Calls f(array) on every per-particle array; keeps resize/permute/checkpointing in step with the fields.
  template <class F>
  void for_each_array(F&& f) {
    f(x); f(y); f(vx); f(vy); f(omega); f(fx); f(fy); f(torque); f(fx_old); f(fy_old); f(torque_old);
    f(radius); f(mass); f(inv_mass); f(inv_inertia); f(id); f(reinserted);
  }
};

}  // namespace dem

// Owns: dense_packing(), a random dense polydisperse packing in an open silo, built in code in O(N), for the
// kernel tests and benchmarks (bench/ includes it). Not here: physics; fills that settle (insertion.cpp).
//
// Grains sit on a jittered triangular lattice of spacing 1 [d] from the base up. Radii are fitted in index
// order: each grain grows to touch its tightest earlier lattice neighbour with a small overlap (<= 2e-3 d,
// like a loaded pile) or, for a tenth of the pairs, stops short of it: ~1 contact per grain, as in a pile.
// The bottom row touches the base; over the orifice it is lowered onto the two edges. On top, a chain of
// r = 1/2 grains at dyadic positions touches its neighbours and both side walls exactly (rsq == rsum^2,
// x - r == -W/2 in floating point): the contact test must agree on "exactly touching = no contact".
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "engine/particles.hpp"
#include "core/rng.hpp"
#include "engine/silo_geometry.hpp"

namespace dem::test {

struct DensePacking {
  ParticleArrays p;
  SiloGeometry g;
};

constexpr double kPackingRMin = 0.44;  // [d] smallest fitted radius (draws are [0.45, 0.55]; a fit may cut 0.01)

// n grains in a silo of integer width `width` [d] with an open orifice of width `orifice` [d].
// moving: fraction of grains given random velocities (the others rest, so some contacts have v_t = 0).
inline DensePacking dense_packing(std::size_t n, int width, double orifice, uint64_t seed, double moving = 0.9) {
  DensePacking out{ParticleArrays{}, SiloGeometry{static_cast<double>(width), orifice, 5.0, true}};
  ParticleArrays& p = out.p;
  Rng rng(seed);
  const double hw = 0.5 * width, ho = 0.5 * orifice;
  const std::size_t chain = static_cast<std::size_t>(width);  // r = 1/2 grains spanning wall to wall
  const std::size_t lattice = n > chain ? n - chain : 0;
  const int per_row = width - 1;
  const double row_h = std::sqrt(3.0) / 2.0;  // [d] triangular lattice row spacing
  for (std::size_t k = 0; k < lattice; ++k) {
    const int row = static_cast<int>(k / per_row), col = static_cast<int>(k % per_row);
    // row 0 at half-integer x, so the first grain over the orifice (x = +-6.5 for D = 14) reaches an edge
    double x = -hw + 1.0 + col + (row % 2 ? 0.0 : 0.5) + rng.uniform(-0.01, 0.01);
    double y = 0.5 + row * row_h + rng.uniform(-0.01, 0.01);
    double r = 0.55;  // [d] largest radius; the fit below shrinks it onto the neighbours
    if (row == 0) {
      const double ex = x - std::copysign(ho, x);  // from the nearer orifice edge
      if (std::fabs(x) >= ho) {
        r = y + rng.uniform(0.0, 2e-3);  // resting on the base
      } else if (std::fabs(ex) >= r - 0.01) {
        r = 0.45;  // [d] over the hole, away from the edges: falls through, never binds a neighbour
      }
    }
    r = std::min(r, hw - std::fabs(x) + rng.uniform(0.0, 2e-3));  // touching a side wall at most lightly
    // fit to the earlier lattice neighbours (same row left, the row below)
    const std::size_t lo = k > static_cast<std::size_t>(per_row) + 2 ? k - per_row - 2 : 0;
    for (std::size_t j = lo; j < k; ++j) {
      const double dx = x - p.x[j], dy = y - p.y[j];
      const double dist = std::sqrt(dx * dx + dy * dy);
      if (dist > 1.3) continue;
      const double u = rng.uniform();
      const double overlap = u < 0.1 ? -rng.uniform(0.0, 0.05) : rng.uniform(0.0, 2e-3);  // [d] gap or contact
      r = std::min(r, dist - p.radius[j] + overlap);
    }
    r = std::max(r, kPackingRMin);
    if (row == 0 && std::fabs(x) < ho) {
      const double ex = x - std::copysign(ho, x);
      if (std::fabs(ex) < r - 0.01) y = std::sqrt((r - 1e-3) * (r - 1e-3) - ex * ex);  // on the edge, 1e-3 d overlap
    }
    p.add(x, y, 2.0 * r, 1.0, static_cast<int32_t>(k));
  }
  double top = 0.0;
  for (std::size_t k = 0; k < p.size(); ++k) top = std::max(top, p.y[k] + p.radius[k]);
  const double y_chain = std::ceil(top) + 1.0;  // integer: exact
  for (std::size_t c = 0; c < chain && p.size() < n; ++c)
    p.add(-hw + 0.5 + static_cast<double>(c), y_chain, 1.0, 1.0, static_cast<int32_t>(p.size()));
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (rng.uniform() >= moving) continue;
    p.vx[k] = rng.uniform(-1.0, 1.0);   // [sqrt(g d)]
    p.vy[k] = rng.uniform(-1.0, 1.0);
    p.omega[k] = rng.uniform(-2.0, 2.0);  // [sqrt(g/d)]
  }
  return out;
}

}  // namespace dem::test

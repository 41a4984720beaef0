// Owns: fill placement and re-insertion sampling.
// Not here: when to reinsert (simulation.cpp).
#include "engine/insertion.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/config.hpp"

namespace dem {

namespace {

// fill.protocol = "dense": rows of a hexagonal lattice of spacing d_max + gap (every neighbour at that distance),
// even rows of per_row sites, odd rows of per_row - 1, each row centred; each grain at a random point of the disk
// of radius (spacing - d)/2 around its site, so no two overlap. 2/sqrt(3) denser than the square boxes.
ParticleArrays hex_fill(const SimConfig& cfg, Rng& rng) {
  const double box = cfg.particles_diameter_max + cfg.fill_lattice_gap;
  const int per_row = static_cast<int>(std::floor(cfg.silo_width / box));
  if (per_row < 2) throw InsertionError("silo.width: narrower than two fill sites");
  const double row_dy = 0.5 * std::sqrt(3.0) * box;
  const int64_t n = cfg.particles_count;
  ParticleArrays p;
  int32_t next_id = 0;
  auto sites = [&](int64_t row) { return row % 2 == 0 ? per_row : per_row - 1; };
  int64_t row = 0;
  for (; next_id < n; ++row) {
    const int m = sites(row);
    const int64_t left = n - next_id;
    std::vector<int> cols(m);
    for (int k = 0; k < m; ++k) cols[k] = k;
    if (left < m)  // the top row: a random subset of its sites
      for (int k = m - 1; k > 0; --k) std::swap(cols[k], cols[static_cast<int>(rng.uniform() * (k + 1))]);
    const int take = left < m ? static_cast<int>(left) : m;
    const double x0 = -0.5 * m * box;
    for (int k = 0; k < take; ++k) {
      const double d = rng.uniform(cfg.particles_diameter_min, cfg.particles_diameter_max);
      const double reach = 0.5 * (box - d);
      double ux, uy;
      do {
        ux = rng.uniform(-1.0, 1.0);
        uy = rng.uniform(-1.0, 1.0);
      } while (ux * ux + uy * uy > 1.0);
      p.add(x0 + (cols[k] + 0.5) * box + reach * ux, 0.5 * box + row * row_dy + reach * uy, d, cfg.particles_density,
            next_id++);
    }
  }
  return p;
}

}  // namespace

ParticleArrays random_fill(const SimConfig& cfg, Rng& rng) {
  if (cfg.fill_protocol == "dense") return hex_fill(cfg, rng);
  const double box = cfg.particles_diameter_max + cfg.fill_lattice_gap;
  const int per_row = static_cast<int>(std::floor(cfg.silo_width / box));
  if (per_row < 1) throw InsertionError("silo.width: narrower than one fill box");
  const double row_x0 = -0.5 * per_row * box;  // rows centred in the silo
  const int64_t n = cfg.particles_count;
  ParticleArrays p;
  const int64_t full_rows = n / per_row;
  const int64_t last = n % per_row;
  std::vector<int> last_row_boxes(per_row);
  for (int k = 0; k < per_row; ++k) last_row_boxes[k] = k;
  for (int k = per_row - 1; k > 0; --k)  // Fisher-Yates with our RNG (std::shuffle is not portable)
    std::swap(last_row_boxes[k], last_row_boxes[static_cast<int>(rng.uniform() * (k + 1))]);
  int32_t next_id = 0;
  auto place = [&](int64_t row, int col) {
    const double d = rng.uniform(cfg.particles_diameter_min, cfg.particles_diameter_max);
    const double free = box - d;  // room to jitter inside the box
    const double x = row_x0 + (col + 0.5) * box + rng.uniform(-0.5, 0.5) * free;
    const double y = (row + 0.5) * box + rng.uniform(-0.5, 0.5) * free;
    p.add(x, y, d, cfg.particles_density, next_id++);
  };
  for (int64_t row = 0; row < full_rows; ++row)
    for (int col = 0; col < per_row; ++col) place(row, col);
  for (int64_t k = 0; k < last; ++k) place(full_rows, last_row_boxes[k]);
  return p;
}

void reinsert_grain(ParticleArrays& p, std::size_t i, double half_width, double y_lo, double height,
                    int64_t max_attempts, double d_max, Rng& rng) {
  const double r = p.radius[i];
  const std::size_t n = p.size();
  for (int64_t attempt = 0; attempt < max_attempts; ++attempt) {
    const double x = rng.uniform(-half_width + r, half_width - r);
    const double y = rng.uniform(y_lo + r, y_lo + height - r);
    bool free = true;
    for (std::size_t j = 0; j < n && free; ++j) {
      if (j == i || std::fabs(p.y[j] - y) > r + 0.5 * d_max) continue;
      const double dx = p.x[j] - x, dy = p.y[j] - y, rs = r + p.radius[j];
      free = dx * dx + dy * dy >= rs * rs;
    }
    if (!free) continue;
    p.x[i] = x; p.y[i] = y;
    p.vx[i] = p.vy[i] = p.omega[i] = 0.0;
    p.reinserted[i] = 1;
    return;
  }
  throw InsertionError("insertion: no free spot for grain " + std::to_string(p.id[i]) + " after " +
                       std::to_string(max_attempts) + " attempts in the band y = [" + std::to_string(y_lo) + ", " +
                       std::to_string(y_lo + height) + "]; raise insertion.band_height");
}

}  // namespace dem

// Owns: fill placement and re-insertion sampling.
// Not here: when to reinsert (simulation.cpp).
#include "engine/insertion.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "core/particle_sizes.hpp"
#include "engine/silo_geometry.hpp"

namespace dem {

namespace {

// [1] gaussian draws before draw_diameter gives up; validate() demands an acceptance of at least 1 %, so a
// grain needs more than this only with probability 0.99^1e6: this stops a loop on an unvalidated config.
constexpr int64_t kMaxGaussianDraws = 1000000;

double draw_gaussian(const SimConfig& cfg, Rng& rng) {
  for (int64_t k = 0; k < kMaxGaussianDraws; ++k) {
    const double u1 = 1.0 - rng.uniform(), u2 = rng.uniform();  // u1 in (0, 1]: log(u1) finite
    const double z = std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
    const double d = cfg.particles_gaussian_mean + cfg.particles_gaussian_sd * z;
    if (d >= cfg.particles_diameter_min && d <= cfg.particles_diameter_max) return d;
  }
  throw InsertionError("particles.gaussian_mean: no gaussian draw fell in [particles.diameter_min, "
                       "particles.diameter_max] in " + std::to_string(kMaxGaussianDraws) + " tries");
}

// The fill lattice and the cell list are sized by particles.diameter_max: it must be the distribution's largest
// diameter (parse_config and apply_override resolve it; a SimConfig built in code may not have).
void check_resolved(const SimConfig& cfg) {
  if (cfg.particles_diameter_max != max_diameter(cfg) || cfg.particles_diameter_min != min_diameter(cfg))
    throw std::logic_error("random_fill: particles.diameter_min/max are not the bounds of particles.distribution = " +
                           cfg.particles_distribution + " (call resolve_particle_sizes)");
}

// fill.protocol = "dense": rows of a hexagonal lattice of spacing d_max + gap (every neighbour at that distance),
// even rows of per_row sites, odd rows of per_row - 1, each row centred; each grain at a random point of the disk
// of radius (spacing - d)/2 around its site, so no two overlap. 2/sqrt(3) denser than the square boxes.
ParticleArrays hex_fill(const SimConfig& cfg, Rng& rng) {
  const double box = cfg.particles_diameter_max + cfg.fill_lattice_gap;
  const int per_row = static_cast<int>(std::floor(cfg.silo_width / box));
  if (per_row < 2) throw InsertionError("silo.width: narrower than two fill sites");
  const double row_dy = 0.5 * std::sqrt(3.0) * box;
  const SiloGeometry walls = SiloGeometry::of(cfg);
  const int64_t n = cfg.particles_count;
  ParticleArrays p;
  int32_t next_id = 0;
  auto sites = [&](int64_t row) { return row % 2 == 0 ? per_row : per_row - 1; };
  int64_t row = 0;
  for (; next_id < n; ++row) {
    const int m = sites(row);
    const double x0 = -0.5 * m * box;
    const double y_site = 0.5 * box + row * row_dy;
    // The row's sites above the hopper walls (a grain placed at a site reaches at most box/2 from it); every
    // site for the flat base.
    std::vector<int> cols;
    for (int k = 0; k < m; ++k)
      if (walls.above_hopper_walls(x0 + (k + 0.5) * box, y_site) >= 0.5 * box) cols.push_back(k);
    const int free_sites = static_cast<int>(cols.size());
    const int64_t left = n - next_id;
    if (left < free_sites)  // the top row: a random subset of its sites
      for (int k = free_sites - 1; k > 0; --k) std::swap(cols[k], cols[static_cast<int>(rng.uniform() * (k + 1))]);
    const int take = left < free_sites ? static_cast<int>(left) : free_sites;
    for (int k = 0; k < take; ++k) {
      const double d = draw_diameter(cfg, rng);
      const double reach = 0.5 * (box - d);
      double ux, uy;
      do {
        ux = rng.uniform(-1.0, 1.0);
        uy = rng.uniform(-1.0, 1.0);
      } while (ux * ux + uy * uy > 1.0);
      p.add(x0 + (cols[k] + 0.5) * box + reach * ux, y_site + reach * uy, d, cfg.particles_density, next_id++);
    }
  }
  return p;
}

}  // namespace

double draw_diameter(const SimConfig& cfg, Rng& rng) {
  switch (size_distribution_of(cfg)) {
    case SizeDistribution::kUniform: return rng.uniform(cfg.particles_diameter_min, cfg.particles_diameter_max);
    case SizeDistribution::kBidisperse:
      return rng.uniform() < cfg.particles_fraction_small ? cfg.particles_diameter_small : cfg.particles_diameter_large;
    case SizeDistribution::kGaussian: return draw_gaussian(cfg, rng);
    case SizeDistribution::kMonodisperse: break;
  }
  return cfg.particles_diameter;
}

ParticleArrays random_fill(const SimConfig& cfg, Rng& rng) {
  check_resolved(cfg);
  if (cfg.fill_protocol == "dense") return hex_fill(cfg, rng);
  const double box = cfg.particles_diameter_max + cfg.fill_lattice_gap;
  const int per_row = static_cast<int>(std::floor(cfg.silo_width / box));
  if (per_row < 1) throw InsertionError("silo.width: narrower than one fill box");
  const double row_x0 = -0.5 * per_row * box;  // rows centred in the silo
  const int64_t n = cfg.particles_count;
  // Each row's boxes above the hopper walls (a grain in a box reaches at most box/2 (cos a + sin a) from its
  // centre along a wall's normal; every box for the flat base). Rows are filled in turn; the last row, the
  // first that holds more free boxes than grains are left (possibly none left), gets a random subset.
  const SiloGeometry walls = SiloGeometry::of(cfg);
  const double clearance = 0.5 * box * (walls.hopper_cos + walls.hopper_sin);
  std::vector<std::vector<int>> rows;
  int64_t left = n;
  for (int64_t row = 0;; ++row) {
    std::vector<int> cols;
    for (int k = 0; k < per_row; ++k)
      if (walls.above_hopper_walls(row_x0 + (k + 0.5) * box, (row + 0.5) * box) >= clearance) cols.push_back(k);
    const bool last_row = left < static_cast<int64_t>(cols.size());
    if (!last_row) left -= static_cast<int64_t>(cols.size());
    rows.push_back(std::move(cols));
    if (last_row) break;
  }
  std::vector<int>& last_row_boxes = rows.back();
  for (int k = static_cast<int>(last_row_boxes.size()) - 1; k > 0; --k)  // Fisher-Yates with our RNG (std::shuffle is not portable)
    std::swap(last_row_boxes[k], last_row_boxes[static_cast<int>(rng.uniform() * (k + 1))]);
  ParticleArrays p;
  int32_t next_id = 0;
  auto place = [&](int64_t row, int col) {
    const double d = draw_diameter(cfg, rng);
    const double free = box - d;  // room to jitter inside the box
    const double x = row_x0 + (col + 0.5) * box + rng.uniform(-0.5, 0.5) * free;
    const double y = (row + 0.5) * box + rng.uniform(-0.5, 0.5) * free;
    p.add(x, y, d, cfg.particles_density, next_id++);
  };
  const int64_t full_rows = static_cast<int64_t>(rows.size()) - 1;
  for (int64_t row = 0; row < full_rows; ++row)
    for (const int col : rows[row]) place(row, col);
  for (int64_t k = 0; k < left; ++k) place(full_rows, last_row_boxes[k]);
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

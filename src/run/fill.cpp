// Owns: the fill schedule, its expected length and the progress estimate (see fill.hpp).
#include "run/fill.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "sim/simulation.hpp"

namespace dem {
namespace {

// [1] packing fraction of a settled pile (measured: 10920 grains, W = 40, pile top at ~257 d: 0.837)
constexpr double kSettledPackingFraction = 0.83;
// [1] after the gravity ramp, a dense fill's energy reaches the default threshold within about this fraction of
// the schedule's length (measured: H = 250, settled_from ~46000 steps, fills of 62000-65000; silo_tiny ~0.03)
constexpr double kDenseSettleFraction = 0.35;
// [1] the pile counts as landed once its mean kinetic energy is this far below its peak (the fall's end: the drop
// fill at H = 250 peaks at ~18 near step 1e5 and is below 0.07 by step 1.4e5)
constexpr double kLandedDrop = 100.0;
// [steps] the drop protocol at D = 14, H = 250 (N = 10920): the mean of five measured fills, 238000-299000
// (seed 1 and bench/compare_fill.sh's four members, 2026-12-17)
constexpr int64_t kDropFillStepsH250 = 258000;

// Height [d] the top of the dense fill's lattice falls: lattice top minus the settled pile's height.
double fall_height(const SimConfig& cfg) {
  const double box = cfg.particles_diameter_max + cfg.fill_lattice_gap;
  const int per_row = std::max(2, static_cast<int>(std::floor(cfg.silo_width / box)));
  const double per_two_rows = 2.0 * per_row - 1.0;
  const double rows = std::ceil(2.0 * static_cast<double>(cfg.particles_count) / per_two_rows);
  const double top = box + (rows - 1.0) * 0.5 * std::sqrt(3.0) * box;
  const double a = cfg.particles_diameter_min, b = cfg.particles_diameter_max;
  const double mean_area = std::numbers::pi / 4.0 * (a * a + a * b + b * b) / 3.0;
  const double settled = static_cast<double>(cfg.particles_count) * mean_area / (kSettledPackingFraction * cfg.silo_width);
  return std::max(0.0, top - settled);
}

}  // namespace

FillSchedule FillSchedule::of(const SimConfig& cfg) {
  FillSchedule s;
  s.dense = cfg.fill_protocol == "dense";
  if (!s.dense) return s;
  s.boost = cfg.fill_gravity_boost;
  s.ramp_steps = cfg.fill_ramp_steps;
  s.boost_steps = cfg.fill_boost_steps;
  s.damping_factor = 1.0 / (1.0 + cfg.fill_damping * cfg.time_dt);
  if (s.boost_steps == 0 && cfg.time_gravity > 0.0) {
    const double t_fall = std::sqrt(2.0 * fall_height(cfg) / (s.boost * cfg.time_gravity));
    s.boost_steps = static_cast<int64_t>(std::ceil(1.3 * t_fall / cfg.time_dt));
  }
  return s;
}

double FillSchedule::gravity_factor(int64_t k) const {
  if (!dense || k >= boost_steps + ramp_steps) return 1.0;
  if (k < boost_steps) return boost;
  return boost + (1.0 - boost) * static_cast<double>(k - boost_steps) / static_cast<double>(ramp_steps);
}

void damp_velocities(ParticleArrays& p, double factor) {
  const std::size_t n = p.size();
  double *vx = p.vx.data(), *vy = p.vy.data(), *w = p.omega.data();
#pragma omp simd
  for (std::size_t i = 0; i < n; ++i) {
    vx[i] *= factor;
    vy[i] *= factor;
    w[i] *= factor;
  }
}

ContactParams fill_contact_params(const SimConfig& cfg) {
  if (cfg.fill_protocol != "dense") return make_contact_params(cfg);
  SimConfig c = cfg;
  c.contact_e_p = c.contact_e_w = cfg.fill_restitution;
  return make_contact_params(c);
}

int64_t expected_fill_steps(const SimConfig& cfg) {
  const FillSchedule s = FillSchedule::of(cfg);
  int64_t steps;
  if (s.dense)
    steps = std::max(cfg.fill_min_steps, static_cast<int64_t>((1.0 + kDenseSettleFraction) * s.settled_from()));
  else
    steps = static_cast<int64_t>(kDropFillStepsH250 * std::sqrt(static_cast<double>(cfg.particles_count) / 10920.0));
  const int64_t c = cfg.fill_check_every;
  return std::min(cfg.fill_max_steps, (steps + c - 1) / c * c);
}

FillEstimate::FillEstimate(const SimConfig& cfg)
    : must_reach_(std::max(cfg.fill_min_steps, FillSchedule::of(cfg).settled_from())),
      expected_(expected_fill_steps(cfg)),
      threshold_(cfg.fill_ke_threshold) {}

void FillEstimate::observe(int64_t k, double mean_ke) {
  k_last_ = k;
  e_last_ = mean_ke;
  if (k_land_ >= 0) {
    if (mean_ke < e_min_) {  // the settling's lower envelope: an avalanche's bump does not move it
      e_min_ = mean_ke;
      k_min_ = k;
    }
    return;
  }
  e_peak_ = std::max(e_peak_, mean_ke);
  if (mean_ke * kLandedDrop < e_peak_) {
    k_land_ = k_min_ = k;
    e_land_ = e_min_ = mean_ke;
  }
}

int64_t FillEstimate::to_go(int64_t k) const {
  const int64_t by_schedule = std::max<int64_t>(0, must_reach_ - k);
  const int64_t by_expectation = std::max<int64_t>(0, expected_ - k);
  int64_t by_energy = 0;
  if (k_last_ >= 0 && threshold_ > 0.0 && e_last_ > threshold_) {
    if (k_land_ >= 0 && k_min_ > k_land_ && e_min_ > 0.0) {  // landed: the lowest energy's decay, extrapolated
      const double rate = std::log(e_land_ / e_min_) / static_cast<double>(k_min_ - k_land_);  // [1/step]
      by_energy = std::max<int64_t>(0, static_cast<int64_t>(std::log(e_min_ / threshold_) / rate) - (k - k_min_));
    } else if (k_land_ >= 0) {  // landed, no lower energy since: as many steps again as since the landing
      by_energy = k - k_land_;
    } else if (by_expectation == 0) {  // past the expected length and still falling: as many steps again
      by_energy = k;
    }
  }
  return std::max<int64_t>({by_schedule, by_expectation, by_energy, 0});
}

}  // namespace dem

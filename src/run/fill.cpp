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
constexpr int64_t kDropFillStepsH250 = 299000;  // [steps] the drop protocol at D = 14, H = 250 (N = 10920)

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
      threshold_(cfg.fill_ke_threshold) {}

void FillEstimate::observe(int64_t k, double mean_ke) {
  k_prev_ = k_last_;
  e_prev_ = e_last_;
  k_last_ = k;
  e_last_ = mean_ke;
}

int64_t FillEstimate::to_go(int64_t k) const {
  const int64_t by_schedule = std::max<int64_t>(0, must_reach_ - k);
  int64_t by_energy = k;  // not decaying (or not measured twice yet): as many steps again
  if (k_prev_ >= 0 && e_last_ > 0.0 && e_prev_ > e_last_ && threshold_ > 0.0) {
    if (e_last_ <= threshold_) {
      by_energy = 0;
    } else {
      const double rate = std::log(e_prev_ / e_last_) / static_cast<double>(k_last_ - k_prev_);  // [1/step]
      by_energy = static_cast<int64_t>(std::log(e_last_ / threshold_) / rate) - (k - k_last_);
    }
  }
  return std::max<int64_t>({by_schedule, by_energy, 0});
}

}  // namespace dem

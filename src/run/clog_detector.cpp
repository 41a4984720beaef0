// Owns: the clog rule and the unclogging protocol: the growing kicks, then the move to the top (clog_detector.hpp).
// Not here: the avalanche table and statistics (avalanches.cpp), the checkpoint (checkpoint.cpp walks ClogState).
#include "run/clog_detector.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace dem {

ClogDetector::ClogDetector(const SimConfig& cfg)
    : window_steps_(static_cast<int64_t>(std::ceil(cfg.clog_window / cfg.time_dt))),
      ke_threshold_(cfg.clog_ke_threshold),
      radius_sq_(std::pow(0.5 * cfg.silo_orifice_width + cfg.clog_region, 2)),
      reach_(cfg.clog_region),
      y_floor_(-cfg.particles_diameter_max),
      kick_speed_(cfg.clog_kick_speed),
      kick_growth_(cfg.clog_kick_growth),
      kick_max_(cfg.clog_kick_max),
      max_kicks_(cfg.clog_max_kicks) {}

double ClogDetector::region_radius_sq(const ParticleArrays& p) const {
  double nearest_sq = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.y[i] <= y_floor_) continue;
    nearest_sq = std::min(nearest_sq, p.x[i] * p.x[i] + p.y[i] * p.y[i]);
  }
  if (nearest_sq < radius_sq_) return radius_sq_;  // today's region holds a grain: it is the region
  return std::pow(std::sqrt(nearest_sq) + reach_, 2);  // infinite when no grain is above the floor: empty
}

ClogDetector::RegionEnergy ClogDetector::region_energy(const ParticleArrays& p, double r_sq) const {
  double e = 0.0;
  int64_t n = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!in_disk(p.x[i], p.y[i], r_sq)) continue;
    e += 0.5 * p.mass[i] * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i]);
    ++n;
  }
  return {n > 0 ? e / static_cast<double>(n) : 0.0, n};
}

double ClogDetector::kick_speed(int64_t kick) const {
  double speed = kick_speed_;
  for (int64_t k = 1; k < kick && speed < kick_max_; ++k) speed *= kick_growth_;
  return std::min(speed, kick_max_);
}

// Each region grain, in memory order, gets a velocity increment uniform in the disk of radius `speed`
// (rejection sampling from the run's RNG: deterministic, and in the checkpoint with the RNG's state).
void ClogDetector::kick(Simulation& sim, double speed, double r_sq) const {
  ParticleArrays& p = sim.particles_mut();
  Rng& rng = sim.rng();
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!in_disk(p.x[i], p.y[i], r_sq)) continue;
    double ux, uy;
    do {
      ux = rng.uniform(-1.0, 1.0);
      uy = rng.uniform(-1.0, 1.0);
    } while (ux * ux + uy * uy > 1.0);
    p.vx[i] += speed * ux;
    p.vy[i] += speed * uy;
  }
}

// In memory order; a moved grain lands in the band at the top, so it is not met again in this loop.
int64_t ClogDetector::remove_region(Simulation& sim, double r_sq) const {
  int64_t n = 0;
  for (std::size_t i = 0; i < sim.particles().size(); ++i) {
    if (!in_disk(sim.particles().x[i], sim.particles().y[i], r_sq)) continue;
    sim.reinsert_at_top(i);
    ++n;
  }
  return n;
}

void ClogDetector::after_step(Simulation& sim, ClogState& st) const {
  const auto& exits = sim.exits();
  const int64_t step = sim.step_count();
  if (st.clogged()) {
    ClogRecord& c = st.clogs.back();
    if (exits.size() > c.exits_at) {  // the flow is back: the clog ends at its first exit
      c.end_step = exits[c.exits_at].step;
      return;
    }
    if (step - c.last_kick_step < window_steps_) return;
    const double r_sq = region_radius_sq(sim.particles());
    const RegionEnergy r = region_energy(sim.particles(), r_sq);
    if (r.grains == 0 || r.mean_ke >= ke_threshold_) return;
    if (max_kicks_ > 0 && c.kicks >= max_kicks_) {
      ++c.removals;
      c.removed += remove_region(sim, r_sq);
    } else {
      ++c.kicks;
      kick(sim, kick_speed(c.kicks), r_sq);
    }
    c.last_kick_step = step;
    return;
  }
  const int64_t last_exit = exits.empty() ? sim.open_step() : exits.back().step;
  if (step - last_exit < window_steps_) return;
  const double r_sq = region_radius_sq(sim.particles());
  const RegionEnergy r = region_energy(sim.particles(), r_sq);
  if (r.grains == 0 || r.mean_ke >= ke_threshold_) return;
  st.clogs.push_back({last_exit, step, -1, step, 1, r.grains, 0, 0, exits.size()});
  kick(sim, kick_speed(1), r_sq);
}

}  // namespace dem

// Owns: the guard scan and its wording.
// Not here: the schedule (run_driver.cpp: every run.max_overlap_check_every steps and before each checkpoint).
#include "sim/guards.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <vector>

#include "core/io.hpp"
#include "core/particle_sizes.hpp"

namespace dem {
namespace {

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

// dt against the collision time of the distribution's smallest pair, the usual culprit of every guard, and against
// the rolling spring's period when it is on (the stiffest spring a torque sees).
std::string dt_cause(const SimConfig& cfg) {
  const double tc = cfg.collision_time_smallest_pair();
  std::string cause = "time.dt = " + fmt(cfg.time_dt) + " too large for contact.k_n = " + fmt(cfg.contact_k_n) +
                      " (dt = t_c/" + fmt(tc / cfg.time_dt) + ", t_c = " + fmt(tc) +
                      " for two grains of the smallest diameter " + fmt(min_diameter(cfg)) + ")";
  const double tr = cfg.rolling_period_smallest_grain();
  if (std::isfinite(tr))
    cause += " or contact.k_r = " + fmt(cfg.contact_k_r) + " (dt = T_r/" + fmt(tr / cfg.time_dt) + ", T_r = " + fmt(tr) + ")";
  return cause;
}

}  // namespace

std::string GuardViolation::message() const {
  return "physics guard at step " + std::to_string(step) + ": grain " + std::to_string(id) + " " + what + "; " +
         cause;
}

std::optional<GuardViolation> check_physics(const Simulation& sim, double domain_top) {
  const ParticleArrays& p = sim.particles();
  const SimConfig& cfg = sim.config();
  const SiloGeometry& g = sim.geometry();
  const int64_t step = sim.step_count();
  const std::size_t n = p.size();
  using K = GuardViolation::Kind;

  for (std::size_t i = 0; i < n; ++i) {
    const double vals[] = {p.x[i], p.y[i], p.vx[i], p.vy[i], p.omega[i], p.fx[i], p.fy[i], p.torque[i]};
    static constexpr const char* kNames[] = {"x", "y", "vx", "vy", "omega", "fx", "fy", "torque"};
    for (std::size_t k = 0; k < std::size(vals); ++k)
      if (!std::isfinite(vals[k]))
        return GuardViolation{K::kNonFinite, step, p.id[i], -1, std::string("has ") + kNames[k] + " = " + fmt(vals[k]),
                              "likely cause: " + dt_cause(cfg) + ", or two grains at the same point"};
  }

  const double hw = 0.5 * g.width;
  const double ceiling = kCeilingFactor * std::max(domain_top, 1.0);
  for (std::size_t i = 0; i < n; ++i) {
    const double x = p.x[i], y = p.y[i];
    std::string where;
    if (std::fabs(x) > hw) where = "is outside the side walls at x = " + fmt(x) + " (|x| > W/2 = " + fmt(hw) + ")";
    else if (!g.orifice_open && y < 0.0) where = "is below the closed base at y = " + fmt(y);
    else if (g.orifice_open && y < 0.0 && std::fabs(x) - g.half_open() - p.radius[i] > kBelowBaseSlope * -y)
      where = "is below the closed part of the base at (" + fmt(x) + ", " + fmt(y) + "), not under the opening";
    else if (g.orifice_open && y < -g.exit_depth) where = "is below the exit at y = " + fmt(y) + " but was not removed";
    else if (g.below_hopper_wall(x, y))
      where = "is below a hopper wall at (" + fmt(x) + ", " + fmt(y) + ") (silo.hopper_angle = " +
              fmt(g.hopper_angle) + ": the wall is at y = " + fmt((std::fabs(x) - 0.5 * g.orifice_width) *
                                                                   g.hopper_sin / g.hopper_cos) + " there)";
    else if (y > ceiling) where = "is above the domain at y = " + fmt(y) + " (limit " + fmt(ceiling) + ")";
    if (!where.empty())
      return GuardViolation{K::kOutside, step, p.id[i], -1, where,
                            "likely cause: it tunnelled through a wall (" + dt_cause(cfg) +
                                ", or contact.k_n too soft), or a bad wall / orifice geometry"};
  }

  const double limit = cfg.run_max_overlap;  // [d], d = 1
  const NeighborList& nl = sim.neighbor_list();
  if (nl.offsets.size() == n + 1) {
    for (std::size_t i = 0; i < n; ++i)
      for (uint32_t k = nl.offsets[i]; k < nl.offsets[i + 1]; ++k) {
        const uint32_t j = nl.neighbors[k];
        const double dist = std::hypot(p.x[i] - p.x[j], p.y[i] - p.y[j]);
        const double overlap = p.radius[i] + p.radius[j] - dist;
        if (overlap > limit)
          return GuardViolation{K::kOverlap, step, p.id[i], p.id[j],
                                "overlaps grain " + std::to_string(p.id[j]) + " by " + fmt(overlap) +
                                    " d (run.max_overlap = " + fmt(limit) + " d)",
                                "likely cause: " + dt_cause(cfg) + ", or contact.k_n too soft for the load " +
                                    "(a static pile of depth h overlaps by ~ rho g h d / k_n)"};
      }
  }
  for (std::size_t i = 0; i < n; ++i) {
    double overlap = 0.0;
    const char* wall = "a wall";
    for_each_wall_overlap(g, p.x[i], p.y[i], p.radius[i], [&](WallPart part, double delta, double, double, double, double) {
      if (delta > overlap) overlap = delta, wall = wall_part_name(part);
    });
    if (overlap > limit)
      return GuardViolation{K::kWallOverlap, step, p.id[i], -1,
                            std::string("overlaps ") + wall + " by " + fmt(overlap) + " d (run.max_overlap = " +
                                fmt(limit) + " d)",
                            "likely cause: " + dt_cause(cfg) + ", or a bad wall (contact.e_w, contact.k_n)"};
  }

  if (cfg.time_gravity > 0.0) {
    const double ke_per_mass_max = kEnergyBlowUpFactor * cfg.time_gravity * (domain_top + g.exit_depth);
    for (std::size_t i = 0; i < n; ++i) {
      const double e = 0.5 * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] +
                              p.omega[i] * p.omega[i] / (p.inv_inertia[i] * p.mass[i]));
      if (e > ke_per_mass_max)
        return GuardViolation{K::kEnergy, step, p.id[i], -1,
                              "has kinetic energy per unit mass " + fmt(e) + " > " + fmt(kEnergyBlowUpFactor) +
                                  " g (top + exit_depth) = " + fmt(ke_per_mass_max) + " (energy blow-up)",
                              "likely cause: " + dt_cause(cfg) + " (numerical instability)"};
    }
  }
  return std::nullopt;
}

std::string state_dump_csv(const Simulation& sim, const std::string& reason) {
  const ParticleArrays& p = sim.particles();
  std::vector<std::size_t> by_id(p.size());
  for (std::size_t k = 0; k < p.size(); ++k) by_id[static_cast<std::size_t>(p.id[k])] = k;
  std::ostringstream s;
  s.precision(17);
  s << "# silodem state dump at step " << sim.step_count() << ": " << reason << "\n";
  s << "id,x,y,vx,vy,omega,fx,fy,torque,radius,mass\n";
  for (std::size_t k : by_id)
    s << p.id[k] << ',' << p.x[k] << ',' << p.y[k] << ',' << p.vx[k] << ',' << p.vy[k] << ',' << p.omega[k] << ','
      << p.fx[k] << ',' << p.fy[k] << ',' << p.torque[k] << ',' << p.radius[k] << ',' << p.mass[k] << '\n';
  return s.str();
}

std::filesystem::path write_state_dump(const Simulation& sim, const GuardViolation& v,
                                       const std::filesystem::path& dir) {
  const auto path = dir / ("guard_dump_step" + std::to_string(v.step) + ".csv");
  write_file_atomic(path, state_dump_csv(sim, v.message()));
  return path;
}

}  // namespace dem

// Owns: the guard scan and its wording.
// Not here: the schedule (run_driver.cpp: every run.max_overlap_check_every steps and before each checkpoint).
#include "sim/guards.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <utility>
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

namespace {

using K = GuardViolation::Kind;

// First, because a NaN or an infinity poisons every test after it.
std::optional<GuardViolation> non_finite_grain(const ParticleArrays& p, int64_t step, const SimConfig& cfg) {
  static constexpr const char* kNames[] = {"x", "y", "vx", "vy", "omega", "fx", "fy", "torque"};
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double vals[] = {p.x[i], p.y[i], p.vx[i], p.vy[i], p.omega[i], p.fx[i], p.fy[i], p.torque[i]};
    for (std::size_t k = 0; k < std::size(vals); ++k)
      if (!std::isfinite(vals[k]))
        return GuardViolation{K::kNonFinite, step, p.id[i], -1, std::string("has ") + kNames[k] + " = " + fmt(vals[k]),
                              "likely cause: " + dt_cause(cfg) + ", or two grains at the same point"};
  }
  return std::nullopt;
}

// Where grain (x, y) of radius r is outside the silo, or "" when it is inside.
std::string outside_where(const SiloGeometry& g, double x, double y, double r, double ceiling) {
  const double hw = 0.5 * g.width;
  if (std::fabs(x) > hw) return "is outside the side walls at x = " + fmt(x) + " (|x| > W/2 = " + fmt(hw) + ")";
  if (!g.orifice_open && y < 0.0) return "is below the closed base at y = " + fmt(y);
  if (g.orifice_open && y < 0.0 && std::fabs(x) - g.half_open() - r > kBelowBaseSlope * -y)
    return "is below the closed part of the base at (" + fmt(x) + ", " + fmt(y) + "), not under the opening";
  if (g.orifice_open && y < -g.exit_depth) return "is below the exit at y = " + fmt(y) + " but was not removed";
  if (g.below_hopper_wall(x, y))
    return "is below a hopper wall at (" + fmt(x) + ", " + fmt(y) + ") (silo.hopper_angle = " + fmt(g.hopper_angle) +
           ": the wall is at y = " + fmt((std::fabs(x) - 0.5 * g.orifice_width) * g.hopper_sin / g.hopper_cos) +
           " there)";
  if (y > ceiling) return "is above the domain at y = " + fmt(y) + " (limit " + fmt(ceiling) + ")";
  return "";
}

std::optional<GuardViolation> grain_outside(const ParticleArrays& p, const SiloGeometry& g, int64_t step,
                                            const SimConfig& cfg, double domain_top) {
  const double ceiling = kCeilingFactor * std::max(domain_top, 1.0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    std::string where = outside_where(g, p.x[i], p.y[i], p.radius[i], ceiling);
    if (!where.empty())
      return GuardViolation{K::kOutside, step, p.id[i], -1, std::move(where),
                            "likely cause: it tunnelled through a wall (" + dt_cause(cfg) +
                                ", or contact.k_n too soft), or a bad wall / orifice geometry"};
  }
  return std::nullopt;
}

// Over the neighbour list's pairs, when the list is of these grains (it is not before the first build).
std::optional<GuardViolation> pair_overlap(const ParticleArrays& p, const NeighborList& nl, int64_t step,
                                           const SimConfig& cfg) {
  const double limit = cfg.run_max_overlap;  // [d], d = 1
  if (nl.offsets.size() != p.size() + 1) return std::nullopt;
  for (std::size_t i = 0; i < p.size(); ++i)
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
  return std::nullopt;
}

std::optional<GuardViolation> wall_overlap(const ParticleArrays& p, const SiloGeometry& g, int64_t step,
                                           const SimConfig& cfg) {
  const double limit = cfg.run_max_overlap;  // [d], d = 1
  for (std::size_t i = 0; i < p.size(); ++i) {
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
  return std::nullopt;
}

// Only under gravity: the bound is the energy of a fall from the domain top to the exit.
std::optional<GuardViolation> energy_blow_up(const ParticleArrays& p, const SiloGeometry& g, int64_t step,
                                             const SimConfig& cfg, double domain_top) {
  if (!(cfg.time_gravity > 0.0)) return std::nullopt;
  const double ke_per_mass_max = kEnergyBlowUpFactor * cfg.time_gravity * (domain_top + g.exit_depth);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double e = 0.5 * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] +
                            p.omega[i] * p.omega[i] / (p.inv_inertia[i] * p.mass[i]));
    if (e > ke_per_mass_max)
      return GuardViolation{K::kEnergy, step, p.id[i], -1,
                            "has kinetic energy per unit mass " + fmt(e) + " > " + fmt(kEnergyBlowUpFactor) +
                                " g (top + exit_depth) = " + fmt(ke_per_mass_max) + " (energy blow-up)",
                            "likely cause: " + dt_cause(cfg) + " (numerical instability)"};
  }
  return std::nullopt;
}

}  // namespace

std::optional<GuardViolation> check_physics(const Simulation& sim, double domain_top) {
  const ParticleArrays& p = sim.particles();
  const SimConfig& cfg = sim.config();
  const SiloGeometry& g = sim.geometry();
  const int64_t step = sim.step_count();
  if (auto v = non_finite_grain(p, step, cfg)) return v;
  if (auto v = grain_outside(p, g, step, cfg, domain_top)) return v;
  if (auto v = pair_overlap(p, sim.neighbor_list(), step, cfg)) return v;
  if (auto v = wall_overlap(p, g, step, cfg)) return v;
  return energy_blow_up(p, g, step, cfg, domain_top);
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

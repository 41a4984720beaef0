// Owns: grain-wall contact detection for the side walls, the base segments, the hopper walls and the orifice
// edges. Not here: the force law (contact_model.hpp); which grains are candidates (cell_list.cpp).
#include "engine/silo_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/config.hpp"

#include "engine/contact_history.hpp"

namespace dem {

SiloGeometry SiloGeometry::of(const SimConfig& cfg) {
  SiloGeometry g{cfg.silo_width, cfg.silo_orifice_width, cfg.silo_exit_depth, false};
  g.set_hopper_angle(cfg.silo_hopper_angle);
  return g;
}

void SiloGeometry::set_hopper_angle(double degrees) {
  hopper_angle = degrees;
  const double a = degrees * std::numbers::pi / 180.0;
  hopper_cos = degrees > 0.0 ? std::cos(a) : 1.0;
  hopper_sin = degrees > 0.0 ? std::sin(a) : 0.0;
}

double SiloGeometry::hopper_top() const {
  return hopper() ? 0.5 * (width - orifice_width) * hopper_sin / hopper_cos : 0.0;
}

double SiloGeometry::above_hopper_walls(double x, double y) const {
  if (!hopper()) return std::numeric_limits<double>::infinity();
  const double dx = std::fabs(x) - 0.5 * orifice_width;  // the walls are mirror images: fold x onto the right one
  return -dx * hopper_sin + y * hopper_cos;
}

bool SiloGeometry::below_hopper_wall(double x, double y) const {
  const double ax = std::fabs(x);
  return hopper() && y >= 0.0 && ax > 0.5 * orifice_width && ax <= 0.5 * width && above_hopper_walls(x, y) < 0.0;
}

bool SiloGeometry::near_wall(double x, double y, double r, double margin) const {
  const double reach = r + margin;
  const double hw = 0.5 * width;
  if (x - reach < -hw || x + reach > hw) return true;
  if (std::fabs(y) < reach) return true;  // base plane or an orifice edge (both at y = 0)
  if (hopper()) {  // within reach of either hopper wall's line (the infinite lines: a superset of the walls)
    const double foot = 0.5 * orifice_width;
    for (const double side : {-1.0, 1.0})
      if (std::fabs(-side * (x - side * foot) * hopper_sin + y * hopper_cos) < reach) return true;
  }
  return false;
}

namespace {

// Adds the force f of one wall contact at point (cx, cy) to grain i.
inline void add_wall_contact(ParticleArrays& p, uint32_t i, const ContactForce& f, double cx, double cy,
                             std::vector<WallContact>* log) {
  p.fx[i] += f.fx;
  p.fy[i] += f.fy;
  p.torque[i] += -p.radius[i] * f.t_cross;
  if (log) log->push_back({static_cast<int32_t>(i), f.fx, f.fy, cx, cy});
}

// Which wall a contact is on, for its spring's key: the part and the side of x = 0 its contact point is on
// (the left or right side wall, base segment, orifice edge or hopper wall). A grain sliding across x = 0 on a
// closed base (the fill) therefore starts a new spring there.
inline uint32_t wall_element(WallPart part, double cx) { return 2u * static_cast<uint32_t>(part) + (cx >= 0.0 ? 1u : 0u); }

}  // namespace

const char* wall_part_name(WallPart w) {
  switch (w) {
    case WallPart::kSideWall: return "a side wall";
    case WallPart::kBase: return "the base";
    case WallPart::kEdge: return "an orifice edge";
    case WallPart::kHopperWall: return "a hopper wall";
  }
  return "a wall";
}

namespace {

// The walls of one force evaluation under kLaw: a law with state finds each contact's springs (shear, rolling)
// by (grain id, wall element), advances them, and drops those of contacts that opened (WallSprings::finish_step). One function per law, not
// inlined into the switch below, and a const ContactForce in each branch, as the two overloads this replaced
// had: inlined, callgrind counted 3 % more instructions in the viscous walls, with one ContactForce assigned in
// either branch 0.4 % more (silo_tiny, compact).
template <ContactLaw kLaw>
[[gnu::noinline]] void add_wall_forces_of(ParticleArrays& p, const std::vector<uint32_t>& candidates,
                                          const SiloGeometry& g, const ContactParams& cp, const WallState& s,
                                          std::vector<WallContact>* log) {
  for (const uint32_t i : candidates)
    for_each_wall_overlap(g, p.x[i], p.y[i], p.radius[i],
                          [&](WallPart part, double delta, double nx, double ny, double cx, double cy) {
                            // the wall: normal n (unit, from wall to grain), overlap delta, at rest, infinite mass
                            if constexpr (kLaw == ContactLaw::kSpring) {
                              ShearSpring& xi = s.springs->find(wall_key(p.id[i], wall_element(part, cx)));
                              const ContactForce f =
                                  contact_force_history(delta, nx, ny, p.vx[i], p.vy[i], p.omega[i] * p.radius[i],
                                                        p.mass[i], cp.beta_w, cp.mu_w, cp, s.dt, xi.x, xi.y);
                              add_wall_contact(p, i, f, cx, cy, log);
                            } else if constexpr (has_rolling(kLaw)) {
                              ShearSpring& xi = s.springs->find(wall_key(p.id[i], wall_element(part, cx)));
                              const ContactForce f = [&] {
                                if constexpr (has_shear_spring(kLaw))
                                  return contact_force_history(delta, nx, ny, p.vx[i], p.vy[i], p.omega[i] * p.radius[i],
                                                               p.mass[i], cp.beta_w, cp.mu_w, cp, s.dt, xi.x, xi.y);
                                else
                                  return contact_force(delta, nx, ny, p.vx[i], p.vy[i], p.omega[i] * p.radius[i],
                                                       p.mass[i], cp.beta_w, cp.mu_w, cp);
                              }();
                              // a flat wall is a grain of infinite radius at rest: R_eff = r_i (as LAMMPS's walls)
                              p.torque[i] += rolling_resistance(p.radius[i], p.omega[i], f.f_n, cp, s.dt, xi.roll);
                              add_wall_contact(p, i, f, cx, cy, log);
                            } else {
                              static_assert(kLaw == ContactLaw::kViscous, "a contact law without its wall branch");
                              const ContactForce f = contact_force(delta, nx, ny, p.vx[i], p.vy[i],
                                                                   p.omega[i] * p.radius[i], p.mass[i], cp.beta_w,
                                                                   cp.mu_w, cp);
                              add_wall_contact(p, i, f, cx, cy, log);
                            }
                          });
  if constexpr (has_contact_state(kLaw)) s.springs->finish_step();
}

}  // namespace

void add_wall_forces(ParticleArrays& p, const std::vector<uint32_t>& candidates, const SiloGeometry& g,
                     const ContactParams& cp, const WallState& state, std::vector<WallContact>* log) {
  switch (state.law) {
    case ContactLaw::kViscous: return add_wall_forces_of<ContactLaw::kViscous>(p, candidates, g, cp, state, log);
    case ContactLaw::kSpring: return add_wall_forces_of<ContactLaw::kSpring>(p, candidates, g, cp, state, log);
    case ContactLaw::kViscousRolling:
      return add_wall_forces_of<ContactLaw::kViscousRolling>(p, candidates, g, cp, state, log);
    case ContactLaw::kSpringRolling:
      return add_wall_forces_of<ContactLaw::kSpringRolling>(p, candidates, g, cp, state, log);
  }
}

}  // namespace dem

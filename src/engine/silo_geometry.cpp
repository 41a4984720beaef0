// Owns: grain-wall contact detection for the side walls, the base segments, the hopper walls and the orifice
// edges. Not here: the force law (contact_model.hpp); which grains are candidates (cell_list.cpp).
#include "engine/silo_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/config.hpp"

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

// Applies one wall contact with normal n (unit, from wall to grain) and overlap delta at point (cx, cy).
inline void apply_wall_contact(ParticleArrays& p, uint32_t i, double delta, double nx, double ny, double cx,
                               double cy, const ContactParams& cp, std::vector<WallContact>* log) {
  const double r = p.radius[i];
  const ContactForce f = contact_force(delta, nx, ny, p.vx[i], p.vy[i], p.omega[i] * r, p.mass[i], cp.beta_w,
                                       cp.mu_w, cp);
  p.fx[i] += f.fx;
  p.fy[i] += f.fy;
  p.torque[i] += -r * f.t_cross;
  if (log) log->push_back({static_cast<int32_t>(i), f.fx, f.fy, cx, cy});
}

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

void add_wall_forces(ParticleArrays& p, const std::vector<uint32_t>& candidates, const SiloGeometry& g,
                     const ContactParams& cp, std::vector<WallContact>* log) {
  for (const uint32_t i : candidates)
    for_each_wall_overlap(g, p.x[i], p.y[i], p.radius[i],
                          [&](WallPart, double delta, double nx, double ny, double cx, double cy) {
                            apply_wall_contact(p, i, delta, nx, ny, cx, cy, cp, log);
                          });
}

}  // namespace dem

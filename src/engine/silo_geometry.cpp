// Owns: grain-wall contact detection for the side walls, the base segments and the orifice edges.
// Not here: the force law (contact_model.hpp); which grains are candidates (cell_list.cpp).
#include "engine/silo_geometry.hpp"

#include <cmath>

namespace dem {

bool SiloGeometry::near_wall(double x, double y, double r, double margin) const {
  const double reach = r + margin;
  const double hw = 0.5 * width;
  if (x - reach < -hw || x + reach > hw) return true;
  if (std::fabs(y) < reach) return true;  // base plane or an orifice edge (both at y = 0)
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

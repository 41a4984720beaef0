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

// Point obstacle at (ex, ey): an orifice edge.
inline void edge_contact(ParticleArrays& p, uint32_t i, double ex, double ey, const ContactParams& cp,
                         std::vector<WallContact>* log) {
  const double dx = p.x[i] - ex, dy = p.y[i] - ey;
  const double rsq = dx * dx + dy * dy;
  const double r = p.radius[i];
  if (rsq >= r * r || rsq == 0.0) return;
  const double dist = std::sqrt(rsq);
  apply_wall_contact(p, i, r - dist, dx / dist, dy / dist, ex, ey, cp, log);
}

}  // namespace

void add_wall_forces(ParticleArrays& p, const std::vector<uint32_t>& candidates, const SiloGeometry& g,
                     const ContactParams& cp, std::vector<WallContact>* log) {
  const double hw = 0.5 * g.width;
  const double ho = g.half_open();
  for (const uint32_t i : candidates) {
    const double x = p.x[i], y = p.y[i], r = p.radius[i];
    // side walls x = -W/2 (normal +x) and x = +W/2 (normal -x)
    if (x - r < -hw) apply_wall_contact(p, i, r - (x + hw), 1.0, 0.0, -hw, y, cp, log);
    if (x + r > hw) apply_wall_contact(p, i, r - (hw - x), -1.0, 0.0, hw, y, cp, log);
    // base y = 0: two segments [-W/2, -D/2] and [D/2, W/2]; a closed orifice (D = 0) is one plane
    if (std::fabs(y) < r) {
      if (std::fabs(x) >= ho) {
        const double ny = y >= 0.0 ? 1.0 : -1.0;
        apply_wall_contact(p, i, r - std::fabs(y), 0.0, ny, x, 0.0, cp, log);
      } else {
        edge_contact(p, i, -ho, 0.0, cp, log);
        edge_contact(p, i, ho, 0.0, cp, log);
      }
    }
  }
}

}  // namespace dem

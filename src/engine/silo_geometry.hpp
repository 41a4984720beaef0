// Owns: the silo's walls (two side walls, the base with its orifice, the two orifice edges as point
// obstacles) and the grain-wall contact forces. Not here: the force law itself (contact_model.hpp).
#pragma once
#include <cmath>
#include <cstdint>
#include <vector>
#include "engine/contact_model.hpp"
#include "engine/particles.hpp"

namespace dem {

// One grain-wall contact: force on grain i and the contact point (for the collisional stress).
struct WallContact {
  int32_t i;
  double fx, fy;  // force on i from the wall [rho g d^2]
  double cx, cy;  // contact point on the wall [d]
};

struct SiloGeometry {
  double width;           // W [d]
  double orifice_width;   // D [d]; 0 while closed
  double exit_depth;      // grains below y = -exit_depth have left
  bool orifice_open = false;

  double half_open() const { return orifice_open ? 0.5 * orifice_width : 0.0; }
  // True when grain at (x, y) with radius r might touch a wall within `margin`.
  bool near_wall(double x, double y, double r, double margin) const;
};

enum class WallPart { kSideWall, kBase, kEdge };
const char* wall_part_name(WallPart w);  // "a side wall", "the base", "an orifice edge"

// Every wall element a grain at (x, y) of radius r overlaps: fn(part, delta, nx, ny, cx, cy) with the overlap
// delta > 0 [d], the unit normal n from the wall to the grain and the contact point (cx, cy) on the wall, in
// the order add_wall_forces applies them (left wall, right wall, then the base or the two orifice edges).
// The one statement of the walls' geometry: the forces and the physics guards both use it.
template <class Fn>
inline void for_each_wall_overlap(const SiloGeometry& g, double x, double y, double r, Fn&& fn) {
  const double hw = 0.5 * g.width;
  const double ho = g.half_open();
  // side walls x = -W/2 (normal +x) and x = +W/2 (normal -x)
  if (x - r < -hw) fn(WallPart::kSideWall, r - (x + hw), 1.0, 0.0, -hw, y);
  if (x + r > hw) fn(WallPart::kSideWall, r - (hw - x), -1.0, 0.0, hw, y);
  // base y = 0: two segments [-W/2, -D/2] and [D/2, W/2]; a closed orifice (D = 0) is one plane
  if (std::fabs(y) < r) {
    if (std::fabs(x) >= ho) {
      fn(WallPart::kBase, r - std::fabs(y), 0.0, y >= 0.0 ? 1.0 : -1.0, x, 0.0);
    } else {
      for (const double ex : {-ho, ho}) {  // the orifice edges: points
        const double dx = x - ex, dy = y;
        const double rsq = dx * dx + dy * dy;
        if (rsq >= r * r || rsq == 0.0) continue;
        const double dist = std::sqrt(rsq);
        fn(WallPart::kEdge, r - dist, dx / dist, dy / dist, ex, 0.0);
      }
    }
  }
}

// Adds grain-wall forces for the grains in `candidates` (indices into p) to p.fx/fy/torque.
// When `log` is non-null every active contact is appended to it.
void add_wall_forces(ParticleArrays& p, const std::vector<uint32_t>& candidates, const SiloGeometry& g,
                     const ContactParams& cp, std::vector<WallContact>* log);
class WallSprings;
// The same with the tangential spring (cp.k_t > 0, contact_force_history): each contact's shear displacement is
// springs' one for (grain id, wall element), advanced by dt; the springs of contacts that opened are dropped.
void add_wall_forces(ParticleArrays& p, const std::vector<uint32_t>& candidates, const SiloGeometry& g,
                     const ContactParams& cp, WallSprings& springs, double dt, std::vector<WallContact>* log);

}  // namespace dem

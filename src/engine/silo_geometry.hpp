// Owns: the silo's walls (side walls, the base with its orifice or two hopper walls rising from its edges, the
// orifice edges as point obstacles) and the grain-wall contact forces. Not here: the force law (contact_model.hpp).
#pragma once
#include <cmath>
#include <cstdint>
#include <vector>
#include "engine/contact_law.hpp"
#include "engine/contact_model.hpp"
#include "engine/particles.hpp"

namespace dem {

struct SimConfig;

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
  // silo.hopper_angle: each half of the base is a wall rising from the orifice edge (+-D/2, 0) at this angle
  // above the horizontal until it meets the side wall; 0 is the flat base. Set through set_hopper_angle.
  double hopper_angle = 0.0;  // [deg]
  double hopper_cos = 1.0, hopper_sin = 0.0;  // of hopper_angle

  static SiloGeometry of(const SimConfig& cfg);  // the run's walls, orifice closed
  void set_hopper_angle(double degrees);
  bool hopper() const { return hopper_angle > 0.0; }
  double half_open() const { return orifice_open ? 0.5 * orifice_width : 0.0; }
  // Height where the hopper walls meet the side walls: (W - D)/2 tan(angle) [d]; 0 for the flat base.
  double hopper_top() const;
  // Signed distance of (x, y) above the nearer hopper wall's line [d] (negative below it); +inf for the flat
  // base. The lines are infinite: a superset of the walls, for clearance tests (fill sites, masks).
  double above_hopper_walls(double x, double y) const;
  // True when the point (x, y) lies below a hopper wall, inside the solid under it (|x| in (D/2, W/2], y >= 0;
  // below y = 0 is the exit's side, where the guards' rule for the flat base applies).
  bool below_hopper_wall(double x, double y) const;
  // True when grain at (x, y) with radius r might touch a wall within `margin`.
  bool near_wall(double x, double y, double r, double margin) const;
};

enum class WallPart { kSideWall, kBase, kEdge, kHopperWall };
const char* wall_part_name(WallPart w);  // "a side wall", "the base", "an orifice edge", "a hopper wall"

// The hopper walls of g (g.hopper()): each a segment from its foot E = (+-D/2, 0) up to the side wall, along
// u = (+-cos a, sin a), length L = (W - D) / (2 cos a). A grain whose centre projects inside (0, L) touches the
// segment along its normal (two-sided, like the flat base); beyond the top it is in the concave corner with the
// side wall, which the side wall's own contact covers; below the foot (t <= 0) it meets the foot as the point
// obstacle of the orifice edge when the orifice is open, and the closed orifice's lid otherwise.
template <class Fn>
inline void for_each_hopper_overlap(const SiloGeometry& g, double x, double y, double r, Fn&& fn) {
  const double hw = 0.5 * g.width, foot = 0.5 * g.orifice_width;
  const double c = g.hopper_cos, s = g.hopper_sin;
  const double length = (hw - foot) / c;
  const bool edges = g.orifice_open && foot > 0.0;
  for (const double side : {-1.0, 1.0}) {  // the left wall, then the right one
    const double ex = side * foot;
    const double dx = x - ex, dy = y;
    const double t = side * dx * c + dy * s;   // along the wall from its foot [d]
    const double dn = -side * dx * s + dy * c;  // above the wall's line (into the hopper) [d]
    if (t > 0.0) {
      if (t < length && std::fabs(dn) < r)
        fn(WallPart::kHopperWall, r - std::fabs(dn), dn >= 0.0 ? -side * s : side * s, dn >= 0.0 ? c : -c,
           ex + side * t * c, t * s);
    } else if (edges) {  // the orifice edge: a point
      const double rsq = dx * dx + dy * dy;
      if (rsq >= r * r || rsq == 0.0) continue;
      const double dist = std::sqrt(rsq);
      fn(WallPart::kEdge, r - dist, dx / dist, dy / dist, ex, 0.0);
    }
  }
  // the closed orifice: a lid y = 0 over [-D/2, D/2] (concave corners with the walls at its ends)
  if (!g.orifice_open && foot > 0.0 && std::fabs(x) <= foot && std::fabs(y) < r)
    fn(WallPart::kBase, r - std::fabs(y), 0.0, y >= 0.0 ? 1.0 : -1.0, x, 0.0);
}

// Every wall element a grain at (x, y) of radius r overlaps: fn(part, delta, nx, ny, cx, cy) with the overlap
// delta > 0 [d], the unit normal n from the wall to the grain and the contact point (cx, cy) on the wall, in
// the order add_wall_forces applies them (left wall, right wall, then the base or the two orifice edges; with
// a hopper: the left hopper wall or edge, the right one, then the closed orifice's lid).
// The one statement of the walls' geometry: the forces and the physics guards both use it.
template <class Fn>
inline void for_each_wall_overlap(const SiloGeometry& g, double x, double y, double r, Fn&& fn) {
  const double hw = 0.5 * g.width;
  const double ho = g.half_open();
  // side walls x = -W/2 (normal +x) and x = +W/2 (normal -x)
  if (x - r < -hw) fn(WallPart::kSideWall, r - (x + hw), 1.0, 0.0, -hw, y);
  if (x + r > hw) fn(WallPart::kSideWall, r - (hw - x), -1.0, 0.0, hw, y);
  if (g.hopper()) {
    for_each_hopper_overlap(g, x, y, r, fn);
    return;
  }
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

// Adds grain-wall forces for the grains in `candidates` (indices into p) to p.fx/fy/torque, by state.law with
// its wall state (ContactState::walls; a law without state needs only WallState{}). When `log` is non-null every
// active contact is appended to it.
void add_wall_forces(ParticleArrays& p, const std::vector<uint32_t>& candidates, const SiloGeometry& g,
                     const ContactParams& cp, const WallState& state, std::vector<WallContact>* log);

}  // namespace dem

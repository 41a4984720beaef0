// Owns: the silo's walls (two side walls, the base with its orifice, the two orifice edges as point
// obstacles) and the grain-wall contact forces. Not here: the force law itself (contact_model.hpp).
#pragma once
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

// Adds grain-wall forces for the grains in `candidates` (indices into p) to p.fx/fy/torque.
// When `log` is non-null every active contact is appended to it.
void add_wall_forces(ParticleArrays& p, const std::vector<uint32_t>& candidates, const SiloGeometry& g,
                     const ContactParams& cp, std::vector<WallContact>* log);

}  // namespace dem

// Owns: the VTK XML PolyData documents a run writes for ParaView (raw binary appended data, header_type UInt64,
// little-endian): one snapshot frame of the grains, and walls.vtp. Not here: when they are written (snapshot.cpp).
#pragma once
#include <cstdint>
#include <string>

#include "engine/particles.hpp"

namespace dem {

// One frame: a point and a vertex per grain, in id order (sorted by ParticleArrays::id, not storage order, so
// point k is the same grain in every frame). Points (x, y, 0) [d], Float64. Point data, each name carrying
// its unit: "radius [d]", "velocity [sqrt(g d)]" (vx, vy, 0), "angular_velocity [sqrt(g/d)]" (omega_z,
// counter-clockwise positive), "id" (Int32), "reinserted" (UInt8, 0/1). Field data: "TimeValue" [sqrt(d/g)]
// (since the orifice opened, as in snapshots.pvd) and "step" (the step the frame was taken after).
std::string particles_vtp(const ParticleArrays& p, double time, int64_t step);

// The silo's walls as 4 two-point lines over 6 points: the left side wall (x = -W/2, from y = top down to 0),
// the base's left segment [-W/2, -D/2], its right segment [D/2, W/2] (the orifice is the gap between them)
// and the right side wall back up to y = top. Cell data "part": 0 side wall, 1 base. Field data
// "width [d]", "orifice_width [d]". With hopper_angle [deg] > 0 (silo.hopper_angle) the two middle lines are
// the hopper walls, from the side walls at y = (W - D)/2 tan(angle) down to the orifice edges (+-D/2, 0), the
// side walls end there, "part" is 2 for them, and the field data adds "hopper_angle [deg]".
std::string walls_vtp(double width, double orifice_width, double top, double hopper_angle = 0.0);

}  // namespace dem

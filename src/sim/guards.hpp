// Owns: the physics guards (non-finite state, overlap above run.max_overlap, a grain outside the silo or under a
// hopper wall, kinetic-energy blow-up), their messages with a likely cause, the state dump. Not here: when they run.
#pragma once
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "sim/simulation.hpp"

namespace dem {

// A grain falling from the top of the domain to the exit reaches v^2/2 = g (top + exit_depth); collisions
// in a dissipative packing never multiply that tenfold, while a numerical blow-up grows exponentially and
// passes any such bound within a few steps. [1]
constexpr double kEnergyBlowUpFactor = 10.0;
// No grain rises above this multiple of the domain top (fill top or insertion band top) [1].
constexpr double kCeilingFactor = 2.0;
// A grain that left through the open orifice is below the base only near the opening: its centre crossed
// y = 0 within |x| < D/2, and it falls faster than it drifts sideways. One further from the opening (beyond a
// radius) than kBelowBaseSlope times its depth went through the closed part of the base [1]. Exiting grains
// in the reduced study's silos never went beyond D/2 + r (measured: 1.2e6 grain samples below the base,
// 458 exits, D = 9 and 14, N = 1075 and 2150, 6 time units each): the slope 2 leaves a wide margin.
constexpr double kBelowBaseSlope = 2.0;

struct GuardViolation {
  enum class Kind { kNonFinite, kOverlap, kWallOverlap, kOutside, kEnergy } kind;
  int64_t step;
  int32_t id;             // grain id (stable, not memory index)
  int32_t other_id = -1;  // the other grain of an overlap
  std::string what;       // "overlaps grain 12 by 0.21 d (run.max_overlap = 0.05 d)"
  std::string cause;      // "likely cause: ..."
  std::string message() const;  // "step S: grain I what; cause"
};

// Scans the state once: O(N + pairs). domain_top [d]: the highest point a grain may start from (fill top,
// insertion band top). Returns the first violation found (non-finite first: it poisons the others).
std::optional<GuardViolation> check_physics(const Simulation& sim, double domain_top);

// Every grain in id order (id, x, y, vx, vy, omega, fx, fy, torque, radius, mass) as CSV with a header line.
std::string state_dump_csv(const Simulation& sim, const std::string& reason);

// Writes the dump atomically as dir/guard_dump_step<S>.csv and returns its path (OutputError on failure).
std::filesystem::path write_state_dump(const Simulation& sim, const GuardViolation& v,
                                       const std::filesystem::path& dir);

}  // namespace dem

// Owns: ClogDetector, the rule that declares a clog (no exit for clog.window and the region above the orifice at
// rest) and the protocol that breaks it (random kicks to the region's grains, each faster; then moving them up).
// Not here: its state's layout (clog_state.hpp), avalanches and outputs (avalanches.hpp), when it runs (run_driver).
#pragma once
#include <cstdint>

#include "core/config.hpp"
#include "run/clog_state.hpp"
#include "sim/simulation.hpp"

namespace dem {

class ClogDetector {
 public:
  explicit ClogDetector(const SimConfig& cfg);

  // After every step with the orifice open (clogging on): closes the open clog at its first exit; declares a
  // clog (and kicks) when no grain has exited for window_steps and the region is at rest; kicks an open clog
  // again when window_steps have passed since its last kick and the region is at rest again, or, once it has
  // had clog.max_kicks kicks, moves the region's grains to the top.
  void after_step(Simulation& sim, ClogState& st) const;

  int64_t window_steps() const { return window_steps_; }

  // The grains of the region: centre within D/2 + clog.region of the orifice centre (0, 0), above y = -d_max.
  bool in_region(double x, double y) const { return in_disk(x, y, radius_sq_); }
  // The region watched and kicked now: that disk, or, when no grain is in it (an arch standing higher, on
  // columns of grains beside the orifice, as rolling resistance builds), the disk reaching clog.region beyond
  // the grain nearest the orifice centre, so the arch is the region. Its squared radius.
  double region_radius_sq(const ParticleArrays& p) const;

 private:
  bool in_disk(double x, double y, double r_sq) const { return y > y_floor_ && x * x + y * y < r_sq; }
  // Mean translational kinetic energy per grain of the region (a grain spinning in place is at rest), and its
  // grain count (0: no grain at all above the floor, never "at rest").
  struct RegionEnergy {
    double mean_ke;
    int64_t grains;
  };
  RegionEnergy region_energy(const ParticleArrays& p, double r_sq) const;
  // The speed of a clog's kick number `kick` (1 the first): kick_speed * kick_growth^(kick-1), at most kick_max.
  double kick_speed(int64_t kick) const;
  void kick(Simulation& sim, double speed, double r_sq) const;
  // Moves every grain of the region to the top (Simulation::reinsert_at_top); returns how many.
  int64_t remove_region(Simulation& sim, double r_sq) const;

  int64_t window_steps_;
  double ke_threshold_, radius_sq_, reach_, y_floor_, kick_speed_, kick_growth_, kick_max_;
  int64_t max_kicks_;
};

}  // namespace dem

// Owns: the step pipeline's integration against an analytic result (a free fall: velocity Verlet is exact
// for a constant acceleration). Not here: contact forces (tests/kernels, tests/engine), guards (test_guards.cpp).
#include <gtest/gtest.h>

#include <cmath>

#include "support/test_support.hpp"

namespace dem {
namespace {

// One grain far from everything under gravity: after n steps v = -g t and y = y0 - g t^2 / 2 up to rounding,
// at every step and at the end.
TEST(Step, FreeFallFollowsTheParabola) {
  SimConfig cfg;
  cfg.silo_width = 10.0;
  cfg.silo_orifice_width = 3.0;
  cfg.particles_count = 1;
  cfg.run_kernel = "scalar";
  constexpr int kSteps = 1000;
  ParticleArrays p;
  p.add(0.0, 50.0, 1.0, 1.0, 0);
  Simulation sim(cfg, p);
  for (int s = 0; s < kSteps; ++s) {
    sim.step();
    ASSERT_NEAR(sim.particles().vy[0], -cfg.time_gravity * sim.time(), 1e-12) << "step " << s + 1;
  }
  const double t = sim.time();
  const auto& q = sim.particles();
  EXPECT_NEAR(q.vy[0], -cfg.time_gravity * t, 1e-12);
  EXPECT_NEAR(q.y[0], 50.0 - 0.5 * cfg.time_gravity * t * t, 1e-9);
  EXPECT_EQ(q.vx[0], 0.0);
  EXPECT_EQ(q.x[0], 0.0);
}

}  // namespace
}  // namespace dem

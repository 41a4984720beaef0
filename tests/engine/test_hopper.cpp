// Owns: the wedge hopper's tests: wall contacts and their ends, near_wall, a disk on an incline (k_t = 0 and > 0), fill,
// guards, band, analysis mask, walls.vtp, refused angles. Not here: its resume (tests/run/test_hopper_resume.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <tuple>
#include <vector>
#include <algorithm>
#include <memory>

#include "analysis/cg_grid.hpp"
#include "core/config_keys.hpp"
#include "core/damping.hpp"
#include "engine/insertion.hpp"
#include "ensemble/piles.hpp"
#include "engine/silo_geometry.hpp"
#include "run/vtp.hpp"
#include "sim/guards.hpp"
#include "support/test_support.hpp"
#include "support/vtp_reader.hpp"

namespace dem {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct Touch {
  WallPart part;
  double delta, nx, ny, cx, cy;
};

std::vector<Touch> touches(const SiloGeometry& g, double x, double y, double r) {
  std::vector<Touch> out;
  for_each_wall_overlap(g, x, y, r, [&](WallPart part, double delta, double nx, double ny, double cx, double cy) {
    out.push_back({part, delta, nx, ny, cx, cy});
  });
  return out;
}

// W = 40, D = 10, 45 degrees: the right wall runs from (5, 0) to (20, 15).
SiloGeometry hopper45(bool open) {
  SiloGeometry g{40.0, 10.0, 5.0, open};
  g.set_hopper_angle(45.0);
  return g;
}

TEST(HopperGeometry, AGrainOnAWallTouchesItAlongItsNormalAtTheFootOfThePerpendicular) {
  const SiloGeometry g = hopper45(true);
  EXPECT_DOUBLE_EQ(g.hopper_top(), 15.0);
  const double s = std::sqrt(0.5);
  // 0.4 above the right wall's point (12, 7): centre (12, 7) + 0.4 (-s, s); radius 0.5 overlaps by 0.1.
  const auto right = touches(g, 12.0 - 0.4 * s, 7.0 + 0.4 * s, 0.5);
  ASSERT_EQ(right.size(), 1u);
  EXPECT_EQ(right[0].part, WallPart::kHopperWall);
  EXPECT_NEAR(right[0].delta, 0.1, 1e-12);
  EXPECT_NEAR(right[0].nx, -s, 1e-12);
  EXPECT_NEAR(right[0].ny, s, 1e-12);
  EXPECT_NEAR(right[0].cx, 12.0, 1e-12);
  EXPECT_NEAR(right[0].cy, 7.0, 1e-12);
  // the mirror image on the left wall: normal (+s, s), contact at (-12, 7)
  const auto left = touches(g, -12.0 + 0.4 * s, 7.0 + 0.4 * s, 0.5);
  ASSERT_EQ(left.size(), 1u);
  EXPECT_EQ(left[0].part, WallPart::kHopperWall);
  EXPECT_NEAR(left[0].nx, s, 1e-12);
  EXPECT_NEAR(left[0].cx, -12.0, 1e-12);
  // a grain well above the walls touches nothing (the flat base's plane y = 0 is gone)
  EXPECT_TRUE(touches(g, 12.0, 9.0, 0.5).empty());
  // 0.4 under the wall: pushed down and out (the wall is two-sided, like the flat base)
  const auto under = touches(g, 12.0 + 0.4 * s, 7.0 - 0.4 * s, 0.5);
  ASSERT_EQ(under.size(), 1u);
  EXPECT_NEAR(under[0].nx, s, 1e-12);
  EXPECT_NEAR(under[0].ny, -s, 1e-12);
}

TEST(HopperGeometry, TheTopCornerIsTheSideWallsAndTheFootIsAnOrificeEdgeOrTheLid) {
  const SiloGeometry open = hopper45(true), closed = hopper45(false);
  // In the concave corner at (20, 15): the side wall and the hopper wall, no third contact at the corner point.
  const auto corner = touches(open, 19.6, 15.1, 0.5);
  ASSERT_EQ(corner.size(), 2u);
  EXPECT_EQ(corner[0].part, WallPart::kSideWall);
  EXPECT_EQ(corner[1].part, WallPart::kHopperWall);
  // Above the corner (projection beyond the wall's top): the side wall alone.
  const auto above = touches(open, 19.7, 15.6, 0.5);
  ASSERT_EQ(above.size(), 1u);
  EXPECT_EQ(above[0].part, WallPart::kSideWall);
  // Inside the open orifice, 0.3 left of the foot (5, 0) at its height: the edge, a point, normal (-1, 0).
  const auto edge = touches(open, 4.7, 0.0, 0.5);
  ASSERT_EQ(edge.size(), 1u);
  EXPECT_EQ(edge[0].part, WallPart::kEdge);
  EXPECT_NEAR(edge[0].delta, 0.2, 1e-12);
  EXPECT_NEAR(edge[0].nx, -1.0, 1e-12);
  EXPECT_DOUBLE_EQ(edge[0].cx, 5.0);
  // Closed: the lid y = 0 over [-5, 5] holds a grain above the orifice; in the concave corner at the foot
  // both the lid and the wall touch it.
  const auto lid = touches(closed, 4.0, 0.4, 0.5);
  ASSERT_EQ(lid.size(), 1u);
  EXPECT_EQ(lid[0].part, WallPart::kBase);
  EXPECT_NEAR(lid[0].delta, 0.1, 1e-12);
  EXPECT_DOUBLE_EQ(lid[0].ny, 1.0);
  EXPECT_TRUE(touches(open, 4.0, 0.4, 0.5).empty()) << "open: no lid, and the edge (5, 0) is 1.08 away";
  const auto foot = touches(closed, 4.7, 0.4, 0.5);
  ASSERT_EQ(foot.size(), 2u);
  EXPECT_EQ(foot[0].part, WallPart::kHopperWall);
  EXPECT_NEAR(foot[0].delta, 0.5 - 0.7 * std::sqrt(0.5), 1e-12);
  EXPECT_EQ(foot[1].part, WallPart::kBase);
  EXPECT_TRUE(touches(open, 4.7, 0.6, 0.5).empty()) << "open: nothing at (4.7, 0.6), 0.67 from the edge";
}

TEST(HopperGeometry, NearWallFlagsEveryGrainAWallTouchesWithinTheMargin) {
  for (const double angle : {0.0, 20.0, 45.0, 70.0})
    for (const bool open : {false, true}) {
      SiloGeometry g{16.0, 4.0, 5.0, open};
      g.set_hopper_angle(angle);
      const double r = 0.5, margin = 0.2;
      int flagged = 0;
      for (double x = -8.5; x <= 8.5; x += 0.05)
        for (double y = -2.0; y <= 25.0; y += 0.05) {
          bool touches_within = false;
          for_each_wall_overlap(g, x, y, r + margin, [&](WallPart, double, double, double, double, double) {
            touches_within = true;
          });
          if (!touches_within) continue;
          ++flagged;
          ASSERT_TRUE(g.near_wall(x, y, r, margin)) << "angle " << angle << " at (" << x << ", " << y << ")";
        }
      EXPECT_GT(flagged, 1000);
    }
}

// A disk of diameter 1 released on the right wall of a hopper (paper's law: k_t = 0, F_t = -min(eta_t |v_s|,
// mu F_n) along the slip). Along the slope, with v the centre's downhill speed, omega its spin (I = m r^2 / 2)
// and s = v - r omega the slip of the contact point, F_n = m g cos a at rest in the normal direction and f the
// friction force (up the slope):
//   m dv/dt = m g sin a - f,   I domega/dt = r f   =>   ds/dt = g sin a - 3 f / m.
// Viscous regime, f = eta_t s: s relaxes (time m / (3 eta_t) ~ 0.01) to s* = m g sin a / (3 eta_t), so
// f = m g sin a / 3 and the centre accelerates at (2/3) g sin a, as a disk rolling without slipping does, with a
// constant slip s*; that holds while f <= mu F_n, i.e. mu >= tan(a) / 3. Otherwise the friction saturates,
// f = mu m g cos a: the disk slides, its centre accelerating at g (sin a - mu cos a) and its spin at
// r domega/dt = 2 mu g cos a.
struct Incline {
  double v_down, slip;  // [sqrt(g d)]
};

class DiskOnIncline {
 public:
  DiskOnIncline(double angle, double mu, double k_t = 0.0) : a_(angle * kDeg) {
    cfg_ = test::free_space_config();
    cfg_.contact_k_t = k_t;
    cfg_.silo_width = 200.0;
    cfg_.silo_orifice_width = 10.0;
    cfg_.silo_hopper_angle = angle;
    cfg_.time_gravity = 1.0;
    cfg_.contact_mu_w = mu;
    cfg_.particles_count = 1;
    const double m = std::numbers::pi / 4.0, r = 0.5;
    const double sink = m * std::cos(a_) / cfg_.contact_k_n;  // the static overlap m g cos a / k_n
    const double t0 = 60.0;  // [d] along the wall from its foot (5, 0); the wall is 95 / cos a long
    const double c = std::cos(a_), s = std::sin(a_);
    ParticleArrays p;
    p.add(5.0 + t0 * c - (r - sink) * s, t0 * s + (r - sink) * c, 1.0, 1.0, 0);
    sim_ = std::make_unique<Simulation>(cfg_, p);
  }
  Incline advance_to(double t) {
    while (sim_->time() < t - 0.5 * cfg_.time_dt) sim_->step();
    const ParticleArrays& p = sim_->particles();
    const double v = -p.vx[0] * std::cos(a_) - p.vy[0] * std::sin(a_);
    return {v, v - 0.5 * p.omega[0]};
  }
  double eta_t() const {  // contact_model.hpp's eta_t for a grain-wall contact (m_eff = m)
    return cfg_.contact_eta_t_ratio * 2.0 * damping_beta(cfg_.contact_e_w) * std::sqrt(std::numbers::pi / 4.0 * cfg_.contact_k_n);
  }
  const Simulation& sim() const { return *sim_; }
  // The wall spring's length |xi| [d] (contact.k_t > 0): the disk's one remembered wall contact, 0 if none.
  double wall_spring() const {
    const std::vector<ShearSpring> w = sim_->contact_history().walls;
    return w.size() == 1 ? std::hypot(w[0].x, w[0].y) : 0.0;
  }

 private:
  double a_;
  SimConfig cfg_;
  std::unique_ptr<Simulation> sim_;
};

// Over t = 0.5 .. 3 (after the normal bounce of the release and the slip's relaxation have died out) the
// measured acceleration is within 2e-3 of the closed form: the integration error at dt = 1e-4 is ~1e-6 and the
// residual normal oscillation (decay time 1 / (beta omega_n) ~ 0.03) is gone; a missing cap, a wrong normal, a
// wall treated as frictionless (g sin a) or as the flat base (no motion) are off by 10 % or more.
TEST(HopperIncline, SaturatedFrictionSlidesAtGSinMinusMuCos) {
  const double a = 45.0, mu = 0.1;  // mu < tan(a) / 3 = 0.33
  DiskOnIncline d(a, mu);
  const Incline i1 = d.advance_to(0.5), i2 = d.advance_to(3.0);
  const double expected = std::sin(a * kDeg) - mu * std::cos(a * kDeg);
  EXPECT_NEAR((i2.v_down - i1.v_down) / 2.5, expected, 2e-3 * expected);
  // the slip grows at g sin a - 3 mu g cos a (the spin at 2 mu g cos a / r)
  const double slip_rate = std::sin(a * kDeg) - 3.0 * mu * std::cos(a * kDeg);
  EXPECT_NEAR((i2.slip - i1.slip) / 2.5, slip_rate, 2e-3 * slip_rate);
  EXPECT_FALSE(check_physics(d.sim(), 200.0).has_value());
}

TEST(HopperIncline, ViscousRegimeRollsAtTwoThirdsGSinWithAConstantSlip) {
  const double a = 30.0, mu = 0.4;  // mu > tan(a) / 3 = 0.19
  DiskOnIncline d(a, mu);
  const Incline i1 = d.advance_to(0.5), i2 = d.advance_to(3.0);
  const double expected = 2.0 / 3.0 * std::sin(a * kDeg);
  EXPECT_NEAR((i2.v_down - i1.v_down) / 2.5, expected, 2e-3 * expected);
  const double slip = std::numbers::pi / 4.0 * std::sin(a * kDeg) / (3.0 * d.eta_t());  // s* = m g sin a / (3 eta_t)
  EXPECT_NEAR(i1.slip, slip, 1e-2 * slip);
  EXPECT_NEAR(i2.slip, slip, 1e-2 * slip);
}

// The same disk with the tangential spring (contact.k_t > 0, docs/MODEL.md): f = k_t |xi| + eta_t s with
// dxi/dt = s (the wall's normal is fixed, so the projection keeps xi along the wall). With ds/dt from above,
//   d^2 xi/dt^2 = g sin a - 3 (k_t xi + eta_t dxi/dt) / m,
// a damped oscillator (Omega = sqrt(3 k_t / m) ~ 1e3, decay time 2 m / (3 eta_t) ~ 0.02 here) whose rest point
// is s = 0 with k_t xi* = m g sin a / 3: the disk rolls without slipping (the viscous law's slip s* is gone),
// its centre accelerating at (2/3) g sin a, while f = m g sin a / 3 <= mu F_n = mu m g cos a, i.e. where
// mu >= tan(a) / 3. Where mu is smaller the cap holds f = mu m g cos a (the spring rescaled to it), and the disk
// slides as with k_t = 0: centre at g (sin a - mu cos a), slip growing at g sin a - 3 mu g cos a.
// Both regimes on one angle, mu either side of tan(30 deg) / 3 = 0.192, with k_t = 2/7 k_n (38 steps per
// tangential period at dt = 1e-4). A wall contact without the spring keeps the slip s* (~4e-3 here, against
// s* / 100 asserted) and no xi; a spring of the wrong stiffness misses xi* by far more than 1 %.
TEST(HopperIncline, WithTheSpringItRollsWithoutSlippingAtTwoThirdsGSinWhereMuAboveTanOverThree) {
  const double a = 30.0, mu = 0.25;  // mu > tan(a) / 3
  const double k_t = 2.0 / 7.0 * SimConfig{}.contact_k_n;
  DiskOnIncline d(a, mu, k_t);
  const Incline i1 = d.advance_to(0.5);
  const double xi1 = d.wall_spring();
  const Incline i2 = d.advance_to(3.0);
  const double expected = 2.0 / 3.0 * std::sin(a * kDeg);
  EXPECT_NEAR((i2.v_down - i1.v_down) / 2.5, expected, 2e-3 * expected);
  const double viscous_slip = std::numbers::pi / 4.0 * std::sin(a * kDeg) / (3.0 * d.eta_t());
  EXPECT_LT(std::fabs(i1.slip), 1e-2 * viscous_slip) << "the contact point sticks (k_t = 0 slips at s*)";
  EXPECT_LT(std::fabs(i2.slip), 1e-2 * viscous_slip) << "the contact point sticks (k_t = 0 slips at s*)";
  const double xi_star = std::numbers::pi / 4.0 * std::sin(a * kDeg) / (3.0 * k_t);  // k_t xi* = m g sin a / 3
  EXPECT_NEAR(xi1, xi_star, 1e-2 * xi_star);
  EXPECT_NEAR(d.wall_spring(), xi_star, 1e-2 * xi_star);
  EXPECT_FALSE(check_physics(d.sim(), 200.0).has_value());
}

TEST(HopperIncline, WithTheSpringItSlidesAtGSinMinusMuCosWhereMuBelowTanOverThree) {
  const double a = 30.0, mu = 0.1;  // mu < tan(a) / 3
  const double k_t = 2.0 / 7.0 * SimConfig{}.contact_k_n;
  DiskOnIncline d(a, mu, k_t);
  const Incline i1 = d.advance_to(0.5), i2 = d.advance_to(3.0);
  const double expected = std::sin(a * kDeg) - mu * std::cos(a * kDeg);
  EXPECT_NEAR((i2.v_down - i1.v_down) / 2.5, expected, 2e-3 * expected);
  const double slip_rate = std::sin(a * kDeg) - 3.0 * mu * std::cos(a * kDeg);
  EXPECT_NEAR((i2.slip - i1.slip) / 2.5, slip_rate, 2e-3 * slip_rate);
  // sliding, the spring is rescaled to the cap each step (LAMMPS's rule): xi = -(F_t + eta_t v_t) / k_t with
  // |F_t| = mu F_n against the slip s, so k_t |xi| = |eta_t s - mu m g cos a|
  const double xi_capped = std::fabs(d.eta_t() * i2.slip - mu * std::numbers::pi / 4.0 * std::cos(a * kDeg)) / k_t;
  EXPECT_NEAR(d.wall_spring(), xi_capped, 1e-2 * xi_capped);
  EXPECT_FALSE(check_physics(d.sim(), 200.0).has_value());
}

// --- the fill and the guards ---

// W = 20, D = 4, 50 degrees: walls from (+-2, 0) up to (+-10, 9.5); 300 grains fill the hopper and a few rows.
SimConfig hopper_silo(const std::string& protocol) {
  SimConfig cfg;
  cfg.silo_width = 20.0;
  cfg.silo_orifice_width = 4.0;
  cfg.silo_hopper_angle = 50.0;
  cfg.particles_count = 300;
  cfg.fill_protocol = protocol;
  cfg.run_kernel = "scalar";
  cfg.validate();
  return cfg;
}

TEST(HopperFill, TheLatticeStartsAboveTheWallsWithoutOverlaps) {
  for (const std::string protocol : {"dense", "drop"}) {
    const SimConfig cfg = hopper_silo(protocol);
    Rng rng(7);
    const ParticleArrays p = random_fill(cfg, rng);
    ASSERT_EQ(p.size(), 300u) << protocol;
    const SiloGeometry g = SiloGeometry::of(cfg);
    int in_hopper = 0;  // grains below the walls' top: the hopper is filled, not skipped
    for (std::size_t i = 0; i < p.size(); ++i) {
      EXPECT_TRUE(touches(g, p.x[i], p.y[i], p.radius[i]).empty())
          << protocol << ": grain " << i << " at (" << p.x[i] << ", " << p.y[i] << ") starts inside a wall";
      EXPECT_GE(g.above_hopper_walls(p.x[i], p.y[i]), p.radius[i]) << protocol << ": grain " << i;
      if (p.y[i] < g.hopper_top()) ++in_hopper;
      for (std::size_t j = i + 1; j < p.size(); ++j)
        EXPECT_GE(std::hypot(p.x[i] - p.x[j], p.y[i] - p.y[j]), p.radius[i] + p.radius[j]) << protocol;
    }
    EXPECT_GT(in_hopper, 40) << protocol;
  }
}

// The random fill settles under gravity into the hopper: the guards (which know the walls) pass at every check,
// and at the end no grain is inside or under a wall.
TEST(HopperFill, SettledPileStaysAboveTheWallsAndPassesTheGuards) {
  SimConfig cfg = hopper_silo("drop");
  cfg.particles_count = 150;
  cfg.contact_e_p = cfg.contact_e_w = 0.1;  // a quick settling (the dense fill's restitution)
  Simulation sim(cfg);
  const SiloGeometry& g = sim.geometry();
  const double top = sim.pile_top();
  for (int k = 1; k <= 60; ++k) {
    for (int s = 0; s < 1000; ++s) sim.step();
    const auto v = check_physics(sim, top);
    ASSERT_FALSE(v.has_value()) << v->message();
  }
  EXPECT_LT(sim.mean_kinetic_energy(), 0.05) << "the pile has come to rest";
  const ParticleArrays& p = sim.particles();
  for (std::size_t i = 0; i < p.size(); ++i)
    EXPECT_GT(g.above_hopper_walls(p.x[i], p.y[i]), p.radius[i] - cfg.run_max_overlap) << "grain " << p.id[i];
}

TEST(HopperGuards, AGrainUnderAWallOrDeepInOneIsAViolation) {
  SimConfig cfg = hopper_silo("drop");
  cfg.particles_count = 1;
  const SiloGeometry g = SiloGeometry::of(cfg);
  {
    ParticleArrays p;
    p.add(8.0, 2.0, 1.0, 1.0, 0);  // the right wall is at y = 6 tan 50 = 7.15 above x = 8
    const Simulation s(cfg, p);  // no step: the guard reads positions (and needs no neighbour list for walls)
    const auto v = check_physics(s, 20.0);
    ASSERT_TRUE(v.has_value());
    EXPECT_EQ(v->kind, GuardViolation::Kind::kOutside);
    EXPECT_NE(v->message().find("below a hopper wall at (8"), std::string::npos) << v->message();
    EXPECT_NE(v->message().find("silo.hopper_angle = 50"), std::string::npos) << v->message();
  }
  {
    const double c = std::cos(50.0 * kDeg), s = std::sin(50.0 * kDeg);
    ParticleArrays p;
    p.add(2.0 + 5.0 * c - 0.3 * s, 5.0 * s + 0.3 * c, 1.0, 1.0, 0);  // 0.2 d into the right wall
    const Simulation sim(cfg, p);
    const auto v = check_physics(sim, 20.0);
    ASSERT_TRUE(v.has_value());
    EXPECT_EQ(v->kind, GuardViolation::Kind::kWallOverlap);
    EXPECT_NE(v->message().find("overlaps a hopper wall by 0.2"), std::string::npos) << v->message();
  }
  EXPECT_FALSE(g.below_hopper_wall(8.0, 7.3));
  EXPECT_TRUE(g.below_hopper_wall(-8.0, 7.0));
  // A grain leaving through the open orifice, just past the foot below y = 0, is not under the wall (seen in a
  // 30-degree run: (-5.015, -3.61) at D = 10): the flat base's rule for the exit applies there.
  EXPECT_FALSE(g.below_hopper_wall(-2.015, -3.61));
  ParticleArrays p;
  p.add(-2.015, -3.61, 1.0, 1.0, 0);
  Simulation exiting(cfg, p);
  exiting.open_orifice();
  EXPECT_FALSE(check_physics(exiting, 20.0).has_value());
}

TEST(HopperInsertion, TheBandStartsAboveTheWallsEvenOverAShallowPile) {
  SimConfig cfg = hopper_silo("drop");
  cfg.particles_count = 1;
  ParticleArrays p;
  p.add(0.0, 0.5, 1.0, 1.0, 0);  // one grain in the orifice: the pile top (1.0) is far below the walls' top
  Simulation sim(cfg, p);
  sim.open_orifice();
  EXPECT_DOUBLE_EQ(sim.band_lo(), sim.geometry().hopper_top() + cfg.insertion_band_gap);
}

// A hopper's walls start at the orifice edges, so its fill reads D: members of different D share no pile.
TEST(HopperFill, APilesKeyHoldsTheOrificeWidthOfAHopper) {
  SimConfig cfg = hopper_silo("dense");
  SimConfig other_d = cfg;
  other_d.silo_orifice_width = 6.0;
  EXPECT_NE(pile_key_of(other_d), pile_key_of(cfg));
  cfg.silo_hopper_angle = other_d.silo_hopper_angle = 0.0;
  EXPECT_EQ(pile_key_of(other_d), pile_key_of(cfg)) << "the flat base's closed fill does not read D";
}

// --- the analysis grid ---

TEST(HopperGrid, AccessibleAreasSumToTheHopperAndBinsUnderTheWallsAreMasked) {
  const double W = 20.0, D = 4.0, a = 50.0, tan_a = std::tan(a * kDeg);
  const analysis::BinGrid g = analysis::BinGrid::make(1.0, W, D, 3.0, 30.0, a);
  const double h = 0.5 * (W - D) * tan_a;
  double total = 0.0;
  int masked = 0;
  for (int iy = 0; iy < g.ny; ++iy)
    for (int ix = 0; ix < g.nx; ++ix) {
      total += g.accessible_area(ix, iy);
      if (!g.below_walls(ix, iy)) continue;
      ++masked;
      EXPECT_LT(g.y_centre(iy), (std::fabs(g.x_centre(ix)) - 0.5 * D) * tan_a);
    }
  // The silo above the floor up to the grid's top edge, less the two triangles under the walls, plus the exit
  // channel (|x| < D/2) from the grid's bottom edge up to y = 0.
  const double y_top = g.y_centre(g.ny - 1) + 0.5 * g.w, y_bottom = g.y_centre(0) - 0.5 * g.w;
  const double expected = W * y_top - 0.5 * (W - D) * h + D * -y_bottom;
  EXPECT_NEAR(total, expected, 1e-9 * expected);
  // bin centres (x, y) with y = 0, 1, ... below (|x| - 2) tan 50 for |x| = 3..10: 2+3+4+5+6+8+9+10 per side
  EXPECT_EQ(masked, 94);
  // Two bins the right wall y = (x - 2) tan 50 cuts, against a fine midpoint sum: centre (3, 2) above the wall,
  // centre (6, 4) below it (masked, though 4 % of it is above).
  for (const auto [xc, yc, below] : {std::tuple{3, 2, false}, std::tuple{6, 4, true}}) {
    double fine = 0.0;
    const int n = 4000;
    for (int u = 0; u < n; ++u) {
      const double x = xc - 0.5 + (u + 0.5) / n;
      fine += std::clamp(yc + 0.5 - std::max(yc - 0.5, (x - 2.0) * tan_a), 0.0, 1.0) / n;
    }
    const int ix = xc - g.k_min, iy = yc - g.l_min;
    EXPECT_NEAR(g.accessible_area(ix, iy), fine, 1e-6) << xc << ", " << yc;
    EXPECT_GT(fine, 0.0);
    EXPECT_LT(fine, 1.0);
    EXPECT_EQ(g.below_walls(ix, iy), below) << xc << ", " << yc;
  }
}

TEST(HopperGrid, TheFlatBaseIsUnchanged) {
  const analysis::BinGrid flat = analysis::BinGrid::make(1.0, 20.0, 4.0, 3.0, 30.0);
  for (int iy = 0; iy < flat.ny; ++iy)
    for (int ix = 0; ix < flat.nx; ++ix) EXPECT_FALSE(flat.below_walls(ix, iy));
  analysis::BinGrid hop = flat;
  hop.hopper_angle = 10.0;
  EXPECT_FALSE(flat.compatible(hop)) << "members of different hoppers never merge";
}

// --- walls.vtp and the key ---

TEST(HopperVtp, WallsVtpDrawsTheHopperWallsFromTheSideWallsToTheOrificeEdges) {
  const test::VtpFile f = test::parse_vtp(walls_vtp(40.0, 10.0, 300.0, 45.0));
  EXPECT_EQ(f.piece("NumberOfLines"), 4);
  const std::vector<double> xyz = f.values<double>("Points", "Float64");
  const std::vector<double> expected = {-20, 300, 0, -20, 15, 0, -5, 0, 0, 5, 0, 0, 20, 15, 0, 20, 300, 0};
  ASSERT_EQ(xyz.size(), expected.size());
  for (std::size_t k = 0; k < xyz.size(); ++k) EXPECT_NEAR(xyz[k], expected[k], 1e-12) << k;
  EXPECT_EQ(f.values<uint8_t>("part", "UInt8"), (std::vector<uint8_t>{0, 2, 2, 0}));
  EXPECT_EQ(f.values<double>("hopper_angle [deg]", "Float64"), std::vector<double>{45.0});
  EXPECT_EQ(walls_vtp(40.0, 10.0, 300.0, 0.0), walls_vtp(40.0, 10.0, 300.0)) << "angle 0 is the flat base";
  EXPECT_EQ(walls_vtp(40.0, 10.0, 300.0).find("hopper"), std::string::npos);
}

TEST(HopperConfig, TheKeyIsListedAndBadAnglesAreRefusedNamingIt) {
  bool listed = false;
  for (const ConfigKeyInfo& k : config_key_table())
    if (k.name == "silo.hopper_angle") {
      listed = true;
      EXPECT_EQ(k.unit, "deg");
      EXPECT_EQ(k.lo, 0.0);
      EXPECT_EQ(k.hi, 90.0);
      EXPECT_EQ(k.default_value, "0");
    }
  EXPECT_TRUE(listed);
  SimConfig cfg;
  EXPECT_NE(cfg.to_toml().find("hopper_angle = 0"), std::string::npos);
  auto refusal = [](const std::string& value, const std::string& extra = "") {
    try {
      parse_config("[silo]\nhopper_angle = " + value + "\n" + extra, "hopper.toml");
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  for (const std::string bad : {"-1", "90", "120"})
    EXPECT_NE(refusal(bad).find("silo.hopper_angle"), std::string::npos) << bad << ": " << refusal(bad);
  EXPECT_NE(refusal("90").find("below 90"), std::string::npos) << refusal("90");
  // W = 40, D = 10: 89.95 degrees puts the walls' top at 15 tan(89.95) = 17000 d, above the 5000 d domain
  const std::string steep = refusal("89.95");
  EXPECT_NE(steep.find("silo.hopper_angle"), std::string::npos) << steep;
  EXPECT_NE(steep.find("(W - D)/2 tan(angle)"), std::string::npos) << steep;
  EXPECT_EQ(refusal("60"), "accepted");
  EXPECT_EQ(refusal("89", "[particles]\ncount = 100\n"), "accepted");  // 15 tan 89 = 859 d
}

}  // namespace
}  // namespace dem

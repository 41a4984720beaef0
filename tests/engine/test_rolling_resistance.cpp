// Owns: the rolling resistance (contact.rolling = "sds") against its closed forms: a disk on an incline (a
// hopper wall) stays at rest for tan(theta) < mu_r and rolls down at a = 2/3 g (sin theta - mu_r cos theta)
// above; a disk rolling on the base stops at 2/3 mu_r g with either tangential law (k_t = 0 and k_t > 0); the
// torque of a pair through the scalar kernel (its sign, R_eff lever, the cap mu_r |F_n| R_eff, the rescaled
// displacement, the same for both tangential laws, gone when the pair parts); the keys and time-step guard.
// Not here: the displacements' bookkeeping (test_contact_history.cpp), resume (tests/run/test_history_resume.cpp).
//
// Tolerances: the rolling spring winds up in ~mu_r F_n / (k_r v) ~ 1e-5 time units and the viscous tangential
// law slips at u = m a / eta_t ~ 2e-3 sqrt(g d): the rates below are exact to well under 1 %, so 2 % catches a
// wrong lever (a factor 2 for a pair, the wall's R_eff = r), a missing cap or a wrong inertia (2/3 -> 1/2).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "core/config.hpp"
#include "core/config_keys.hpp"
#include "engine/cell_list.hpp"
#include "engine/integrator.hpp"
#include "kernels/contact_kernel.hpp"
#include "kernels/kernel_list.hpp"
#include "support/test_support.hpp"

namespace dem {
namespace {

constexpr double kMuR = 0.2;
constexpr double kPi = std::numbers::pi;

SimConfig rolling_config(bool spring) {
  SimConfig cfg = test::free_space_config();
  cfg.time_gravity = 1.0;
  cfg.contact_rolling = "sds";
  cfg.contact_mu_r = kMuR;
  cfg.contact_mu_w = 0.8;  // no sliding on the inclines below (tan theta <= 0.25)
  cfg.contact_k_t = spring ? 2.0 / 7.0 * cfg.contact_k_n : 0.0;
  return cfg;
}

// A unit disk on the right hopper wall (it rises from (D/2, 0) at theta), 40 d up it, at its equilibrium overlap.
struct DiskOnIncline {
  SimConfig cfg = rolling_config(true);
  double theta, m = kPi / 4.0;
  explicit DiskOnIncline(double tan_theta) : theta(std::atan(tan_theta)) {
    cfg.silo_width = 200.0;
    cfg.silo_orifice_width = 10.0;
    cfg.silo_hopper_angle = theta * 180.0 / kPi;
  }
  Simulation start() const {
    const double c = std::cos(theta), s = std::sin(theta), h = 0.5 - m * c / cfg.contact_k_n;
    ParticleArrays p;
    p.add(5.0 + 40.0 * c - h * s, 40.0 * s + h * c, 1.0, 1.0, 0);
    return Simulation(cfg, std::move(p));
  }
  double uphill_speed(const ParticleArrays& p) const { return p.vx[0] * std::cos(theta) + p.vy[0] * std::sin(theta); }
};

TEST(RollingResistance, DiskOnAnInclineStaysAtRestBelowTheRollingLimit) {
  const DiskOnIncline d(0.8 * kMuR);
  Simulation sim = d.start();
  const double x0 = sim.particles().x[0];
  double max_speed_late = 0.0;
  for (int s = 0; s < 30000; ++s) {  // 3 time units: free rolling would cover 0.5 g sin(theta) t^2 ~ 0.7 d
    sim.step();
    if (sim.time() > 1.0) max_speed_late = std::max(max_speed_late, std::fabs(d.uphill_speed(sim.particles())));
  }
  EXPECT_LT(std::fabs(sim.particles().x[0] - x0), 1e-4) << "the rolling spring holds the disk";
  EXPECT_LT(max_speed_late, 1e-5);
  EXPECT_LT(std::fabs(sim.particles().omega[0]), 1e-4);
}

TEST(RollingResistance, DiskOnAnInclineRollsAboveTheRollingLimitAtTheResistedRate) {
  const DiskOnIncline d(1.25 * kMuR);
  Simulation sim = d.start();
  double v1 = 0.0;
  for (int s = 0; s < 30000; ++s) {
    sim.step();
    if (s + 1 == 10000) v1 = d.uphill_speed(sim.particles());
  }
  const double a = (d.uphill_speed(sim.particles()) - v1) / 2.0;  // between t = 1 and t = 3
  const double want = -2.0 / 3.0 * (std::sin(d.theta) - kMuR * std::cos(d.theta));  // (J + m r^2) alpha = torques
  EXPECT_NEAR(a, want, 0.02 * std::fabs(want)) << "free rolling: " << -2.0 / 3.0 * std::sin(d.theta);
  const ParticleArrays& p = sim.particles();
  EXPECT_NEAR(p.omega[0] * 0.5, -d.uphill_speed(p), 1e-2 * std::fabs(d.uphill_speed(p))) << "rolls, no slip";
}

// A unit disk on the base at x = 100, rolling along +x at v0 (omega = -v0 / r): it stops at 2/3 mu_r g.
void expect_rolling_disk_stops(bool spring) {
  SimConfig cfg = rolling_config(spring);
  const double m = kPi / 4.0, v0 = 0.3;
  ParticleArrays p;
  p.add(100.0, 0.5 - m / cfg.contact_k_n, 1.0, 1.0, 0);
  p.vx[0] = v0;
  p.omega[0] = -v0 / 0.5;
  Simulation sim(cfg, std::move(p));
  const double a = 2.0 / 3.0 * kMuR, t_stop = v0 / a;
  double v1 = 0.0;
  while (sim.time() < 1.5 * t_stop) {
    sim.step();
    if (v1 == 0.0 && sim.time() >= 0.5 * t_stop) v1 = sim.particles().vx[0];
  }
  // v = v0 - a t halfway, and at rest after t_stop
  EXPECT_NEAR(v1, 0.5 * v0, 0.01 * v0) << (spring ? "k_t > 0" : "k_t = 0");
  EXPECT_LT(std::fabs(sim.particles().vx[0]), 1e-3 * v0) << (spring ? "k_t > 0" : "k_t = 0") << ": stopped";
  EXPECT_LT(std::fabs(sim.particles().omega[0]), 2e-3 * v0 / 0.5);
}

TEST(RollingResistance, RollingDiskStopsAtTwoThirdsMuRGWithTheViscousTangentialLaw) {
  expect_rolling_disk_stops(false);
}

TEST(RollingResistance, RollingDiskStopsAtTwoThirdsMuRGWithTheTangentialSpring) { expect_rolling_disk_stops(true); }

// Two touching grains of radii 0.5 and 0.6 (overlap 0.01, positions held), no sliding friction (mu_p = 0: the
// torques are the rolling ones alone), through the scalar kernel under either tangential law.
struct SpinningPair {
  ParticleArrays p;
  NeighborList nl;
  ContactParams cp;
  std::vector<double> xi_x{0.0}, xi_y{0.0}, roll{0.0};
  double dt = 1e-4;
  double r_eff = 0.5 * 0.6 / 1.1;
  KernelScratch scratch;
  bool spring;

  explicit SpinningPair(bool with_spring) : spring(with_spring) {
    p.add(0.0, 0.0, 1.0, 1.0, 0);
    p.add(1.09, 0.0, 1.2, 1.0, 1);
    nl.offsets = {0, 1, 1};
    nl.neighbors.push_back(1);
    SimConfig cfg = rolling_config(spring);
    cfg.contact_mu_p = 0.0;
    cp = make_contact_params(cfg);
  }
  void evaluate() {
    reset_forces(p, 0.0);
    const PairState s{xi_x.data(), xi_y.data(), dt, roll.data()};
    if (spring) kernels::scalar::compute<ContactLaw::kSpringRolling>(p, nl, cp, s, nullptr, 1, scratch);
    else kernels::scalar::compute<ContactLaw::kViscousRolling>(p, nl, cp, s, nullptr, 1, scratch);
  }
  double cap() const { return cp.mu_r * cp.k_n * 0.01 * r_eff; }  // |F_n| = k_n delta at rest
};

void expect_pair_torques(bool spring) {
  SpinningPair q(spring);
  const double w = 1e-2;
  q.p.omega[0] = w;
  for (int s = 1; s <= 5; ++s) {  // winding: s = n R w dt, torque_i = R F_r = -R (k_r s + gamma_r R w)
    q.evaluate();
    const double want = -q.r_eff * (q.cp.k_r * s * q.r_eff * w * q.dt + q.cp.gamma_r * q.r_eff * w);
    EXPECT_NEAR(q.p.torque[0], want, 1e-12 * q.cap()) << "step " << s;
    EXPECT_LT(q.p.torque[0], 0.0) << "opposes i's rolling";
    EXPECT_EQ(q.p.torque[1], -q.p.torque[0]) << "j gets the opposite";
  }
  q.p.omega[0] = 0.0;
  q.p.omega[1] = -w;  // the same relative rotation from the other grain: the same torques
  q.evaluate();
  EXPECT_NEAR(q.p.torque[0], -q.r_eff * (q.cp.k_r * 6 * q.r_eff * w * q.dt + q.cp.gamma_r * q.r_eff * w),
              1e-12 * q.cap());
  EXPECT_GT(q.p.torque[1], 0.0) << "opposes j's rolling";

  q.p.omega[1] = 0.0;
  q.p.omega[0] = 10.0;  // past the cap: |torque| = mu_r |F_n| R_eff, the displacement rescaled to match
  for (int s = 0; s < 50; ++s) q.evaluate();
  EXPECT_NEAR(q.p.torque[0], -q.cap(), 1e-12 * q.cap());
  const double f_r = q.p.torque[0] / q.r_eff, v_roll = q.r_eff * 10.0;
  EXPECT_NEAR(q.roll[0], -(f_r + q.cp.gamma_r * v_roll) / q.cp.k_r, 1e-12 * std::fabs(q.roll[0]));
  q.p.omega[0] = 0.0;  // the stretched spring alone
  q.evaluate();
  EXPECT_NEAR(q.p.torque[0], -q.cap() + q.r_eff * q.cp.gamma_r * v_roll, 1e-12 * q.cap());

  q.p.x[1] = 2.0;  // parted: the rolling displacement is gone
  q.evaluate();
  EXPECT_EQ(q.roll[0], 0.0);
  EXPECT_EQ(q.p.torque[0], 0.0);
  q.p.x[1] = 1.09;  // touching again, at rest: no torque
  q.evaluate();
  EXPECT_EQ(q.p.torque[0], 0.0);
}

TEST(RollingResistance, PairTorqueSignLeverCapAndParting) {
  expect_pair_torques(false);
  expect_pair_torques(true);
}

TEST(RollingResistance, ConfigKeysLawAndTimeStepGuard) {
  int listed = 0;
  for (const ConfigKeyInfo& k : config_key_table()) {
    if (k.name == "contact.rolling") listed += k.default_value == "none";
    if (k.name == "contact.k_r") listed += k.unit == "rho g d" && k.lo > 0.0;
    if (k.name == "contact.gamma_r") listed += k.unit == "rho d sqrt(g d)";
    if (k.name == "contact.mu_r") listed += k.unit == "1";
  }
  EXPECT_EQ(listed, 4);
  SimConfig cfg;
  EXPECT_EQ(contact_law(make_contact_params(cfg)), ContactLaw::kViscous) << "off by default";
  cfg.contact_rolling = "sds";
  EXPECT_EQ(contact_law(make_contact_params(cfg)), ContactLaw::kViscousRolling);
  cfg.contact_k_t = 1e5;
  EXPECT_EQ(contact_law(make_contact_params(cfg)), ContactLaw::kSpringRolling);
  EXPECT_NO_THROW(cfg.validate()) << "the defaults run as they are";
  cfg.contact_k_r = 2e7;  // T_r = 2 pi sqrt(m / (2 k_r)) ~ 8e-4 for d = 0.9: 8 steps of dt = 1e-4
  try {
    cfg.validate();
    FAIL() << "a k_r the time step cannot resolve was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("contact.k_r"), std::string::npos) << e.what();
  }
  cfg.contact_rolling = "none";
  EXPECT_NO_THROW(cfg.validate()) << "k_r is unused without rolling";
}

TEST(RollingResistance, KernelsWithoutItAreRefusedByNameAndAutoFallsBack) {
  ::unsetenv("DEM_KERNEL");
  EXPECT_EQ(select_kernel("auto", ContactLaw::kSpringRolling).name, "scalar");
  EXPECT_EQ(select_kernel("auto", ContactLaw::kViscousRolling).name, "scalar");
  try {
    select_kernel("compact", ContactLaw::kViscousRolling);
    FAIL() << "compact was accepted for rolling resistance";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("'compact'"), std::string::npos) << m;
    EXPECT_NE(m.find("contact.rolling"), std::string::npos) << m;
    EXPECT_NE(m.find("scalar"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace dem

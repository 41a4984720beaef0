// Owns: the tangential spring (contact.k_t > 0) against its closed form: a disk on the base given a slip
// velocity sticks (the spring's oscillation at Omega = sqrt(3 k_t / m): rotation makes the contact's effective
// mass m/3) or slides at mu F_n until it rolls at a third of the slip; a pair loaded tangentially, released,
// turned and parted (the scalar kernel); the contact.k_t key and its time-step guard.
// Not here: the bookkeeping of the springs (test_contact_history.cpp), other kernels (tests/kernels).
//
// Tolerances: dt = T/400 of the tangential period T, so the integrator's phase error is ~(2 pi / 400)^2 / 24
// ~ 1e-5 per period; 2e-3 on the period and 1e-2 on amplitudes and speeds sit far above it and far below what
// a wrong effective mass (sqrt 3 in the period), a missing rescale or a wrong sign give (tens of percent).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "core/config.hpp"
#include "core/config_keys.hpp"
#include "engine/cell_list.hpp"
#include "kernels/contact_kernel.hpp"
#include "kernels/kernel_list.hpp"
#include "engine/integrator.hpp"
#include "support/test_support.hpp"

namespace dem {
namespace {

constexpr double kMu = 0.5;

struct DiskOnBase {
  SimConfig cfg;
  double m, k_t, omega_t;  // mass, spring, Omega = sqrt(3 k_t / m)

  DiskOnBase() : cfg(test::free_space_config()) {
    cfg.time_gravity = 1.0;
    cfg.contact_mu_w = kMu;
    cfg.contact_eta_t_ratio = 0.0;  // undamped: the oscillation's frequency and amplitude are exact
    cfg.contact_k_t = 2.0 / 7.0 * cfg.contact_k_n;
    m = std::numbers::pi / 4.0;
    k_t = cfg.contact_k_t;
    omega_t = std::sqrt(3.0 * k_t / m);
    cfg.time_dt = 2.0 * std::numbers::pi / omega_t / 400.0;
  }
  // At rest on the base (at its equilibrium overlap), x = 100 (far from x = 0, where the base's spring changes
  // element), spinning so that its contact point slips at u0 > 0 along +x.
  Simulation start(double u0) const {
    ParticleArrays p;
    p.add(100.0, 0.5 - m * cfg.time_gravity / cfg.contact_k_n, 1.0, 1.0, 0);
    p.omega[0] = u0 / 0.5;
    return Simulation(cfg, std::move(p));
  }
};

TEST(TangentialSpring, DiskOnTheBaseSticksAndOscillatesAtTheRotatingContactsFrequency) {
  const DiskOnBase d;
  const double f_max = 0.5 * kMu * d.m;  // half the friction cone: it must stick
  const double u0 = f_max * d.omega_t / d.k_t;
  Simulation sim = d.start(u0);
  std::vector<double> crossings;
  double prev = 0.0, peak = 0.0, cone_used = 0.0;
  for (int s = 0; s < 1200; ++s) {  // three periods
    sim.step();
    const ParticleArrays& p = sim.particles();
    const double f = p.fx[0];
    peak = std::max(peak, std::fabs(f));
    cone_used = std::max(cone_used, std::fabs(f) / (kMu * (p.fy[0] + d.m)));
    if (s > 0 && (prev < 0.0) != (f < 0.0)) crossings.push_back(sim.time() - sim.config().time_dt * f / (f - prev));
    if (s == 0) {
      EXPECT_LT(f, 0.0) << "the spring opposes the slip";
    }
    prev = f;
  }
  ASSERT_GE(crossings.size(), 4u);
  const double half_period = (crossings.back() - crossings.front()) / static_cast<double>(crossings.size() - 1);
  EXPECT_NEAR(half_period, std::numbers::pi / d.omega_t, 2e-3 * std::numbers::pi / d.omega_t)
      << "m_eff = m would give " << std::numbers::pi * std::sqrt(d.m / d.k_t);
  EXPECT_NEAR(peak, f_max, 1e-2 * f_max);
  EXPECT_LT(cone_used, 0.55) << "a sticking contact stays inside the cone";
}

TEST(TangentialSpring, DiskOnTheBaseSlidesAtMuFnThenRollsAtAThirdOfTheSlip) {
  const DiskOnBase d;
  const double u0 = 0.3;
  Simulation sim = d.start(u0);
  const double t_slip = u0 / (3.0 * kMu * sim.config().time_gravity);  // d(v + omega r)/dt = -3 mu g
  int sliding = 0, off_cone = 0;
  double slip_end = -1.0, v_sum = 0.0;
  int v_count = 0;
  for (int s = 0; s < 40000; ++s) {
    sim.step();
    const ParticleArrays& p = sim.particles();
    const double cap = kMu * (p.fy[0] + d.m);  // mu F_n (fy = F_n - m g)
    const double u = p.vx[0] + p.omega[0] * p.radius[0];
    if (sim.time() < 0.9 * t_slip) {
      ++sliding;
      off_cone += std::fabs(std::fabs(p.fx[0]) - cap) > 1e-9 * cap || !(p.fx[0] < 0.0) || !(u > 0.0);
    } else if (slip_end < 0.0 && std::fabs(p.fx[0]) < cap * (1.0 - 1e-9)) {
      slip_end = sim.time();
    }
    if (sim.time() > 1.2 * t_slip) {
      v_sum += p.vx[0];
      ++v_count;
    }
  }
  EXPECT_GT(sliding, 1000);
  EXPECT_EQ(off_cone, 0) << "sliding: |F_t| = mu F_n exactly, opposing the slip";
  EXPECT_NEAR(slip_end, t_slip, 1e-2 * t_slip);
  EXPECT_NEAR(v_sum / v_count, -u0 / 3.0, 1e-2 * u0 / 3.0) << "rolling: m v = -m u0 / 3";
}

// Two touching grains, j fixed, through the scalar history kernel called as a step would (positions held).
struct LoadedPair {
  ParticleArrays p;
  NeighborList nl;
  ContactParams cp;
  std::vector<double> xi_x{0.0}, xi_y{0.0};
  double dt = 1e-4;
  KernelScratch scratch;

  LoadedPair() {
    p.add(0.0, 0.0, 1.0, 1.0, 0);
    p.add(0.99, 0.0, 1.0, 1.0, 1);  // overlap 0.01, n = (-1, 0) from j to i
    nl.offsets = {0, 1, 1};
    nl.neighbors.push_back(1);
    SimConfig cfg;
    cfg.contact_k_t = 2.0 / 7.0 * cfg.contact_k_n;
    cp = make_contact_params(cfg);
  }
  // One force evaluation; returns the force on grain 0 minus its normal part (F_t).
  std::pair<double, double> tangential() {
    reset_forces(p, 0.0);
    kernels::scalar::compute<ContactLaw::kSpring>(p, nl, cp, PairState{xi_x.data(), xi_y.data(), dt}, nullptr, 1,
                                                   scratch);
    const double dx = p.x[0] - p.x[1], dy = p.y[0] - p.y[1], dist = std::hypot(dx, dy);
    const double nx = dx / dist, ny = dy / dist, fn = p.fx[0] * nx + p.fy[0] * ny;
    return {p.fx[0] - fn * nx, p.fy[0] - fn * ny};
  }
  double eta_t() const { return cp.eta_t_ratio * normal_damping(reduced_mass(p.mass[0], p.mass[1]), cp.beta_p, cp); }
  double cap() const { return cp.mu_p * cp.k_n * 0.01; }
};

TEST(TangentialSpring, PairLoadedReleasedTurnedAndParted) {
  LoadedPair q;
  const double v = 1e-3;
  q.p.vy[0] = v;
  for (int s = 1; s <= 10; ++s) {  // loading: xi = s v dt, F_t = -(k_t xi + eta_t v)
    const double ft = q.tangential().second;
    EXPECT_NEAR(ft, -(q.cp.k_t * s * v * q.dt + q.eta_t() * v), 1e-12 * q.cap()) << "step " << s;
  }
  q.p.vy[0] = 0.0;  // released: the spring holds its force
  const double held = -q.cp.k_t * 10 * v * q.dt;
  for (int s = 0; s < 3; ++s) EXPECT_NEAR(q.tangential().second, held, 1e-12 * q.cap());

  q.p.vy[0] = 10.0;  // past the cone: capped, xi rescaled to match
  for (int s = 0; s < 50; ++s) q.tangential();
  const double capped = q.tangential().second;
  EXPECT_NEAR(capped, -q.cap(), 1e-12 * q.cap());
  EXPECT_NEAR(q.xi_y[0], -(capped + q.eta_t() * 10.0) / q.cp.k_t, 1e-12 * std::fabs(q.xi_y[0]));
  q.p.vy[0] = 0.0;
  const double relaxed = q.tangential().second;  // the stretched spring alone: -(cap - eta_t v)
  EXPECT_NEAR(relaxed, capped + q.eta_t() * 10.0, 1e-12 * q.cap());

  // Turned by 60 degrees about grain 0 (same overlap): xi follows into the new tangent, |xi| cos 60.
  const double xi0 = q.xi_y[0], a = std::numbers::pi / 3.0;
  q.p.x[1] = 0.99 * std::cos(a);
  q.p.y[1] = 0.99 * std::sin(a);
  const auto [tx, ty] = q.tangential();
  EXPECT_NEAR(std::hypot(tx, ty), q.cp.k_t * std::fabs(xi0) * std::cos(a), 1e-9 * q.cap());

  q.p.x[1] = 2.0;  // parted: the spring is gone
  q.p.y[1] = 0.0;
  q.tangential();
  EXPECT_EQ(q.xi_x[0], 0.0);
  EXPECT_EQ(q.xi_y[0], 0.0);
  q.p.x[1] = 0.99;  // touching again, at rest: no tangential force
  const auto [rx, ry] = q.tangential();
  EXPECT_NEAR(std::hypot(rx, ry), 0.0, 1e-12 * q.cap());
  EXPECT_EQ(q.xi_y[0], 0.0);
}

TEST(TangentialSpring, ConfigKeyAndTimeStepGuard) {
  bool listed = false;
  for (const ConfigKeyInfo& k : config_key_table())
    if (k.name == "contact.k_t") {
      listed = true;
      EXPECT_EQ(k.unit, "rho g d");
      EXPECT_EQ(k.default_value, "0");
      EXPECT_EQ(k.lo, 0.0);
    }
  EXPECT_TRUE(listed);
  SimConfig cfg;
  EXPECT_NE(cfg.to_toml().find("k_t = 0"), std::string::npos);
  cfg.contact_k_t = 2.0 / 7.0 * cfg.contact_k_n;
  EXPECT_NO_THROW(cfg.validate());
  cfg.contact_k_t = 4.0 * cfg.contact_k_n;  // T_t = 2 pi sqrt(m/6 / k_t) ~ 1e-3: 10 steps of dt = 1e-4
  try {
    cfg.validate();
    FAIL() << "a k_t the time step cannot resolve was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("contact.k_t"), std::string::npos) << e.what();
  }
  EXPECT_THROW(apply_override(cfg, "contact.k_t=-1"), ConfigError);
}

}  // namespace
}  // namespace dem

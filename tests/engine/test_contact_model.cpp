// Owns: analytic checks of the contact law through the full step pipeline: binary and wall restitution,
// contact time, friction cap, rolling, resting overlap, energy conservation. Not here: kernel equivalence.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "engine/integrator.hpp"
#include "core/rng.hpp"
#include "support/test_support.hpp"

namespace dem {
namespace {

double analytic_tc(double k_n, double m_eff, double e) {
  const double beta = damping_beta(e);
  const double eta = 2.0 * beta * std::sqrt(m_eff * k_n);
  return std::numbers::pi / std::sqrt(k_n / m_eff - std::pow(eta / (2.0 * m_eff), 2));
}

struct CollisionResult {
  double v_ratio;   // -(relative normal velocity after)/(before)
  double duration;  // time with overlap > 0
};

// Two disks approaching head-on along x with speeds +v and -v.
CollisionResult head_on(double d1, double d2, double v, double e, double dt) {
  SimConfig cfg = test::free_space_config();
  cfg.contact_e_p = e;
  cfg.time_dt = dt;
  ParticleArrays p;
  p.add(-0.5 * (d1 + d2) / 2 - 0.01, 100.0, d1, 1.0, 0);
  p.add(+0.5 * (d1 + d2) / 2 + 0.01, 100.0, d2, 1.0, 1);
  p.vx[0] = v;
  p.vx[1] = -v;
  Simulation sim(cfg, std::move(p));
  int contact_steps = 0;
  for (int k = 0; k < 200000; ++k) {
    sim.step();
    const auto& q = sim.particles();
    const double gap = std::fabs(q.x[1] - q.x[0]) - q.radius[0] - q.radius[1];
    if (gap < 0) ++contact_steps;
    if (contact_steps > 0 && gap > 0.01) break;
  }
  const auto& q = sim.particles();
  const int a = q.id[0] == 0 ? 0 : 1, b = 1 - a;
  return {(q.vx[b] - q.vx[a]) / (2.0 * v), contact_steps * cfg.time_dt};
}

// The dashpot switches on and off with the overlap; a step resolves contact onset and end only to dt,
// which biases e upward by O(dt/t_c): ~0.008 at the production dt = t_c/20. So e is checked to 1e-3 at
// dt = t_c/200, the production dt to 1e-2, and the bias must shrink with dt (first order).
TEST(ContactModel, BinaryRestitutionIsEForEveryPairSize) {
  for (double d2 : {0.9, 1.0, 1.1}) {
    for (double v : {0.1, 1.0}) {
      const double m1 = std::numbers::pi / 4, m2 = std::numbers::pi * d2 * d2 / 4;
      const double tc = analytic_tc(1e6, m1 * m2 / (m1 + m2), 0.9);
      const CollisionResult fine = head_on(1.0, d2, v, 0.9, 1e-5);
      const CollisionResult prod = head_on(1.0, d2, v, 0.9, 1e-4);
      EXPECT_NEAR(fine.v_ratio, 0.9, 1e-3) << "d2 = " << d2 << " v = " << v;
      EXPECT_NEAR(prod.v_ratio, 0.9, 1e-2) << "d2 = " << d2 << " v = " << v;
      EXPECT_LT(std::fabs(fine.v_ratio - 0.9), 0.3 * std::fabs(prod.v_ratio - 0.9) + 1e-4);
      EXPECT_NEAR(prod.duration, tc, 2e-4) << "d2 = " << d2;  // two production steps
      EXPECT_NEAR(fine.duration, tc, 2e-5) << "d2 = " << d2;
    }
  }
}

TEST(ContactModel, WallRestitutionOnTheBase) {
  SimConfig cfg = test::free_space_config();
  cfg.time_dt = 1e-5;  // see BinaryRestitution: 1e-3 needs dt = t_c/200
  ParticleArrays p;
  p.add(0.0, 0.51, 1.0, 1.0, 0);
  p.vy[0] = -1.0;
  Simulation sim(cfg, std::move(p));
  int contact_steps = 0;
  for (int k = 0; k < 50000; ++k) {
    sim.step();
    if (sim.particles().y[0] < 0.5) ++contact_steps;
    if (contact_steps > 0 && sim.particles().y[0] > 0.52) break;
  }
  EXPECT_NEAR(sim.particles().vy[0], 0.9, 1e-3);
  EXPECT_NEAR(contact_steps * cfg.time_dt, analytic_tc(1e6, std::numbers::pi / 4, 0.9), 2e-5);
}

TEST(ContactModel, RestingDiskSettlesAtOverlapMgOverKn) {
  SimConfig cfg = test::free_space_config();
  cfg.time_gravity = 1.0;
  ParticleArrays p;
  p.add(3.0, 0.5, 1.0, 1.0, 0);
  Simulation sim(cfg, std::move(p));
  for (int k = 0; k < 20000; ++k) sim.step();
  const double m = std::numbers::pi / 4;
  const double overlap = 0.5 - sim.particles().y[0];
  EXPECT_NEAR(overlap, m * 1.0 / 1e6, 1e-3 * m / 1e6);
}

TEST(ContactModel, TangentialForceNeverExceedsMuFn) {
  ContactParams cp{1e6, damping_beta(0.9), damping_beta(0.9), 0.4, 0.4, 0.5, false};
  Rng rng(3);
  for (int k = 0; k < 10000; ++k) {
    const double a = rng.uniform(0, 2 * std::numbers::pi);
    const double nx = std::cos(a), ny = std::sin(a);
    const ContactForce f = contact_force(rng.uniform(0, 1e-3), nx, ny, rng.uniform(-3, 3), rng.uniform(-3, 3),
                                         rng.uniform(-3, 3), rng.uniform(0.2, 0.5), cp.beta_p, cp.mu_p, cp);
    const double fn_vec = f.fx * nx + f.fy * ny;
    const double ftx = f.fx - fn_vec * nx, fty = f.fy - fn_vec * ny;
    EXPECT_NEAR(fn_vec, f.f_n, 1e-9 * (1 + std::fabs(f.f_n)));
    EXPECT_LE(std::hypot(ftx, fty), 0.4 * std::fabs(f.f_n) * (1 + 1e-12) + 1e-12);
  }
}

// A disk sliding on the base without spin: friction (Coulomb-capped) decelerates it and spins it up until
// the contact point stops slipping, v = omega r. With J = m r^2/2 the rolling speed is v0 * 2/3
// (angular momentum about the contact point is conserved while the normal force passes through it).
TEST(ContactModel, SlidingDiskSpinsUpAndRolls) {
  SimConfig cfg = test::free_space_config();
  cfg.time_gravity = 1.0;
  ParticleArrays p;
  p.add(0.0, 0.5 - std::numbers::pi / 4 / 1e6, 1.0, 1.0, 0);
  p.vx[0] = 1.0;
  Simulation sim(cfg, std::move(p));
  double first_omega = 0.0;
  for (int k = 0; k < 40000; ++k) {
    sim.step();
    if (k == 10) first_omega = sim.particles().omega[0];
  }
  const auto& q = sim.particles();
  EXPECT_LT(first_omega, 0.0);  // moving +x on the floor spins clockwise
  EXPECT_NEAR(q.vx[0], 2.0 / 3.0, 5e-3);
  EXPECT_NEAR(q.vx[0] + q.omega[0] * q.radius[0], 0.0, 5e-3);  // rolling without slip
}

// Spring energy k delta^2 / 2 of every overlap, grains and walls (brute force).
double spring_energy(const ParticleArrays& p, double k_n, double half_width) {
  double e = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double delta = p.radius[i] + p.radius[j] - std::hypot(p.x[i] - p.x[j], p.y[i] - p.y[j]);
      if (delta > 0) e += 0.5 * k_n * delta * delta;
    }
    for (double delta : {p.radius[i] - (p.x[i] + half_width), p.radius[i] - (half_width - p.x[i]),
                         p.radius[i] - std::fabs(p.y[i])})
      if (delta > 0) e += 0.5 * k_n * delta * delta;
  }
  return e;
}

// e = 1, mu = 0: no dissipation, so kinetic + spring energy is conserved up to velocity Verlet's
// bounded error; at dt = t_c/20 each contact's onset costs or gains O((dt/t_c)^2) of its energy, a
// random walk over the ~10^3 contacts here. Damping at e = 0.9 would lose ~20 % of the energy.
TEST(ContactModel, ElasticFrictionlessGasConservesEnergy) {
  SimConfig cfg = test::free_space_config();
  cfg.silo_width = 20.0;
  cfg.contact_e_p = cfg.contact_e_w = 1.0;
  cfg.contact_mu_p = cfg.contact_mu_w = 0.0;
  ParticleArrays p;
  Rng rng(11);
  int id = 0;
  for (int row = 0; row < 10; ++row)
    for (int col = 0; col < 10; ++col) {
      const std::size_t i = p.add(-9.0 + 1.8 * col + 0.5, 1.0 + 1.8 * row, rng.uniform(0.9, 1.1), 1.0, id++);
      p.vx[i] = rng.uniform(-1, 1);
      p.vy[i] = rng.uniform(-1, 1);
    }
  // The box has no lid; with no gravity and speeds below 1.5 no grain leaves the 18 d tall region
  // in the one time unit simulated, and the 100 grains at area fraction ~0.25 collide often.
  Simulation sim(cfg, std::move(p));
  const double e0 = kinetic_energy(sim.particles()) + spring_energy(sim.particles(), cfg.contact_k_n, 10.0);
  for (int k = 0; k < 10000; ++k) sim.step();
  const double e1 = kinetic_energy(sim.particles()) + spring_energy(sim.particles(), cfg.contact_k_n, 10.0);
  EXPECT_NEAR(e1, e0, 1e-3 * e0);
}

}  // namespace
}  // namespace dem

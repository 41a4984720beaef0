// Owns: the contact law through the real code paths against its closed-form solution (contact_analytic.hpp):
// a grain hitting a side wall and an orifice edge (restitution e_w, contact time, force direction, Coulomb
// spin-up), and, for every pair kernel, a sliding pair (Coulomb cap, torques) and a spinning disk (viscous
// tangential force, spin-up of the disk it hits), each with clip_normal off and on and eta_t_ratio != 0.5.
// Not here: the kernels against the scalar reference (test_kernel_equivalence.cpp), binary restitution and the
// base (test_contact_model.cpp).
//
// Tolerances: a step resolves contact onset and end only to dt, so the rebound speed, the impulses and the
// spins carry an O(dt / t_c) error (test_contact_model.cpp: ~0.008 of e at dt = t_c/20). Here dt = t_c/1000,
// so 2e-3 relative leaves a factor >= 3 over the largest measured error (6e-4), while a wrong damping,
// a missing clip, eta_t_ratio ignored (0.5 instead of 2) or a cap on the wrong side change the result by
// 5 % to 100 %.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "support/contact_analytic.hpp"
#include "support/test_support.hpp"

namespace dem {
namespace {

constexpr double kSteps = 1000.0;  // [1] time steps per contact duration
constexpr double kRelTol = 2e-3;   // [1] see the header comment

double disk_mass(double d) { return std::numbers::pi * d * d / 4.0; }  // density 1

SimConfig analytic_config(const std::string& kernel, bool clip, double eta_t_ratio, double mu) {
  SimConfig cfg = test::free_space_config();
  cfg.run_kernel = kernel;
  cfg.contact_clip_normal = clip;
  cfg.contact_eta_t_ratio = eta_t_ratio;
  cfg.contact_mu_p = cfg.contact_mu_w = mu;
  cfg.contact_e_p = 0.8;
  cfg.contact_e_w = 0.7;
  return cfg;
}

// Steps until the grains (or the grain and the wall) have touched and separated again. `gap` < 0 in contact.
template <class Gap, class Each>
int run_collision(Simulation& sim, Gap gap, Each each) {
  int contact_steps = 0;
  for (int k = 0; k < 100000; ++k) {
    sim.step();
    if (gap(sim.particles()) < 0.0) {
      ++contact_steps;
      each(sim.particles());
    } else if (contact_steps > 0) {
      break;
    }
  }
  return contact_steps;
}

std::string describe(bool clip, const std::string& kernel = "") {
  return (kernel.empty() ? "" : kernel + ", ") + (clip ? "clip_normal on" : "clip_normal off");
}

// --- walls (the step pipeline's add_wall_forces) ---

// Head on into the right side wall x = W/2: rebound e_w (or the clipped contact's), duration, and the force
// on the grain along -x only.
TEST(ContactAnalytic, SideWallRestitutionDurationAndForceDirection) {
  for (bool clip : {false, true}) {
    SimConfig cfg = analytic_config("scalar", clip, 2.0, 0.5);
    const double m = disk_mass(1.0), v = 0.3;
    const test::NormalContact nc{m, cfg.contact_k_n, damping_beta(cfg.contact_e_w), v, clip};
    cfg.time_dt = nc.duration() / kSteps;
    cfg.silo_width = 40.0;
    ParticleArrays p;
    p.add(20.0 - 0.5 - 1e-3, 30.0, 1.0, 1.0, 0);
    p.vx[0] = v;
    Simulation sim(cfg, std::move(p));
    int pushing = 0, pulling = 0, sideways = 0;
    const int steps = run_collision(sim, [](const ParticleArrays& q) { return 20.0 - q.x[0] - q.radius[0]; },
                                    [&](const ParticleArrays& q) {
                                      pushing += q.fx[0] < 0.0;
                                      pulling += q.fx[0] > 0.0;
                                      sideways += q.fy[0] != 0.0;
                                    });
    const auto& q = sim.particles();
    // Along the normal only; away from the wall until t*, then (unclipped) the dashpot pulls, clipped nothing.
    EXPECT_EQ(sideways, 0) << describe(clip);
    EXPECT_NEAR(pushing * cfg.time_dt, nc.pushing_time(), 2.0 * cfg.time_dt) << describe(clip);
    if (clip) EXPECT_EQ(pulling, 0) << "clip_normal: the wall never pulls";
    else EXPECT_NEAR(pulling * cfg.time_dt, nc.duration() - nc.pushing_time(), 2.0 * cfg.time_dt);
    EXPECT_NEAR(-q.vx[0] / v, nc.rebound_speed() / v, kRelTol) << describe(clip);
    if (!clip) EXPECT_NEAR(-q.vx[0] / v, cfg.contact_e_w, kRelTol) << "unclipped: exactly e_w";
    EXPECT_NEAR(steps * cfg.time_dt, nc.duration(), 2.0 * cfg.time_dt) << describe(clip);
    EXPECT_EQ(q.vy[0], 0.0);
    EXPECT_EQ(q.omega[0], 0.0) << "a normal impact exerts no torque";
  }
}

// Into the orifice edge at (D/2, 0) from above the opening, along the diagonal: the edge is a point, so the
// force points from it to the grain's centre throughout, and the grain rebounds along the same diagonal.
TEST(ContactAnalytic, OrificeEdgeRestitutionDurationAndForceDirection) {
  for (bool clip : {false, true}) {
    SimConfig cfg = analytic_config("scalar", clip, 2.0, 0.5);
    const double m = disk_mass(1.0), v = 0.3;
    const test::NormalContact nc{m, cfg.contact_k_n, damping_beta(cfg.contact_e_w), v, clip};
    cfg.time_dt = nc.duration() / kSteps;
    cfg.silo_width = 40.0;
    cfg.silo_orifice_width = 10.0;
    const double ex = 5.0, s = std::sqrt(0.5), start = 0.5 + 1e-3;  // edge x; diagonal; centre-edge distance
    ParticleArrays p;
    p.add(ex - start * s, start * s, 1.0, 1.0, 0);
    p.vx[0] = v * s;
    p.vy[0] = -v * s;
    Simulation sim(cfg, std::move(p));
    sim.open_orifice();
    int pushing = 0, pulling = 0;
    double worst_sine = 0.0;
    auto gap = [&](const ParticleArrays& q) { return std::hypot(q.x[0] - ex, q.y[0]) - q.radius[0]; };
    const int steps = run_collision(sim, gap, [&](const ParticleArrays& q) {
      const double nx = q.x[0] - ex, ny = q.y[0];  // edge -> centre
      const double f = std::hypot(q.fx[0], q.fy[0]), d = std::hypot(nx, ny);
      const double along = q.fx[0] * nx + q.fy[0] * ny;
      pushing += along > 0.0;
      pulling += along < 0.0;
      if (f > 0.0) worst_sine = std::max(worst_sine, std::fabs(q.fx[0] * ny - q.fy[0] * nx) / (f * d));
    });
    const auto& q = sim.particles();
    EXPECT_NEAR(pushing * cfg.time_dt, nc.pushing_time(), 2.0 * cfg.time_dt) << describe(clip);
    if (clip) EXPECT_EQ(pulling, 0) << "clip_normal: the edge never pulls";
    else EXPECT_NEAR(pulling * cfg.time_dt, nc.duration() - nc.pushing_time(), 2.0 * cfg.time_dt);
    EXPECT_LT(worst_sine, 1e-9) << describe(clip) << ": the edge force is along edge -> centre";
    const double out_x = -q.vx[0] / s, out_y = q.vy[0] / s;  // speed back along the diagonal, both components
    EXPECT_NEAR(out_x / v, nc.rebound_speed() / v, kRelTol) << describe(clip);
    EXPECT_NEAR(out_y / v, nc.rebound_speed() / v, kRelTol) << describe(clip);
    if (!clip) EXPECT_NEAR(std::hypot(q.vx[0], q.vy[0]) / v, cfg.contact_e_w, kRelTol);
    EXPECT_NEAR(steps * cfg.time_dt, nc.duration(), 2.0 * cfg.time_dt) << describe(clip);
    EXPECT_NEAR(q.omega[0], 0.0, 1e-9) << "a central impact exerts no torque";
  }
}

// Sliding up the side wall fast enough that friction stays at its Coulomb cap mu_w |F_n| through the whole
// contact: the spin is -mu_w r / J times the integral of |F_n| (clipped or not), the tangential slowdown
// mu_w / m times it; the normal rebound is that of the head-on impact.
TEST(ContactAnalytic, SideWallSlidingGrainSpinsUpAtTheCoulombCap) {
  for (bool clip : {false, true}) {
    SimConfig cfg = analytic_config("scalar", clip, 2.0, 0.5);
    const double m = disk_mass(1.0), r = 0.5, inertia = m * r * r / 2.0, v = 0.3, u = 3.0;
    const test::NormalContact nc{m, cfg.contact_k_n, damping_beta(cfg.contact_e_w), v, clip};
    cfg.time_dt = nc.duration() / kSteps;
    cfg.silo_width = 40.0;
    const double jt = cfg.contact_mu_w * nc.abs_normal_impulse();  // tangential impulse at the cap
    // Cap binding throughout: eta_t |slip| > mu |F_n| at the peak force, with the slip left at the end.
    const double slip_end = u - 3.0 * jt / m;
    const double peak = nc.force(0.5 * std::numbers::pi / nc.w());
    ASSERT_GT(cfg.contact_eta_t_ratio * nc.eta() * slip_end, 1.5 * cfg.contact_mu_w * peak) << "test set-up";
    ParticleArrays p;
    p.add(20.0 - 0.5 - 1e-3, 30.0, 1.0, 1.0, 0);
    p.vx[0] = v;
    p.vy[0] = u;
    Simulation sim(cfg, std::move(p));
    run_collision(sim, [](const ParticleArrays& q) { return 20.0 - q.x[0] - q.radius[0]; },
                  [](const ParticleArrays&) {});
    const auto& q = sim.particles();
    EXPECT_NEAR(q.omega[0] / (-jt * r / inertia), 1.0, kRelTol) << describe(clip) << ": omega " << q.omega[0];
    EXPECT_NEAR((u - q.vy[0]) / (jt / m), 1.0, kRelTol) << describe(clip);
    EXPECT_NEAR(-q.vx[0] / nc.rebound_speed(), 1.0, kRelTol) << describe(clip);
  }
}

// --- pair kernels (the step pipeline with each registered kernel) ---

class PairContactAnalytic : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    if (!kernel_supported(test::kernel_named(GetParam()))) GTEST_SKIP() << GetParam() << " is not supported on this CPU";
  }
};

// Two equal disks, i on the left, approach along x at relative speed v while sliding past each other at u
// (i up, j down), mu_p small enough that friction stays at mu_p |F_n| throughout. Each disk gets the tangential
// impulse J_t = mu_p * integral |F_n| (opposing its slip) and the same spin -J_t r / J: both turn clockwise.
TEST_P(PairContactAnalytic, SlidingPairAtTheCoulombCap) {
  for (bool clip : {false, true}) {
    // u t_c ~ 4e-4 d of sliding turns the normal by ~4e-4 rad: a ~ (u / v) 4e-4 = 2e-4 error in the rebound.
    SimConfig cfg = analytic_config(GetParam(), clip, 2.0, 0.03);
    const double m = disk_mass(1.0), r = 0.5, inertia = m * r * r / 2.0, v = 0.3, u = 0.15;
    const test::NormalContact nc{m / 2.0, cfg.contact_k_n, damping_beta(cfg.contact_e_p), v, clip};
    cfg.time_dt = nc.duration() / kSteps;
    const double jt = cfg.contact_mu_p * nc.abs_normal_impulse();
    const double slip_end = u - 6.0 * jt / m;  // 2/m from the linear velocities, 4/m from the two spins
    const double peak = nc.force(0.5 * std::numbers::pi / nc.w());
    ASSERT_GT(cfg.contact_eta_t_ratio * nc.eta() * slip_end, 1.5 * cfg.contact_mu_p * peak) << "test set-up";
    ParticleArrays p;
    p.add(-0.5 - 5e-4, 100.0, 1.0, 1.0, 0);
    p.add(+0.5 + 5e-4, 100.0, 1.0, 1.0, 1);
    p.vx[0] = v / 2; p.vy[0] = u / 2;
    p.vx[1] = -v / 2; p.vy[1] = -u / 2;
    Simulation sim(cfg, std::move(p));
    auto gap = [](const ParticleArrays& q) { return std::hypot(q.x[1] - q.x[0], q.y[1] - q.y[0]) - 1.0; };
    run_collision(sim, gap, [](const ParticleArrays&) {});
    const auto& q = sim.particles();
    const int a = q.id[0] == 0 ? 0 : 1, b = 1 - a;
    const double expect_omega = -jt * r / inertia;
    EXPECT_NEAR(q.omega[a] / expect_omega, 1.0, kRelTol) << describe(clip, GetParam()) << ": " << q.omega[a];
    EXPECT_NEAR(q.omega[b] / expect_omega, 1.0, kRelTol) << describe(clip, GetParam()) << ": " << q.omega[b];
    // Along the normal at separation (it turned by ~u t_c / d ~ 1e-2 rad while they slid past each other).
    const double dx = q.x[a] - q.x[b], dy = q.y[a] - q.y[b], d = std::hypot(dx, dy);
    const double nx = dx / d, ny = dy / d;
    const double vrx = q.vx[a] - q.vx[b], vry = q.vy[a] - q.vy[b];
    EXPECT_NEAR((vrx * nx + vry * ny) / nc.rebound_speed(), 1.0, kRelTol) << describe(clip, GetParam());
    // Tangential: the slip left, u - 6 J_t / m (relative velocity + both rims); a difference of two terms
    // 3x its size, and the turning normal mixes in ~1e-3 of it (measured 1.6e-3): checked to 5e-3.
    const double slip = vrx * ny - vry * nx + q.omega[a] * r + q.omega[b] * r;
    EXPECT_NEAR(std::fabs(slip) / slip_end, 1.0, 5e-3) << describe(clip, GetParam());
    EXPECT_NEAR(q.vy[a] + q.vy[b], 0.0, 1e-12) << "momentum";
  }
}

// A disk spinning at w0 hits a resting one head on, slowly enough in slip (w0 r = 0.1) that friction stays
// viscous, F_t = -eta_t v_t with eta_t = eta_t_ratio eta_n: the slip decays as exp(-6 eta_t t / m) while
// F_n > 0 (all the contact without clipping, until t* with it), and the resting disk spins up by the same
// torque impulse as slows the spinning one: dw = -(r / J) u0 (1 - exp(-6 eta_t T / m)) / (6 / m).
TEST_P(PairContactAnalytic, SpinningDiskSpinsUpTheOtherViscously) {
  for (bool clip : {false, true}) {
    SimConfig cfg = analytic_config(GetParam(), clip, 2.0, 10.0);
    const double m = disk_mass(1.0), r = 0.5, inertia = m * r * r / 2.0, v = 0.3, w0 = 0.2, u0 = w0 * r;
    const test::NormalContact nc{m / 2.0, cfg.contact_k_n, damping_beta(cfg.contact_e_p), v, clip};
    cfg.time_dt = nc.duration() / kSteps;
    const double eta_t = cfg.contact_eta_t_ratio * nc.eta();
    // Viscous throughout: eta_t u0 below mu |F_n| at the contact's start (F_n = eta v) and end.
    ASSERT_LT(eta_t * u0, 0.5 * cfg.contact_mu_p * nc.eta() * v * cfg.contact_e_p) << "test set-up";
    const double decay = std::exp(-6.0 * eta_t * nc.force_time() / m);
    const double dw = -(r / inertia) * u0 * (1.0 - decay) / (6.0 / m);
    ParticleArrays p;
    p.add(-0.5 - 5e-4, 100.0, 1.0, 1.0, 0);
    p.add(+0.5 + 5e-4, 100.0, 1.0, 1.0, 1);
    p.vx[0] = v;
    p.omega[0] = w0;
    Simulation sim(cfg, std::move(p));
    auto gap = [](const ParticleArrays& q) { return std::hypot(q.x[1] - q.x[0], q.y[1] - q.y[0]) - 1.0; };
    run_collision(sim, gap, [](const ParticleArrays&) {});
    const auto& q = sim.particles();
    const int a = q.id[0] == 0 ? 0 : 1, b = 1 - a;
    EXPECT_NEAR((q.omega[a] - w0) / dw, 1.0, kRelTol) << describe(clip, GetParam()) << ": " << q.omega[a];
    EXPECT_NEAR(q.omega[b] / dw, 1.0, kRelTol) << describe(clip, GetParam()) << ": spin-up " << q.omega[b];
    const double slip = (q.vy[a] - q.vy[b]) + q.omega[a] * r + q.omega[b] * r;  // n ~ (-1, 0), n x z = (0, 1)
    EXPECT_NEAR(slip / (u0 * decay), 1.0, kRelTol) << describe(clip, GetParam());
    EXPECT_NEAR(std::fabs(q.vx[a] - q.vx[b]) / nc.rebound_speed(), 1.0, kRelTol) << describe(clip, GetParam());
  }
}

// A disk spinning fast (w0 r = 3) against a resting one: friction at its cap throughout; both disks get
// the spin change -mu_p r / J times the integral of |F_n|.
TEST_P(PairContactAnalytic, SpinningDiskAtTheCoulombCap) {
  for (bool clip : {false, true}) {
    SimConfig cfg = analytic_config(GetParam(), clip, 2.0, 0.5);
    const double m = disk_mass(1.0), r = 0.5, inertia = m * r * r / 2.0, v = 0.3, w0 = 8.0;
    const test::NormalContact nc{m / 2.0, cfg.contact_k_n, damping_beta(cfg.contact_e_p), v, clip};
    cfg.time_dt = nc.duration() / kSteps;
    const double jt = cfg.contact_mu_p * nc.abs_normal_impulse();
    const double peak = nc.force(0.5 * std::numbers::pi / nc.w());
    ASSERT_GT(cfg.contact_eta_t_ratio * nc.eta() * (w0 * r - 6.0 * jt / m), 1.5 * cfg.contact_mu_p * peak);
    ParticleArrays p;
    p.add(-0.5 - 5e-4, 100.0, 1.0, 1.0, 0);
    p.add(+0.5 + 5e-4, 100.0, 1.0, 1.0, 1);
    p.vx[0] = v;
    p.omega[0] = w0;
    Simulation sim(cfg, std::move(p));
    auto gap = [](const ParticleArrays& q) { return std::hypot(q.x[1] - q.x[0], q.y[1] - q.y[0]) - 1.0; };
    run_collision(sim, gap, [](const ParticleArrays&) {});
    const auto& q = sim.particles();
    const int a = q.id[0] == 0 ? 0 : 1, b = 1 - a;
    EXPECT_NEAR((q.omega[a] - w0) / (-jt * r / inertia), 1.0, kRelTol) << describe(clip, GetParam());
    EXPECT_NEAR(q.omega[b] / (-jt * r / inertia), 1.0, kRelTol) << describe(clip, GetParam()) << ": spin-up";
    EXPECT_NEAR(std::fabs(q.vy[a] - q.vy[b]) / (2.0 * jt / m), 1.0, kRelTol) << describe(clip, GetParam());
  }
}

std::vector<std::string> kernel_names() {
  std::vector<std::string> out;
  for (const auto& k : available_kernels()) out.emplace_back(k.name);
  return out;
}

INSTANTIATE_TEST_SUITE_P(AllKernels, PairContactAnalytic, ::testing::ValuesIn(kernel_names()),
                         [](const auto& info) { return info.param; });

}  // namespace
}  // namespace dem

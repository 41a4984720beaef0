// Owns: tests of the physics guards (each kind fires on a state built to break it, names step and grain,
// gives a cause; a sane state passes) and of the guard path through the CLI (exit 1, dump, no checkpoint).
// Not here: checkpoint tests (test_checkpoint.cpp).
#include <fstream>
#include <regex>

#include <gtest/gtest.h>

#include "run/checkpoint.hpp"
#include "sim/guards.hpp"
#include "core/io.hpp"
#include "support/test_support.hpp"

namespace dem {
namespace {

namespace fs = std::filesystem;
using Kind = GuardViolation::Kind;

constexpr double kTop = 20.0;  // [d] domain top given to the guard

// Three unit disks at rest well apart in a closed silo of width 10; one step builds the neighbour list.
struct Scene {
  SimConfig cfg;
  ParticleArrays p;
  Scene() {
    cfg.silo_width = 10.0;
    cfg.silo_orifice_width = 3.0;
    cfg.particles_count = 3;
    cfg.run_kernel = "scalar";
    p.add(-2.0, 5.0, 1.0, 1.0, 0);
    p.add(0.0, 5.0, 1.0, 1.0, 1);
    p.add(2.0, 5.0, 1.0, 1.0, 2);
  }
  // Index of grain `id` (the cell sort permutes arrays).
  static std::size_t at(const Simulation& s, int32_t id) {
    for (std::size_t k = 0; k < s.particles().size(); ++k)
      if (s.particles().id[k] == id) return k;
    return 0;
  }
  Simulation stepped() {
    Simulation s(cfg, p);
    s.step();
    return s;
  }
};

TEST(Guards, SaneStatePasses) {
  Scene sc;
  Simulation s = sc.stepped();
  EXPECT_FALSE(check_physics(s, kTop).has_value());
}

TEST(Guards, OverlapAboveTheLimitNamesBothGrainsAndTheCause) {
  Scene sc;
  sc.p.x[1] = -1.2;  // 0.2 d into grain 0
  Simulation s = sc.stepped();
  const auto v = check_physics(s, kTop);
  ASSERT_TRUE(v.has_value());
  EXPECT_EQ(v->kind, Kind::kOverlap);
  EXPECT_EQ(std::min(v->id, v->other_id), 0);
  EXPECT_EQ(std::max(v->id, v->other_id), 1);
  const std::string m = v->message();
  EXPECT_NE(m.find("physics guard at step 1: grain"), std::string::npos) << m;
  EXPECT_NE(m.find("run.max_overlap = 0.05 d"), std::string::npos) << m;
  EXPECT_NE(m.find("likely cause: time.dt"), std::string::npos) << m;
}

TEST(Guards, OverlapJustBelowTheLimitPasses) {
  Scene sc;
  sc.p.x[1] = -1.0 + 0.04;  // 0.04 d < run.max_overlap = 0.05 d
  Simulation s = sc.stepped();
  EXPECT_FALSE(check_physics(s, kTop).has_value());
}

TEST(Guards, NonFiniteValueIsFoundFirst) {
  Scene sc;
  Simulation s = sc.stepped();
  s.particles_mut().vy[Scene::at(s, 2)] = std::numeric_limits<double>::quiet_NaN();
  s.particles_mut().x[Scene::at(s, 0)] = 50.0;  // also outside, but NaN poisons everything: reported first
  const auto v = check_physics(s, kTop);
  ASSERT_TRUE(v.has_value());
  EXPECT_EQ(v->kind, Kind::kNonFinite);
  EXPECT_EQ(v->id, 2);
  EXPECT_NE(v->what.find("vy = nan"), std::string::npos) << v->what;
}

TEST(Guards, GrainOutsideTheDomain) {
  Scene sc;
  Simulation s = sc.stepped();
  s.particles_mut().x[Scene::at(s, 2)] = 5.3;  // W/2 = 5
  auto v = check_physics(s, kTop);
  ASSERT_TRUE(v.has_value());
  EXPECT_EQ(v->kind, Kind::kOutside);
  EXPECT_EQ(v->id, 2);
  EXPECT_NE(v->cause.find("tunnelled through a wall"), std::string::npos);
  s.particles_mut().x[Scene::at(s, 2)] = 2.0;
  s.particles_mut().y[Scene::at(s, 1)] = -0.7;  // below the closed base
  v = check_physics(s, kTop);
  ASSERT_TRUE(v.has_value());
  EXPECT_NE(v->what.find("below the closed base"), std::string::npos) << v->what;
  s.particles_mut().y[Scene::at(s, 1)] = 3.0 * kTop;  // above kCeilingFactor * top
  v = check_physics(s, kTop);
  ASSERT_TRUE(v.has_value());
  EXPECT_NE(v->what.find("above the domain"), std::string::npos) << v->what;
}

// Once the orifice (D = 3) is open, a grain below the base is legitimate under the opening and just beside it
// (an exiting grain drifting outwards as it falls), but not further out than kBelowBaseSlope times its depth.
TEST(Guards, GrainBelowTheClosedPartOfAnOpenBase) {
  Scene sc;
  Simulation s(sc.cfg, sc.p);
  s.open_orifice();
  s.step();
  const std::size_t i = Scene::at(s, 1);
  auto place = [&](double x, double y) {
    s.particles_mut().x[i] = x;
    s.particles_mut().y[i] = y;
    return check_physics(s, kTop);
  };
  EXPECT_FALSE(place(0.0, -0.7).has_value()) << "under the opening: leaving";
  EXPECT_FALSE(place(1.5 + 0.5 + 1.0, -1.0).has_value()) << "beside the opening, falling steeply";
  auto v = place(4.0, -0.3);  // 2 d beyond the opening, 0.3 d down: came through the closed base
  ASSERT_TRUE(v.has_value());
  EXPECT_EQ(v->kind, Kind::kOutside);
  EXPECT_NE(v->what.find("below the closed part of the base"), std::string::npos) << v->what;
  EXPECT_NE(v->cause.find("tunnelled through a wall"), std::string::npos);
}

TEST(Guards, WallOverlap) {
  Scene sc;
  sc.p.x[2] = 5.0 - 0.5 + 0.1;  // 0.1 d into the right wall
  Simulation s = sc.stepped();
  const auto v = check_physics(s, kTop);
  ASSERT_TRUE(v.has_value());
  EXPECT_EQ(v->kind, Kind::kWallOverlap);
  EXPECT_EQ(v->id, 2);
  EXPECT_NE(v->what.find("a side wall"), std::string::npos) << v->what;
}

TEST(Guards, EnergyBlowUp) {
  Scene sc;
  Simulation s = sc.stepped();
  // v^2/2 = 5e5 >> kEnergyBlowUpFactor g (top + exit_depth) = 250
  s.particles_mut().vx[Scene::at(s, 1)] = 1e3;
  const auto v = check_physics(s, kTop);
  ASSERT_TRUE(v.has_value());
  EXPECT_EQ(v->kind, Kind::kEnergy);
  EXPECT_EQ(v->id, 1);
  EXPECT_NE(v->what.find("energy blow-up"), std::string::npos);
  s.particles_mut().vx[Scene::at(s, 1)] = 10.0;  // v^2/2 = 50 < 250: a fast grain, not a blow-up
  EXPECT_FALSE(check_physics(s, kTop).has_value());
}

TEST(Guards, StateDumpListsEveryGrainInIdOrder) {
  Scene sc;
  Simulation s = sc.stepped();
  const fs::path dir = test::fresh_dir("guard_dump");
  fs::create_directories(dir);
  const GuardViolation v{Kind::kOverlap, s.step_count(), 1, 2, "test", "test cause"};
  const fs::path f = write_state_dump(s, v, dir);
  EXPECT_EQ(f.filename(), "guard_dump_step1.csv");
  std::ifstream in(f);
  std::string line;
  std::getline(in, line);
  EXPECT_NE(line.find("test cause"), std::string::npos) << line;
  std::getline(in, line);
  EXPECT_EQ(line, "id,x,y,vx,vy,omega,fx,fy,torque,radius,mass");
  for (int id = 0; id < 3; ++id) {
    ASSERT_TRUE(std::getline(in, line));
    EXPECT_EQ(line.substr(0, line.find(',')), std::to_string(id));
  }
  EXPECT_FALSE(std::getline(in, line));
  fs::remove_all(dir);
}

// Through the CLI: a limit no real pile meets trips the guard at the first scan after the first contacts;
// exit 1, the message names step, grain and cause, a dump is written, and the last checkpoint predates it.
TEST(Guards, CliStopsWithExitStatus1AndADump) {
  const fs::path dir = test::fresh_dir("guard_cli");
  const auto r = test::run_silodem("run " + test::source_path("configs/silo_tiny.toml") + " --out " + dir.string() +
                                   " --set run.max_overlap=1e-6 --set run.checkpoint_every=1000");
  EXPECT_EQ(r.status, 1) << r.output;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.output, m, std::regex(R"(physics guard at step (\d+): grain \d+ overlaps)")))
      << r.output;
  const int64_t step = std::stoll(m[1]);
  EXPECT_EQ(step % 1000, 0) << "guards run every run.max_overlap_check_every = 1000 steps";
  EXPECT_NE(r.output.find("likely cause"), std::string::npos) << r.output;
  const std::string dump = "guard_dump_step" + std::to_string(step) + ".csv";
  EXPECT_NE(r.output.find(dump), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(dir / dump));
  if (fs::exists(dir / kCheckpointFileName)) EXPECT_LT(read_checkpoint(dir / kCheckpointFileName).step, step);
  EXPECT_FALSE(fs::exists(dir / "summary.json"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace dem

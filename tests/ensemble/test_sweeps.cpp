// Owns: tests of a study's [study.sweeps]: the case list and folder names, the base's value being the base case, which
// sweep cases share piles, each bad sweep refused before anything runs, a small sweep study run and resumed.
// Not here: the paper's cases (test_ensemble.cpp), the piles themselves (test_shared_fills.cpp), the Python loader.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/io.hpp"
#include "ensemble/ensemble.hpp"
#include "ensemble/piles.hpp"
#include "ensemble/study.hpp"
#include "support/test_support.hpp"

namespace dem {
namespace {

namespace fs = std::filesystem;

// The tiny silo (W = 20, N = 400) with no D or H sweep but the base case D8-H20, one member per case, and short runs:
// ~1 s per member on one core (the fill ~26000 steps, then 3000).
const std::string kStudyHead = R"(
[study]
runs = 1
steps = 1000
orifice_widths = []
orifice_sweep_height = 20
heights = [20]
particle_counts = [400]
height_sweep_orifice = 8
snapshots_per_member = 0
)";
const std::string kPhysics = R"(
[silo]
width = 20.0
exit_depth = 2.0

[fill]
min_steps = 5000

[run]
seed = 7
transient_steps = 2000

[analysis]
sample_every = 50
)";

std::string study_text(const std::string& sweeps) {
  return kStudyHead + "\n[study.sweeps]\n" + sweeps + "\n" + kPhysics;
}

StudyPlan plan_of(const fs::path& dir, const std::string& sweeps) {
  ensure_directory(dir);
  write_file_atomic(dir / "study.toml", study_text(sweeps));
  return load_study((dir / "study.toml").string());
}

std::vector<std::string> names(const std::vector<StudyCase>& cases) {
  std::vector<std::string> out;
  for (const auto& c : cases) out.push_back(c.name());
  return out;
}

TEST(Sweeps, CasesAreNamedByKeyAndShortestValueAndTheBaseValueIsTheBaseCase) {
  const fs::path dir = test::fresh_dir("sweep_cases");
  const StudyPlan plan =
      plan_of(dir, "\"contact.mu_p\" = [0.1, 0.4, 10.0, 1e-5, 2]\n"
                   "fill.protocol = [\"drop\"]\n"          // the dotted form reads the same
                   "\"contact.clip_normal\" = [true]\n"
                   "\"silo.orifice_width\" = [6, 8.0]\n");
  ASSERT_EQ(plan.sweeps.size(), 4u);
  // Sweeps in key order, values in the config's order; the base's own values (mu_p 0.4, D 8) are the base case.
  EXPECT_EQ(names(plan.cases()),
            (std::vector<std::string>{"D8-H20", "sweep-contact.clip_normal-true", "sweep-contact.mu_p-0.1",
                                      "sweep-contact.mu_p-10", "sweep-contact.mu_p-1e-05", "sweep-contact.mu_p-2",
                                      "sweep-fill.protocol-drop", "sweep-silo.orifice_width-6"}));
  std::map<std::string, std::vector<std::string>> where;
  for (const auto& s : plan.sweep_cases()) {
    EXPECT_EQ(s.base_case, "D8-H20");
    for (const auto& p : s.points) where[s.key].push_back(p.case_name);
  }
  EXPECT_EQ(where["contact.mu_p"],
            (std::vector<std::string>{"sweep-contact.mu_p-0.1", "D8-H20", "sweep-contact.mu_p-10",
                                      "sweep-contact.mu_p-1e-05", "sweep-contact.mu_p-2"}));
  EXPECT_EQ(where["silo.orifice_width"], (std::vector<std::string>{"sweep-silo.orifice_width-6", "D8-H20"}));
  EXPECT_EQ(plan.sweep_cases()[1].base.label, "0.4");

  // Each case's config is the base case's with that one key changed.
  const auto cases = plan.cases();
  const SimConfig base = plan.case_config(cases[0]);
  for (const auto& c : cases) {
    const SimConfig cfg = plan.case_config(c);
    SCOPED_TRACE(c.name());
    if (c.name() == "sweep-contact.mu_p-1e-05") EXPECT_EQ(cfg.contact_mu_p, 1e-5);
    if (c.name() == "sweep-contact.mu_p-2") EXPECT_EQ(cfg.contact_mu_p, 2.0);
    if (c.name() == "sweep-fill.protocol-drop") EXPECT_EQ(cfg.fill_protocol, "drop");
    if (c.name() == "sweep-silo.orifice_width-6") {
      EXPECT_EQ(c.orifice_width, 6.0);
      EXPECT_EQ(cfg.silo_orifice_width, 6.0);
    }
    EXPECT_EQ(cfg.particles_count, 400);
    EXPECT_EQ(cfg.run_steps, 1000);
    const std::string diff = config_differences(base.to_toml(), cfg.to_toml(), "base");
    if (c.sweep_key.empty())
      EXPECT_EQ(diff, "");
    else
      EXPECT_EQ(diff.substr(0, c.sweep_key.size() + 1), c.sweep_key + " ") << diff;
    EXPECT_EQ(diff.find("),"), std::string::npos) << "more than one key changed: " << diff;
  }

  // Shared fills: a sweep of D keeps the base's pile (member 0 of both cases fills it once); any other key its own.
  const StudyFills f = study_fills(plan);
  std::map<std::string, std::string> pile;
  for (std::size_t i = 0; i < cases.size(); ++i) pile[cases[i].name()] = f.member_piles[i][0];
  EXPECT_NE(pile["D8-H20"], "");
  EXPECT_EQ(pile["sweep-silo.orifice_width-6"], pile["D8-H20"]);
  EXPECT_EQ(pile["sweep-contact.mu_p-0.1"], "") << "another mu_p is another pile: its member fills its own";
  EXPECT_EQ(f.piles.size(), cases.size() - 1);
  fs::remove_all(dir);
}

TEST(Sweeps, FrictionSweepConfigIsThePapersBaseCaseWithMuPSwept) {
  const StudyPlan fr = load_study(test::source_path("configs/friction-sweep.toml"));
  EXPECT_EQ(names(fr.cases()), (std::vector<std::string>{"D14-H250", "sweep-contact.mu_p-0.1", "sweep-contact.mu_p-0.2",
                                                         "sweep-contact.mu_p-0.8"}));
  const auto sc = fr.sweep_cases();
  ASSERT_EQ(sc.size(), 1u);
  EXPECT_EQ(sc[0].points.front().value.label, "0.1");
  EXPECT_EQ(sc[0].points.back().value.label, "0.8");
  EXPECT_LT(fr.runs, 50) << "reduced statistics";
  // Its base case is the paper's D14-H250 but for the statistics (run.steps, and the snapshot interval from it).
  const StudyPlan paper = load_study(test::source_path("configs/paper.toml"));
  SimConfig base = fr.case_config(fr.cases().front());
  SimConfig paper_base;
  for (const auto& c : paper.cases())
    if (c.name() == "D14-H250") paper_base = paper.case_config(c);
  base.run_steps = paper_base.run_steps;
  base.output_snapshot_every = paper_base.output_snapshot_every;
  EXPECT_EQ(base.to_toml(), paper_base.to_toml()) << config_differences(paper_base.to_toml(), base.to_toml(), "paper");
}

TEST(Sweeps, EveryBadSweepIsRefusedNamingTheKeyBeforeAnythingRuns) {
  const fs::path dir = test::fresh_dir("sweep_refusals");
  ensure_directory(dir);
  struct Bad {
    std::string entry, key, reason;
  };
  const std::vector<Bad> bad = {
      {"\"contact.mu_q\" = [0.1]", "contact.mu_q", "did you mean 'contact.mu_p'"},
      {"\"contact.mu_p\" = [0.1, 12.0]", "contact.mu_p", "out of range"},
      {"\"contact.mu_p\" = [\"high\"]", "contact.mu_p", "must be a number"},
      {"\"run.transient_steps\" = [1000.0]", "run.transient_steps", "must be an integer"},
      {"\"contact.clip_normal\" = [1]", "contact.clip_normal", "must be true or false"},
      {"\"contact.mu_p\" = [[0.1]]", "contact.mu_p", "must be a number, true/false or a string"},
      {"\"contact.mu_p\" = 0.1", "contact.mu_p", "must be an array"},
      {"\"contact.mu_p\" = []", "contact.mu_p", "has no values"},
      {"\"contact.mu_p\" = [0.1, 0.10]", "contact.mu_p", "twice"},
      {"\"fill.protocol\" = [\"a/b\"]", "fill.protocol", "cannot name a case folder"},
      {"\"fill.protocol\" = [\"heap\"]", "fill.protocol", "neither \"dense\" nor \"drop\""},
      {"\"run.kernel\" = [\"warp9\"]", "run.kernel", "unknown kernel"},
      {"\"silo.orifice_width\" = [20]", "silo.orifice_width", "must be smaller than silo.width"},
      {"\"run.seed\" = [1, 2]", "run.seed", "cannot be swept"},
      {"\"run.steps\" = [10]", "run.steps", "cannot be swept"},
      {"\"run.threads\" = [2]", "run.threads", "cannot be swept"},
      {"\"particles.count\" = [300]", "particles.count", "cannot be swept"},
  };
  for (std::size_t i = 0; i < bad.size(); ++i) {
    const Bad& b = bad[i];
    SCOPED_TRACE(b.entry);
    write_file_atomic(dir / "bad.toml", study_text(b.entry));
    const fs::path out = dir / "out";
    // A run refuses each; --plan (the same checks, before its calibration) a few, to keep the test short.
    const std::vector<std::string> modes = {" --no-figures --quiet", " --plan --json"};
    for (std::size_t k = 0; k < (i % 4 == 0 ? 2u : 1u); ++k) {
      const std::string& mode = modes[k];
      const auto r = test::run_silodem("study " + (dir / "bad.toml").string() + " --out " + out.string() + mode);
      EXPECT_EQ(r.status, 2) << r.output;
      EXPECT_NE(r.output.find(b.key), std::string::npos) << r.output;
      EXPECT_NE(r.output.find(b.reason), std::string::npos) << r.output;
      EXPECT_FALSE(fs::exists(out)) << "a refused study wrote " << out;
    }
  }
  // study.sweeps must be a table.
  write_file_atomic(dir / "bad.toml", kStudyHead + "sweeps = 3\n" + kPhysics);
  const auto r = test::run_silodem("study " + (dir / "bad.toml").string() + " --plan");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("study.sweeps must be a table"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

TEST(Sweeps, ASweepStudyListsItsCasesSharesTheBasePileAndResumes) {
  const fs::path dir = test::fresh_dir("sweep_run");
  ensure_directory(dir);
  write_file_atomic(dir / "study.toml", study_text("\"contact.mu_p\" = [0.1, 0.4]\n\"silo.orifice_width\" = [6]\n"));
  const fs::path out = dir / "study";
  const std::string cmd =
      "study " + (dir / "study.toml").string() + " --no-figures --quiet --jobs 2 --out " + out.string();
  const auto r = test::run_silodem(cmd);
  ASSERT_EQ(r.status, 0) << r.output;

  const auto m = nlohmann::json::parse(read_file(out / "study.json"));
  ASSERT_EQ(m.at("cases").size(), 1u) << "the D and H sweeps' list holds only their cases";
  EXPECT_EQ(m.at("cases")[0].at("name"), "D8-H20");
  const auto& sweeps = m.at("sweeps");
  ASSERT_EQ(sweeps.size(), 2u);
  EXPECT_EQ(sweeps[0].at("key"), "contact.mu_p");
  EXPECT_EQ(sweeps[0].at("base").get<double>(), 0.4);
  EXPECT_EQ(sweeps[0].at("base_case"), "D8-H20");
  const auto& pts = sweeps[0].at("points");
  ASSERT_EQ(pts.size(), 2u);
  EXPECT_EQ(pts[0].at("value").get<double>(), 0.1);
  EXPECT_EQ(pts[0].at("case"), "sweep-contact.mu_p-0.1");
  EXPECT_EQ(pts[1].at("case"), "D8-H20");
  EXPECT_EQ(sweeps[1].at("points")[0].at("D").get<double>(), 6.0);
  EXPECT_TRUE(sweeps[1].at("points")[0].at("value").is_number_float()) << "a float key's value is a float";

  for (const char* c : {"D8-H20", "sweep-contact.mu_p-0.1", "sweep-silo.orifice_width-6"}) {
    SCOPED_TRACE(c);
    EXPECT_TRUE(fs::exists(out / c / "merged" / "summary.json"));
    EXPECT_TRUE(m.at("wall_seconds").at("cases").contains(c));
  }
  EXPECT_EQ(load_config((out / "sweep-contact.mu_p-0.1" / "ensemble.toml").string()).contact_mu_p, 0.1);
  // D6's member starts from the pile D8's member filled; mu_p 0.1's fills its own.
  const auto summary = [&](const char* c) {
    return nlohmann::json::parse(read_file(out / c / member_name(0) / "summary.json"));
  };
  const std::string base_pile = summary("D8-H20").at("fill_source");
  EXPECT_TRUE(pile_finished(out / kPilesDirName, base_pile)) << base_pile;
  EXPECT_EQ(summary("sweep-silo.orifice_width-6").at("fill_source"), base_pile);
  EXPECT_EQ(summary("sweep-contact.mu_p-0.1").at("fill_source"), "own");
  EXPECT_NE(summary("sweep-contact.mu_p-0.1").at("state_hash"), summary("D8-H20").at("state_hash"));

  // A rerun finds every case finished; --plan with --out projects nothing left.
  const auto again = test::run_silodem(cmd);
  ASSERT_EQ(again.status, 0) << again.output;
  const auto m2 = nlohmann::json::parse(read_file(out / "study.json"));
  for (const auto& [name, t] : m2.at("wall_seconds").at("cases").items()) {
    EXPECT_EQ(t.at("computed").get<int>(), 0) << name;
    EXPECT_EQ(t.at("reused").get<int>(), 1) << name;
  }
  const auto plan = test::run_silodem("study " + (dir / "study.toml").string() + " --plan --json --jobs 1 --out " +
                                      out.string());
  ASSERT_EQ(plan.status, 0) << plan.output;
  const auto pj = nlohmann::json::parse(plan.output);
  ASSERT_EQ(pj.at("cases").size(), 3u);
  EXPECT_EQ(pj.at("cases")[1].at("sweep").at("key"), "contact.mu_p");
  EXPECT_EQ(pj.at("cases")[1].at("sweep").at("value"), "0.1");
  for (const auto& c : pj.at("cases")) EXPECT_EQ(c.at("members").get<int>(), 0) << c.at("name");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace dem

// Owns: tests of a study's shared fills: a two-case D sweep with shared piles bitwise its own-fill ensembles, the pile
// key (every config key but silo.orifice_width), an interrupted pile fill resuming bitwise, --plan counting piles once.
// Not here: member resume (test_ensemble.cpp), the study's figures (test_figures.cpp).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "core/io.hpp"
#include "ensemble/ensemble.hpp"
#include "ensemble/piles.hpp"
#include "ensemble/study.hpp"
#include "run/checkpoint.hpp"
#include "run/run_driver.hpp"
#include "sim/state_hash.hpp"
#include "support/test_support.hpp"

namespace dem {
namespace {

namespace fs = std::filesystem;

// The tiny silo (configs/silo_tiny.toml's physics: W = 20, N = 400, exit depth 2): a D sweep {6, 8} at one H,
// 2 members each, 2.2 time units after the opening (grains exit from ~2). Both cases have N = 400: member k of each case has
// the same pile. ~1 s per member on one core.
const char* kTwoCaseSweep = R"(
[study]
runs = 2
steps = 2000
orifice_widths = [6, 8]
orifice_sweep_height = 20
heights = [20]
particle_counts = [400]
height_sweep_orifice = 8
snapshots_per_member = 0

[silo]
width = 20.0
exit_depth = 2.0

[fill]
min_steps = 5000

[run]
seed = 7
transient_steps = 20000

[analysis]
sample_every = 50
)";

nlohmann::json summary_of(const fs::path& member) { return nlohmann::json::parse(read_file(member / "summary.json")); }

std::map<std::string, std::string> merged_tables(const fs::path& ensemble) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::directory_iterator(ensemble / "merged" / "tables")) out[e.path().filename()] = read_file(e.path());
  return out;
}

TEST(SharedFills, TwoCaseDSweepFromSharedPilesIsBitwiseItsOwnFillEnsembles) {
  const fs::path dir = test::fresh_dir("shared_fills");
  ensure_directory(dir);
  write_file_atomic(dir / "sweep.toml", kTwoCaseSweep);
  const fs::path study = dir / "study";
  const auto r = test::run_silodem("study " + (dir / "sweep.toml").string() + " --no-figures --quiet --jobs 2 --out " +
                                   study.string());
  ASSERT_EQ(r.status, 0) << r.output;

  const auto manifest = nlohmann::json::parse(read_file(study / "study.json"));
  EXPECT_EQ(manifest.at("fills").at("distinct").get<int>(), 2);
  EXPECT_EQ(manifest.at("fills").at("shared").get<int>(), 2);
  EXPECT_EQ(manifest.at("fills").at("members_from_shared").get<int>(), 4);
  std::set<std::string> piles_on_disk;
  for (const auto& e : fs::directory_iterator(study / kPilesDirName))
    if (e.is_directory()) piles_on_disk.insert(e.path().filename());
  EXPECT_EQ(piles_on_disk.size(), 2u) << "one pile per member index, none left unfinished";

  int flowing = 0;
  std::set<std::string> sources;
  for (const char* c : {"D6-H20", "D8-H20"}) {
    // The same case as an ensemble of its own (its config is the study's case config): every member fills itself.
    const fs::path own = dir / "own" / c;
    const auto e = test::run_silodem("ensemble " + (study / c / "ensemble.toml").string() + " --runs 2 --jobs 2 --quiet --out " +
                                     own.string());
    ASSERT_EQ(e.status, 0) << e.output;
    for (int k = 0; k < 2; ++k) {
      SCOPED_TRACE(std::string(c) + " " + member_name(k));
      const fs::path shared_m = study / c / member_name(k), own_m = own / member_name(k);
      const auto s = summary_of(shared_m), o = summary_of(own_m);
      // It really started from a shared pile, and the pile's bookkeeping is its own.
      const std::string src = s.at("fill_source").get<std::string>();
      EXPECT_EQ(o.at("fill_source").get<std::string>(), "own");
      ASSERT_TRUE(piles_on_disk.count(src)) << "fill_source " << src << " is not a pile of the study";
      sources.insert(src);
      const auto pile = nlohmann::json::parse(read_file(study / kPilesDirName / src / "pile.json"));
      EXPECT_EQ(s.at("fill_steps"), pile.at("fill_steps"));
      EXPECT_EQ(s.at("wall_seconds").at("fill"), pile.at("wall_seconds").at("fill"));
      EXPECT_EQ(s.at("resumes"), nlohmann::json::array()) << "a start from a pile is no resume";
      EXPECT_FALSE(read_file(shared_m / "log.txt").find("starting from the settled pile " + src) == std::string::npos);
      // Bitwise the member that filled on its own.
      EXPECT_EQ(s.at("state_hash"), o.at("state_hash"));
      for (const char* key : {"fill_steps", "neighbor_builds", "exits_recorded", "insertion_band_lo", "kernel"})
        EXPECT_EQ(s.at(key), o.at(key)) << key;
      const std::string discharge = read_file(shared_m / "discharge.csv");
      EXPECT_EQ(discharge, read_file(own_m / "discharge.csv"));
      flowing += std::count(discharge.begin(), discharge.end(), '\n') > 1;
    }
    EXPECT_EQ(merged_tables(study / c), merged_tables(own));
  }
  EXPECT_EQ(sources.size(), 2u) << "members 0 and 1 share one pile";
  EXPECT_GE(flowing, 3) << "too few grains exited for discharge.csv to mean anything";
  // The piles are D-free, the flow is not: the two cases' member 0 differ after the opening.
  EXPECT_NE(summary_of(study / "D6-H20" / "member-000").at("state_hash"),
            summary_of(study / "D8-H20" / "member-000").at("state_hash"));
  fs::remove_all(dir);
}

// Every "section.key = value" of a resolved config with one value changed to another valid-looking one.
std::map<std::string, std::string> each_key_changed(const std::string& toml) {
  std::map<std::string, std::string> out;
  std::istringstream in(toml);
  std::string line, section;
  std::vector<std::string> lines;
  while (std::getline(in, line)) lines.push_back(line);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::string& l = lines[i];
    if (!l.empty() && l[0] == '[') {
      section = l.substr(1, l.find(']') - 1);
      continue;
    }
    const auto eq = l.find(" = ");
    if (eq == std::string::npos) continue;
    const std::string key = l.substr(0, eq), value = l.substr(eq + 3);
    std::string changed;
    if (value == "true" || value == "false")
      changed = value == "true" ? "false" : "true";
    else if (value.front() == '\'' || value.front() == '"')
      changed = value.substr(0, 1) + "x" + value.substr(1);  // 'auto' -> 'xauto'
    else if (value.find_first_of(".eE") != std::string::npos) {
      std::ostringstream v;  // another float (the key compares parsed values, so the digits must change it)
      v.precision(17);
      v << std::stod(value) * 1.5 + 0.25;
      changed = v.str();
      if (changed.find_first_of(".eE") == std::string::npos) changed += ".0";
    } else
      changed = std::to_string(std::stoll(value) + 1);
    std::string text;
    for (std::size_t j = 0; j < lines.size(); ++j) text += (j == i ? key + " = " + changed : lines[j]) + "\n";
    out[section + "." + key] = text;
  }
  return out;
}

TEST(SharedFills, PileKeyHoldsEveryConfigKeyButTheOrificeWidthAndTheKernel) {
  const SimConfig cfg = load_config(test::source_path("configs/silo_tiny.toml"));
  const std::string base = pile_key(cfg.to_toml(), "scalar");
  const auto changed = each_key_changed(cfg.to_toml());
  EXPECT_EQ(changed.size(), config_keys().size()) << "every key of the config table is tried";
  for (const auto& [key, text] : changed) {
    const bool same = pile_key(text, "scalar") == base;
    if (key == "silo.orifice_width")
      EXPECT_TRUE(same) << "the closed fill does not read D";
    else
      EXPECT_FALSE(same) << key << " is not in the pile key";
  }
  EXPECT_NE(pile_key(cfg.to_toml(), "avx2"), base) << "the kernel is in the key";
  SimConfig other_d = cfg;
  other_d.silo_orifice_width = 3.0;
  EXPECT_EQ(pile_key_of(other_d), pile_key_of(cfg));
  EXPECT_EQ(pile_id(pile_key_of(other_d)), pile_id(pile_key_of(cfg)));
  EXPECT_EQ(pile_id(base).size(), 5u + 16u);
  EXPECT_THROW(pile_key("not [toml", "scalar"), ConfigError);
}

TEST(SharedFills, AnInterruptedPileFillResumesBitwiseAndMembersRefuseAnotherConfigsPile) {
  const fs::path dir = test::fresh_dir("pile_resume");
  SimConfig cfg = member_config(load_config(test::source_path("configs/silo_tiny.toml")), 0);
  cfg.run_checkpoint_every = 1000;
  const std::string id = pile_id(pile_key_of(cfg));
  PileOptions po;
  po.quiet = true;
  po.jobs = 1;
  // Uninterrupted.
  ASSERT_EQ(make_piles({{id, cfg}}, dir / "a", po), 1);
  // Interrupted at step 3000 of its fill (as a kill after a checkpoint), in the folder make_piles uses, then rerun.
  const fs::path tmp = dir / "b" / (id + ".tmp");
  ensure_directory(tmp);
  write_file_atomic(tmp / "pile.toml", pile_key_of(cfg));
  write_file_atomic(tmp / "config.toml", cfg.to_toml());
  RunOptions stop;
  stop.quiet = true;
  stop.stop_at_step = 3000;
  EXPECT_THROW(fill_pile(cfg, tmp, tmp / kPileFileName, stop), Interrupted);
  ASSERT_TRUE(fs::exists(tmp / kCheckpointFileName));
  ASSERT_FALSE(pile_finished(dir / "b", id));
  ASSERT_EQ(make_piles({{id, cfg}}, dir / "b", po), 1);
  EXPECT_FALSE(fs::exists(tmp)) << "the tmp folder is renamed into place";
  const auto a = nlohmann::json::parse(read_file(dir / "a" / id / "pile.json"));
  const auto b = nlohmann::json::parse(read_file(dir / "b" / id / "pile.json"));
  EXPECT_EQ(b.at("resumes"), nlohmann::json::array({3000})) << "the rerun continued the checkpoint";
  for (const char* key : {"state_hash", "fill_steps", "neighbor_builds", "kernel"}) EXPECT_EQ(a.at(key), b.at(key)) << key;
  EXPECT_EQ(make_piles({{id, cfg}}, dir / "b", po), 0) << "a finished pile is not filled again";

  // A member of another D starts from it; one of another config is refused, naming the key.
  SimConfig d3 = cfg;
  d3.silo_orifice_width = 3.0;
  const CheckpointData start = member_start_from_pile(dir / "a", id, d3);
  EXPECT_TRUE(settled_pile(start.progress));
  EXPECT_EQ(start.progress.fill_source, id);
  EXPECT_EQ(start.config_toml, d3.to_toml());
  SimConfig other = cfg;
  other.contact_mu_p = 0.3;
  try {
    member_start_from_pile(dir / "a", id, other);
    ADD_FAILURE() << "another config's pile was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("contact.mu_p"), std::string::npos) << e.what();
  }
  EXPECT_THROW(member_start_from_pile(dir / "a", "pile-0000000000000000", cfg), ConfigError);
  fs::remove_all(dir);
}

TEST(SharedFills, PlanCountsEachPileOnce) {
  const fs::path dir = test::fresh_dir("shared_plan");
  ensure_directory(dir);
  write_file_atomic(dir / "sweep.toml", kTwoCaseSweep);
  const auto r = test::run_silodem("study " + (dir / "sweep.toml").string() + " --plan --json --jobs 1");
  ASSERT_EQ(r.status, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  ASSERT_EQ(j.at("cases").size(), 2u);
  ASSERT_EQ(j.at("fills").size(), 2u) << "two distinct piles: member 0's and member 1's";
  int64_t fills_ps = 0;
  for (const auto& f : j.at("fills")) {
    EXPECT_TRUE(f.at("shared").get<bool>());
    EXPECT_EQ(f.at("members").get<int>(), 2);
    EXPECT_EQ(f.at("case").get<std::string>(), "D6-H20");
    fills_ps += f.at("particle_steps").get<int64_t>();
  }
  const auto& c0 = j.at("cases")[0];
  const auto& c1 = j.at("cases")[1];
  EXPECT_EQ(c0.at("fills").get<int>(), 2);
  EXPECT_EQ(c1.at("fills").get<int>(), 0);
  const int64_t n = 400, flow = 20000 + 2000, fill = c0.at("fill_steps").get<int64_t>();
  EXPECT_EQ(c0.at("particle_steps").get<int64_t>(), n * (2 * fill + 2 * flow));
  EXPECT_EQ(c1.at("particle_steps").get<int64_t>(), n * 2 * flow);
  EXPECT_EQ(j.at("particle_steps").get<int64_t>(), fills_ps + 4 * n * flow);
  EXPECT_EQ(j.at("fill_particle_steps_saved").get<int64_t>(), 2 * n * fill);
  fs::remove_all(dir);
}

// Under mpirun the ranks split the piles (pile j to rank j % size), then the members; the result is the local study's.
TEST(SharedFills, MpiStudySharesPilesAndEqualsTheLocalStudy) {
#ifndef SILODEM_HAVE_MPI
  GTEST_SKIP() << "built without MPI";
#else
  if (std::system("command -v mpirun > /dev/null 2>&1") != 0) GTEST_SKIP() << "mpirun not on PATH";
  const fs::path dir = test::fresh_dir("shared_fills_mpi");
  ensure_directory(dir);
  write_file_atomic(dir / "sweep.toml", kTwoCaseSweep);
  const std::string args = " study " + (dir / "sweep.toml").string() + " --no-figures --quiet --out ";
  const auto local = test::run_silodem(args + (dir / "local").string());
  ASSERT_EQ(local.status, 0) << local.output;
  const std::string cmd = "mpirun --allow-run-as-root --oversubscribe -np 2 " + std::string(SILODEM_BINARY) + args +
                          (dir / "mpi").string() + " 2>&1";
  FILE* pipe = ::popen(cmd.c_str(), "r");
  std::string log;
  char buf[1024];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, pipe)) log.append(buf, n);
  ASSERT_EQ(WEXITSTATUS(::pclose(pipe)), 0) << log;
  std::set<std::string> piles;
  for (const auto& e : fs::directory_iterator(dir / "mpi" / kPilesDirName))
    if (e.is_directory()) piles.insert(e.path().filename());
  EXPECT_EQ(piles.size(), 2u);
  for (const char* c : {"D6-H20", "D8-H20"})
    for (int k = 0; k < 2; ++k) {
      SCOPED_TRACE(std::string(c) + " " + member_name(k));
      const fs::path a = dir / "mpi" / c / member_name(k), b = dir / "local" / c / member_name(k);
      const auto sa = summary_of(a), sb = summary_of(b);
      EXPECT_NE(sa.at("fill_source").get<std::string>(), "own");
      for (const char* key : {"fill_source", "state_hash", "fill_steps", "neighbor_builds"}) EXPECT_EQ(sa.at(key), sb.at(key)) << key;
      EXPECT_EQ(read_file(a / "discharge.csv"), read_file(b / "discharge.csv"));
    }
  fs::remove_all(dir);
#endif
}

}  // namespace
}  // namespace dem

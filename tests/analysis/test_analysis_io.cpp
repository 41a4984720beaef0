// Owns: checks of the analysis files: fields.h5 round trip, `silodem analyze` recomputing the tables and
// refusing a missing or truncated fields.h5 (exit 2, file named, nothing written), merging member folders
// on disk, the observer's checkpointed state. Not here: the arithmetic (test_analysis_fields.cpp).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "analysis/cg_observer.hpp"
#include "analysis/ensemble_merge.hpp"
#include "analysis/run_outputs.hpp"
#include "core/config.hpp"
#include "core/io.hpp"
#include "support/test_support.hpp"

namespace dem::analysis {
namespace {

namespace fs = std::filesystem;

// Random grains and contacts, `samples` snapshots, on a W = 12, D = 4 grid.
CgAccumulators random_sums(uint64_t seed, int samples, double y_top) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ux(-5.5, 5.5), uy(-0.9, y_top), uv(-2.0, 2.0), uf(0.0, 3.0);
  CgAccumulators acc;
  acc.reset(BinGrid::make(1.0, 12.0, 4.0, 1.0, y_top));
  for (int s = 0; s < samples; ++s) {
    ParticleArrays p;
    for (int i = 0; i < 300; ++i) {
      p.add(ux(rng), uy(rng), 0.3, 1.0, i);
      p.vx[i] = uv(rng);
      p.vy[i] = uv(rng) - 1.0;
    }
    std::vector<PairContact> pairs;
    for (uint32_t i = 0; i + 1 < 300; i += 2)
      if (std::hypot(p.x[i] - p.x[i + 1], p.y[i] - p.y[i + 1]) < 2.0) pairs.push_back({i, i + 1, uf(rng), uf(rng)});
    acc.add_sample(p, pairs, {});
  }
  return acc;
}

StoredFields stored_of(const CgAccumulators& acc) {
  StoredFields st;
  st.acc = acc;
  st.params.min_samples = 2;
  st.config_toml = SimConfig{}.to_toml();
  return st;
}

std::string slurp(const fs::path& p) { return read_file(p); }

TEST(AnalysisIo, FieldsRoundTripAndAnalyzeRecomputesTheSameTables) {
  const fs::path dir = test::fresh_dir("analysis_roundtrip");
  const CgAccumulators acc = random_sums(1, 30, 6.0);
  write_analysis_outputs(dir, stored_of(acc));
  const StoredFields back = read_fields_h5(dir / "fields.h5");
  EXPECT_EQ(back.acc.samples, acc.samples);
  EXPECT_EQ(state_bytes(back.acc), state_bytes(acc));  // every sum bit for bit
  EXPECT_EQ(back.params.min_samples, 2);
  const std::string field_csv = slurp(dir / "tables" / "field.csv");
  EXPECT_NE(field_csv.find("x,y,n_samples,phi,vx,vy,v,P,gammadot,I,mu"), std::string::npos);
  EXPECT_NE(field_csv.find("nan"), std::string::npos);  // empty bins are NaN, never 0
  for (const char* t : {"outlet_velocity.csv", "centreline.csv", "equi_inertial.csv", "inertial_profiles.csv"})
    EXPECT_TRUE(fs::exists(dir / "tables" / t)) << t;
  fs::remove_all(dir / "tables");
  const std::string h5 = slurp(dir / "fields.h5");
  const auto r = test::run_silodem("analyze " + dir.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(slurp(dir / "tables" / "field.csv"), field_csv);
  EXPECT_TRUE(slurp(dir / "fields.h5") == h5);  // no timestamps: the same sums give the same bytes
  fs::remove_all(dir);
}

TEST(AnalysisIo, AnalyzeRefusesMissingOrTruncatedFieldsAndWritesNothing) {
  const fs::path dir = test::fresh_dir("analysis_corrupt");
  write_analysis_outputs(dir, stored_of(random_sums(2, 5, 6.0)));
  fs::remove_all(dir / "tables");
  const std::string whole = slurp(dir / "fields.h5");
  for (std::size_t keep : {std::size_t{0}, std::size_t{100}, whole.size() / 2, whole.size() - 64}) {
    write_file_atomic(dir / "fields.h5", whole.substr(0, keep));
    const auto r = test::run_silodem("analyze " + dir.string());
    EXPECT_EQ(r.status, 2) << "kept " << keep << " bytes: " << r.output;
    EXPECT_NE(r.output.find((dir / "fields.h5").string()), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir / "tables")) << "kept " << keep;
  }
  fs::remove(dir / "fields.h5");
  const auto r = test::run_silodem("analyze " + dir.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("fields.h5"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

TEST(AnalysisIo, MergingMemberFoldersOnDiskEqualsSummedAccumulators) {
  const fs::path dir = test::fresh_dir("analysis_merge");
  const CgAccumulators a = random_sums(3, 20, 5.0), b = random_sums(4, 20, 7.0);
  write_analysis_outputs(dir / "member-0", stored_of(a));
  write_analysis_outputs(dir / "member-1", stored_of(b));
  write_file_atomic(dir / "member-0" / "summary.json", R"({"discharge_rate": 70.0})");
  write_file_atomic(dir / "member-1" / "summary.json", R"({"discharge_rate": 74.0})");
  fs::create_directories(dir / "member-002.tmp");  // an unfinished member (the ensemble's naming): ignored
  analyze_directory(dir);
  const StoredFields merged = read_fields_h5(dir / "merged" / "fields.h5");
  CgAccumulators want = a;
  want.merge(b);
  EXPECT_EQ(merged.members, 2);
  EXPECT_EQ(state_bytes(merged.acc), state_bytes(want));
  ASSERT_EQ(merged.member_fields.size(), 2u);
  const auto summary = nlohmann::json::parse(slurp(dir / "merged" / "summary.json"));
  EXPECT_DOUBLE_EQ(summary["discharge_rate"].get<double>(), 72.0);
  EXPECT_DOUBLE_EQ(summary["discharge_rate_se"].get<double>(), 2.0);  // sd = 2 sqrt(2), over sqrt(2)
  // The merged tables carry standard errors; re-analysing the merged folder alone keeps them.
  const std::string centre = slurp(dir / "merged" / "tables" / "centreline.csv");
  fs::remove_all(dir / "member-0");
  fs::remove_all(dir / "member-1");
  fs::remove_all(dir / "merged" / "tables");
  analyze_directory(dir / "merged");
  EXPECT_EQ(slurp(dir / "merged" / "tables" / "centreline.csv"), centre);
  fs::remove_all(dir);
}

// The observer's checkpointed state through its walk: a known set of sums restores bit for bit; a truncated or
// corrupted state, or a grid this config does not build, is a CheckpointError (exit status 2).
TEST(AnalysisIo, ObserverStateRestoresEverySumAndRefusesABadOne) {
  SimConfig cfg;  // random_sums' grid: W = 12, D = 4, exit depth 1, bins of 1
  cfg.silo_width = 12.0;
  cfg.silo_orifice_width = 4.0;
  cfg.silo_exit_depth = 1.0;
  cfg.analysis_bin_width = 1.0;
  CoarseGrainObserver a(cfg), b(cfg);
  auto load = [](CoarseGrainObserver& o, std::string_view bytes) {
    StateReader r(bytes, "ck.bin", "analysis observer state");
    o.load_state(r);
    r.expect_end();
  };
  auto save = [](const CoarseGrainObserver& o) {
    StateWriter w;
    o.save_state(w);
    return w.bytes();
  };
  EXPECT_NO_THROW(load(b, save(a)));  // before recording starts
  // A recorded state, field by field as the walk reads it: started, start step, sampling seconds, the sums.
  const CgAccumulators acc = random_sums(5, 10, 6.0);
  StateWriter w;
  w.flag("started", true);
  w.value("start step", int64_t{12345});
  w.value("sampling seconds", 0.25);
  w.piece("accumulators", acc);
  const std::string bytes = w.bytes();
  load(b, bytes);
  EXPECT_EQ(state_bytes(b.accumulators()), state_bytes(acc));  // every sum bit for bit
  EXPECT_EQ(save(b), bytes);
  EXPECT_DOUBLE_EQ(b.sample_seconds(), 0.25);
  for (std::size_t keep : {std::size_t{0}, std::size_t{5}, std::size_t{40}, bytes.size() - 8})
    EXPECT_THROW(load(b, bytes.substr(0, keep)), CheckpointError) << keep;
  EXPECT_THROW(load(b, "garbage"), CheckpointError);
  EXPECT_THROW(load(b, bytes + "x"), CheckpointError);  // trailing bytes
  SimConfig other = cfg;
  other.silo_width = 14.0;
  CoarseGrainObserver c(other);
  try {
    load(c, bytes);
    ADD_FAILURE() << "accepted the sums of another grid";
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("ck.bin: analysis observer state: its grid"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace dem::analysis

namespace dem::analysis {
namespace {

std::string first_line(const std::filesystem::path& p) {
  const std::string s = read_file(p);
  return s.substr(0, s.find('\n'));
}

// The whole chain on the tiny silo: `silodem run` writes fields.h5, the tables with the interface's
// column names and the summary keys; `analyze` then reproduces the tables from the stored sums.
TEST(AnalysisIo, RunWritesFieldsTablesAndSummaryKeys) {
  const auto dir = test::fresh_dir("analysis_run");
  const auto r = test::run_silodem("run " + test::source_path("configs/silo_tiny.toml") + " --out " + dir.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const auto t = dir / "tables";
  EXPECT_EQ(first_line(t / "outlet_velocity.csv").rfind("x_bar,v_o,v_o_se,v_bar_o,v_bar_o_se", 0), 0u);
  EXPECT_EQ(first_line(t / "centreline.csv").rfind("y,v,v_se,v_bar,P,gammadot,I", 0), 0u);
  EXPECT_EQ(first_line(t / "field.csv").rfind("x,y,n_samples,phi,vx,vy,v,P,gammadot,I,mu", 0), 0u);
  const std::string eq = first_line(t / "equi_inertial.csv");
  for (const char* c : {"I_star", "x_bar", "h_e", "h_e_se", "v_e", "v_e_se", "v_hat_e", "v_bar_e", "v_r", "v_hat_r",
                        "v_bar_r"})
    EXPECT_NE(eq.find(c), std::string::npos) << c;
  const auto summary = nlohmann::json::parse(read_file(dir / "summary.json"));
  ASSERT_TRUE(summary.contains("discharge_rate_se"));
  ASSERT_TRUE(summary["sampling_overhead"].is_number());
  EXPECT_GT(summary["sampling_overhead"].get<double>(), 0.0);
  EXPECT_LT(summary["sampling_overhead"].get<double>(), 1.0);
  const StoredFields st = read_fields_h5(dir / "fields.h5");
  const SimConfig cfg = load_config(test::source_path("configs/silo_tiny.toml"));
  EXPECT_EQ(st.acc.samples, cfg.run_steps / cfg.analysis_sample_every);
  const std::string field = read_file(t / "field.csv"), equi = read_file(t / "equi_inertial.csv");
  std::filesystem::remove_all(t);
  ASSERT_EQ(test::run_silodem("analyze " + dir.string()).status, 0);
  EXPECT_EQ(read_file(t / "field.csv"), field);
  EXPECT_EQ(read_file(t / "equi_inertial.csv"), equi);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace dem::analysis

namespace dem::analysis {
namespace {

// Through the real checkpoint path: a run stopped in the middle of its recorded phase and resumed writes
// the same fields.h5, byte for byte, as the uninterrupted run (every sum restored from the observer blob).
TEST(AnalysisIo, RunResumedMidRecordingWritesTheSameFields) {
  const auto whole = test::fresh_dir("analysis_whole"), split = test::fresh_dir("analysis_split");
  const std::string cfg = test::source_path("configs/silo_tiny.toml");
  ASSERT_EQ(test::run_silodem("run " + cfg + " --out " + whole.string()).status, 0);
  const auto s = nlohmann::json::parse(read_file(whole / "summary.json"));
  const int64_t stop = s["fill_steps"].get<int64_t>() + s["transient_steps"].get<int64_t>() + s["steps"].get<int64_t>() / 2;
  const auto first = test::run_silodem("run " + cfg + " --out " + split.string() + " --stop-at-step " + std::to_string(stop));
  ASSERT_NE(first.status, 0) << "expected a stop at step " << stop << ": " << first.output;
  ASSERT_FALSE(std::filesystem::exists(split / "fields.h5"));
  const auto resumed = test::run_silodem("run --resume " + split.string());
  ASSERT_EQ(resumed.status, 0) << resumed.output;
  EXPECT_TRUE(read_file(split / "fields.h5") == read_file(whole / "fields.h5"));
  EXPECT_EQ(read_file(split / "tables" / "equi_inertial.csv"), read_file(whole / "tables" / "equi_inertial.csv"));
  std::filesystem::remove_all(whole);
  std::filesystem::remove_all(split);
}

}  // namespace
}  // namespace dem::analysis

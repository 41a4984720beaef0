// Owns: tests of `silodem study` end to end on a tiny study and of `silodem figures` (the Python package run
// by the binary): every figure is a valid PNG and PDF beside a CSV with the columns it plots, and fits.json;
// a missing interpreter is named; the VTK snapshots and Fig. 1's data.
// Not here: ensemble resume (test_ensemble.cpp), the tables' numbers (analysis tests), the figures' and fits'
// content (python/tests).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/io.hpp"
#include "support/test_support.hpp"
#include "support/vtp_reader.hpp"

namespace dem {
namespace {

namespace fs = std::filesystem;

// A study of the tiny silo (W = 20, tests/benches' configs/silo_tiny.toml physics) small enough for CI:
// D sweep {5, 6} at H = 20 (N = 400), H sweep {15, 20} at D = 6; 2 members of 2000 recorded steps.
const char* kTinyStudy = R"(
[study]
runs = 2
steps = 2000
orifice_widths = [5, 6]
orifice_sweep_height = 20
heights = [15, 20]
particle_counts = [300, 400]
height_sweep_orifice = 6
snapshots_per_member = 2

[silo]
width = 20.0

[fill]
min_steps = 5000

[run]
seed = 7
transient_steps = 2000

[analysis]
sample_every = 50
)";

std::string header_of(const fs::path& csv) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  return line;
}

bool is_png(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  char magic[8] = {};
  in.read(magic, 8);
  return in.gcount() == 8 && std::string(magic, 8) == std::string("\x89PNG\r\n\x1a\n", 8);
}

// One study serves every check below: ctest runs each TEST in its own process, so a fixture shared by
// several TESTs would run the (~20 s) study once per TEST.
struct TinyStudyRun {
  fs::path dir_;
  test::CommandResult result_;
  TinyStudyRun() : dir_(test::fresh_dir("study")) {
    fs::create_directories(dir_);
    write_file_atomic(dir_ / "tiny-study.toml", kTinyStudy);
    result_ = test::run_silodem("study " + (dir_ / "tiny-study.toml").string() + " --quiet --out " + (dir_ / "out").string());
  }
  ~TinyStudyRun() { fs::remove_all(dir_); }
};

void check_layout(const TinyStudyRun& run) {
  const auto& dir_ = run.dir_;
  const auto& result_ = run.result_;
  ASSERT_EQ(result_.status, 0) << result_.output;
  for (const char* c : {"D5-H20", "D6-H20", "D6-H15"}) {
    const fs::path e = dir_ / "out" / c;
    EXPECT_TRUE(fs::exists(e / "member-000" / "summary.json")) << c;
    EXPECT_TRUE(fs::exists(e / "member-001" / "summary.json")) << c;
    EXPECT_TRUE(fs::exists(e / "merged" / "tables" / "equi_inertial.csv")) << c;
    EXPECT_EQ(nlohmann::json::parse(read_file(e / "merged" / "summary.json")).at("members").get<int>(), 2) << c;
  }
  EXPECT_FALSE(fs::exists(dir_ / "out" / "D5-H15")) << "only the D sweep at H and the H sweep at D are cases";
  const auto manifest = nlohmann::json::parse(read_file(dir_ / "out" / "study.json"));
  EXPECT_EQ(manifest.at("cases").size(), 3u);
  EXPECT_TRUE(manifest.contains("wall_seconds"));
}

void check_figures(const TinyStudyRun& run) {
  const auto& dir_ = run.dir_;
  const auto& result_ = run.result_;
  ASSERT_EQ(result_.status, 0) << result_.output;
  // The columns each figure plots (the first ones of its CSV, in this order).
  const std::map<std::string, std::string> expected = {
      {"fig1", "x,y,r,reinserted"},
      {"fig2", "H,x_bar,v_o,v_o_se"},
      {"fig3", "x,y,v,vx,vy,I,arrow"},
      {"fig4", "D,x_bar,v_o,v_o_se,v_bar_o,v_bar_o_se"},
      {"fig5", "D,y,v_bar,v,v_se"},
      {"fig6", "y,x_bar,I"},
      {"fig7", "D,I_star,x_bar,h_e,h_e_se,v_e"},
      {"fig8", "D,I_star,x_bar,h_e,h_e_se,v_e,v_e_se,v_hat_e,v_bar_e"},
      {"fig9", "D,I_star,x_bar,h_e,h_e_se,v_e,v_e_se,v_hat_e,v_bar_e,v_r,v_hat_r,v_bar_r"},
      {"fig10", "D,I_star,v_hat_r,v_bar_r"},
      {"figS1", "D,I_star,x_bar,h_e,h_e_se,v_e,v_e_se,v_hat_e,v_bar_e,v_r,v_hat_r,v_bar_r"},
      {"figS2", "D,I_star,x_bar,h_e,h_e_se,v_e,v_e_se,v_hat_e,v_bar_e,v_r,v_hat_r,v_bar_r"},
      {"fig_beverloo", "D,W,W_se,W_fit"},
      {"fig_mu_I", "D,I,mu"},
  };
  const fs::path figs = dir_ / "out" / "figures";
  for (const auto& [name, cols] : expected) {
    const fs::path png = figs / (name + ".png");
    ASSERT_TRUE(fs::exists(png)) << name << " missing; " << result_.output;
    EXPECT_TRUE(is_png(png)) << name;
    EXPECT_GT(fs::file_size(png), 2000u) << name << " is suspiciously small";
    EXPECT_EQ(read_file(figs / (name + ".pdf")).rfind("%PDF-", 0), 0u) << name << ".pdf";
    EXPECT_EQ(header_of(figs / (name + ".csv")).rfind(cols, 0), 0u) << name << ": " << header_of(figs / (name + ".csv"));
  }
  const auto fits = nlohmann::json::parse(read_file(figs / "fits.json"));
  EXPECT_TRUE(fits.contains("beverloo") && fits.contains("outlet_profile"));
  // The D-sweep figures hold both orifices' rows.
  const std::string fig4 = read_file(figs / "fig4.csv");
  EXPECT_NE(fig4.find("\n5,"), std::string::npos);
  EXPECT_NE(fig4.find("\n6,"), std::string::npos);
}

void check_rerender(const TinyStudyRun& run) {
  const auto& dir_ = run.dir_;
  const auto& result_ = run.result_;
  ASSERT_EQ(result_.status, 0) << result_.output;
  const fs::path figs = dir_ / "out" / "figures";
  fs::remove(figs / "fig7.png");
  const auto again = test::run_silodem("figures " + (dir_ / "out").string());
  ASSERT_EQ(again.status, 0) << again.output;
  EXPECT_TRUE(is_png(figs / "fig7.png"));
  // A missing interpreter is named, with the variable that overrides it; nothing else is attempted.
  const std::string cmd = "env SILODEM_PYTHON=/nonexistent/python3 " + std::string(SILODEM_BINARY) + " figures " +
                          (dir_ / "out").string() + " 2>&1";
  FILE* pipe = ::popen(cmd.c_str(), "r");
  std::string out;
  char buf[512];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, pipe)) out.append(buf, n);
  const int rc = ::pclose(pipe);
  EXPECT_NE(WEXITSTATUS(rc), 0);
  EXPECT_EQ(WEXITSTATUS(rc), kExitRunFailure);
  EXPECT_NE(out.find("/nonexistent/python3"), std::string::npos) << out;
  EXPECT_NE(out.find("SILODEM_PYTHON"), std::string::npos) << out;
  // A folder that is not a study: exit status 2, the message names it.
  const auto bad = test::run_silodem("figures " + (dir_ / "nope").string());
  EXPECT_EQ(bad.status, kExitBadInput) << bad.output;
  EXPECT_NE(bad.output.find((dir_ / "nope").string()), std::string::npos) << bad.output;
}

void check_snapshots(const TinyStudyRun& run) {
  const auto& dir_ = run.dir_;
  const auto& result_ = run.result_;
  ASSERT_EQ(result_.status, 0) << result_.output;
  const fs::path m = dir_ / "out" / "D6-H20" / "member-000";
  const std::string pvd = read_file(m / "snapshots.pvd");
  const std::regex ds(R"re(<DataSet timestep="[^"]+" part="0" file="(snapshots/snap-[0-9]+\.vtp)"/>)re");
  int frames = 0;
  for (auto it = std::sregex_iterator(pvd.begin(), pvd.end(), ds); it != std::sregex_iterator(); ++it) {
    ++frames;
    const test::VtpFile vtp = test::parse_vtp(read_file(m / (*it)[1].str()));  // binary, appended
    EXPECT_EQ(vtp.piece("NumberOfPoints"), 400);
    EXPECT_EQ(vtp.values<uint8_t>("reinserted", "UInt8").size(), 400u);
  }
  EXPECT_EQ(test::parse_vtp(read_file(m / "walls.vtp")).piece("NumberOfLines"), 4);
  EXPECT_EQ(frames, 2);  // snapshots_per_member = 2
  std::ifstream csv(m / "snapshot.csv");
  std::string line;
  int rows = -1;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, 400);
}

TEST(TinyStudy, RunsEndToEndIntoEveryFigureAndSnapshot) {
  const TinyStudyRun run;
  ASSERT_EQ(run.result_.status, 0) << run.result_.output;
  {
    SCOPED_TRACE("layout");
    check_layout(run);
  }
  {
    SCOPED_TRACE("figures");
    check_figures(run);
  }
  {
    SCOPED_TRACE("snapshots");
    check_snapshots(run);
  }
  {
    SCOPED_TRACE("rerender, missing interpreter, bad folder");
    check_rerender(run);
  }
}

}  // namespace
}  // namespace dem

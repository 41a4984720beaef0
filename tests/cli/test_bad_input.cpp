// Owns: the table of bad configs, command lines and files; each must give exit status 2, a message naming
// the key or file, and leave the output directory untouched. Not here: the run's own failures (exit 1).
#include <sys/stat.h>

#include <cstring>
#include <fstream>
#include <map>

#include <gtest/gtest.h>

#include "run/checkpoint.hpp"
#include "core/io.hpp"
#include "cli/default_observers.hpp"
#include "run/run_driver.hpp"
#include "support/test_support.hpp"

namespace dem {
namespace {

namespace fs = std::filesystem;

// A valid small config as "section.key" -> TOML value; each row changes or adds a few keys.
using Keys = std::vector<std::pair<std::string, std::string>>;
const Keys kBase = {{"silo.width", "14.0"},        {"silo.orifice_width", "6.0"}, {"particles.count", "200"},
                    {"fill.min_steps", "2000"},    {"fill.ke_threshold", "1e-2"}, {"run.seed", "3"},
                    {"run.transient_steps", "2000"}, {"run.steps", "2000"},       {"run.kernel", "\"scalar\""}};

std::string render(const Keys& changes) {
  std::map<std::string, std::map<std::string, std::string>> t;
  Keys all = kBase;
  all.insert(all.end(), changes.begin(), changes.end());
  for (const auto& [k, v] : all) {
    const auto dot = k.find('.');
    t[k.substr(0, dot)][k.substr(dot + 1)] = v;
  }
  std::string s;
  for (const auto& [sec, kv] : t) {
    s += "[" + sec + "]\n";
    for (const auto& [k, v] : kv) s += k + " = " + v + "\n";
  }
  return s;
}

struct BadInput {
  std::string name;
  std::string config;  // written to {cfg}; empty: the valid base config
  std::string args;    // {cfg} {out} {ck:NAME} {fields} are substituted
  std::string expect;  // must appear in the output (names the key or the file)
};

void PrintTo(const BadInput& b, std::ostream* os) { *os << b.name << ": silodem " << b.args; }

// Prepared once: a checkpoint of the base config and damaged copies, and a run dir with a truncated fields.h5.
class BadInputTable : public ::testing::TestWithParam<BadInput> {
 public:
  static void SetUpTestSuite() {
    root_ = test::fresh_dir("bad_input");
    fs::create_directories(root_);
    std::ofstream(root_ / "base.toml") << render({});
    const SimConfig cfg = load_config((root_ / "base.toml").string());
    RunOptions o;
    o.quiet = true;
    o.stop_at_step = 1000;
    const fs::path good = root_ / "ck_good";
    EXPECT_THROW(run_member(cfg, good, o, default_observers(cfg)), Interrupted);
    const std::string bytes = read_file(good / kCheckpointFileName);
    auto variant = [&](const std::string& name, const std::string& content) {
      fs::create_directories(root_ / name);
      fs::copy_file(good / "config.toml", root_ / name / "config.toml");
      write_file_atomic(root_ / name / kCheckpointFileName, content);
    };
    std::string v2 = bytes;
    const uint32_t other = kCheckpointFormatVersion + 1;
    std::memcpy(v2.data() + 8, &other, sizeof other);
    variant("ck_version", v2);
    std::string v_old = bytes;
    const uint32_t older = kCheckpointFormatVersion - 1;
    std::memcpy(v_old.data() + 8, &older, sizeof older);
    variant("ck_old_version", v_old);
    variant("ck_truncated", bytes.substr(0, bytes.size() * 2 / 3));
    std::string flipped = bytes;
    flipped[bytes.size() / 3] ^= 0x10;
    variant("ck_checksum", flipped);
    variant("ck_garbage", "this is not a checkpoint\n");
    variant("ck_empty", "");
    fs::create_directories(root_ / "ck_missing");
    // A finished run whose fields.h5 is cut in half, for `silodem analyze`.
    RunOptions full;
    full.quiet = true;
    run_member(cfg, root_ / "fields", full, default_observers(cfg));
    const std::string h5 = read_file(root_ / "fields" / "fields.h5");
    write_file_atomic(root_ / "fields" / "fields.h5", h5.substr(0, h5.size() / 2));
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }
  static fs::path root_;
};
fs::path BadInputTable::root_;

// (name, size, mtime) of every entry below dir: "nothing was written" means this does not change.
std::map<std::string, std::pair<uintmax_t, int64_t>> snapshot(const fs::path& dir) {
  std::map<std::string, std::pair<uintmax_t, int64_t>> out;
  if (!fs::exists(dir)) return out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    struct stat st {};
    ::stat(e.path().c_str(), &st);
    out[e.path().string()] = {static_cast<uintmax_t>(st.st_size),
                              static_cast<int64_t>(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec};
  }
  return out;
}

std::string substitute(std::string s, const std::string& what, const std::string& with) {
  for (std::size_t at; (at = s.find(what)) != std::string::npos;) s.replace(at, what.size(), with);
  return s;
}

TEST_P(BadInputTable, ExitStatus2MessageNamesItNothingWritten) {
  const BadInput& row = GetParam();
  const fs::path dir = root_ / ("row_" + row.name);
  fs::create_directories(dir);
  const fs::path cfg = dir / "in.toml";
  std::ofstream(cfg) << (row.config.empty() ? render({}) : row.config);
  const fs::path out = dir / "out";
  std::string args = substitute(row.args, "{cfg}", cfg.string());
  args = substitute(args, "{out}", out.string());
  args = substitute(args, "{fields}", (root_ / "fields").string());
  args = substitute(args, "{ck:", (root_ / "ck_").string());
  args = substitute(args, "}", "");
  const auto before_ck = snapshot(root_);
  const auto r = test::run_silodem(args);
  EXPECT_EQ(r.status, 2) << args << "\n" << r.output;
  EXPECT_NE(r.output.find(row.expect), std::string::npos) << args << "\nexpected '" << row.expect << "' in:\n"
                                                          << r.output;
  EXPECT_FALSE(fs::exists(out)) << "bad input wrote " << out;
  auto after = snapshot(root_);
  for (auto it = after.begin(); it != after.end();)  // this row's own dir and config are not outputs
    it = it->first.rfind(dir.string(), 0) == 0 ? after.erase(it) : std::next(it);
  auto before = before_ck;
  for (auto it = before.begin(); it != before.end();)
    it = it->first.rfind(dir.string(), 0) == 0 ? before.erase(it) : std::next(it);
  EXPECT_EQ(before, after) << "bad input changed a file of a prepared run dir";
}

const std::vector<BadInput> kRows = {
    // config keys: unknown (with did-you-mean), wrong type, out of range
    {"unknown_key", render({{"silo.widht", "14.0"}}), "run {cfg} --out {out}", "did you mean 'silo.width'"},
    {"unknown_section", render({{"silos.width", "14.0"}}), "run {cfg} --out {out}", "unknown key 'silos.width'"},
    {"section_not_table", "silo = 3\n", "run {cfg} --out {out}", "'silo' must be a [section] table"},
    {"string_for_number", render({{"silo.width", "\"wide\""}}), "run {cfg} --out {out}", "'silo.width' must be a number"},
    {"float_for_integer", render({{"particles.count", "1.5"}}), "run {cfg} --out {out}", "'particles.count' must be an integer"},
    {"int_for_bool", render({{"contact.clip_normal", "1"}}), "run {cfg} --out {out}", "'contact.clip_normal' must be true or false"},
    {"number_for_string", render({{"run.kernel", "3"}}), "run {cfg} --out {out}", "'run.kernel' must be a string"},
    {"restitution_above_1", render({{"contact.e_p", "1.5"}}), "run {cfg} --out {out}", "'contact.e_p' = 1.5"},
    {"negative_count", render({{"particles.count", "-5"}}), "run {cfg} --out {out}", "'particles.count' = -5"},
    {"zero_dt", render({{"time.dt", "0.0"}}), "run {cfg} --out {out}", "'time.dt'"},
    {"inf_width", render({{"silo.width", "inf"}}), "run {cfg} --out {out}", "'silo.width'"},
    {"nan_stiffness", render({{"contact.k_n", "nan"}}), "run {cfg} --out {out}", "'contact.k_n'"},
    {"zero_threads", render({{"run.threads", "0"}}), "run {cfg} --out {out}", "'run.threads'"},
    {"max_overlap_above_d", render({{"run.max_overlap", "2.0"}}), "run {cfg} --out {out}", "'run.max_overlap'"},
    {"rolling_unknown_model", render({{"contact.rolling", "\"cdt\""}}), "run {cfg} --out {out}", "contact.rolling: \"cdt\" is neither \"none\" nor \"sds\""},
    {"rolling_not_a_string", render({{"contact.rolling", "true"}}), "run {cfg} --out {out}", "'contact.rolling' must be a string"},
    {"rolling_zero_stiffness", render({{"contact.k_r", "0.0"}}), "run {cfg} --out {out}", "'contact.k_r' = 0"},
    {"rolling_negative_damping", render({{"contact.gamma_r", "-1.0"}}), "run {cfg} --out {out}", "'contact.gamma_r' = -1"},
    {"rolling_negative_mu", render({{"contact.mu_r", "-0.1"}}), "run {cfg} --out {out}", "'contact.mu_r' = -0.1"},
    {"rolling_too_stiff_for_dt", render({{"contact.rolling", "\"sds\""}, {"contact.k_r", "1e8"}}), "run {cfg} --out {out}", "contact.k_r: 100000000.000000 is too stiff for time.dt"},
    // derived checks: D >= W, N that does not fit, dt > t_c/10, inconsistent pairs
    {"orifice_as_wide_as_silo", render({{"silo.orifice_width", "14.0"}}), "run {cfg} --out {out}", "silo.orifice_width"},
    {"orifice_wider_than_silo", render({{"silo.orifice_width", "20.0"}}), "run {cfg} --out {out}", "silo.orifice_width"},
    {"n_does_not_fit", render({{"particles.count", "10000000"}}), "run {cfg} --out {out}", "particles.count: N = 10000000 does not fit"},
    {"dt_above_tc_over_10", render({{"time.dt", "0.01"}}), "run {cfg} --out {out}", "time.dt: 0.010000 exceeds t_c/10"},
    {"stiff_contacts_for_dt", render({{"contact.k_n", "1e8"}}), "run {cfg} --out {out}", "time.dt"},
    {"diameter_min_above_max", render({{"particles.diameter_min", "1.2"}}), "run {cfg} --out {out}", "particles.diameter_min"},
    // particles.distribution (core/particle_sizes.cpp)
    {"distribution_unknown", render({{"particles.distribution", "\"lognormal\""}}), "run {cfg} --out {out}", "particles.distribution: \"lognormal\" is none of"},
    {"fraction_small_above_1", render({{"particles.distribution", "\"bidisperse\""}, {"particles.fraction_small", "1.5"}}), "run {cfg} --out {out}", "'particles.fraction_small' = 1.5"},
    {"set_fraction_small_negative", "", "run {cfg} --out {out} --set particles.fraction_small=-0.1", "'particles.fraction_small'"},
    {"bidisperse_small_not_below_large", render({{"particles.distribution", "\"bidisperse\""}, {"particles.diameter_small", "1.2"}, {"particles.diameter_large", "1.2"}}), "run {cfg} --out {out}", "particles.diameter_small: 1.200000 must be smaller than particles.diameter_large"},
    {"gaussian_sd_zero", render({{"particles.distribution", "\"gaussian\""}, {"particles.gaussian_sd", "0.0"}}), "run {cfg} --out {out}", "particles.gaussian_sd: 0.000000 must be above 0"},
    {"gaussian_window_misses", render({{"particles.distribution", "\"gaussian\""}, {"particles.gaussian_mean", "2.0"}}), "run {cfg} --out {out}", "particles.gaussian_mean: N(2.000000"},
    {"gaussian_window_a_point", render({{"particles.distribution", "\"gaussian\""}, {"particles.diameter_min", "1.1"}}), "run {cfg} --out {out}", "particles.diameter_min: the gaussian is truncated"},
    {"bidisperse_key_with_uniform", render({{"particles.diameter_small", "0.8"}}), "run {cfg} --out {out}", "particles.diameter_small = 0.800000 is a key of particles.distribution = \"bidisperse\", but the distribution is \"uniform\""},
    {"gaussian_key_with_bidisperse", render({{"particles.distribution", "\"bidisperse\""}, {"particles.gaussian_sd", "0.2"}}), "run {cfg} --out {out}", "particles.gaussian_sd = 0.200000 is a key of particles.distribution = \"gaussian\""},
    {"monodisperse_with_diameter_max", render({{"particles.distribution", "\"monodisperse\""}, {"particles.diameter_max", "1.3"}}), "run {cfg} --out {out}", "particles.diameter_max = 1.300000 conflicts with particles.distribution = \"monodisperse\""},
    {"set_diameter_min_under_bidisperse", render({{"particles.distribution", "\"bidisperse\""}}), "run {cfg} --out {out} --set particles.diameter_min=0.5", "--set: particles.diameter_min = 0.500000 conflicts"},
    {"dt_for_smallest_bidisperse_pair", render({{"particles.distribution", "\"bidisperse\""}, {"particles.diameter_small", "0.6"}, {"particles.diameter_large", "1.5"}, {"time.dt", "1.5e-4"}}), "run {cfg} --out {out}", "time.dt: 0.000150 exceeds t_c/10"},
    {"silo_too_narrow", render({{"silo.width", "2.0"}, {"silo.orifice_width", "1.0"}}), "run {cfg} --out {out}", "silo.width"},
    {"fill_min_above_max", render({{"fill.min_steps", "100"}, {"fill.max_steps", "10"}}), "run {cfg} --out {out}", "fill.min_steps"},
    {"empty_kernel", render({{"run.kernel", "\"\""}}), "run {cfg} --out {out}", "run.kernel"},
    {"not_toml", "[silo\nwidth = = 3\n", "run {cfg} --out {out}", "not valid TOML"},
    // files
    {"missing_config", "", "run /nonexistent/silodem.toml --out {out}", "/nonexistent/silodem.toml: cannot open config file"},
    {"config_is_directory", "", "run /tmp --out {out}", "/tmp: is a directory"},
    {"unreadable_config", "", "run /proc/self/mem --out {out}", "/proc/self/mem: cannot read config file"},
    // command line
    {"set_without_equals", "", "run {cfg} --out {out} --set silo.width", "--set 'silo.width': expected section.key=value"},
    {"set_unknown_key", "", "run {cfg} --out {out} --set silo.orifice_widht=3", "did you mean 'silo.orifice_width'"},
    {"set_not_a_value", "", "run {cfg} --out {out} --set silo.width=abc", "key 'silo.width': value 'abc' is not a TOML value"},
    {"set_out_of_range", "", "run {cfg} --out {out} --set contact.mu_p=-1", "'contact.mu_p'"},
    {"set_wrong_type", "", "run {cfg} --out {out} --set particles.count=1.5", "'particles.count' must be an integer"},
    {"set_breaks_d_lt_w", "", "run {cfg} --out {out} --set silo.orifice_width=30", "silo.orifice_width"},
    {"unknown_kernel", "", "run {cfg} --out {out} --kernel nosuch", "nosuch"},
    {"threads_out_of_range", "", "run {cfg} --out {out} --threads 5000", "run.threads"},
    {"seed_not_a_number", "", "run {cfg} --out {out} --seed abc", "--seed"},
    {"unknown_option", "", "run {cfg} --out {out} --frobnicate", "--frobnicate"},
    {"no_config_no_resume", "", "run --out {out}", "give a CONFIG file, or --resume DIR"},
    {"unknown_subcommand", "", "frobnicate {out}", "unknown command 'frobnicate'"},
    // checkpoints
    {"resume_no_checkpoint", "", "run --resume {ck:missing}", "checkpoint.bin: no checkpoint to resume from"},
    {"resume_nonexistent_dir", "", "run --resume /nonexistent/run", "/nonexistent/run/checkpoint.bin: no checkpoint"},
    {"checkpoint_other_version", "", "run --resume {ck:version}", "checkpoint format version " + std::to_string(kCheckpointFormatVersion + 1) + ", this silodem reads version " + std::to_string(kCheckpointFormatVersion) + " only (written by a newer silodem)"},
    {"checkpoint_old_version", "", "run --resume {ck:old_version}", "checkpoint format version " + std::to_string(kCheckpointFormatVersion - 1) + ", this silodem reads version " + std::to_string(kCheckpointFormatVersion) + " only (written by an older silodem): finish the run with the silodem that wrote it, or start it again"},
    {"checkpoint_truncated", "", "run --resume {ck:truncated}", "truncated checkpoint"},
    {"checkpoint_bad_checksum", "", "run --resume {ck:checksum}", "checksum mismatch"},
    {"checkpoint_garbage", "", "run --resume {ck:garbage}", "not a silodem checkpoint"},
    {"checkpoint_empty", "", "run --resume {ck:empty}", "ck_empty/checkpoint.bin: not a silodem checkpoint"},
    {"checkpoint_other_config_set", "", "run --resume {ck:good} --set run.steps=5", "different config: run.steps (checkpoint 2000, now 5)"},
    {"checkpoint_other_config_file", render({{"contact.mu_p", "0.3"}}), "run {cfg} --resume {ck:good}", "different config: contact.mu_p"},
    {"checkpoint_other_seed", "", "run --resume {ck:good} --seed 99", "run.seed (checkpoint 3, now 99)"},
    {"resume_with_other_out", "", "run --resume {ck:good} --out {out}", "--out"},
    {"resume_finished_run", "", "run --resume {fields}", "the run has finished"},
    {"resume_with_bad_config_file", "", "run /nonexistent/x.toml --resume {ck:good}", "/nonexistent/x.toml"},
    // the analysis stage's reader
    {"analyze_truncated_fields_h5", "", "analyze {fields}", "fields.h5"},
    {"analyze_missing_dir", "", "analyze /nonexistent/run", "/nonexistent/run"},
};

INSTANTIATE_TEST_SUITE_P(Rows, BadInputTable, ::testing::ValuesIn(kRows),
                         [](const auto& info) { return info.param.name; });

TEST(BadInputTableSize, AtLeastThirtyRows) { EXPECT_GE(kRows.size(), 30u); }

}  // namespace
}  // namespace dem

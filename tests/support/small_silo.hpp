// Owns: the tests' small silo (200 grains that fill, drain and record in ~0.3 s) and the quiet run_member call
// the resume tests step it with. Not here: what the tests assert (test_checkpoint.cpp, test_history_resume.cpp).
#pragma once
#include <cstdint>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "cli/default_observers.hpp"
#include "core/config.hpp"
#include "core/io.hpp"
#include "run/checkpoint.hpp"
#include "run/run_driver.hpp"

namespace dem::test {

// ~48000 fill steps, then 20000 + 20000, ~12 exits while recording, so every phase spans several
// checkpoint-grid steps. [run] is its last table: a test may append keys of it to the text.
constexpr const char* kSmallSilo = R"(
[silo]
width = 14.0
orifice_width = 6.0
[particles]
count = 200
[fill]
min_steps = 2000
ke_threshold = 1e-2
[run]
seed = 3
transient_steps = 20000
steps = 20000
kernel = "scalar"
)";

inline SimConfig small_silo(const std::string& kernel = "scalar", int64_t threads = 1) {
  SimConfig cfg = parse_config(kSmallSilo, "small silo");
  cfg.run_kernel = kernel;
  cfg.run_threads = threads;
  return cfg;
}

// run_member with progress off and the default observers; stop_at >= 0 stops there with a checkpoint. Returns
// the run's summary.json.
inline nlohmann::json run_quiet(const SimConfig& cfg, const std::filesystem::path& dir,
                                const CheckpointData* resume = nullptr, int64_t stop_at = -1) {
  RunOptions o;
  o.quiet = true;
  o.resume = resume;
  o.stop_at_step = stop_at;
  run_member(cfg, dir, o, default_observers(cfg));
  return nlohmann::json::parse(read_file(dir / kSummaryFileName));  // with the keys the observers added
}

}  // namespace dem::test

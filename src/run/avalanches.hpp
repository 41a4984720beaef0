// Owns: the avalanches of a clogging run (the exits between two clogs), their statistics (mean size, clogging
// probability, standard errors), avalanches.csv and clogs.csv, and the summary.json keys of clogging.
// Not here: declaring or breaking clogs (clog_detector.hpp), pooling members (analysis/avalanche_merge.hpp).
#pragma once
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "run/clog_state.hpp"
#include "sim/simulation.hpp"

namespace dem {

inline constexpr const char* kAvalanchesFileName = "avalanches.csv";
inline constexpr const char* kClogsFileName = "clogs.csv";

// Avalanche k holds the exits [b_k, b_{k+1}) with b_0 = 0, b_k = clogs[k-1].exits_at and the last one ending at
// the last exit, so the sizes sum to the exits since the opening. complete: a clog ended it (the last one is cut
// by the end of the run unless the run ends clogged). counted: complete and not the first (the first starts from
// the fill's packing, not from a broken arch; the usual practice, Zuriguel et al. PRE 71, 051303): the statistics'.
struct Avalanche {
  int64_t first_step = -1, last_step = -1;  // its first and last exit (-1: size 0)
  int64_t size = 0;                         // grains
  double mass = 0.0;
  bool complete = false, counted = false;
};
std::vector<Avalanche> avalanches_of(const std::vector<ExitEvent>& exits, const ClogState& st);

// Over the sizes s_k (grains) of counted avalanches: mean <s> with se = sd / sqrt(n) (sd with n - 1), the clogging
// probability per grain p = 1 / <s> with se_p = se / <s>^2 (first-order propagation). NaN where undefined
// (no avalanche: all; one: the errors).
struct AvalancheStats {
  int64_t n = 0;
  double mean = NAN, mean_se = NAN, probability = NAN, probability_se = NAN;
};
AvalancheStats avalanche_stats(std::span<const double> sizes);

// The summary.json keys (interface: avalanches, mean_avalanche_size, mean_avalanche_size_se, clogging_probability,
// clogging_probability_se; null where NaN), and `clogs` (clogs declared) when clogs >= 0.
nlohmann::json avalanche_summary_keys(const AvalancheStats& s, int64_t clogs);

// avalanches.csv: avalanche,t_start,t_end,size,mass,complete,counted (t since the opening, as discharge.csv; nan
// for a size-0 avalanche). clogs.csv: clog,t_start,t_declared,t_end,duration,kicks,arch_grains,exits_before
// (t_start: the last exit before it; t_end: the first exit after it, nan while it lasts).
std::string avalanches_csv(const std::vector<Avalanche>& avs, const Simulation& sim);
std::string clogs_csv(const ClogState& st, const Simulation& sim);

// A finished clogging run: writes both files atomically into out_dir and adds the summary keys to `added`.
void write_clog_outputs(const std::filesystem::path& out_dir, const Simulation& sim, const ClogState& st,
                        nlohmann::json& added);

// The sizes of the counted avalanches of an avalanches.csv file; ConfigError naming the file when it is missing or
// not of that form.
std::vector<double> counted_avalanche_sizes(const std::filesystem::path& file);

}  // namespace dem

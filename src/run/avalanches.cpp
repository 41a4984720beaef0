// Owns: avalanches_of, their statistics, avalanches.csv / clogs.csv (avalanches.hpp).
// Not here: the clog rule (clog_detector.cpp), pooling members (analysis/avalanche_merge.cpp).
#include "run/avalanches.hpp"

#include <cmath>
#include <sstream>

#include "core/csv.hpp"
#include "core/errors.hpp"
#include "core/io.hpp"

namespace dem {

namespace {
constexpr int kAvalancheDigits = 10;  // significant digits (sizes and steps stay exact to 1e10)
}  // namespace

std::vector<Avalanche> avalanches_of(const std::vector<ExitEvent>& exits, const ClogState& st) {
  std::vector<uint64_t> bounds{0};
  for (const ClogRecord& c : st.clogs) bounds.push_back(c.exits_at);
  bounds.push_back(exits.size());
  std::vector<Avalanche> out;
  for (std::size_t k = 0; k + 1 < bounds.size(); ++k) {
    // A run that ended clogged has no avalanche after its last clog (not one of size 0).
    if (k == st.clogs.size() && st.clogged()) break;
    Avalanche a;
    const uint64_t lo = bounds[k], hi = bounds[k + 1];
    a.size = static_cast<int64_t>(hi - lo);
    for (uint64_t e = lo; e < hi; ++e) a.mass += exits[e].mass;
    if (hi > lo) {
      a.first_step = exits[lo].step;
      a.last_step = exits[hi - 1].step;
    }
    a.complete = k < st.clogs.size();
    a.counted = a.complete && k > 0;
    out.push_back(a);
  }
  return out;
}

AvalancheStats avalanche_stats(std::span<const double> sizes) {
  AvalancheStats s;
  s.n = static_cast<int64_t>(sizes.size());
  if (s.n == 0) return s;
  double sum = 0.0;
  for (double x : sizes) sum += x;
  s.mean = sum / static_cast<double>(s.n);
  s.probability = s.mean > 0 ? 1.0 / s.mean : NAN;
  if (s.n < 2) return s;
  double ss = 0.0;
  for (double x : sizes) ss += (x - s.mean) * (x - s.mean);
  s.mean_se = std::sqrt(ss / static_cast<double>(s.n - 1) / static_cast<double>(s.n));
  s.probability_se = s.mean > 0 ? s.mean_se / (s.mean * s.mean) : NAN;
  return s;
}

nlohmann::json avalanche_summary_keys(const AvalancheStats& s, int64_t clogs) {
  auto num = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); };
  nlohmann::json j = {{"avalanches", s.n},
                      {"mean_avalanche_size", num(s.mean)},
                      {"mean_avalanche_size_se", num(s.mean_se)},
                      {"clogging_probability", num(s.probability)},
                      {"clogging_probability_se", num(s.probability_se)}};
  if (clogs >= 0) j["clogs"] = clogs;
  return j;
}

std::string avalanches_csv(const std::vector<Avalanche>& avs, const Simulation& sim) {
  const double dt = sim.config().time_dt;
  auto t = [&](int64_t step) { return step < 0 ? NAN : static_cast<double>(step - sim.open_step()) * dt; };
  CsvWriter s({"avalanche", "t_start", "t_end", "size", "mass", "complete", "counted"}, kAvalancheDigits);
  for (std::size_t k = 0; k < avs.size(); ++k) {
    const Avalanche& a = avs[k];
    s.row({static_cast<double>(k), t(a.first_step), t(a.last_step), static_cast<double>(a.size), a.mass,
           a.complete ? 1.0 : 0.0, a.counted ? 1.0 : 0.0});
  }
  return s.str();
}

std::string clogs_csv(const ClogState& st, const Simulation& sim) {
  const double dt = sim.config().time_dt;
  auto t = [&](int64_t step) { return step < 0 ? NAN : static_cast<double>(step - sim.open_step()) * dt; };
  CsvWriter s({"clog", "t_start", "t_declared", "t_end", "duration", "kicks", "arch_grains", "exits_before",
               "removals", "removed"},
              kAvalancheDigits);
  for (std::size_t k = 0; k < st.clogs.size(); ++k) {
    const ClogRecord& c = st.clogs[k];
    const double duration = c.end_step < 0 ? NAN : static_cast<double>(c.end_step - c.start_step) * dt;
    s.row({static_cast<double>(k), t(c.start_step), t(c.declared_step), t(c.end_step), duration,
           static_cast<double>(c.kicks), static_cast<double>(c.arch_grains), static_cast<double>(c.exits_at),
           static_cast<double>(c.removals), static_cast<double>(c.removed)});
  }
  return s.str();
}

void write_clog_outputs(const std::filesystem::path& out_dir, const Simulation& sim, const ClogState& st,
                        nlohmann::json& added) {
  const std::vector<Avalanche> avs = avalanches_of(sim.exits(), st);
  std::vector<double> sizes;
  for (const Avalanche& a : avs)
    if (a.counted) sizes.push_back(static_cast<double>(a.size));
  write_file_atomic(out_dir / kAvalanchesFileName, avalanches_csv(avs, sim));
  write_file_atomic(out_dir / kClogsFileName, clogs_csv(st, sim));
  const nlohmann::json keys = avalanche_summary_keys(avalanche_stats(sizes), static_cast<int64_t>(st.clogs.size()));
  for (const auto& [key, value] : keys.items()) added[key] = value;
}

std::vector<double> counted_avalanche_sizes(const std::filesystem::path& file) {
  std::istringstream in(read_file<ConfigError>(file, "avalanches table"));
  std::string line;
  const std::string header = "avalanche,t_start,t_end,size,mass,complete,counted";
  if (!std::getline(in, line) || line != header)
    throw ConfigError(file.string() + ": not an avalanches table (its header is not \"" + header + "\")");
  std::vector<double> sizes;
  for (int row = 2; std::getline(in, line); ++row) {
    std::vector<std::string> cells;
    std::stringstream ls(line);
    for (std::string cell; std::getline(ls, cell, ',');) cells.push_back(cell);
    char* end = nullptr;
    const double size = cells.size() == 7 ? std::strtod(cells[3].c_str(), &end) : NAN;
    if (cells.size() != 7 || end == cells[3].c_str() || !(size >= 0) || (cells[6] != "0" && cells[6] != "1"))
      throw ConfigError(file.string() + ": row " + std::to_string(row) + " is not an avalanche row");
    if (cells[6] == "1") sizes.push_back(size);
  }
  return sizes;
}

}  // namespace dem

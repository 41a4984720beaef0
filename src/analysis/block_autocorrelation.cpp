// Owns: block_autocorrelation.hpp: the pooled lag-1 estimator, its per-bin maps and their summary.
// Not here: reading the blocks (ensemble_merge.cpp), drawing the map (python/silodem/figures/chains.py).
#include "analysis/block_autocorrelation.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "core/csv.hpp"

namespace dem::analysis {
namespace {

constexpr int kTableDigits = 6;  // significant digits of block_autocorrelation.csv

// The field's r1 in every bin of the grid (NaN where a block has none).
std::vector<double> per_bin(const std::vector<MemberFields>& blocks, std::vector<double> MemberFields::*field,
                            std::span<const BlockPlace> places, std::size_t bins) {
  std::vector<double> r(bins, NAN), x(blocks.size());
  for (std::size_t i = 0; i < bins; ++i) {
    for (std::size_t j = 0; j < blocks.size(); ++j) x[j] = (blocks[j].*field)[i];
    r[i] = lag1_autocorrelation(x, places);
  }
  return r;
}

nlohmann::json map_summary(const std::vector<double>& r, double threshold) {
  std::vector<double> finite;
  for (double v : r)
    if (std::isfinite(v)) finite.push_back(v);
  const auto beyond = std::count_if(finite.begin(), finite.end(), [&](double v) { return v > threshold; });
  nlohmann::json median = nullptr;
  if (!finite.empty()) {
    std::sort(finite.begin(), finite.end());
    const std::size_t h = finite.size() / 2;
    median = finite.size() % 2 ? finite[h] : 0.5 * (finite[h - 1] + finite[h]);
  }
  return {{"bins", finite.size()}, {"beyond", beyond}, {"median", median}};
}

}  // namespace

double lag1_autocorrelation(std::span<const double> values, std::span<const BlockPlace> places) {
  const std::size_t n = values.size();
  double m = 0.0;
  for (double v : values) {
    if (!std::isfinite(v)) return NAN;
    m += v;
  }
  m /= static_cast<double>(n);
  std::map<std::pair<int, int>, double> at;  // (chain, block) -> deviation
  double den = 0.0;
  for (std::size_t j = 0; j < n; ++j) {
    at[{places[j].chain, places[j].block}] = values[j] - m;
    den += (values[j] - m) * (values[j] - m);
  }
  double num = 0.0;
  int pairs = 0;
  for (const auto& [key, dev] : at) {
    const auto next = at.find({key.first, key.second + 1});
    if (next == at.end()) continue;
    num += dev * next->second;
    ++pairs;
  }
  return pairs > 0 && den > 0.0 ? num / den : NAN;
}

BlockAutocorrelation block_autocorrelation(const BinGrid& grid, const std::vector<MemberFields>& blocks,
                                           std::span<const double> rates, std::span<const BlockPlace> places) {
  const double n = static_cast<double>(blocks.size());
  const double threshold = 2.0 / std::sqrt(n);
  const std::vector<double> v = per_bin(blocks, &MemberFields::v, places, grid.size());
  const std::vector<double> inertial = per_bin(blocks, &MemberFields::I, places, grid.size());
  int chains = 0;
  for (const auto& p : places) chains = std::max(chains, p.chain + 1);
  const double rate = lag1_autocorrelation(rates, places);
  BlockAutocorrelation out;
  out.summary = {{"chains", chains},
                 {"blocks", blocks.size()},
                 {"threshold", threshold},
                 {"discharge_rate", std::isfinite(rate) ? nlohmann::json(rate) : nlohmann::json(nullptr)},
                 {"v", map_summary(v, threshold)},
                 {"I", map_summary(inertial, threshold)}};
  CsvWriter csv({"x", "y", "v", "I"}, kTableDigits);
  for (int iy = 0; iy < grid.ny; ++iy)
    for (int ix = 0; ix < grid.nx; ++ix) {
      const std::size_t i = grid.index(ix, iy);
      csv.row({grid.x_centre(ix), grid.y_centre(iy), v[i], inertial[i]});
    }
  out.table_csv = csv.str();
  return out;
}

}  // namespace dem::analysis

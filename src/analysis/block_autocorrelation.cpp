// Owns: block_autocorrelation.hpp: the pooled lag-1 estimator, its per-bin maps, the bins above the threshold
// expected by chance, and their summary. Not here: reading the blocks (ensemble_merge.cpp), drawing the map
// (python/silodem/figures/chains.py).
#include "analysis/block_autocorrelation.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>

#include "core/csv.hpp"
#include "core/rng.hpp"

namespace dem::analysis {
namespace {

constexpr int kTableDigits = 6;  // significant digits of block_autocorrelation.csv
// Random reorderings of each bin's block means that estimate how many bins pass the threshold by chance (the
// expected count's own error is below 1 / sqrt(2 x this) of it), and their seed (a merge is reproducible).
constexpr int kPermutations = 200;
constexpr uint64_t kPermutationSeed = 26;

// The consecutive blocks (j, j') of each chain, as indices into the values: computed once per merge.
using Pairs = std::vector<std::pair<std::size_t, std::size_t>>;
Pairs consecutive_pairs(std::span<const BlockPlace> places) {
  std::map<std::pair<int, int>, std::size_t> at;  // (chain, block) -> index
  for (std::size_t j = 0; j < places.size(); ++j) at[{places[j].chain, places[j].block}] = j;
  Pairs pairs;
  for (const auto& [key, j] : at) {
    const auto next = at.find({key.first, key.second + 1});
    if (next != at.end()) pairs.emplace_back(j, next->second);
  }
  return pairs;
}

double lag1(std::span<const double> values, const Pairs& pairs) {
  double m = 0.0;
  for (double v : values) {
    if (!std::isfinite(v)) return NAN;
    m += v;
  }
  m /= static_cast<double>(values.size());
  double den = 0.0, num = 0.0;
  for (double v : values) den += (v - m) * (v - m);
  for (const auto& [a, b] : pairs) num += (values[a] - m) * (values[b] - m);
  return !pairs.empty() && den > 0.0 ? num / den : NAN;
}

// The share of kPermutations reorderings of x (Fisher-Yates over rng) whose r1 is above the threshold.
double chance_above(std::vector<double> x, const Pairs& pairs, double threshold, Rng& rng) {
  int above = 0;
  for (int p = 0; p < kPermutations; ++p) {
    for (std::size_t i = x.size() - 1; i > 0; --i) std::swap(x[i], x[rng.next() % (i + 1)]);
    above += lag1(x, pairs) > threshold;
  }
  return static_cast<double>(above) / kPermutations;
}

struct FieldMap {
  std::vector<double> r1;  // per bin, NaN where a block has no value
  double expected_above = 0.0;  // bins above the threshold expected if the blocks were exchangeable
};

FieldMap per_bin(const std::vector<MemberFields>& blocks, std::vector<double> MemberFields::*field,
                 const Pairs& pairs, std::size_t bins, double threshold) {
  FieldMap out{std::vector<double>(bins, NAN), 0.0};
  std::vector<double> x(blocks.size());
  Rng rng(kPermutationSeed);
  for (std::size_t i = 0; i < bins; ++i) {
    for (std::size_t j = 0; j < blocks.size(); ++j) x[j] = (blocks[j].*field)[i];
    out.r1[i] = lag1(x, pairs);
    if (std::isfinite(out.r1[i])) out.expected_above += chance_above(x, pairs, threshold, rng);
  }
  return out;
}

nlohmann::json map_summary(const FieldMap& f, double threshold) {
  std::vector<double> finite;
  for (double v : f.r1)
    if (std::isfinite(v)) finite.push_back(v);
  const auto beyond = std::count_if(finite.begin(), finite.end(), [&](double v) { return v > threshold; });
  nlohmann::json median = nullptr;
  if (!finite.empty()) {
    std::sort(finite.begin(), finite.end());
    const std::size_t h = finite.size() / 2;
    median = finite.size() % 2 ? finite[h] : 0.5 * (finite[h - 1] + finite[h]);
  }
  return {{"bins", finite.size()}, {"beyond", beyond}, {"expected_beyond", f.expected_above}, {"median", median}};
}

}  // namespace

double lag1_autocorrelation(std::span<const double> values, std::span<const BlockPlace> places) {
  if (values.size() != places.size())
    throw std::invalid_argument("lag1_autocorrelation: " + std::to_string(values.size()) + " values for " +
                                std::to_string(places.size()) + " blocks");
  return lag1(values, consecutive_pairs(places));
}

BlockAutocorrelation block_autocorrelation(const BinGrid& grid, const std::vector<MemberFields>& blocks,
                                           std::span<const double> rates, std::span<const BlockPlace> places) {
  if (blocks.size() != places.size() || rates.size() != places.size())
    throw std::invalid_argument("block_autocorrelation: " + std::to_string(blocks.size()) + " blocks' fields and " +
                                std::to_string(rates.size()) + " rates for " + std::to_string(places.size()) +
                                " blocks");
  const double threshold = 2.0 / std::sqrt(static_cast<double>(blocks.size()));
  const Pairs pairs = consecutive_pairs(places);
  const FieldMap v = per_bin(blocks, &MemberFields::v, pairs, grid.size(), threshold);
  const FieldMap inertial = per_bin(blocks, &MemberFields::I, pairs, grid.size(), threshold);
  int chains = 0;
  for (const auto& p : places) chains = std::max(chains, p.chain + 1);
  const double rate = lag1(rates, pairs);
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
      csv.row({grid.x_centre(ix), grid.y_centre(iy), v.r1[i], inertial.r1[i]});
    }
  out.table_csv = csv.str();
  return out;
}

}  // namespace dem::analysis

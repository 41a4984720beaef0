// Owns: whether the blocks of a study's chains are independent samples: the lag-1 autocorrelation of block means
// (the discharge rate, and v and I per bin) pooled over the chains, its 2 / sqrt(n) threshold, the summary.json key
// and the per-bin table. Not here: the blocks themselves (ensemble/chain_blocks.hpp), the merge (ensemble_merge.cpp).
#pragma once
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/cg_grid.hpp"
#include "analysis/tables.hpp"

namespace dem::analysis {

inline constexpr const char* kBlockAutocorrelationTable = "block_autocorrelation.csv";  // merged/tables/

// Where each merged member sits: block `block` of chain `chain` (summary.json's keys of a chain's block).
struct BlockPlace {
  int chain = 0, block = 0;
};

// The lag-1 autocorrelation r1 = sum over each chain's consecutive blocks of (x_b - m)(x_{b+1} - m) / sum over every
// block of (x - m)^2, m the mean over every block (the usual estimator, chains pooled: one process, several runs of
// it); values[j] is block places[j]'s. NaN when a value is not finite, when no chain has two blocks, or when every
// value is the same. For independent blocks r1 is about -1/n +- 1/sqrt(n) (n blocks in all).
double lag1_autocorrelation(std::span<const double> values, std::span<const BlockPlace> places);

// The autocorrelation of the merged blocks: "block_autocorrelation" of merged/summary.json ({chains, blocks,
// threshold = 2 / sqrt(n), discharge_rate, v and I: {bins with a finite r1, beyond = bins with r1 > threshold,
// expected_beyond = the bins above it if the blocks were exchangeable (each bin's blocks randomly reordered: for
// few blocks 2 / sqrt(n) is far out in r1's tail), median}}), and the per-bin table (x, y, v, I: r1 in each bin of
// the grid, nan where a block has no value).
struct BlockAutocorrelation {
  nlohmann::json summary;
  std::string table_csv;
};
BlockAutocorrelation block_autocorrelation(const BinGrid& grid, const std::vector<MemberFields>& blocks,
                                           std::span<const double> rates, std::span<const BlockPlace> places);

}  // namespace dem::analysis

// Owns: the CSV tables of tables/ (one per figure of the paper, plus the long-form field) built from the
// merged fields and the members' fields. Not here: computing fields (derived_fields), fields.h5 (fields_h5).
#pragma once
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "analysis/derived_fields.hpp"

namespace dem::analysis {

// The per-bin fields of one member that carry standard errors, on the merged grid (NaN-padded above a
// member's top row).
struct MemberFields {
  std::vector<double> v, P, gammadot, I, phi;
};
MemberFields member_fields(const DerivedFields& f, const BinGrid& target);

// Everything the tables need. Means come from `merged` (the summed accumulators); every _se column is
// sd/sqrt(M) across `members` (NaN when there is one member: a single run gives no within-run error).
// Per-member quantities (h_e, v_e, ...) are means of the members' values.
struct AnalysisSet {
  DerivedFields merged;
  std::vector<MemberFields> members;
  FieldParams params;
};

// Heights [d] of tables/inertial_profiles.csv (the paper's Fig. 6 shows I(x_bar) at a few heights).
inline const std::vector<double> kProfileHeights = {0, 1, 2, 3, 4, 5, 6, 8, 10, 12, 15, 20, 25, 30, 40, 50};

// file name under tables/ -> CSV text (header row, then data; NaN written as "nan").
std::map<std::string, std::string> build_tables(const AnalysisSet& set);
// Writes DIR/tables/*.csv, each atomically.
void write_tables(const std::filesystem::path& dir, const AnalysisSet& set);

}  // namespace dem::analysis

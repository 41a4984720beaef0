// Owns: turning stored sums into a folder's outputs (fields.h5 + tables/), shared by the observer,
// `analyze` and the ensemble merge. Not here: reading members or the CLI.
#pragma once
#include <filesystem>

#include "analysis/fields_h5.hpp"

namespace dem::analysis {

// Derives the fields from stored.acc and writes DIR/fields.h5 and DIR/tables/*.csv. For members == 1 the
// _se columns come from the one member (NaN); otherwise from stored.member_fields.
void write_analysis_outputs(const std::filesystem::path& dir, const StoredFields& stored);

}  // namespace dem::analysis

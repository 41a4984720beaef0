// Owns: the standard error of every field over the members (or blocks) of an ensemble, bin by bin, from each
// member's own derived fields. Not here: the fields (derived_fields), where the errors are written (fields_h5, vti).
#pragma once
#include <vector>

#include "analysis/derived_fields.hpp"

namespace dem::analysis {

// For every field of DerivedFields::named() and every bin of `target`: sd / sqrt(n) over the n members whose own
// field is finite there (mean_se: sd with n - 1), NaN where n < 2. A member is one sample: a ratio field such as
// v = sum u / n is each member's own ratio, never a propagation of the pooled sums. A member's grid may stop below
// target's top row (members differ only there): its bins above count as missing. Any set of independent samples
// of one case works the same (members, or blocks of a long run). The result's grid and samples are target's and
// the members' total; every named vector holds the errors, in the field's units.
DerivedFields field_standard_errors(const std::vector<DerivedFields>& members, const BinGrid& target);

}  // namespace dem::analysis

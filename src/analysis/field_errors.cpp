// Owns: field_standard_errors (field_errors.hpp).
// Not here: the per-member fields (derived_fields.cpp), the scalar statistics (paper_quantities.cpp's mean_se).
#include "analysis/field_errors.hpp"

#include <limits>
#include <stdexcept>

#include "analysis/paper_quantities.hpp"

namespace dem::analysis {

DerivedFields field_standard_errors(const std::vector<DerivedFields>& members, const BinGrid& target) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  DerivedFields se;
  se.grid = target;
  std::vector<std::vector<DerivedFields::Named>> in;
  for (const DerivedFields& m : members) {
    if (!target.compatible(m.grid) || m.grid.ny > target.ny)
      throw std::runtime_error("analysis: a member's grid does not fit the merged grid");
    se.samples += m.samples;
    in.push_back(m.named());
  }
  const auto out = se.named_arrays();
  std::vector<double> vals(members.size());
  for (std::size_t k = 0; k < out.size(); ++k) {
    out[k]->assign(target.size(), kNaN);
    for (std::size_t b = 0; b < target.size(); ++b) {
      const int iy = static_cast<int>(b / target.nx);
      for (std::size_t m = 0; m < members.size(); ++m)
        vals[m] = iy < members[m].grid.ny ? (*in[m][k].data)[b] : kNaN;  // same nx: bin b is (ix, iy) in both
      out[k]->at(b) = mean_se(vals).se;
    }
  }
  return se;
}

}  // namespace dem::analysis

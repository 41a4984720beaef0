// Owns: checks of every field's standard error over an ensemble's members (fields.h5's /fields_se, fields.vti's
// *_se arrays) against values computed by hand. Not here: the fields themselves (test_analysis_fields.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <span>

#include "analysis/ensemble_merge.hpp"
#include "analysis/run_outputs.hpp"
#include "core/config.hpp"
#include "core/io.hpp"
#include "support/test_support.hpp"

namespace dem::analysis {
namespace {

namespace fs = std::filesystem;

// One grain per sample in a bin, moving at (ux, 0): the member's fields there are exact (vx = v = ux).
struct Visit {
  double x, y, ux;
};

// A member of `samples` samples on a W = 12, D = 4 grid (bins of 1, centres on integers), each sample one grain at
// every visit.
StoredFields member(int samples, std::initializer_list<Visit> visits, double y_top = 6.0) {
  StoredFields st;
  st.acc.reset(BinGrid::make(1.0, 12.0, 4.0, 1.0, y_top));
  for (int s = 0; s < samples; ++s)
    for (const Visit& v : visits) st.acc.add_grain(v.x, v.y, v.ux, 0.0, 0.45, 1.0);
  st.acc.samples = samples;
  st.params.min_samples = 2;
  st.config_toml = SimConfig{}.to_toml();
  return st;
}

// The members written as member-<k>/ folders of dir, merged as `silodem analyze dir` does; the merged fields.h5.
StoredFields merge_on_disk(const fs::path& dir, std::span<const StoredFields> members) {
  for (std::size_t k = 0; k < members.size(); ++k) {
    const fs::path md = dir / ("member-" + std::to_string(k));
    write_analysis_outputs(md, members[k]);
    write_file_atomic(md / "summary.json", R"({"discharge_rate": 1.0})");
  }
  analyze_directory(dir);
  return read_fields_h5(dir / "merged" / "fields.h5");
}

double at(const std::vector<double>& f, const BinGrid& g, double x, double y) {
  return f[g.index(g.column_of(x), g.row_of(y))];
}

// Three members, hand-computed:
//  bin A (0, 2): all three, ux = 1, 2, 4 over 10, 30, 20 samples. The members' own v: 1, 2, 4, mean 7/3,
//    sd^2 = ((4/3)^2 + (1/3)^2 + (5/3)^2) / 2 = 7/3, se = sqrt(7/3) / sqrt(3) = sqrt(7) / 3 (the pooled sums
//    give v = 150 / 60 = 2.5; weighting each member by its samples would give another se). n_samples: 10, 30, 20:
//    sd 10, se 10 / sqrt(3).
//  bin B (3, 2): members 0 and 1 only, ux = 1 and 3: sd sqrt(2), se 1.
//  bin C (-3, 4): member 2 only: NaN (fewer than 2 members have it).
TEST(FieldErrors, ThreeMemberStandardErrorsEqualTheHandComputedOnes) {
  const fs::path dir = test::fresh_dir("field_errors");
  const StoredFields m[3] = {member(10, {{0, 2, 1.0}, {3, 2, 1.0}}), member(30, {{0, 2, 2.0}, {3, 2, 3.0}}),
                             member(20, {{0, 2, 4.0}, {-3, 4, 5.0}})};
  const StoredFields merged = merge_on_disk(dir, m);
  ASSERT_TRUE(merged.field_se.has_value());
  const DerivedFields& se = *merged.field_se;
  const BinGrid& g = merged.acc.grid;
  EXPECT_NEAR(at(se.v, g, 0, 2), std::sqrt(7.0) / 3.0, 1e-12);
  EXPECT_NEAR(at(se.vx, g, 0, 2), std::sqrt(7.0) / 3.0, 1e-12);
  EXPECT_NEAR(at(se.n_samples, g, 0, 2), 10.0 / std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(at(se.vy, g, 0, 2), 0.0, 1e-15);
  EXPECT_NEAR(at(se.v, g, 3, 2), 1.0, 1e-12);
  EXPECT_TRUE(std::isnan(at(se.v, g, -3, 4)));
  EXPECT_TRUE(std::isnan(at(se.v, g, 0, 5)));  // no member has it
  const DerivedFields pooled = derive_fields(merged.acc, merged.params);
  EXPECT_NEAR(at(pooled.v, g, 0, 2), 2.5, 1e-12);  // the mean itself stays the pooled ratio
  // fields.vti carries the errors; re-analysing the merged folder alone writes the same fields.h5.
  EXPECT_NE(read_file(dir / "merged" / "fields.vti").find("Name=\"v_se [sqrt(g d)]\""), std::string::npos);
  const std::string h5 = read_file(dir / "merged" / "fields.h5");
  for (int k = 0; k < 3; ++k) fs::remove_all(dir / ("member-" + std::to_string(k)));
  analyze_directory(dir / "merged");
  EXPECT_TRUE(read_file(dir / "merged" / "fields.h5") == h5);
  fs::remove_all(dir);
}

// Members differ in their top row (their fill heights): a member's grid that stops below a bin counts as missing
// there. Bin (0, 5): members 0 and 1 (ux = 1, 3: se 1); member 2's grid ends at y = 3.
TEST(FieldErrors, AMemberWhoseGridEndsBelowABinDoesNotCountThere) {
  const fs::path dir = test::fresh_dir("field_errors_heights");
  const StoredFields m[3] = {member(10, {{0, 5, 1.0}, {0, 1, 1.0}}), member(10, {{0, 5, 3.0}, {0, 1, 2.0}}),
                             member(10, {{0, 1, 6.0}}, 3.0)};
  ASSERT_LT(m[2].acc.grid.ny, m[0].acc.grid.ny);
  const StoredFields merged = merge_on_disk(dir, m);
  const BinGrid& g = merged.acc.grid;
  ASSERT_EQ(g.ny, m[0].acc.grid.ny);
  EXPECT_NEAR(at(merged.field_se->v, g, 0, 5), 1.0, 1e-12);
  EXPECT_NEAR(at(merged.field_se->v, g, 0, 1), std::sqrt(7.0 / 3.0), 1e-12);  // 1, 2, 6: sd^2 = 7, se = sqrt(7/3)
  fs::remove_all(dir);
}

// A single run has no members to compare: no /fields_se, no *_se arrays (its files keep their bytes).
TEST(FieldErrors, ASingleRunWritesNoStandardErrors) {
  const fs::path dir = test::fresh_dir("field_errors_single");
  write_analysis_outputs(dir, member(10, {{0, 2, 1.0}}));
  EXPECT_FALSE(read_fields_h5(dir / "fields.h5").field_se.has_value());
  EXPECT_EQ(read_file(dir / "fields.vti").find("_se ["), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace dem::analysis

// Owns: checks of the paper's derived quantities on synthetic fields: the equi-inertial crossing (exact on
// exponential I(y)), v_e and its scalings, mean and standard error across members. Not here: fields.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "analysis/paper_quantities.hpp"

namespace dem::analysis {
namespace {

TEST(AnalysisEqui, CrossingIsExactOnExponentialInertialNumber) {
  const double I0 = 0.8, lambda = 3.7;  // I(y) = I0 exp(-y / lambda)
  std::vector<double> y, I;
  for (int l = -3; l <= 60; ++l) { y.push_back(l); I.push_back(I0 * std::exp(-l / lambda)); }
  for (double I_star : kIStar) {
    const EquiCrossing c = find_equi_crossing(y, I, I_star, 0.0);
    EXPECT_NEAR(c.h, lambda * std::log(I0 / I_star), 1e-12) << "I* = " << I_star;
  }
  // Below the scan start (y < 0) the value I0 e^{3/lambda} is never reported; above I(0) there is no crossing.
  EXPECT_TRUE(std::isnan(find_equi_crossing(y, I, 1.5 * I0, 0.0).h));
}

TEST(AnalysisEqui, UntrustedBinsAndRisesAreSkipped) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // I falls below 0.1 between y = 1 and 2 only after a NaN gap; the first usable downward crossing is 3 -> 4.
  const std::vector<double> y = {0, 1, 2, 3, 4, 5};
  const std::vector<double> I = {0.05, 0.2, nan, 0.4, 0.04, 0.01};
  const EquiCrossing c = find_equi_crossing(y, I, 0.1, 0.0);
  EXPECT_NEAR(c.h, 3.0 + std::log(0.4 / 0.1) / std::log(0.4 / 0.04), 1e-12);
  EXPECT_EQ(c.lower, 3);
}

TEST(AnalysisEqui, EquiInertialCurveAndScalingsOnSyntheticFields) {
  const BinGrid g = BinGrid::make(1.0, 40.0, 14.0, 5.0, 40.0);
  std::vector<double> I(g.size()), v(g.size());
  const double a = 4.0, b = -0.05;  // |v| = a + b y, linear, so its linear interpolation is exact
  for (int iy = 0; iy < g.ny; ++iy)
    for (int ix = 0; ix < g.nx; ++ix) {
      const double x = g.x_centre(ix), y = g.y_centre(iy);
      const double lambda = 3.0 + 0.02 * x * x;  // h_e varies across the outlet
      I[g.index(ix, iy)] = 0.6 * std::exp(-y / lambda);
      v[g.index(ix, iy)] = a + b * y;
    }
  const std::vector<int> cols = central_columns(g);
  ASSERT_EQ(cols.size(), 15u);  // x = -7..7 for D = 14, w = 1
  const std::vector<EquiPoint> e = equi_inertial(g, I, v, 1.0);
  ASSERT_EQ(e.size(), kIStar.size() * cols.size());
  for (std::size_t s = 0; s < kIStar.size(); ++s)
    for (std::size_t c = 0; c < cols.size(); ++c) {
      const double x = g.x_centre(cols[c]), lambda = 3.0 + 0.02 * x * x;
      const double h = lambda * std::log(0.6 / kIStar[s]);
      const EquiPoint& p = e[s * cols.size() + c];
      EXPECT_NEAR(p.h_e, h, 1e-12);
      EXPECT_NEAR(p.v_e, a + b * h, 1e-12);
      EXPECT_NEAR(p.v_hat_e, (a + b * h) / std::sqrt(h), 1e-12);
      EXPECT_NEAR(p.v_bar_e, (a + b * h) / std::sqrt(14.0), 1e-12);
      EXPECT_NEAR(p.v_r, b * h, 1e-12);  // v_o = a at y = 0
      EXPECT_NEAR(p.v_hat_r, std::fabs(b * h) / std::sqrt(h), 1e-12);
      EXPECT_NEAR(p.v_bar_r, std::fabs(b * h) / std::sqrt(14.0), 1e-12);
    }
}

// At the free surface P -> 0 and I rises (and falls, with noise) again: that is not the equi-inertial curve.
TEST(AnalysisEqui, FreeSurfaceLayerIsNotTakenForTheCurve) {
  const BinGrid g = BinGrid::make(1.0, 40.0, 14.0, 5.0, 40.0);
  std::vector<double> I(g.size()), v(g.size(), 1.0);
  for (int iy = 0; iy < g.ny; ++iy)
    for (int ix = 0; ix < g.nx; ++ix) {
      const double y = g.y_centre(iy);
      double value = 0.2 * std::exp(-y / 5.0);           // below I* = 0.3 from the outlet up
      if (y >= 30.0) value = 0.05 * std::exp(y - 30.0);  // the surface layer: rising towards the top
      if (y == 36.0) value = 0.1;                        // ... with a dip: 0.3 is crossed downward at 35 -> 36
      I[g.index(ix, iy)] = value;
    }
  const std::vector<EquiPoint> e = equi_inertial(g, I, v, 1.0);
  const std::size_t nc = central_columns(g).size();
  for (std::size_t s = 0; s < kIStar.size(); ++s)
    for (std::size_t c = 0; c < nc; ++c) {
      const double h = e[s * nc + c].h_e;
      if (kIStar[s] > 0.2) EXPECT_TRUE(std::isnan(h)) << "I* = " << kIStar[s] << " h_e = " << h;
      else EXPECT_NEAR(h, 5.0 * std::log(0.2 / kIStar[s]), 1e-12) << "I* = " << kIStar[s];
    }
}

TEST(AnalysisEqui, MeanAndStandardErrorSkipNaN) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const MeanSe m = mean_se(std::vector<double>{1.0, 2.0, nan, 3.0, 6.0});
  EXPECT_EQ(m.n, 4);
  EXPECT_DOUBLE_EQ(m.mean, 3.0);
  EXPECT_NEAR(m.se, std::sqrt(14.0 / 3.0) / 2.0, 1e-14);  // sd with n - 1, over sqrt(n)
  EXPECT_TRUE(std::isnan(mean_se(std::vector<double>{2.0}).se));  // one member: no error bar
}

}  // namespace
}  // namespace dem::analysis

// Owns: analytic checks of the coarse-graining on synthetic particles and contacts fed straight into the
// accumulators: translation, linear shear (the Artoni bin-size independence), lattice compression, branch
// split conservation, merging. Not here: files (test_analysis_io.cpp), a real pile (test_analysis_column.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <random>

#include "analysis/cg_accumulators.hpp"
#include "analysis/derived_fields.hpp"

namespace dem::analysis {
namespace {

struct Lattice {
  ParticleArrays p;
  double spacing;
  std::vector<int> parity;  // (i + j) % 2 of each grain's lattice indices
};

// Square lattice of spacing a with grains at (x0 + (i + 1/2) a, y0 + (j + 1/2) a) filling [x0, x1] x [y0, y1].
Lattice make_lattice(double x0, double x1, double y0, double y1, double a, double diameter) {
  Lattice L;
  L.spacing = a;
  const int ni = static_cast<int>(std::lround((x1 - x0) / a)), nj = static_cast<int>(std::lround((y1 - y0) / a));
  int id = 0;
  for (int j = 0; j < nj; ++j)
    for (int i = 0; i < ni; ++i) {
      L.p.add(x0 + (i + 0.5) * a, y0 + (j + 0.5) * a, diameter, 1.0, id++);
      L.parity.push_back((i + j) % 2);
    }
  return L;
}

BinGrid test_grid(double w) { return BinGrid::make(w, /*W*/ 12.0, /*D*/ 4.0, /*exit_depth*/ 1.0, /*y_top*/ 8.0); }

FieldParams params_min1() {
  FieldParams f;
  f.min_samples = 1;
  return f;
}

// True when bin (ix, iy) lies at least `margin` [d] inside the rectangle.
bool inside(const BinGrid& g, int ix, int iy, double x0, double x1, double y0, double y1, double margin) {
  const double x = g.x_centre(ix), y = g.y_centre(iy), h = 0.5 * g.w;
  return x - h >= x0 + margin && x + h <= x1 - margin && y - h >= y0 + margin && y + h <= y1 - margin;
}

TEST(AnalysisFields, UniformTranslationIsExactWithNoStreamingStressAndNoShear) {
  const double ux = 0.7, uy = -1.3;  // [sqrt(g d)]
  Lattice L = make_lattice(-6.0, 6.0, 0.0, 8.0, 0.25, 0.2);
  for (std::size_t i = 0; i < L.p.size(); ++i) { L.p.vx[i] = ux; L.p.vy[i] = uy; }
  CgAccumulators acc;
  acc.reset(test_grid(1.0));
  for (int s = 0; s < 3; ++s) acc.add_sample(L.p, {}, {});
  const DerivedFields f = derive_fields(acc, params_min1());
  const double m = L.p.mass[0];
  const double scale = m * (ux * ux + uy * uy) / (L.spacing * L.spacing);  // kinetic stress scale [rho g d]
  int checked = 0;
  for (std::size_t b = 0; b < f.grid.size(); ++b) {
    if (f.n_samples[b] == 0) { EXPECT_TRUE(std::isnan(f.v[b])); continue; }  // empty: NaN, never 0
    ASSERT_EQ(f.trusted[b], 1.0);
    EXPECT_NEAR(f.vx[b], ux, 1e-12);
    EXPECT_NEAR(f.vy[b], uy, 1e-12);
    EXPECT_NEAR(f.v[b], std::hypot(ux, uy), 1e-12);
    // Cancellation in sum m u u - 2 sum m w u V + sum m w w V V: roundoff ~1e-15 of the kinetic scale.
    EXPECT_NEAR(f.ss_xx[b], 0.0, 1e-12 * scale);
    EXPECT_NEAR(f.ss_xy[b], 0.0, 1e-12 * scale);
    EXPECT_NEAR(f.ss_yy[b], 0.0, 1e-12 * scale);
    EXPECT_NEAR(f.gammadot[b], 0.0, 1e-12);
    ++checked;
  }
  EXPECT_GT(checked, 100);
}

// u = (gamma y + delta s_i, 0) with s_i = +-1 on a checkerboard (zero mean in every bin of either width) and
// flipped each sample. The bilinear mean field is exactly gamma y, so u' = delta s_i and
// sigma_s = diag(delta^2 m / a^2, 0) whatever the bin width; the own-bin-mean fluctuation would add
// gamma^2 var(y in bin) ~ w^2, which the last check shows.
struct ShearResult {
  double max_gammadot_err = 0, max_ss_err = 0, naive_xx = 0;
  int checked = 0;
};
ShearResult shear_case(double w, double gamma, double delta) {
  const double x0 = -6, x1 = 6, y0 = 0, y1 = 8;
  Lattice L = make_lattice(x0, x1, y0, y1, 0.125, 0.1);
  CgAccumulators acc;
  acc.reset(test_grid(w));
  for (int s = 0; s < 4; ++s) {
    const double sign = (s % 2) ? -1.0 : 1.0;
    for (std::size_t i = 0; i < L.p.size(); ++i) {
      L.p.vx[i] = gamma * L.p.y[i] + sign * delta * (L.parity[i] ? 1.0 : -1.0);
      L.p.vy[i] = 0.0;
    }
    acc.add_sample(L.p, {}, {});
  }
  const DerivedFields f = derive_fields(acc, params_min1());
  const double rho_m = L.p.mass[0] / (L.spacing * L.spacing);  // mass per area [rho]
  ShearResult r;
  for (int iy = 0; iy < f.grid.ny; ++iy)
    for (int ix = 0; ix < f.grid.nx; ++ix) {
      if (!inside(f.grid, ix, iy, x0, x1, y0, y1, 2.0 * w)) continue;  // stencils see only full bins
      const std::size_t b = f.grid.index(ix, iy);
      EXPECT_NEAR(f.vx[b], gamma * f.grid.y_centre(iy), 1e-12);
      r.max_gammadot_err = std::max(r.max_gammadot_err, std::fabs(f.gammadot[b] - gamma));
      r.max_ss_err = std::max({r.max_ss_err, std::fabs(f.ss_xx[b] - delta * delta * rho_m), std::fabs(f.ss_xy[b]),
                               std::fabs(f.ss_yy[b])});
      using S = CgAccumulators;
      const double at = f.grid.accessible_area(ix, iy) * acc.samples;
      r.naive_xx = (acc.sum(S::kMuxux, b) - acc.sum(S::kMux, b) * acc.sum(S::kMux, b) / acc.sum(S::kMass, b)) / at;
      ++r.checked;
    }
  return r;
}

TEST(AnalysisFields, LinearShearGivesExactShearRateAndBinSizeIndependentStreamingStress) {
  const double gamma = 0.8;  // [sqrt(g/d)]
  for (double delta : {0.0, 0.05}) {
    const ShearResult coarse = shear_case(1.0, gamma, delta), fine = shear_case(0.5, gamma, delta);
    ASSERT_GT(coarse.checked, 10);
    ASSERT_GT(fine.checked, 40);
    EXPECT_LT(coarse.max_gammadot_err, 1e-12);
    EXPECT_LT(fine.max_gammadot_err, 1e-12);
    EXPECT_LT(coarse.max_ss_err, 1e-10) << "delta = " << delta;  // 1e-10 of a kinetic scale ~ rho_m gamma^2 y^2
    EXPECT_LT(fine.max_ss_err, 1e-10) << "delta = " << delta;
    // The own-bin fluctuation depends on w (gamma^2 w^2 / 12 rho_m for a filled bin): the test can tell.
    EXPECT_GT(std::fabs(coarse.naive_xx - fine.naive_xx), 1e-3);
  }
}

// Square lattice of spacing a, every nearest-neighbour pair pushing apart with force F: the virial gives
// sigma_c = (F / a) 1 (one horizontal and one vertical contact per cell of area a^2).
TEST(AnalysisFields, CollisionalStressOfACompressedLatticeIsAnalytic) {
  const double a = 0.5, F = 3.0;  // spacing [d], contact force [rho g d^2]
  const double x0 = -6, x1 = 6, y0 = 0, y1 = 8;
  Lattice L = make_lattice(x0, x1, y0, y1, a, a);
  const int ni = static_cast<int>(std::lround((x1 - x0) / a)), nj = static_cast<int>(std::lround((y1 - y0) / a));
  std::vector<PairContact> pairs;
  for (int j = 0; j < nj; ++j)
    for (int i = 0; i < ni; ++i) {
      const uint32_t k = j * ni + i;
      if (i + 1 < ni) pairs.push_back({k + 1, k, F, 0.0});           // force on the right grain from the left
      if (j + 1 < nj) pairs.push_back({k + static_cast<uint32_t>(ni), k, 0.0, F});  // on the upper grain
    }
  for (double w : {1.0, 0.5}) {
    CgAccumulators acc;
    acc.reset(test_grid(w));
    acc.add_sample(L.p, pairs, {});
    const DerivedFields f = derive_fields(acc, params_min1());
    int checked = 0;
    for (int iy = 0; iy < f.grid.ny; ++iy)
      for (int ix = 0; ix < f.grid.nx; ++ix) {
        if (!inside(f.grid, ix, iy, x0, x1, y0, y1, w)) continue;
        const std::size_t b = f.grid.index(ix, iy);
        EXPECT_NEAR(f.sc_xx[b], F / a, 1e-12 * F / a);
        EXPECT_NEAR(f.sc_yy[b], F / a, 1e-12 * F / a);
        EXPECT_NEAR(f.sc_xy[b], 0.0, 1e-12 * F / a);
        EXPECT_NEAR(f.P[b], F / a, 1e-12 * F / a);  // at rest: no streaming part
        EXPECT_NEAR(f.mu[b], 0.0, 1e-12);
        ++checked;
      }
    EXPECT_GT(checked, 20) << "w = " << w;
  }
}

TEST(AnalysisFields, BranchSplitConservesEveryContactsTotal) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> ux(-5.0, 5.0), uy(-0.5, 7.0), ul(-3.0, 3.0), uf(-2.0, 2.0);
  for (double w : {1.0, 0.5, 0.3}) {
    CgAccumulators acc;
    acc.reset(test_grid(w));
    double total[4] = {0, 0, 0, 0};
    for (int k = 0; k < 2000; ++k) {
      double ax = ux(rng), ay = uy(rng), bx = ax + ul(rng), by = ay + ul(rng);
      if (k % 10 == 0) by = ay;                     // horizontal
      if (k % 10 == 1) { bx = ax; ay = 0.5 * w; }   // vertical, starting on a bin edge
      if (bx < -5.9 || bx > 5.9 || by < -0.9 || by > 7.9) continue;  // keep segments inside the grid
      const double fx = uf(rng), fy = uf(rng);
      acc.add_branch(ax, ay, bx, by, fx, fy);
      total[0] += fx * (bx - ax); total[1] += fx * (by - ay); total[2] += fy * (bx - ax); total[3] += fy * (by - ay);
    }
    using S = CgAccumulators;
    const int comp[4] = {S::kCxx, S::kCxy, S::kCyx, S::kCyy};
    for (int c = 0; c < 4; ++c) {
      double sum = 0.0;
      for (double v : acc.scalar_array(comp[c])) sum += v;
      EXPECT_NEAR(sum, total[c], 1e-10 * (1.0 + std::fabs(total[c]))) << "w = " << w << " component " << c;
    }
  }
  // One segment across three bins: fractions by length.
  CgAccumulators acc;
  acc.reset(test_grid(1.0));
  acc.add_branch(0.0, 2.0, 2.0, 2.0, 1.0, 0.0);  // x from 0 to 2: bins 0 (1/4), 1 (1/2), 2 (1/4)
  const BinGrid& g = acc.grid;
  const int iy = g.row_of(2.0);
  EXPECT_NEAR(acc.sum(CgAccumulators::kCxx, g.index(g.column_of(0.0), iy)), 0.5, 1e-14);
  EXPECT_NEAR(acc.sum(CgAccumulators::kCxx, g.index(g.column_of(1.0), iy)), 1.0, 1e-14);
  EXPECT_NEAR(acc.sum(CgAccumulators::kCxx, g.index(g.column_of(2.0), iy)), 0.5, 1e-14);
}

// Random moving grains and random contacts: samples 0-4 into one set (on a shorter grid: a member whose
// pile top was lower), 5-9 into another, all ten into a third. The merge equals the whole.
TEST(AnalysisFields, MergingTwoHalvesEqualsTheWhole) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> ux(-5.5, 5.5), uv(-2.0, 2.0), uf(0.0, 3.0);
  const BinGrid tall = test_grid(1.0);
  const BinGrid low = BinGrid::make(1.0, 12.0, 4.0, 1.0, 5.0);
  CgAccumulators whole, first, second;
  whole.reset(tall);
  first.reset(low);
  second.reset(tall);
  for (int s = 0; s < 10; ++s) {
    std::uniform_real_distribution<double> uy(-0.9, s < 5 ? 5.4 : 8.4);
    ParticleArrays p;
    for (int i = 0; i < 400; ++i) {
      p.add(ux(rng), uy(rng), 0.3, 1.0, i);
      p.vx[i] = uv(rng);
      p.vy[i] = uv(rng);
    }
    std::vector<PairContact> pairs;
    for (uint32_t i = 0; i + 1 < 400; i += 2)
      if (std::hypot(p.x[i] - p.x[i + 1], p.y[i] - p.y[i + 1]) < 2.0) pairs.push_back({i, i + 1, uf(rng), uf(rng)});
    std::vector<WallContact> walls = {{3, 0.0, uf(rng), p.x[3], 0.0}};
    whole.add_sample(p, pairs, walls);
    (s < 5 ? first : second).add_sample(p, pairs, walls);
  }
  CgAccumulators merged = first;
  merged.merge(second);
  ASSERT_EQ(merged.grid.ny, whole.grid.ny);
  EXPECT_EQ(merged.samples, whole.samples);
  for (int k = 0; k < CgAccumulators::kNumScalar; ++k)
    for (std::size_t b = 0; b < whole.grid.size(); ++b)
      EXPECT_NEAR(merged.sum(k, b), whole.sum(k, b), 1e-12 * (1.0 + std::fabs(whole.sum(k, b))));  // summation order
  const std::vector<double> mq = merged.quad_array(), wq = whole.quad_array();
  for (std::size_t b = 0; b < wq.size(); ++b) EXPECT_NEAR(mq[b], wq[b], 1e-12 * (1.0 + std::fabs(wq[b])));
  FieldParams fp;
  fp.min_samples = 3;
  const DerivedFields fm = derive_fields(merged, fp), fw = derive_fields(whole, fp);
  int finite = 0;
  for (std::size_t b = 0; b < fw.grid.size(); ++b) {
    ASSERT_EQ(std::isnan(fw.P[b]), std::isnan(fm.P[b]));
    if (std::isnan(fw.P[b])) continue;
    EXPECT_NEAR(fm.P[b], fw.P[b], 1e-10 * (1.0 + std::fabs(fw.P[b])));
    EXPECT_NEAR(fm.v[b], fw.v[b], 1e-12 * (1.0 + fw.v[b]));
    ++finite;
  }
  EXPECT_GT(finite, 50);
}

}  // namespace
}  // namespace dem::analysis

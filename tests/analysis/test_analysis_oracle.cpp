// Owns: the accumulation checked against a plain recomputation (an oracle written here, bin by bin, from the
// definitions in docs/MODEL.md) on real samples of a small flowing silo, and the branch split checked bit for bit
// against the edge-by-edge walk. Not here: analytic cases (test_analysis_fields.cpp), files (test_analysis_io.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "analysis/cg_accumulators.hpp"
#include "run/run_driver.hpp"
#include "sim/simulation.hpp"
#include "support/test_support.hpp"

namespace dem::analysis {
namespace {

struct Sample {
  ParticleArrays p;
  std::vector<PairContact> pairs;
  std::vector<WallContact> walls;
};

struct RealSamples {
  std::vector<Sample> samples;
  double pile_top = 0.0;
  SimConfig cfg;
};

// configs/silo_tiny.toml (400 grains) filled, opened and flowing for 3000 steps, then four samples 250 steps
// apart: grains and contacts in the exit channel, at the walls and crossing bin edges every way.
const RealSamples& real_samples() {
  static RealSamples* rs = nullptr;
  if (!rs) {
    rs = new RealSamples;
    rs->cfg = load_config(test::source_path("configs/silo_tiny.toml"));
    rs->cfg.run_kernel = "scalar";
    Simulation sim(rs->cfg);
    settle_fill(sim, /*quiet=*/true);
    sim.open_orifice();
    for (int s = 0; s < 3000; ++s) sim.step();
    rs->pile_top = sim.pile_top();
    sim.set_sampler(250, [&](const SampleView& v) { rs->samples.push_back({v.particles, v.pair_contacts, v.wall_contacts}); });
    for (int s = 0; s < 1000; ++s) sim.step();
  }
  return *rs;
}

// The oracle: every sum of every bin, straight from the definitions, with a scale per sum (the sum of the
// magnitudes of what went into it) for the tolerance.
struct Oracle {
  BinGrid g;
  std::vector<double> sum, scale;   // (grid.size(), kNumScalar) and (grid.size(), kQuadPerBin) blocks
  std::vector<double> quad, qscale;
  explicit Oracle(const BinGrid& grid)
      : g(grid), sum(grid.size() * CgAccumulators::kNumScalar, 0.0), scale(sum.size(), 0.0),
        quad(grid.size() * kQuadPerBin, 0.0), qscale(quad.size(), 0.0) {}
  void add(std::size_t b, int k, double v, double s) {
    sum[b * CgAccumulators::kNumScalar + k] += v;
    scale[b * CgAccumulators::kNumScalar + k] += s;
  }

  // Heaviside: the grain counts in the bin whose centre (k w, l w) is nearest, |x - k w| <= w/2.
  void grain(double x, double y, double ux, double uy, double r, double m) {
    const int k = static_cast<int>(std::floor(x / g.w + 0.5)), l = static_cast<int>(std::floor(y / g.w + 0.5));
    const int ix = k - g.k_min, iy = l - g.l_min;
    if (ix < 0 || ix >= g.nx || iy < 0 || iy >= g.ny) return;
    const std::size_t b = g.index(ix, iy);
    using S = CgAccumulators;
    const double a = std::numbers::pi * r * r;
    add(b, S::kCount, 1.0, 1.0);
    add(b, S::kArea, a, a);
    add(b, S::kUx, ux, std::fabs(ux));
    add(b, S::kUy, uy, std::fabs(uy));
    add(b, S::kMass, m, m);
    add(b, S::kMux, m * ux, m * std::fabs(ux));
    add(b, S::kMuy, m * uy, m * std::fabs(uy));
    add(b, S::kMuxux, m * ux * ux, m * ux * ux);
    add(b, S::kMuxuy, m * ux * uy, m * std::fabs(ux * uy));
    add(b, S::kMuyuy, m * uy * uy, m * uy * uy);
    // Bilinear weights to the four bin centres around the grain: columns k0, k0 + 1 with k0 w <= x, rows
    // l0, l0 + 1; node a = (a & 1 ? right : left) + (a >> 1 ? upper : lower). The quadrant of the bin is
    // qx = 1 when the grain is right of (or on) its bin's centre, i.e. when k0 is the bin's own column.
    const int k0 = static_cast<int>(std::floor(x / g.w)), l0 = static_cast<int>(std::floor(y / g.w));
    const double sx = x / g.w - k0, sy = y / g.w - l0;
    const int q = (k0 == k ? 1 : 0) + 2 * (l0 == l ? 1 : 0);
    double wa[4];
    for (int n = 0; n < 4; ++n) wa[n] = ((n & 1) ? sx : 1.0 - sx) * ((n >> 1) ? sy : 1.0 - sy);
    double* qs = quad.data() + b * kQuadPerBin + q * kQuadPerQuadrant;
    double* sc = qscale.data() + b * kQuadPerBin + q * kQuadPerQuadrant;
    int k2 = 0;
    for (int n1 = 0; n1 < 4; ++n1)
      for (int n2 = n1; n2 < 4; ++n2, ++k2) {
        qs[k2] += m * wa[n1] * wa[n2];
        sc[k2] += m;
      }
    for (int n = 0; n < 4; ++n) {
      qs[kQuadPairs + 2 * n] += m * wa[n] * ux;
      qs[kQuadPairs + 2 * n + 1] += m * wa[n] * uy;
      sc[kQuadPairs + 2 * n] += m * std::fabs(ux);
      sc[kQuadPairs + 2 * n + 1] += m * std::fabs(uy);
    }
  }

  // f (x) (b - a) times the length fraction of the segment a -> b inside each bin's square, that fraction
  // by clipping the segment's parameter t in [0, 1] to the square (every bin of the grid near the segment).
  void branch(double ax, double ay, double bx, double by, double fx, double fy) {
    const double dx = bx - ax, dy = by - ay;
    const double c[4] = {fx * dx, fx * dy, fy * dx, fy * dy};
    // Rounding in the split grows with the coordinates (t comes from differences of positions), not with b.
    const double s = (std::fabs(fx) + std::fabs(fy)) * (std::max({std::fabs(ax), std::fabs(ay), std::fabs(bx),
                                                                  std::fabs(by)}) + g.w);
    for (int iy = 0; iy < g.ny; ++iy) {
      const double y0 = g.y_centre(iy) - 0.5 * g.w, y1 = g.y_centre(iy) + 0.5 * g.w;
      if (std::max(ay, by) < y0 || std::min(ay, by) > y1) continue;
      for (int ix = 0; ix < g.nx; ++ix) {
        const double x0 = g.x_centre(ix) - 0.5 * g.w, x1 = g.x_centre(ix) + 0.5 * g.w;
        double lo = 0.0, hi = 1.0;
        auto clip = [&](double a, double d, double e0, double e1) {
          if (d == 0.0) {
            if (a < e0 || a >= e1) hi = -1.0;  // parallel and outside (edges belong to the upper bin)
            return;
          }
          const double t0 = (e0 - a) / d, t1 = (e1 - a) / d;
          lo = std::max(lo, std::min(t0, t1));
          hi = std::min(hi, std::max(t0, t1));
        };
        clip(ax, dx, x0, x1);
        clip(ay, dy, y0, y1);
        if (hi <= lo) continue;
        const std::size_t b = g.index(ix, iy);
        for (int k = 0; k < 4; ++k) add(b, CgAccumulators::kCxx + k, (hi - lo) * c[k], s);
      }
    }
  }

  void sample(const Sample& sm) {
    const ParticleArrays& p = sm.p;
    for (std::size_t i = 0; i < p.size(); ++i) grain(p.x[i], p.y[i], p.vx[i], p.vy[i], p.radius[i], p.mass[i]);
    for (const PairContact& c : sm.pairs) branch(p.x[c.j], p.y[c.j], p.x[c.i], p.y[c.i], c.fx, c.fy);
    for (const WallContact& c : sm.walls) branch(c.cx, c.cy, p.x[c.i], p.y[c.i], c.fx, c.fy);
  }
};

constexpr double kTol = 1e-12;  // |accumulated - oracle| <= kTol * (sum of the magnitudes added to that sum)

// The largest |acc - oracle| / (oracle's scale) over every sum of every bin (0 when all agree exactly).
double worst_error(const CgAccumulators& acc, const Oracle& o) {
  double worst = 0.0;
  for (std::size_t b = 0; b < acc.grid.size(); ++b) {
    for (int k = 0; k < CgAccumulators::kNumScalar; ++k) {
      const std::size_t j = b * CgAccumulators::kNumScalar + k;
      const double d = std::fabs(acc.sum(k, b) - o.sum[j]);
      if (d > 0.0) worst = std::max(worst, o.scale[j] > 0.0 ? d / o.scale[j] : INFINITY);
    }
    for (int k = 0; k < kQuadPerBin; ++k) {
      const std::size_t j = b * kQuadPerBin + k;
      const double d = std::fabs(acc.quad_of(b)[k] - o.quad[j]);
      if (d > 0.0) worst = std::max(worst, o.qscale[j] > 0.0 ? d / o.qscale[j] : INFINITY);
    }
  }
  return worst;
}

BinGrid grid_for(const RealSamples& rs, double w, double y_top) {
  return BinGrid::make(w, rs.cfg.silo_width, rs.cfg.silo_orifice_width, rs.cfg.silo_exit_depth, y_top);
}

// Four real samples into the accumulators and into the oracle, for bins narrower than a grain (the split's
// walk), of a grain's size (its three-piece path) and wider; the grid's top cuts the pile, so grains and
// branches above it (and pieces of branches across it) must be left out.
TEST(AnalysisOracle, RealSamplesMatchAPlainRecomputationOfEverySum) {
  const RealSamples& rs = real_samples();
  ASSERT_EQ(rs.samples.size(), 4u);
  std::size_t pairs = 0, walls = 0;
  for (const Sample& s : rs.samples) pairs += s.pairs.size(), walls += s.walls.size();
  EXPECT_GT(pairs, 4 * 300u);
  EXPECT_GT(walls, 4 * 20u);
  for (double w : {0.4, 1.0, 1.7}) {
    CgAccumulators acc;
    acc.reset(grid_for(rs, w, 0.6 * rs.pile_top));
    Oracle o(acc.grid);
    for (const Sample& s : rs.samples) {
      acc.add_sample(s.p, s.pairs, s.walls);
      o.sample(s);
    }
    EXPECT_EQ(acc.samples, 4);
    const double worst = worst_error(acc, o);
    EXPECT_LE(worst, kTol) << "w = " << w;
    char text[32];
    std::snprintf(text, sizeof text, "%.3g", worst);
    RecordProperty("worst_relative_error_w" + std::to_string(static_cast<int>(10 * w)), text);
    // Something was checked: grains and contact stress in a hundred bins or more.
    std::size_t filled = 0, stressed = 0;
    for (std::size_t b = 0; b < acc.grid.size(); ++b) {
      filled += acc.sum(CgAccumulators::kCount, b) > 0.0;
      stressed += acc.sum(CgAccumulators::kCyy, b) != 0.0;
    }
    EXPECT_GT(filled, 100u) << "w = " << w;
    EXPECT_GT(stressed, 100u) << "w = " << w;
  }
}

// The comparison is sharp enough to see one contact dropped, one branch's piece in the next bin, or one grain
// in the next bin (each run through the same accumulators, so the oracle's own rounding is not what differs).
TEST(AnalysisOracle, TheComparisonFailsOnADroppedContactOrAWrongBin) {
  const RealSamples& rs = real_samples();
  const Sample& s = rs.samples.back();
  const BinGrid g = grid_for(rs, 1.0, rs.pile_top);
  Oracle o(g);
  o.sample(s);
  auto error_of = [&](const Sample& t) {
    CgAccumulators acc;
    acc.reset(g);
    acc.add_sample(t.p, t.pairs, t.walls);
    return worst_error(acc, o);
  };
  EXPECT_LE(error_of(s), kTol);
  for (std::size_t k : {std::size_t{0}, s.pairs.size() / 2, s.pairs.size() - 1}) {
    Sample dropped = s;
    dropped.pairs.erase(dropped.pairs.begin() + static_cast<std::ptrdiff_t>(k));
    EXPECT_GT(error_of(dropped), 1e3 * kTol) << "pair " << k << " dropped";
  }
  Sample no_wall = s;
  no_wall.walls.pop_back();
  EXPECT_GT(error_of(no_wall), 1e3 * kTol) << "wall contact dropped";
  // A branch moved by one bin width (the same f and b, the wrong bins), and a grain moved by one bin width.
  Sample shifted = s;
  const auto& c = shifted.pairs[shifted.pairs.size() / 3];
  ParticleArrays& p = shifted.p;
  CgAccumulators acc;
  acc.reset(g);
  acc.add_sample(p, {}, {});
  for (std::size_t k = 0; k < shifted.pairs.size(); ++k) {
    const auto& d = shifted.pairs[k];
    const double off = &d == &c ? g.w : 0.0;
    acc.add_branch(p.x[d.j] + off, p.y[d.j], p.x[d.i] + off, p.y[d.i], d.fx, d.fy);
  }
  for (const WallContact& wc : shifted.walls) acc.add_branch(wc.cx, wc.cy, p.x[wc.i], p.y[wc.i], wc.fx, wc.fy);
  EXPECT_GT(worst_error(acc, o), 1e3 * kTol) << "one branch one bin to the right";
  Sample moved = s;
  std::size_t i = 0;
  while (moved.p.y[i] < 2.0 || moved.p.y[i] > 0.8 * rs.pile_top) ++i;  // a grain inside the grid
  moved.p.x[i] += moved.p.x[i] > 0.0 ? -g.w : g.w;
  EXPECT_GT(error_of(moved), 1e3 * kTol) << "grain " << i << " one bin over";
}

// add_branch's three-piece path gives the edge-by-edge walk's sums to the last bit, contact by contact and in
// total, on every real branch and on branches built to hit its edge cases (an end on an edge or a corner, axis
// parallel, zero length, leaving the grid).
TEST(AnalysisOracle, ThreePieceSplitIsTheWalkBitForBit) {
  const RealSamples& rs = real_samples();
  for (double w : {1.0, 1.7, 0.4}) {
    const BinGrid g = grid_for(rs, w, 0.6 * rs.pile_top);
    CgAccumulators split, walk;
    split.reset(g);
    walk.reset(g);
    std::size_t n = 0;
    auto both = [&](double ax, double ay, double bx, double by, double fx, double fy) {
      split.add_branch(ax, ay, bx, by, fx, fy);
      walk.add_branch_walk(ax, ay, bx, by, fx, fy);
      ++n;
    };
    for (const Sample& s : rs.samples) {
      for (const PairContact& c : s.pairs) both(s.p.x[c.j], s.p.y[c.j], s.p.x[c.i], s.p.y[c.i], c.fx, c.fy);
      for (const WallContact& c : s.walls) both(c.cx, c.cy, s.p.x[c.i], s.p.y[c.i], c.fx, c.fy);
    }
    const double h = 0.5 * w;
    const double edge_cases[][4] = {{h, 1.0, h + 0.3, 1.2},  {h, 1.0, h - 0.3, 1.2},  {0.1, h, 0.2, h - 0.4},
                                    {h, h, h + 0.5, h + 0.5}, {h, h, h - 0.5, h - 0.5}, {h - 0.2, h - 0.2, h + 0.2, h + 0.2},
                                    {0.3, 2.0, 0.3, 2.0},     {0.3, 2.0, 0.3, 2.9},     {-0.2, 3.0, 0.7, 3.0},
                                    {-9.9, 1.0, -10.6, 1.3},  {1.0, -2.1, 1.2, -1.8},   {2.0, 0.6 * rs.pile_top - 0.1, 2.3, 0.6 * rs.pile_top + 0.6}};
    for (const auto& e : edge_cases) both(e[0], e[1], e[2], e[3], 0.7, -1.3);
    EXPECT_GT(n, 1000u);
    for (int k = CgAccumulators::kCxx; k < CgAccumulators::kNumScalar; ++k)
      for (std::size_t b = 0; b < g.size(); ++b)
        ASSERT_EQ(split.sum(k, b), walk.sum(k, b)) << "w = " << w << " sum " << k << " bin " << b;
  }
}

// add_sample by every form this CPU runs (its grain pass with prefetches; its contact pass four contacts at a time
// in the avx2 form) gives the sums of the plain per-grain add_grain and per-contact walk, in the same order, to the
// last bit; and the form add_sample picks is the first of the table that runs here.
TEST(AnalysisOracle, EveryFormIsThePlainGrainLoopAndTheWalkBitForBit) {
  const RealSamples& rs = real_samples();
  int forms_run = 0;
  for (const CgAccumulators::Form& form : CgAccumulators::forms()) {
    if (!form.runs_here()) continue;
    ++forms_run;
    for (double w : {1.0, 0.4}) {
      CgAccumulators fast, plain;
      fast.reset(grid_for(rs, w, 0.6 * rs.pile_top));
      plain.reset(fast.grid);
      for (const Sample& s : rs.samples) {
        fast.add_sample(s.p, s.pairs, s.walls, form);
        for (std::size_t i = 0; i < s.p.size(); ++i)
          plain.add_grain(s.p.x[i], s.p.y[i], s.p.vx[i], s.p.vy[i], s.p.radius[i], s.p.mass[i]);
        for (const PairContact& c : s.pairs)
          plain.add_branch_walk(s.p.x[c.j], s.p.y[c.j], s.p.x[c.i], s.p.y[c.i], c.fx, c.fy);
        for (const WallContact& c : s.walls) plain.add_branch_walk(c.cx, c.cy, s.p.x[c.i], s.p.y[c.i], c.fx, c.fy);
      }
      for (int k = 0; k < CgAccumulators::kNumScalar; ++k)
        for (std::size_t b = 0; b < fast.grid.size(); ++b)
          ASSERT_EQ(fast.sum(k, b), plain.sum(k, b)) << form.name << ", w = " << w << " sum " << k << " bin " << b;
      EXPECT_EQ(fast.quad_array(), plain.quad_array()) << form.name << ", w = " << w;
    }
  }
  EXPECT_GE(forms_run, 1);
  if ((cpu_isa() & isa::kAvx2Fma) != 0) EXPECT_EQ(forms_run, static_cast<int>(CgAccumulators::forms().size()));
  EXPECT_EQ(CgAccumulators::forms().back().required_isa, 0u) << "the last form must run anywhere";
  const auto first_here = std::find_if(CgAccumulators::forms().begin(), CgAccumulators::forms().end(),
                                       [](const CgAccumulators::Form& f) { return f.runs_here(); });
  EXPECT_EQ(&CgAccumulators::best_form(), &*first_here);
  if ((cpu_isa() & isa::kAvx2Fma) != 0) EXPECT_EQ(CgAccumulators::best_form().name, "avx2");
}

// Merging accumulators of different heights (the sink bin past the last row must not leak into the taller
// one's rows) and the checkpoint blob give the same sums as accumulating everything in one.
TEST(AnalysisOracle, MergeAndBlobKeepEverySumOfRealSamples) {
  const RealSamples& rs = real_samples();
  CgAccumulators low, tall;
  low.reset(grid_for(rs, 1.0, 0.5 * rs.pile_top));
  tall.reset(grid_for(rs, 1.0, rs.pile_top));
  for (std::size_t k = 0; k < rs.samples.size(); ++k) {
    const Sample& s = rs.samples[k];
    (k % 2 ? tall : low).add_sample(s.p, s.pairs, s.walls);
  }
  // The oracle of tall's samples on the tall grid plus low's on the low grid (cut at its top row).
  Oracle o(tall.grid);
  for (std::size_t k = 0; k < rs.samples.size(); ++k)
    if (k % 2) o.sample(rs.samples[k]);
  Oracle lo(low.grid);
  for (std::size_t k = 0; k < rs.samples.size(); ++k)
    if (!(k % 2)) lo.sample(rs.samples[k]);
  for (std::size_t j = 0; j < lo.sum.size(); ++j) o.sum[j] += lo.sum[j], o.scale[j] += lo.scale[j];
  for (std::size_t j = 0; j < lo.quad.size(); ++j) o.quad[j] += lo.quad[j], o.qscale[j] += lo.qscale[j];
  CgAccumulators merged = low;
  merged.merge(tall);
  EXPECT_EQ(merged.grid.ny, tall.grid.ny);
  EXPECT_EQ(merged.samples, 4);
  EXPECT_LE(worst_error(merged, o), kTol);
  CgAccumulators back;
  load_state_bytes(back, state_bytes(merged), "mem", "accumulators");
  EXPECT_EQ(state_bytes(back), state_bytes(merged));
  EXPECT_EQ(worst_error(back, o), worst_error(merged, o));
}

}  // namespace
}  // namespace dem::analysis

// Owns: the momentum-balance check of the analysis on a real settled pile: in every row of bins inside the
// pile, the coarse-grained vertical stress carries the weight of the grains above (walls included).
// Not here: synthetic checks (test_analysis_fields.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "analysis/cg_accumulators.hpp"
#include "analysis/derived_fields.hpp"
#include "run/run_driver.hpp"
#include "sim/simulation.hpp"
#include "support/test_support.hpp"

namespace dem::analysis {
namespace {

// For a pile at rest, the vertical force transmitted across the line y (the contacts that cross it) equals
// the weight of the grains above minus the vertical wall forces on them. The Heaviside split makes
// sum over a row of sigma_yy * A_b the integral over the row band of that force, so it is compared with the
// band average of weight-above minus wall-support-above, sample by sample.
TEST(AnalysisColumn, SettledColumnCarriesTheWeightAbove) {
  SimConfig cfg = load_config(test::source_path("configs/silo_tiny.toml"));
  cfg.run_kernel = "scalar";
  // The plain fill: the dense fill's low restitution and velocity damping last until the orifice opens, and
  // this pile is sampled with the orifice closed, where the balance needs the run's own contact law.
  cfg.fill_protocol = "drop";
  Simulation sim(cfg);
  settle_fill(sim, /*quiet=*/true);  // orifice closed: a column resting on the base
  const double w = cfg.analysis_bin_width;
  const double top = sim.pile_top();
  CgAccumulators acc;
  acc.reset(BinGrid::make(w, cfg.silo_width, cfg.silo_orifice_width, cfg.silo_exit_depth, top));
  std::vector<double> expected(acc.grid.ny, 0.0);  // band-averaged force across each row, summed over samples
  // The settled pile still rings in its elastic modes (period ~ 4 H / sqrt(k_n/m) ~ 0.1 time units): average
  // over ~20 periods, sampling every 200 steps, or the mean acceleration of the ringing biases the balance.
  sim.set_sampler(200, [&](const SampleView& v) {
    acc.add_sample(v.particles, v.pair_contacts, v.wall_contacts);
    const auto& p = v.particles;
    for (int iy = 0; iy < acc.grid.ny; ++iy) {
      const double lo = acc.grid.y_centre(iy) - 0.5 * w;
      auto above = [&](double y) { return std::clamp((y - lo) / w, 0.0, 1.0); };  // band fraction below y
      double f = 0.0;
      for (std::size_t i = 0; i < p.size(); ++i) f += p.mass[i] * cfg.time_gravity * above(p.y[i]);
      for (const WallContact& c : v.wall_contacts) f -= c.fy * above(p.y[c.i]);
      expected[iy] += f;
    }
  });
  for (int k = 0; k < 20000; ++k) sim.step();
  ASSERT_EQ(acc.samples, 100);
  FieldParams fp;
  fp.min_samples = 1;
  const DerivedFields f = derive_fields(acc, fp);
  int rows = 0;
  for (int iy = acc.grid.row_of_base() + 2; iy < acc.grid.ny; ++iy) {
    const double y = acc.grid.y_centre(iy);
    if (y > top - 3.0) break;  // the loose top layers carry almost nothing: relative errors are meaningless
    // The raw collisional sums: in a frozen pile some bins hold branch segments but never a centre (they
    // are untrusted, NaN in the fields), yet their share of the force is real. Streaming from trusted bins.
    double carried = 0.0;
    for (int ix = 0; ix < acc.grid.nx; ++ix) {
      const std::size_t b = acc.grid.index(ix, iy);
      carried += acc.sum(CgAccumulators::kCyy, b) / (static_cast<double>(acc.samples) * w);
      if (f.trusted[b] > 0.0) carried += f.ss_yy[b] * acc.grid.accessible_area(ix, iy) / w;
    }
    const double want = expected[iy] / static_cast<double>(acc.samples);
    // Residual accelerations of a pile with mean kinetic energy < fill.ke_threshold: ~0.3 % seen, 1 % allowed.
    EXPECT_NEAR(carried / want, 1.0, 0.01) << "row y = " << y;
    ++rows;
  }
  EXPECT_GE(rows, 5);
}

}  // namespace
}  // namespace dem::analysis

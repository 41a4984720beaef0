// Owns: the hopper's bitwise resume (stops in every phase, all outputs identical; walls.vtp and fields.h5's mask).
// Not here: the flat silo's resume (test_checkpoint.cpp), the hopper's geometry (tests/engine/test_hopper.cpp).
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>

#include "analysis/derived_fields.hpp"
#include "analysis/fields_h5.hpp"
#include "cli/default_observers.hpp"
#include "run/checkpoint.hpp"
#include "run/run_driver.hpp"
#include "run/snapshot.hpp"
#include "support/run_outputs.hpp"
#include "support/small_silo.hpp"
#include "support/test_support.hpp"
#include "support/vtp_reader.hpp"

namespace dem {
namespace {

namespace fs = std::filesystem;

// The tests' small silo (tests/support/small_silo.hpp) with 40-degree hopper walls from (+-3, 0) to (+-7, 3.36):
// ~200 grains that fill the hopper, drain a dozen while recording, in well under a second per run; frames too.
SimConfig small_hopper() {
  SimConfig cfg = test::small_silo();
  cfg.silo_hopper_angle = 40.0;
  cfg.output_snapshot_every = 4000;
  cfg.validate();
  return cfg;
}

using test::run_quiet;

TEST(HopperResume, ChainOfResumesEqualsUninterruptedRun) {
  const SimConfig cfg = small_hopper();
  const fs::path base = test::fresh_dir("hopper_resume");
  const nlohmann::json full = run_quiet(cfg, base / "full");
  ASSERT_GT(full["exits_recorded"].get<int64_t>(), 0) << "the hopper must drain while recording";
  // walls.vtp holds the hopper walls (part 2) down to the orifice edges
  const test::VtpFile walls = test::parse_vtp(read_file(base / "full" / kWallsFileName));
  EXPECT_EQ(walls.values<uint8_t>("part", "UInt8"), (std::vector<uint8_t>{0, 2, 2, 0}));
  const std::vector<double> xyz = walls.values<double>("Points", "Float64");
  EXPECT_NEAR(xyz[4], 4.0 * std::tan(40.0 * std::numbers::pi / 180.0), 1e-12);
  // fields.h5 keeps the hopper, and every bin centred under a wall is untrusted (NaN). Grain centres seldom reach
  // such a bin (only the sliver of it above the wall); here one is given samples, so the mask alone must blank it.
  analysis::StoredFields st = analysis::read_fields_h5(base / "full" / "fields.h5");
  EXPECT_EQ(st.acc.grid.hopper_angle, 40.0);
  std::vector<double> counts = st.acc.scalar_array(analysis::CgAccumulators::kCount);
  int masked = 0;
  for (int iy = 0; iy < st.acc.grid.ny; ++iy)
    for (int ix = 0; ix < st.acc.grid.nx; ++ix)
      if (st.acc.grid.below_walls(ix, iy)) counts[st.acc.grid.index(ix, iy)] = 1000.0, ++masked;
  st.acc.set_scalar_array(analysis::CgAccumulators::kCount, counts);
  EXPECT_GT(masked, 10);
  const analysis::DerivedFields df = analysis::derive_fields(st.acc, st.params);
  for (int iy = 0; iy < df.grid.ny; ++iy)
    for (int ix = 0; ix < df.grid.nx; ++ix) {
      if (!df.grid.below_walls(ix, iy)) continue;
      EXPECT_EQ(df.trusted[df.grid.index(ix, iy)], 0.0) << ix << ", " << iy;
      EXPECT_TRUE(std::isnan(df.v[df.grid.index(ix, iy)]));
    }
  const int64_t fill = full["fill_steps"].get<int64_t>();
  const int64_t stops[] = {fill / 2, fill + cfg.run_transient_steps / 2,
                           fill + cfg.run_transient_steps + cfg.run_steps / 2};
  const fs::path dir = base / "resumed";
  EXPECT_THROW(run_quiet(cfg, dir, nullptr, stops[0]), Interrupted);
  for (int s = 0; s < 3; ++s) {
    const CheckpointData c = read_checkpoint(dir / kCheckpointFileName);
    EXPECT_GE(c.step, stops[s]);
    if (s < 2) EXPECT_THROW(run_quiet(cfg, dir, &c, stops[s + 1]), Interrupted);
    else run_quiet(cfg, dir, &c);
  }
  const nlohmann::json resumed = test::read_json(dir / "summary.json");
  EXPECT_EQ(resumed["state_hash"], full["state_hash"]);
  test::expect_same_outputs(base / "full", dir);
  fs::remove_all(base);
}

}  // namespace
}  // namespace dem

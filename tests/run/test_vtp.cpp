// Owns: tests of the .vtp documents byte by byte: a frame's header, appended block, counts and offsets hold the
// particle state in id order; walls.vtp holds the geometry. Not here: frames of a real run (test_checkpoint.cpp).
#include <gtest/gtest.h>

#include "run/vtp.hpp"
#include "support/vtp_reader.hpp"

namespace dem {
namespace {

// Five grains stored out of id order (as the cell sort leaves them), each with its own values.
ParticleArrays five_grains() {
  ParticleArrays p;
  const int32_t ids[] = {3, 0, 4, 1, 2};
  for (int k = 0; k < 5; ++k) {
    const std::size_t i = p.add(-2.0 + k, 10.0 + 0.5 * k, 0.9 + 0.05 * k, 1.0, ids[k]);
    p.vx[i] = 0.1 * k - 0.3;
    p.vy[i] = -1.0 / 3.0 - k;  // not representable in float: the file must keep double precision
    p.omega[i] = 0.25 * k - 0.7;
    p.reinserted[i] = k % 2;
  }
  return p;
}

TEST(Vtp, FrameHoldsTheParticleStateInIdOrder) {
  const ParticleArrays p = five_grains();
  const std::string text = particles_vtp(p, 12.5, 116000);
  const test::VtpFile f = test::parse_vtp(text);  // throws on a gap, a bad offset or a truncated block
  EXPECT_EQ(f.piece("NumberOfPoints"), 5);
  EXPECT_EQ(f.piece("NumberOfVerts"), 5);
  EXPECT_EQ(f.piece("NumberOfLines"), 0);
  EXPECT_NE(f.header.find("<PointData Scalars=\"radius [d]\" Vectors=\"velocity [sqrt(g d)]\">"), std::string::npos);
  ASSERT_EQ(f.arrays.size(), 10u);
  // The block starts with the field data: TimeValue (8 + 8 bytes), then step (8 + 8), then radius.
  EXPECT_EQ(f.arrays.at("TimeValue").offset, 0u);
  EXPECT_EQ(f.arrays.at("step").offset, 16u);
  EXPECT_EQ(f.arrays.at("radius [d]").offset, 32u);
  EXPECT_EQ(f.values<double>("TimeValue", "Float64"), std::vector<double>{12.5});
  EXPECT_EQ(f.values<int64_t>("step", "Int64"), std::vector<int64_t>{116000});

  EXPECT_EQ(f.arrays.at("Points").components, 3);
  EXPECT_EQ(f.arrays.at("velocity [sqrt(g d)]").components, 3);
  EXPECT_EQ(f.arrays.at("angular_velocity [sqrt(g/d)]").components, 1);
  const auto xyz = f.values<double>("Points", "Float64");
  const auto r = f.values<double>("radius [d]", "Float64");
  const auto v = f.values<double>("velocity [sqrt(g d)]", "Float64");
  const auto omega = f.values<double>("angular_velocity [sqrt(g/d)]", "Float64");
  const auto id = f.values<int32_t>("id", "Int32");
  const auto reinserted = f.values<uint8_t>("reinserted", "UInt8");
  ASSERT_EQ(xyz.size(), 15u);
  ASSERT_EQ(v.size(), 15u);
  ASSERT_EQ(r.size(), 5u);
  ASSERT_EQ(omega.size(), 5u);
  ASSERT_EQ(id.size(), 5u);
  ASSERT_EQ(reinserted.size(), 5u);
  for (std::size_t i = 0; i < p.size(); ++i) {  // storage index i holds grain id k = p.id[i]: point k
    const auto k = static_cast<std::size_t>(p.id[i]);
    SCOPED_TRACE("grain id " + std::to_string(k));
    EXPECT_EQ(id[k], p.id[i]);
    EXPECT_EQ(xyz[3 * k], p.x[i]);
    EXPECT_EQ(xyz[3 * k + 1], p.y[i]);
    EXPECT_EQ(xyz[3 * k + 2], 0.0);
    EXPECT_EQ(r[k], p.radius[i]);
    EXPECT_EQ(v[3 * k], p.vx[i]);
    EXPECT_EQ(v[3 * k + 1], p.vy[i]);
    EXPECT_EQ(v[3 * k + 2], 0.0);
    EXPECT_EQ(omega[k], p.omega[i]);
    EXPECT_EQ(reinserted[k], p.reinserted[i]);
  }
  EXPECT_EQ(f.values<int32_t>("connectivity", "Int32"), (std::vector<int32_t>{0, 1, 2, 3, 4}));
  EXPECT_EQ(f.values<int32_t>("offsets", "Int32"), (std::vector<int32_t>{1, 2, 3, 4, 5}));
  EXPECT_EQ(particles_vtp(p, 12.5, 116000), text) << "the same state gives the same bytes";
}

TEST(Vtp, EmptyFrameIsStillAWellFormedDocument) {
  const test::VtpFile f = test::parse_vtp(particles_vtp(ParticleArrays{}, 0.0, 0));
  EXPECT_EQ(f.piece("NumberOfPoints"), 0);
  EXPECT_TRUE(f.arrays.at("radius [d]").bytes.empty());
}

TEST(Vtp, WallsAreTheSideWallsAndTheBaseWithTheOrificeGap) {
  const test::VtpFile f = test::parse_vtp(walls_vtp(20.0, 8.0, 51.5));
  EXPECT_EQ(f.piece("NumberOfPoints"), 6);
  EXPECT_EQ(f.piece("NumberOfLines"), 4);
  EXPECT_EQ(f.piece("NumberOfVerts"), 0);
  EXPECT_EQ(f.values<double>("width [d]", "Float64"), std::vector<double>{20.0});
  EXPECT_EQ(f.values<double>("orifice_width [d]", "Float64"), std::vector<double>{8.0});
  EXPECT_EQ(f.values<double>("Points", "Float64"),
            (std::vector<double>{-10, 51.5, 0, -10, 0, 0, -4, 0, 0, 4, 0, 0, 10, 0, 0, 10, 51.5, 0}));
  EXPECT_EQ(f.values<int32_t>("connectivity", "Int32"), (std::vector<int32_t>{0, 1, 1, 2, 3, 4, 4, 5}));
  EXPECT_EQ(f.values<int32_t>("offsets", "Int32"), (std::vector<int32_t>{2, 4, 6, 8}));
  EXPECT_EQ(f.values<uint8_t>("part", "UInt8"), (std::vector<uint8_t>{0, 1, 1, 0}));
}

// The reader used above refuses what it should, so the tests above can fail.
TEST(Vtp, ReaderRefusesATruncatedOrShiftedBlock) {
  const std::string text = particles_vtp(five_grains(), 1.0, 1);
  const std::string tail = "\n  </AppendedData>\n</VTKFile>\n";
  std::string truncated = text.substr(0, text.size() - tail.size() - 1) + tail;  // one data byte short
  EXPECT_THROW(test::parse_vtp(truncated), std::runtime_error);
  std::string shifted = text;
  const auto at = shifted.find("offset=\"16\"");
  ASSERT_NE(at, std::string::npos);
  shifted.replace(at, 11, "offset=\"17\"");
  EXPECT_THROW(test::parse_vtp(shifted), std::runtime_error);
}

}  // namespace
}  // namespace dem

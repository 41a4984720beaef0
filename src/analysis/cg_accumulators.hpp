// Owns: CgAccumulators, the per-bin sums over samples (counts, area, velocity, mass-weighted velocity
// moments, collisional stress, the bilinear-weight sums that make the streaming stress exact at the end),
// exact merging and saving (walk). Not here: anything divided or differentiated (derived_fields).
#pragma once
#include <array>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "analysis/cg_grid.hpp"
#include "core/state_io.hpp"
#include "kernels/contact_kernel.hpp"
#include "engine/particles.hpp"
#include "engine/silo_geometry.hpp"

namespace dem::analysis {

// Streaming stress without a second pass. With V(x) = sum_a w_a(x) V_a the bilinear interpolation of the
// final bin means V_a at the four bin centres around x, the fluctuation u' = u - V(x) gives
//   sum m u'u' = sum m u u - sum_a [ (sum m w_a u) V_a + V_a (sum m w_a u) ] + sum_ab (sum m w_a w_b) V_a V_b,
// so accumulating, per bin and per quadrant of the bin (which fixes the four centres), the sums
// m w_a w_b (10 symmetric pairs) and m w_a u (4 nodes x 2 components) next to sum m u u makes sigma_s
// exact at the end, whatever the number of samples or members (all are plain sums).
constexpr int kQuadPairs = 10;                              // a <= b over the four nodes
constexpr int kQuadPerQuadrant = kQuadPairs + 8;            // + m w_a u_x, m w_a u_y for a = 0..3
constexpr int kQuadPerBin = 4 * kQuadPerQuadrant;           // four quadrants
constexpr std::array<std::array<int, 2>, kQuadPairs> kQuadPairNodes = {
    {{0, 0}, {0, 1}, {0, 2}, {0, 3}, {1, 1}, {1, 2}, {1, 3}, {2, 2}, {2, 3}, {3, 3}}};
// Node a of quadrant q = qx + 2 qy (qx = 1: grain right of its bin centre) sits at column offset
// (a & 1) - 1 + qx and row offset (a >> 1) - 1 + qy from the bin.
inline int quad_node_dx(int q, int a) { return (a & 1) - 1 + (q & 1); }
inline int quad_node_dy(int q, int a) { return (a >> 1) - 1 + (q >> 1); }

struct CgAccumulators {
  struct Form;  // one way of making a sample, per ISA (below)

  enum Scalar : int {
    kCount,   // grain-samples in the bin [1]
    kArea,    // sum of grain areas pi r^2 [d^2]
    kUx, kUy,                    // sum u [sqrt(g d)] (number average: the paper's v)
    kMass,                       // sum m [rho d^2]
    kMux, kMuy,                  // sum m u
    kMuxux, kMuxuy, kMuyuy,      // sum m u u
    kCxx, kCxy, kCyx, kCyy,      // sum f_a b_b x (branch fraction in the bin) [rho g d^3]; f on i, b towards i
    kNumScalar
  };
  static constexpr std::array<const char*, kNumScalar> kScalarNames = {
      "count", "area", "sum_ux", "sum_uy", "sum_m", "sum_m_ux", "sum_m_uy", "sum_m_ux_ux", "sum_m_ux_uy",
      "sum_m_uy_uy", "sum_fb_xx", "sum_fb_xy", "sum_fb_yx", "sum_fb_yy"};

  // Three blocks, each row-major over bins (iy, ix), so a sample touches only the sums it adds to: the grain
  // block (kGrainScalars sums a grain adds to, 80 B a bin), the contact block (the four sum_fb, 32 B a bin,
  // plus kSinkBins sink bins that take the empty pieces of a branch and those outside the grid) and the quadrant block
  // (kQuadPerBin sums a bin, of which a grain adds to one quadrant's 144 B). docs/ANALYSIS.md, Cost.
  static constexpr int kGrainScalars = kCxx;  // count .. sum_m_uy_uy
  static constexpr int kContactScalars = kNumScalar - kCxx;
  static constexpr int kSinkBins = 12;  // after the grid's bins in the contact block, never read
  static constexpr std::size_t kPrefetchAhead = 16;  // [grains] add_sample's prefetch distance
  static constexpr int kStride = kNumScalar + kQuadPerBin;  // sums of one bin

  BinGrid grid;
  int64_t samples = 0;  // snapshots accumulated

  double sum(int k, std::size_t b) const {
    return k < kGrainScalars ? grain_[b * kGrainScalars + k] : contact_[b * kContactScalars + (k - kGrainScalars)];
  }
  const double* quad_of(std::size_t b) const { return quad_.data() + b * kQuadPerBin; }
  std::vector<double> scalar_array(int k) const;  // grid.size() values of sum k
  std::vector<double> quad_array() const;         // grid.size() * kQuadPerBin
  void set_scalar_array(int k, const std::vector<double>& v);
  void set_quad_array(const std::vector<double>& v);

  void reset(const BinGrid& g);
  // One snapshot: every grain in the grid, every contact (pairs centre to centre, walls centre to contact), by
  // best_form() or the form given (every form gives the same sums to the last bit).
  void add_sample(const ParticleArrays& p, const std::vector<PairContact>& pairs,
                  const std::vector<WallContact>& walls);
  void add_sample(const ParticleArrays& p, const std::vector<PairContact>& pairs,
                  const std::vector<WallContact>& walls, const Form& form);
  static std::span<const Form> forms();  // best first
  static const Form& best_form();         // the first form this CPU runs, chosen once
  void add_grain(double x, double y, double ux, double uy, double radius, double mass);
  // Splits f (x) (b_end - a) over the bins the segment a -> b_end crosses, by length fraction.
  void add_branch(double ax, double ay, double bx, double by, double fx, double fy);
  // The same split by the plain edge-by-edge walk (any number of crossings): add_branch's fallback.
  void add_branch_walk(double ax, double ay, double bx, double by, double fx, double fy);
  // Adds another set of sums (same layout; heights may differ: the result covers both).
  void merge(const CgAccumulators& o);
  // The same sums on a taller grid (same layout below); new rows are zero.
  void grow_to(const BinGrid& taller);

  // Saves / loads every sum (core/state_io.hpp): a reader refuses a grid its bytes cannot hold.
  template <class V>
  void walk(V& v);

 private:
  // One grain into bin b of the grid: u, v its position in bin units (x / w + 1/2), fu, fv their floors.
  void add_grain_in(std::size_t b, double u, double v, double fu, double fv, double ux, double uy, double radius,
                    double mass);

  void split_branch(double ax, double ay, double bx, double by, double fx, double fy, double inv_w, std::size_t sink);
  // The forms' two passes: the grains, and the pair contacts (returns how many it added; add_sample splits the
  // rest, then the wall contacts, by split_branch).
  void grain_pass(const ParticleArrays& p, double inv_w);
  std::size_t split_pairs(const ParticleArrays& p, const std::vector<PairContact>& pairs, double inv_w);
  void grain_pass_avx2(const ParticleArrays& p, double inv_w);
  std::size_t split_pairs_avx2(const ParticleArrays& p, const std::vector<PairContact>& pairs, double inv_w);

  std::vector<double> grain_;    // grid.size() * kGrainScalars
  std::vector<double> contact_;  // (grid.size() + kSinkBins) * kContactScalars
  std::vector<double> quad_;     // grid.size() * kQuadPerBin
};

// A row of CgAccumulators::forms(), the kernels' kind of table (kernels/registry.cpp): "avx2" (four contacts
// at a time, the grain pass compiled for AVX2) where the CPU has it, else "plain" (portable C++). The plain form
// alone makes a sample ~1.5x slower on Zen 5, so both are kept (the measurement: forms() in the .cpp).
struct CgAccumulators::Form {
  std::string_view name;
  uint32_t required_isa;  // isa:: bits (kernels/contact_kernel.hpp); 0 runs anywhere
  void (CgAccumulators::*grain_pass)(const ParticleArrays&, double);
  std::size_t (CgAccumulators::*split_pairs)(const ParticleArrays&, const std::vector<PairContact>&, double);
  bool runs_here() const;
};

}  // namespace dem::analysis

// Owns: the sampling loops (grain membership, bilinear weights, branch-segment splitting), merging and
// serialisation of the sums. Not here: the mean fields and stresses computed from them (derived_fields).
#include "analysis/cg_accumulators.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <stdexcept>

namespace dem::analysis {

void CgAccumulators::reset(const BinGrid& g) {
  grid = g;
  samples = 0;
  grain_.assign(g.size() * kGrainScalars, 0.0);
  contact_.assign((g.size() + 1) * kContactScalars, 0.0);
  quad_.assign(g.size() * kQuadPerBin, 0.0);
}

std::vector<double> CgAccumulators::scalar_array(int k) const {
  std::vector<double> out(grid.size());
  for (std::size_t b = 0; b < out.size(); ++b) out[b] = sum(k, b);
  return out;
}

std::vector<double> CgAccumulators::quad_array() const {
  return std::vector<double>(quad_.begin(), quad_.begin() + grid.size() * kQuadPerBin);
}

void CgAccumulators::set_scalar_array(int k, const std::vector<double>& v) {
  if (v.size() != grid.size()) throw std::runtime_error("analysis: scalar array does not match the grid");
  for (std::size_t b = 0; b < v.size(); ++b) {
    if (k < kGrainScalars) grain_[b * kGrainScalars + k] = v[b];
    else contact_[b * kContactScalars + (k - kGrainScalars)] = v[b];
  }
}

void CgAccumulators::set_quad_array(const std::vector<double>& v) {
  if (v.size() != grid.size() * kQuadPerBin) throw std::runtime_error("analysis: quadrant array does not match the grid");
  std::copy(v.begin(), v.end(), quad_.begin());
}

void CgAccumulators::add_grain(double x, double y, double ux, double uy, double radius, double mass) {
  const double inv_w = 1.0 / grid.w;
  // u = x/w + 1/2: bin edges at integer u, so floor(u) is the Heaviside bin and u - floor(u) - 1/2 in
  // [-1/2, 1/2) the position inside it, in bin units.
  const double u = x * inv_w + 0.5, v = y * inv_w + 0.5;
  const double fu = std::floor(u), fv = std::floor(v);
  const int ix = static_cast<int>(fu) - grid.k_min, iy = static_cast<int>(fv) - grid.l_min;
  if (ix < 0 || ix >= grid.nx || iy < 0 || iy >= grid.ny) return;
  const std::size_t b = grid.index(ix, iy);
  double* d = grain_.data() + b * kGrainScalars;
  const double mux = mass * ux, muy = mass * uy;
  d[kCount] += 1.0;
  d[kArea] += std::numbers::pi * radius * radius;
  d[kUx] += ux;
  d[kUy] += uy;
  d[kMass] += mass;
  d[kMux] += mux;
  d[kMuy] += muy;
  d[kMuxux] += mux * ux;
  d[kMuxuy] += mux * uy;
  d[kMuyuy] += muy * uy;
  // The quadrant fixes the interpolation cell (the four bin centres around the grain).
  const double xi = u - fu - 0.5, eta = v - fv - 0.5;
  const int qx = xi >= 0.0 ? 1 : 0, qy = eta >= 0.0 ? 1 : 0;
  const double sx = qx ? xi : 1.0 + xi, sy = qy ? eta : 1.0 + eta;  // from the left / lower node, in [0, 1)
  const double wx[2] = {1.0 - sx, sx}, wy[2] = {1.0 - sy, sy};
  const double wa[4] = {wx[0] * wy[0], wx[1] * wy[0], wx[0] * wy[1], wx[1] * wy[1]};
  double* q = quad_.data() + b * kQuadPerBin + (qx + 2 * qy) * kQuadPerQuadrant;
  for (int k = 0; k < kQuadPairs; ++k) q[k] += mass * wa[kQuadPairNodes[k][0]] * wa[kQuadPairNodes[k][1]];
  for (int a = 0; a < 4; ++a) {
    q[kQuadPairs + 2 * a] += wa[a] * mux;
    q[kQuadPairs + 2 * a + 1] += wa[a] * muy;
  }
}

void CgAccumulators::add_branch(double ax, double ay, double bx, double by, double fx, double fy) {
  const double inv_w = 1.0 / grid.w;
  // Bin units u = x/w + 1/2, where bin edges are the integers (as in add_branch_walk).
  const double ua = ax * inv_w + 0.5, va = ay * inv_w + 0.5, ub = bx * inv_w + 0.5, vb = by * inv_w + 0.5;
  const int i = static_cast<int>(std::floor(ua)), j = static_cast<int>(std::floor(va));
  const int ib = static_cast<int>(std::floor(ub)), jb = static_cast<int>(std::floor(vb));
  // A branch shorter than a bin crosses at most one column edge and one row edge: three pieces, split without
  // a loop or a data-dependent branch. Longer ones (bins narrower than a grain) take the walk.
  if (std::abs(ib - i) > 1 || std::abs(jb - j) > 1) {
    add_branch_walk(ax, ay, bx, by, fx, fy);
    return;
  }
  const double dx = bx - ax, dy = by - ay;
  const double cxx = fx * dx, cxy = fx * dy, cyx = fy * dx, cyy = fy * dy;
  // The same arithmetic as the walk, so the same pieces to the last bit: t of the column edge (2 when none),
  // of the row edge, the first crossing taken first (ties: the column edge), each t clamped to [t0, 1].
  const bool cx = ib != i, cy = jb != j;
  const int si = ib > i ? 1 : -1, sj = jb > j ? 1 : -1;
  const double du = ub - ua, dv = vb - va;
  const double tx = cx ? ((si > 0 ? i + 1 : i) - ua) / du : 2.0;
  const double ty = cy ? ((sj > 0 ? j + 1 : j) - va) / dv : 2.0;
  const bool x_first = cx && (!cy || tx <= ty);
  const double t1 = std::min(1.0, std::max(0.0, x_first ? tx : ty));
  const double t2 = std::min(1.0, std::max(t1, x_first ? ty : tx));
  // Pieces: [0, t1] in the start bin, [t1, t2] in the bin after the first edge, [t2, 1] in the end bin. An
  // empty piece, or one outside the grid, goes to the sink bin (the walk skips both).
  const int mi = x_first ? i + si : (cy ? i : ib), mj = x_first ? j : (cy ? j + sj : jb);
  const double frac[3] = {t1, t2 - t1, 1.0 - t2};
  const int bi[3] = {i, mi, ib}, bj[3] = {j, mj, jb};
  const std::size_t sink = grid.size();
  for (int k = 0; k < 3; ++k) {
    const unsigned ix = static_cast<unsigned>(bi[k] - grid.k_min), iy = static_cast<unsigned>(bj[k] - grid.l_min);
    const bool in = frac[k] > 0.0 && ix < static_cast<unsigned>(grid.nx) && iy < static_cast<unsigned>(grid.ny);
    double* d = contact_.data() + (in ? static_cast<std::size_t>(iy) * grid.nx + ix : sink) * kContactScalars;
    d[0] += frac[k] * cxx;
    d[1] += frac[k] * cxy;
    d[2] += frac[k] * cyx;
    d[3] += frac[k] * cyy;
  }
}

void CgAccumulators::add_branch_walk(double ax, double ay, double bx, double by, double fx, double fy) {
  const double dx = bx - ax, dy = by - ay;
  const double cxx = fx * dx, cxy = fx * dy, cyx = fy * dx, cyy = fy * dy;
  const double inv_w = 1.0 / grid.w;
  // Grid traversal (Amanatides & Woo) in bin units u = x/w + 1/2, where bin edges are the integers: walk
  // from a's bin to b's, crossing the edge whose parameter t is next, and give each piece its length share.
  const double ua = ax * inv_w + 0.5, va = ay * inv_w + 0.5, ub = bx * inv_w + 0.5, vb = by * inv_w + 0.5;
  int i = static_cast<int>(std::floor(ua)), j = static_cast<int>(std::floor(va));
  const int ib = static_cast<int>(std::floor(ub)), jb = static_cast<int>(std::floor(vb));
  int nx_left = std::abs(ib - i), ny_left = std::abs(jb - j);
  const int si = ib > i ? 1 : -1, sj = jb > j ? 1 : -1;
  const double du = ub - ua, dv = vb - va;
  double tx = nx_left ? ((si > 0 ? i + 1 : i) - ua) / du : 2.0, dtx = nx_left ? 1.0 / std::fabs(du) : 0.0;
  double ty = ny_left ? ((sj > 0 ? j + 1 : j) - va) / dv : 2.0, dty = ny_left ? 1.0 / std::fabs(dv) : 0.0;
  double t0 = 0.0;
  auto deposit = [&](double frac) {
    const int ix = i - grid.k_min, iy = j - grid.l_min;
    if (frac <= 0.0 || ix < 0 || ix >= grid.nx || iy < 0 || iy >= grid.ny) return;
    double* d = contact_.data() + grid.index(ix, iy) * kContactScalars;
    d[0] += frac * cxx;
    d[1] += frac * cxy;
    d[2] += frac * cyx;
    d[3] += frac * cyy;
  };
  while (nx_left + ny_left > 0) {
    const bool step_x = nx_left > 0 && (ny_left == 0 || tx <= ty);
    const double t1 = std::min(1.0, std::max(t0, step_x ? tx : ty));
    deposit(t1 - t0);
    t0 = t1;
    if (step_x) { i += si; tx += dtx; --nx_left; }
    else { j += sj; ty += dty; --ny_left; }
  }
  deposit(1.0 - t0);
}

void CgAccumulators::add_sample(const ParticleArrays& p, const std::vector<PairContact>& pairs,
                                const std::vector<WallContact>& walls) {
  for (std::size_t i = 0; i < p.size(); ++i) add_grain(p.x[i], p.y[i], p.vx[i], p.vy[i], p.radius[i], p.mass[i]);
  // f_ij (x) (x_i - x_j): the segment runs from j to i.
  for (const PairContact& c : pairs) add_branch(p.x[c.j], p.y[c.j], p.x[c.i], p.y[c.i], c.fx, c.fy);
  // f_iw (x) (x_i - c): from the contact point to the centre.
  for (const WallContact& c : walls) add_branch(c.cx, c.cy, p.x[c.i], p.y[c.i], c.fx, c.fy);
  ++samples;
}

void CgAccumulators::grow_to(const BinGrid& taller) {
  if (!grid.compatible(taller) || taller.ny < grid.ny)
    throw std::runtime_error("analysis: cannot regrid accumulators onto an incompatible grid");
  if (taller.ny == grid.ny) return;
  // Row-major (iy, ix) with the same nx: the old data is a prefix of each new block (the sink is not kept).
  grain_.resize(taller.size() * kGrainScalars, 0.0);
  contact_.resize(grid.size() * kContactScalars);
  contact_.resize((taller.size() + 1) * kContactScalars, 0.0);
  quad_.resize(taller.size() * kQuadPerBin, 0.0);
  grid = taller;
}

void CgAccumulators::merge(const CgAccumulators& o) {
  if (!grid.compatible(o.grid)) throw std::runtime_error("analysis: merging accumulators of different grids");
  if (o.grid.ny > grid.ny) grow_to(o.grid);
  // o's rows are a prefix of each block
  const std::size_t nb = o.grid.size();
  for (std::size_t j = 0; j < nb * kGrainScalars; ++j) grain_[j] += o.grain_[j];
  for (std::size_t j = 0; j < nb * kContactScalars; ++j) contact_[j] += o.contact_[j];
  for (std::size_t j = 0; j < nb * kQuadPerBin; ++j) quad_[j] += o.quad_[j];
  samples += o.samples;
}

namespace {

constexpr char kMagic[8] = {'S', 'D', 'C', 'G', 'A', 'C', 'C', '2'};  // 2: bin-interleaved sums

template <class T>
void put(std::string& out, const T& v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof v);
}
template <class T>
T get(std::string_view blob, std::size_t& pos) {
  if (pos + sizeof(T) > blob.size()) throw std::runtime_error("analysis state: truncated");
  T v;
  std::memcpy(&v, blob.data() + pos, sizeof v);
  pos += sizeof v;
  return v;
}

}  // namespace

std::string CgAccumulators::serialize() const {
  std::string out(kMagic, sizeof kMagic);
  put(out, grid.w);
  put(out, static_cast<int64_t>(grid.k_min));
  put(out, static_cast<int64_t>(grid.nx));
  put(out, static_cast<int64_t>(grid.l_min));
  put(out, static_cast<int64_t>(grid.ny));
  put(out, grid.width);
  put(out, grid.orifice_width);
  put(out, grid.exit_depth);
  put(out, samples);
  // Bin by bin, each bin's kStride sums in Scalar order then its quadrants (the format of SDCGACC2 blobs).
  std::vector<double> bin(kStride);
  for (std::size_t b = 0; b < grid.size(); ++b) {
    for (int k = 0; k < kNumScalar; ++k) bin[k] = sum(k, b);
    std::copy_n(quad_of(b), kQuadPerBin, bin.begin() + kNumScalar);
    out.append(reinterpret_cast<const char*>(bin.data()), bin.size() * sizeof(double));
  }
  return out;
}

CgAccumulators CgAccumulators::deserialize(std::string_view blob) {
  if (blob.size() < sizeof kMagic || std::memcmp(blob.data(), kMagic, sizeof kMagic) != 0)
    throw std::runtime_error("analysis state: not a silodem accumulator blob");
  std::size_t pos = sizeof kMagic;
  BinGrid g;
  g.w = get<double>(blob, pos);
  g.k_min = static_cast<int>(get<int64_t>(blob, pos));
  g.nx = static_cast<int>(get<int64_t>(blob, pos));
  g.l_min = static_cast<int>(get<int64_t>(blob, pos));
  g.ny = static_cast<int>(get<int64_t>(blob, pos));
  g.width = get<double>(blob, pos);
  g.orifice_width = get<double>(blob, pos);
  g.exit_depth = get<double>(blob, pos);
  if (g.nx < 0 || g.ny < 0 || g.nx > (1 << 20) || g.ny > (1 << 20))
    throw std::runtime_error("analysis state: implausible grid size");
  CgAccumulators acc;
  acc.reset(g);
  acc.samples = get<int64_t>(blob, pos);
  const std::size_t need = g.size() * kStride * sizeof(double);
  if (blob.size() - pos != need) throw std::runtime_error("analysis state: size does not match its grid");
  std::vector<double> bin(kStride);
  for (std::size_t b = 0; b < g.size(); ++b, pos += kStride * sizeof(double)) {
    std::memcpy(bin.data(), blob.data() + pos, kStride * sizeof(double));
    std::copy_n(bin.begin(), kGrainScalars, acc.grain_.begin() + b * kGrainScalars);
    std::copy_n(bin.begin() + kGrainScalars, kContactScalars, acc.contact_.begin() + b * kContactScalars);
    std::copy_n(bin.begin() + kNumScalar, kQuadPerBin, acc.quad_.begin() + b * kQuadPerBin);
  }
  return acc;
}

}  // namespace dem::analysis

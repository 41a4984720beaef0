// Owns: the end-of-run arithmetic from sums to fields (means, exact streaming stress, gradients, I).
// Not here: accumulation, the paper's curves, output.
#include "analysis/derived_fields.hpp"

#include <cmath>
#include <limits>
#include <utility>

namespace dem::analysis {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// d f / d coordinate along one grid direction at bin `i` of a line with values f and trust t:
// central difference when both neighbours are trusted, one-sided when only one is, NaN otherwise.
double line_derivative(const std::vector<double>& f, const std::vector<double>& t, std::size_t i, std::ptrdiff_t stride,
                       bool has_lo, bool has_hi, double w) {
  const bool lo = has_lo && t[i - stride] > 0.0, hi = has_hi && t[i + stride] > 0.0;
  if (lo && hi) return (f[i + stride] - f[i - stride]) / (2.0 * w);
  if (hi) return (f[i + stride] - f[i]) / w;
  if (lo) return (f[i] - f[i - stride]) / w;
  return kNaN;
}

}  // namespace

std::vector<DerivedFields::Named> DerivedFields::named() const {
  return {{"n_samples", "1", &n_samples},   {"trusted", "1", &trusted},       {"phi", "1", &phi},
          {"vx", "sqrt(g d)", &vx},         {"vy", "sqrt(g d)", &vy},         {"v", "sqrt(g d)", &v},
          {"sigma_c_xx", "rho g d", &sc_xx}, {"sigma_c_xy", "rho g d", &sc_xy}, {"sigma_c_yx", "rho g d", &sc_yx},
          {"sigma_c_yy", "rho g d", &sc_yy}, {"sigma_s_xx", "rho g d", &ss_xx}, {"sigma_s_xy", "rho g d", &ss_xy},
          {"sigma_s_yy", "rho g d", &ss_yy}, {"sigma_xx", "rho g d", &s_xx},    {"sigma_xy", "rho g d", &s_xy},
          {"sigma_yx", "rho g d", &s_yx},    {"sigma_yy", "rho g d", &s_yy},    {"P", "rho g d", &P},
          {"tau", "rho g d", &tau},          {"mu", "1", &mu},                  {"dvx_dx", "sqrt(g/d)", &dvx_dx},
          {"dvx_dy", "sqrt(g/d)", &dvx_dy},  {"dvy_dx", "sqrt(g/d)", &dvy_dx},  {"dvy_dy", "sqrt(g/d)", &dvy_dy},
          {"gammadot", "sqrt(g/d)", &gammadot}, {"I", "1", &I},                 {"T", "g d", &T}};
}

std::vector<std::vector<double>*> DerivedFields::named_arrays() {
  std::vector<std::vector<double>*> out;
  // *this is not const: the cast only undoes named()'s read-only view, so the list of fields is written once.
  for (const Named& n : std::as_const(*this).named()) out.push_back(const_cast<std::vector<double>*>(n.data));
  return out;
}

namespace {

using S = CgAccumulators;

// Pass 1: counts, trust, mean velocity (the bilinear mean field of pass 2 needs every bin's mean first).
void mean_velocity_pass(const CgAccumulators& acc, const FieldParams& params, DerivedFields& f) {
  const BinGrid& g = acc.grid;
  const double samples = static_cast<double>(acc.samples);
  const double min_n = static_cast<double>(params.min_samples);
  for (int iy = 0; iy < g.ny; ++iy)
    for (int ix = 0; ix < g.nx; ++ix) {
      const std::size_t b = g.index(ix, iy);
      const double n = acc.sum(S::kCount, b);
      f.n_samples[b] = n;
      const bool ok = n >= min_n && n > 0.0 && g.accessible_area(ix, iy) > 0.0 && !g.below_walls(ix, iy) &&
                      samples > 0.0;
      f.trusted[b] = ok ? 1.0 : 0.0;
      if (!ok) continue;
      f.vx[b] = acc.sum(S::kUx, b) / n;
      f.vy[b] = acc.sum(S::kUy, b) / n;
      f.v[b] = std::hypot(f.vx[b], f.vy[b]);
    }
}

// sum m u'u' of bin (ix, iy) against the bilinear mean field (see cg_accumulators.hpp): xx, xy, yy. A node
// outside the grid or untrusted takes this bin's own mean: constant extrapolation, which keeps the sums exact.
void streaming_sums(const CgAccumulators& acc, const DerivedFields& f, int ix, int iy, double& xx, double& xy,
                    double& yy) {
  const BinGrid& g = acc.grid;
  const std::size_t b = g.index(ix, iy);
  xx = acc.sum(S::kMuxux, b);
  xy = acc.sum(S::kMuxuy, b);
  yy = acc.sum(S::kMuyuy, b);
  for (int q = 0; q < 4; ++q) {
    const double* w = acc.quad_of(b) + q * kQuadPerQuadrant;
    double nvx[4], nvy[4];
    for (int a = 0; a < 4; ++a) {
      const int jx = ix + quad_node_dx(q, a), jy = iy + quad_node_dy(q, a);
      const bool in = jx >= 0 && jx < g.nx && jy >= 0 && jy < g.ny && f.trusted[g.index(jx, jy)] > 0.0;
      const std::size_t nbin = in ? g.index(jx, jy) : b;
      nvx[a] = f.vx[nbin];
      nvy[a] = f.vy[nbin];
    }
    for (int a = 0; a < 4; ++a) {
      const double px = w[kQuadPairs + 2 * a], py = w[kQuadPairs + 2 * a + 1];
      xx -= 2.0 * px * nvx[a];
      yy -= 2.0 * py * nvy[a];
      xy -= px * nvy[a] + nvx[a] * py;
    }
    for (int k = 0; k < kQuadPairs; ++k) {
      const int a = kQuadPairNodes[k][0], c = kQuadPairNodes[k][1];
      const double m = a == c ? w[k] : 2.0 * w[k];  // off-diagonal pairs appear twice in sum_ab
      xx += m * nvx[a] * nvx[c];
      yy += m * nvy[a] * nvy[c];
      xy += 0.5 * m * (nvx[a] * nvy[c] + nvx[c] * nvy[a]);
    }
  }
}

// Pass 2: area fraction, collisional and streaming stresses, P, tau, mu, T.
void stress_pass(const CgAccumulators& acc, DerivedFields& f) {
  const BinGrid& g = acc.grid;
  const double samples = static_cast<double>(acc.samples);
  for (int iy = 0; iy < g.ny; ++iy)
    for (int ix = 0; ix < g.nx; ++ix) {
      const std::size_t b = g.index(ix, iy);
      if (f.trusted[b] == 0.0) continue;
      const double at = g.accessible_area(ix, iy) * samples;  // bin area x samples [d^2]
      f.phi[b] = acc.sum(S::kArea, b) / at;
      f.sc_xx[b] = acc.sum(S::kCxx, b) / at;
      f.sc_xy[b] = acc.sum(S::kCxy, b) / at;
      f.sc_yx[b] = acc.sum(S::kCyx, b) / at;
      f.sc_yy[b] = acc.sum(S::kCyy, b) / at;
      double xx, xy, yy;
      streaming_sums(acc, f, ix, iy, xx, xy, yy);
      f.ss_xx[b] = xx / at;
      f.ss_xy[b] = xy / at;
      f.ss_yy[b] = yy / at;
      f.T[b] = 0.5 * (xx + yy) / acc.sum(S::kMass, b);
      f.s_xx[b] = f.sc_xx[b] + f.ss_xx[b];
      f.s_xy[b] = f.sc_xy[b] + f.ss_xy[b];
      f.s_yx[b] = f.sc_yx[b] + f.ss_xy[b];
      f.s_yy[b] = f.sc_yy[b] + f.ss_yy[b];
      f.P[b] = 0.5 * (f.s_xx[b] + f.s_yy[b]);
      const double sym_xy = 0.5 * (f.s_xy[b] + f.s_yx[b]);
      f.tau[b] = std::hypot(0.5 * (f.s_xx[b] - f.s_yy[b]), sym_xy);
      if (f.P[b] > 0.0) f.mu[b] = f.tau[b] / f.P[b];
    }
}

// Pass 3: gradients over trusted bins only, shear rate, inertial number.
void gradient_pass(const BinGrid& g, const FieldParams& params, DerivedFields& f) {
  const std::ptrdiff_t sx = 1, sy = g.nx;
  for (int iy = 0; iy < g.ny; ++iy)
    for (int ix = 0; ix < g.nx; ++ix) {
      const std::size_t b = g.index(ix, iy);
      if (f.trusted[b] == 0.0) continue;
      f.dvx_dx[b] = line_derivative(f.vx, f.trusted, b, sx, ix > 0, ix + 1 < g.nx, g.w);
      f.dvy_dx[b] = line_derivative(f.vy, f.trusted, b, sx, ix > 0, ix + 1 < g.nx, g.w);
      f.dvx_dy[b] = line_derivative(f.vx, f.trusted, b, sy, iy > 0, iy + 1 < g.ny, g.w);
      f.dvy_dy[b] = line_derivative(f.vy, f.trusted, b, sy, iy > 0, iy + 1 < g.ny, g.w);
      // G_s = G - tr(G)/2 1, D = sym(G_s): 2 D:D = (dvx/dx - dvy/dy)^2 + (dvx/dy + dvy/dx)^2.
      f.gammadot[b] = std::hypot(f.dvx_dx[b] - f.dvy_dy[b], f.dvx_dy[b] + f.dvy_dx[b]);
      if (f.P[b] > 0.0) f.I[b] = f.gammadot[b] * params.diameter / std::sqrt(f.P[b] / params.density);
    }
}

}  // namespace

DerivedFields derive_fields(const CgAccumulators& acc, const FieldParams& params) {
  DerivedFields f;
  f.grid = acc.grid;
  f.samples = acc.samples;
  for (auto* vec : f.named_arrays()) vec->assign(acc.grid.size(), kNaN);
  mean_velocity_pass(acc, params, f);
  stress_pass(acc, f);
  gradient_pass(acc.grid, params, f);
  return f;
}

}  // namespace dem::analysis

// Owns: equi-inertial crossing search and the scalings of docs/MODEL.md's "paper's derived quantities".
// Not here: the fields they read.
#include "analysis/paper_quantities.hpp"

#include <cmath>
#include <limits>

namespace dem::analysis {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kEdgeTol = 1e-9;  // [1] x_bar = +-1 columns are in the central domain despite rounding
}  // namespace

std::vector<int> central_columns(const BinGrid& g) {
  std::vector<int> cols;
  for (int ix = 0; ix < g.nx; ++ix)
    if (std::fabs(2.0 * g.x_centre(ix) / g.orifice_width) <= 1.0 + kEdgeTol) cols.push_back(ix);
  return cols;
}

EquiCrossing find_equi_crossing(std::span<const double> y, std::span<const double> I, double I_star, double y_from,
                                double y_to) {
  auto usable = [&](std::size_t k) { return std::isfinite(I[k]) && I[k] > 0.0; };
  for (std::size_t k = 0; k + 1 < y.size(); ++k) {
    if (y[k + 1] > y_to) break;
    if (y[k] < y_from || !usable(k) || !usable(k + 1)) continue;
    if (I[k] >= I_star && I[k + 1] < I_star) {
      const double frac = (std::log(I[k]) - std::log(I_star)) / (std::log(I[k]) - std::log(I[k + 1]));
      return {y[k] + frac * (y[k + 1] - y[k]), static_cast<int>(k), frac};
    }
  }
  return {kNaN, -1, kNaN};
}

std::vector<EquiPoint> equi_inertial(const BinGrid& g, const std::vector<double>& I, const std::vector<double>& v,
                                     double gravity) {
  const std::vector<int> cols = central_columns(g);
  const double sqrt_gD = std::sqrt(gravity * g.orifice_width);
  std::vector<EquiPoint> out(kIStar.size() * cols.size());
  std::vector<double> ys(g.ny), Ic(g.ny);
  for (int iy = 0; iy < g.ny; ++iy) ys[iy] = g.y_centre(iy);
  for (std::size_t c = 0; c < cols.size(); ++c) {
    const int ix = cols[c];
    // Height of the column's minimum of I above the outlet [d]; -inf (nothing searched) when no I is finite.
    double top = -std::numeric_limits<double>::infinity(), I_min = std::numeric_limits<double>::infinity();
    for (int iy = 0; iy < g.ny; ++iy) {
      Ic[iy] = I[g.index(ix, iy)];
      if (ys[iy] >= 0.0 && std::isfinite(Ic[iy]) && Ic[iy] > 0.0 && Ic[iy] < I_min) { I_min = Ic[iy]; top = ys[iy]; }
    }
    const double v_o = v[g.index(ix, g.row_of_base())];
    for (std::size_t s = 0; s < kIStar.size(); ++s) {
      const EquiCrossing x = find_equi_crossing(ys, Ic, kIStar[s], 0.0, top);
      EquiPoint p{kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN};
      p.h_e = x.h;
      if (x.lower >= 0) {
        const double v0 = v[g.index(ix, x.lower)], v1 = v[g.index(ix, x.lower + 1)];
        p.v_e = v0 + x.frac * (v1 - v0);
        p.v_hat_e = p.h_e > 0.0 ? p.v_e / std::sqrt(gravity * p.h_e) : kNaN;
        p.v_bar_e = p.v_e / sqrt_gD;
        p.v_r = p.v_e - v_o;
        p.v_hat_r = p.h_e > 0.0 ? std::fabs(p.v_r) / std::sqrt(gravity * p.h_e) : kNaN;
        p.v_bar_r = std::fabs(p.v_r) / sqrt_gD;
      }
      out[s * cols.size() + c] = p;
    }
  }
  return out;
}

MeanSe mean_se(std::span<const double> values) {
  double sum = 0.0;
  int n = 0;
  for (double x : values)
    if (std::isfinite(x)) { sum += x; ++n; }
  if (n == 0) return {kNaN, kNaN, 0};
  const double mean = sum / n;
  if (n < 2) return {mean, kNaN, n};
  double ss = 0.0;
  for (double x : values)
    if (std::isfinite(x)) ss += (x - mean) * (x - mean);
  return {mean, std::sqrt(ss / (n - 1)) / std::sqrt(static_cast<double>(n)), n};
}

}  // namespace dem::analysis

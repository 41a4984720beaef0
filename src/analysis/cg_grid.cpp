// Owns: the grid extent and the accessible area of each bin.
// Not here: membership of grains (inline in cg_grid.hpp), accumulation.
#include "analysis/cg_grid.hpp"

#include <algorithm>
#include <limits>

namespace dem::analysis {
namespace {

double overlap(double a0, double a1, double b0, double b1) { return std::max(0.0, std::min(a1, b1) - std::max(a0, b0)); }
constexpr double kUnbounded = std::numeric_limits<double>::infinity();  // the silo is open upward, the channel downward

}  // namespace

BinGrid BinGrid::make(double w, double width, double orifice_width, double exit_depth, double y_top) {
  BinGrid g;
  g.w = w;
  g.width = width;
  g.orifice_width = orifice_width;
  g.exit_depth = exit_depth;
  const int k_max = static_cast<int>(std::floor(0.5 * width / w + 0.5));
  g.k_min = -k_max;
  g.nx = 2 * k_max + 1;
  g.l_min = static_cast<int>(std::floor(-exit_depth / w + 0.5));
  const int l_max = std::max(0, static_cast<int>(std::floor(y_top / w + 0.5)));
  g.ny = l_max - g.l_min + 1;
  return g;
}

double BinGrid::accessible_area(int ix, int iy) const {
  const double xc = x_centre(ix), yc = y_centre(iy), h = 0.5 * w;
  const double silo = overlap(xc - h, xc + h, -0.5 * width, 0.5 * width) * overlap(yc - h, yc + h, 0.0, kUnbounded);
  const double channel =
      overlap(xc - h, xc + h, -0.5 * orifice_width, 0.5 * orifice_width) * overlap(yc - h, yc + h, -kUnbounded, 0.0);
  return silo + channel;
}

bool BinGrid::compatible(const BinGrid& o) const {
  return w == o.w && k_min == o.k_min && nx == o.nx && l_min == o.l_min && width == o.width &&
         orifice_width == o.orifice_width && exit_depth == o.exit_depth;
}

}  // namespace dem::analysis

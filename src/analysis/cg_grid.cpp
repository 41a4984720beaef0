// Owns: the grid extent and the accessible area of each bin.
// Not here: membership of grains (inline in cg_grid.hpp), accumulation.
#include "analysis/cg_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

namespace dem::analysis {
namespace {

double overlap(double a0, double a1, double b0, double b1) { return std::max(0.0, std::min(a1, b1) - std::max(a0, b0)); }
constexpr double kUnbounded = std::numeric_limits<double>::infinity();  // the silo is open upward, the channel downward

}  // namespace

BinGrid BinGrid::make(double w, double width, double orifice_width, double exit_depth, double y_top,
                      double hopper_angle) {
  BinGrid g;
  g.w = w;
  g.width = width;
  g.orifice_width = orifice_width;
  g.exit_depth = exit_depth;
  g.hopper_angle = hopper_angle;
  const int k_max = static_cast<int>(std::floor(0.5 * width / w + 0.5));
  g.k_min = -k_max;
  g.nx = 2 * k_max + 1;
  g.l_min = static_cast<int>(std::floor(-exit_depth / w + 0.5));
  const int l_max = std::max(0, static_cast<int>(std::floor(y_top / w + 0.5)));
  g.ny = l_max - g.l_min + 1;
  return g;
}

namespace {

// Area of [x0, x1] x [y0, y1] above the floor f(x) = max(0, (|x| - D/2) tan a) (the hopper walls and, between
// their feet, y = 0) [d^2]: the integral of clamp(y1 - f(x), 0, y1 - y0), piecewise linear between the feet and
// the points where f crosses y0 and y1, so the trapezoid rule over those pieces is exact.
double area_above_hopper(double x0, double x1, double y0, double y1, double foot, double tan_a) {
  if (x1 <= x0) return 0.0;
  auto floor_at = [&](double x) { return std::max(0.0, (std::fabs(x) - foot) * tan_a); };
  auto height = [&](double x) { return std::clamp(y1 - std::max(y0, floor_at(x)), 0.0, y1 - y0); };
  std::vector<double> xs = {x0, x1};
  for (const double level : {0.0, y0, y1})
    if (level >= 0.0)
      for (const double side : {-1.0, 1.0}) xs.push_back(side * (foot + level / tan_a));
  std::sort(xs.begin(), xs.end());
  double area = 0.0;
  for (std::size_t k = 0; k + 1 < xs.size(); ++k) {
    const double a = std::max(x0, xs[k]), b = std::min(x1, xs[k + 1]);
    if (b > a) area += 0.5 * (height(a) + height(b)) * (b - a);
  }
  return area;
}

double hopper_tan(double degrees) { return std::tan(degrees * std::numbers::pi / 180.0); }

}  // namespace

bool BinGrid::below_walls(int ix, int iy) const {
  if (hopper_angle <= 0.0) return false;
  const double ax = std::fabs(x_centre(ix));
  const double yc = y_centre(iy);  // below y = 0 the accessible area (the exit channel alone) decides
  return yc >= 0.0 && ax > 0.5 * orifice_width && ax <= 0.5 * width &&
         yc < (ax - 0.5 * orifice_width) * hopper_tan(hopper_angle);
}

double BinGrid::accessible_area(int ix, int iy) const {
  const double xc = x_centre(ix), yc = y_centre(iy), h = 0.5 * w;
  const double silo =
      hopper_angle > 0.0
          ? area_above_hopper(std::max(xc - h, -0.5 * width), std::min(xc + h, 0.5 * width), yc - h, yc + h,
                              0.5 * orifice_width, hopper_tan(hopper_angle))
          : overlap(xc - h, xc + h, -0.5 * width, 0.5 * width) * overlap(yc - h, yc + h, 0.0, kUnbounded);
  const double channel =
      overlap(xc - h, xc + h, -0.5 * orifice_width, 0.5 * orifice_width) * overlap(yc - h, yc + h, -kUnbounded, 0.0);
  return silo + channel;
}

bool BinGrid::compatible(const BinGrid& o) const {
  return w == o.w && k_min == o.k_min && nx == o.nx && l_min == o.l_min && width == o.width &&
         orifice_width == o.orifice_width && exit_depth == o.exit_depth && hopper_angle == o.hopper_angle;
}

}  // namespace dem::analysis

// Owns: the paper's derived quantities from a set of fields: central-domain columns, outlet velocity,
// equi-inertial heights h_e (log-I interpolation) and v_e, v_hat_e, v_bar_e, v_r, v_hat_r, v_bar_r; the
// across-member mean and standard error. Not here: the fields themselves (derived_fields), files (tables).
#pragma once
#include <array>
#include <limits>
#include <span>
#include <vector>

#include "analysis/cg_grid.hpp"

namespace dem::analysis {

// docs/MODEL.md: the paper's ten I* values.
constexpr std::array<double, 10> kIStar = {0.0015, 0.0025, 0.005, 0.01, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3};

// Columns with |x_bar| = |2x/D| <= 1 (the central domain), left to right.
std::vector<int> central_columns(const BinGrid& g);

struct EquiCrossing {
  double h;      // height of the crossing [d]; NaN when I never falls to I* above y_from
  int lower;     // index of the bin centre just below it (-1 if none)
  double frac;   // (h - y[lower]) / (y[lower+1] - y[lower])
};
// Walking upward from the first y >= y_from, the first pair of consecutive entries (both finite, > 0, the
// upper one at y <= y_to) with I[k] >= I_star > I[k+1]; h by linear interpolation in log I between them
// (exact for exponential I(y)).
EquiCrossing find_equi_crossing(std::span<const double> y, std::span<const double> I, double I_star,
                                double y_from = 0.0, double y_to = std::numeric_limits<double>::infinity());


struct EquiPoint {
  double h_e, v_e, v_hat_e, v_bar_e, v_r, v_hat_r, v_bar_r;
};
constexpr int kEquiQuantities = 7;
constexpr std::array<const char*, kEquiQuantities> kEquiNames = {"h_e", "v_e", "v_hat_e", "v_bar_e",
                                                                 "v_r", "v_hat_r", "v_bar_r"};
inline double equi_get(const EquiPoint& p, int k) {
  const double v[kEquiQuantities] = {p.h_e, p.v_e, p.v_hat_e, p.v_bar_e, p.v_r, p.v_hat_r, p.v_bar_r};
  return v[k];
}

// For one member's fields (I and |v| per bin on grid g): result[i_star * cols.size() + c] for every I* and
// central column c, searched from y = 0 up to the column's minimum of I (at y >= 0). Above that minimum I
// rises again only towards the free surface, where P -> 0; its noisy up-and-down there would otherwise be
// taken for the curve (seen at H = 250: a spurious h_e ~ 247 for I* = 0.3). The first downward crossing
// below the minimum is never cut off: I must fall below I* before (or at) its minimum. v_e is |v|
// interpolated linearly in y between the same two bin centres; v_o is |v| in the base row of the same
// column; v_r = v_e - v_o.
std::vector<EquiPoint> equi_inertial(const BinGrid& g, const std::vector<double>& I, const std::vector<double>& v,
                                     double gravity);

struct MeanSe {
  double mean, se;  // se = sd / sqrt(n) over the finite values (n - 1 in sd); NaN when n < 2
  int n;            // finite values used
};
MeanSe mean_se(std::span<const double> values);

}  // namespace dem::analysis

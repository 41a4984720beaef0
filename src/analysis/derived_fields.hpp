// Owns: DerivedFields, everything computed from the accumulators at the end: mean velocity, area fraction,
// collisional + streaming stress, P, velocity gradient, shear rate, I, mu, granular temperature, trust mask.
// Not here: the sums (cg_accumulators), the paper's curves (paper_quantities), files.
#pragma once
#include <cstdint>
#include <vector>

#include "analysis/cg_accumulators.hpp"

namespace dem::analysis {

struct FieldParams {
  double diameter = 1.0;     // d in I = gammadot d / sqrt(P / rho) [d]
  double density = 1.0;      // rho [per unit area]
  double gravity = 1.0;      // g [g]
  int64_t min_samples = 20;  // a bin with fewer grain-samples is untrusted: NaN everywhere
};

struct DerivedFields {
  BinGrid grid;
  int64_t samples = 0;
  // One value per bin, row-major (iy, ix). Untrusted bins (too few samples, outside the silo, or centred below a
  // hopper wall: BinGrid::below_walls) hold NaN in every field except n_samples.
  std::vector<double> n_samples;                // grain-samples [1]
  std::vector<double> trusted;                  // 1 trusted, 0 not
  std::vector<double> phi;                      // area fraction [1]
  std::vector<double> vx, vy, v;                // number-averaged mean velocity, |v| [sqrt(g d)]
  std::vector<double> sc_xx, sc_xy, sc_yx, sc_yy;  // collisional stress sigma_c[a][b] = sum f_a b_b / A [rho g d]
  std::vector<double> ss_xx, ss_xy, ss_yy;      // streaming stress (symmetric) [rho g d]
  std::vector<double> s_xx, s_xy, s_yx, s_yy;   // total stress, compression positive [rho g d]
  std::vector<double> P;                        // tr(sigma)/2 [rho g d]
  std::vector<double> tau;                      // sqrt(((s_xx - s_yy)/2)^2 + sym(s_xy)^2) [rho g d]
  std::vector<double> mu;                       // tau / P [1]
  std::vector<double> dvx_dx, dvx_dy, dvy_dx, dvy_dy;  // grad v by central differences [sqrt(g/d)]
  std::vector<double> gammadot;                 // sqrt(2 D:D) [sqrt(g/d)]
  std::vector<double> I;                        // inertial number [1]
  std::vector<double> T;                        // granular temperature sum m |u'|^2 / (2 sum m) [g d]

  struct Named {
    const char* name;
    const char* units;
    const std::vector<double>* data;
  };
  std::vector<Named> named() const;  // every field, for fields.h5
  std::vector<std::vector<double>*> named_arrays();  // the same fields, in named()'s order, to fill
};

DerivedFields derive_fields(const CgAccumulators& acc, const FieldParams& params);

}  // namespace dem::analysis

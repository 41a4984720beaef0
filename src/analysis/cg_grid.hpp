// Owns: BinGrid, the square coarse-graining bins (centres x = k w, y = l w; the orifice centre and the base row are
// bin centres), Heaviside membership, each bin's accessible area and the hopper mask. Not here: sums (cg_accumulators).
#pragma once
#include <cmath>
#include <cstddef>

namespace dem::analysis {

struct BinGrid {
  double w = 1.0;               // bin width [d]
  int k_min = 0, nx = 0;        // columns k = k_min .. k_min + nx - 1, centre x = k w
  int l_min = 0, ny = 0;        // rows l = l_min .. l_min + ny - 1, centre y = l w (l = 0: the base row)
  double width = 40.0;          // W [d], side walls at x = +-W/2
  double orifice_width = 14.0;  // D [d], base open for |x| < D/2
  double exit_depth = 5.0;      // [d] grains below y = -exit_depth have left
  double hopper_angle = 0.0;    // [deg] silo.hopper_angle: the base halves rise from (+-D/2, 0); 0: flat base

  // Columns cover [-W/2, W/2], rows [-exit_depth, y_top] (each edge in the bin that holds it).
  static BinGrid make(double w, double width, double orifice_width, double exit_depth, double y_top,
                      double hopper_angle = 0.0);

  std::size_t size() const { return static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny); }
  std::size_t index(int ix, int iy) const { return static_cast<std::size_t>(iy) * nx + ix; }
  double x_centre(int ix) const { return (k_min + ix) * w; }
  double y_centre(int iy) const { return (l_min + iy) * w; }
  int row_of_base() const { return -l_min; }  // iy of the row centred on y = 0
  // Heaviside membership |x - x_b| <= w/2: the nearest centre (a point exactly on a bin edge, a set of
  // measure zero, goes to the upper bin so each grain is counted once). -1 when outside the grid.
  int column_of(double x) const {
    const int ix = static_cast<int>(std::floor(x / w + 0.5)) - k_min;
    return (ix >= 0 && ix < nx) ? ix : -1;
  }
  int row_of(double y) const {
    const int iy = static_cast<int>(std::floor(y / w + 0.5)) - l_min;
    return (iy >= 0 && iy < ny) ? iy : -1;
  }
  // Area of the bin that grains can occupy [d^2]: the part inside the silo (|x| <= W/2, above the base or the
  // hopper walls) plus the part of the exit channel below the orifice (|x| < D/2, y < 0). Stresses and phi
  // divide by it.
  double accessible_area(int ix, int iy) const;
  // True when the bin's centre (at y >= 0) lies below a hopper wall (in the solid under it): the bin is masked, untrusted
  // and NaN in every field like a bin outside the silo. Bins centred on or above a wall keep their values, on
  // their accessible area (as the bins centred on the side walls and the base do).
  bool below_walls(int ix, int iy) const;
  // Same columns, bin width, geometry and lowest row (members differ only in their top row).
  bool compatible(const BinGrid& o) const;
};

}  // namespace dem::analysis

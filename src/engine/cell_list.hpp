// Owns: the sorted cell list (counting sort of grains into cells, arrays permuted into cell order) and
// the half Verlet neighbour list built from it, with its skin and rebuild test. Not here: forces.
#pragma once
#include <cstdint>
#include <vector>
#include "core/aligned.hpp"
#include "engine/particles.hpp"
#include "engine/silo_geometry.hpp"

namespace dem {

constexpr double kCellSizeFactor = 1.0;  // [1] cell edge / (d_max + skin); below 1, contacts are missed

// Half list in CSR form: pairs (i, neighbors[k]) for k in [offsets[i], offsets[i+1]), each pair once, j > i
// in memory order after the sort. Cutoff r_i + r_j + skin.
struct NeighborList {
  std::vector<uint32_t> offsets;           // size N+1
  AlignedVector<uint32_t> neighbors;       // j indices
  AlignedVector<uint32_t> pair_i;          // i of each entry of neighbors (its CSR row), for pair-streaming kernels
  std::vector<uint32_t> wall_candidates;   // grains within d_max/2 + skin of a wall, base or edge
  AlignedVector<double> x_at_build, y_at_build;
  double skin = 0.2;
  int64_t builds = 0;

  std::size_t pair_count() const { return neighbors.size(); }
  // The rebuild rule, in one place. A list is usable for n grains when it was built for n; it is stale once
  // some grain moved more than skin/2 since the build, i.e. when the largest squared displacement exceeds
  // (skin/2)^2. The step finds that maximum in its fused kick-drift pass (integrator.cpp), needs_rebuild in
  // a pass of its own; both measure a grain's move with moved_sq.
  bool built_for(std::size_t n) const { return x_at_build.size() == n; }
  bool stale(double max_moved_sq) const { return max_moved_sq > 0.25 * skin * skin; }
  static double moved_sq(double x, double y, double xb, double yb) {
    const double dx = x - xb, dy = y - yb;
    return dx * dx + dy * dy;
  }
  // !built_for(p.size()) || stale(largest moved_sq over p's grains).
  bool needs_rebuild(const ParticleArrays& p) const;
};

struct CellGrid {
  double x0, y0;    // lower-left corner [d]
  double cell;      // edge [d]
  int nx, ny;
  std::vector<uint32_t> cell_start;  // size nx*ny+1, after the sort
};

// Sorts p into cell order (permuting every array), then builds the half neighbour list and the wall
// candidate list. d_max: largest diameter. O(N).
void build_neighbor_list(ParticleArrays& p, const SiloGeometry& g, double d_max, double skin,
                         NeighborList& nl, CellGrid& grid);

}  // namespace dem

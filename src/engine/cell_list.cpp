// Owns: counting sort into cells and the half-stencil neighbour-list build.
// Not here: the rebuild policy's caller (simulation.cpp).
#include "engine/cell_list.hpp"

#include <algorithm>
#include <cmath>

namespace dem {

bool NeighborList::needs_rebuild(const ParticleArrays& p) const {
  if (!built_for(p.size())) return true;
  const std::size_t n = p.size();
  const double* x = p.x.data();
  const double* y = p.y.data();
  const double* xb = x_at_build.data();
  const double* yb = y_at_build.data();
  double max_sq = 0.0;
#pragma omp simd reduction(max : max_sq)
  for (std::size_t i = 0; i < n; ++i) {
    const double d2 = moved_sq(x[i], y[i], xb[i], yb[i]);
    max_sq = d2 > max_sq ? d2 : max_sq;
  }
  return stale(max_sq);
}

namespace {

// The cells (side kCellSizeFactor (d_max + skin)) over the silo's width and the grains' height, the exit below.
void size_grid(const ParticleArrays& p, const SiloGeometry& g, double d_max, double skin, CellGrid& grid) {
  double ymin = -g.exit_depth - d_max, ymax = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    ymin = std::min(ymin, p.y[i]);
    ymax = std::max(ymax, p.y[i]);
  }
  grid.cell = kCellSizeFactor * (d_max + skin);
  grid.x0 = -0.5 * g.width - d_max;
  grid.y0 = ymin - 1e-9;
  grid.nx = std::max(1, static_cast<int>(std::ceil((g.width + 2.0 * d_max) / grid.cell)));
  grid.ny = std::max(1, static_cast<int>(std::ceil((ymax - grid.y0) / grid.cell)) + 1);
}

// Counting sort: every particle array permuted into cell order, grid.cell_start the first grain of each cell.
void sort_into_cells(ParticleArrays& p, CellGrid& grid) {
  const std::size_t n = p.size();
  const int ncell = grid.nx * grid.ny;
  std::vector<uint32_t> cell_of(n);
  for (std::size_t i = 0; i < n; ++i) {
    const int cx = std::clamp(static_cast<int>((p.x[i] - grid.x0) / grid.cell), 0, grid.nx - 1);
    const int cy = std::clamp(static_cast<int>((p.y[i] - grid.y0) / grid.cell), 0, grid.ny - 1);
    cell_of[i] = static_cast<uint32_t>(cy * grid.nx + cx);
  }
  grid.cell_start.assign(ncell + 1, 0);
  for (std::size_t i = 0; i < n; ++i) ++grid.cell_start[cell_of[i] + 1];
  for (int c = 0; c < ncell; ++c) grid.cell_start[c + 1] += grid.cell_start[c];
  std::vector<uint32_t> order(n);
  {
    std::vector<uint32_t> fill(grid.cell_start.begin(), grid.cell_start.end() - 1);
    for (std::size_t i = 0; i < n; ++i) order[fill[cell_of[i]]++] = static_cast<uint32_t>(i);
  }
  p.permute(order);
}

// The CSR half list of the sorted grains and their wall candidates: same cell (j > i) and the forward half
// stencil (+1,0), (-1,+1), (0,+1), (+1,+1).
void fill_half_list(const ParticleArrays& p, const SiloGeometry& g, double skin, const CellGrid& grid,
                    NeighborList& nl) {
  nl.skin = skin;
  nl.offsets.assign(p.size() + 1, 0);
  nl.neighbors.clear();
  nl.pair_i.clear();
  nl.wall_candidates.clear();
  static constexpr int kStencil[4][2] = {{1, 0}, {-1, 1}, {0, 1}, {1, 1}};
  for (int cy = 0; cy < grid.ny; ++cy) {
    for (int cx = 0; cx < grid.nx; ++cx) {
      const int c = cy * grid.nx + cx;
      for (uint32_t i = grid.cell_start[c]; i < grid.cell_start[c + 1]; ++i) {
        const double xi = p.x[i], yi = p.y[i], ri = p.radius[i];
        auto consider = [&](uint32_t j) {
          const double dx = xi - p.x[j], dy = yi - p.y[j];
          const double cut = ri + p.radius[j] + skin;
          if (dx * dx + dy * dy < cut * cut) {
            nl.neighbors.push_back(j);
            nl.pair_i.push_back(i);
          }
        };
        for (uint32_t j = i + 1; j < grid.cell_start[c + 1]; ++j) consider(j);
        for (const auto& s : kStencil) {
          const int ox = cx + s[0], oy = cy + s[1];
          if (ox < 0 || ox >= grid.nx || oy >= grid.ny) continue;
          const int o = oy * grid.nx + ox;
          for (uint32_t j = grid.cell_start[o]; j < grid.cell_start[o + 1]; ++j) consider(j);
        }
        nl.offsets[i + 1] = static_cast<uint32_t>(nl.neighbors.size());
        if (g.near_wall(xi, yi, ri, skin)) nl.wall_candidates.push_back(i);
      }
    }
  }
}

}  // namespace

void build_neighbor_list(ParticleArrays& p, const SiloGeometry& g, double d_max, double skin, NeighborList& nl,
                         CellGrid& grid) {
  size_grid(p, g, d_max, skin, grid);
  sort_into_cells(p, grid);
  fill_half_list(p, g, skin, grid, nl);
  nl.x_at_build.assign(p.x.begin(), p.x.end());
  nl.y_at_build.assign(p.y.begin(), p.y.end());
  ++nl.builds;
}

}  // namespace dem

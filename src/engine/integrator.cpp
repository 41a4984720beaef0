// Owns: the velocity-Verlet loops: elementwise SoA loops, vectorised, OpenMP over grains (so bitwise alike at any
// thread count). Not here: the step order (simulation.cpp).
// No FMA contraction: every clone below (and every CPU) then rounds exactly as the baseline build does.
// finite-math-only, no-signed-zeros: they let kick_drift_reset's min/max scan (and so its whole loop) vectorise.
// Neither changes a finite result of this file: no reassociation is allowed, no arithmetic here has a zero
// constant operand, and a NaN (a broken state, the guards' business) never won the ?: scan either.
#pragma GCC optimize("fp-contract=off", "finite-math-only", "no-signed-zeros")
#include "engine/integrator.hpp"

#include "engine/cell_list.hpp"

#include <omp.h>

#include <algorithm>
#include <limits>

#include "core/branch_stats.hpp"

namespace dem {

namespace {
// Each loop is compiled for AVX-512, AVX2 and baseline x86-64, picked at load time by the CPU (GCC function
// multi-versioning): one binary for any x86-64, and no ISA flags on this file. The arithmetic has no
// reductions across grains, so every version gives bitwise the same state.
// Clang (the sanitizer and fuzz builds) gets the baseline loop only: clang 14 given target_clones on a
// function declared before without it (the header) silently emits the first clone alone (AVX-512: SIGILL on
// an AVX2 CPU), and with -fsanitize=thread it instruments the ifunc resolver, which then crashes at load,
// before the TSan runtime is up. The loops' threading, what the sanitizers check, is the same in every clone.
#if defined(__clang__)
#define DEM_INTEGRATOR_CLONES
#else
#define DEM_INTEGRATOR_CLONES __attribute__((target_clones("arch=x86-64-v4", "avx2", "default")))
#endif
// [grains] below this per thread, a fork/join (~1-2 us) costs more than the loop it splits
constexpr std::size_t kMinGrainsPerThread = 4096;
int loop_threads(std::size_t n, int max) {
  const int by_size = static_cast<int>(n / kMinGrainsPerThread);
  return by_size < 1 ? 1 : (by_size < max ? by_size : max);
}
}  // namespace

// The drift scan's min/max reductions vectorise only when GCC may assume finite values and ignore the sign of
// zero (without, every clone of this loop ran scalar: 16 arrays a grain, one at a time). Neither changes a
// finite result here: no reassociation is allowed, the loop has no zero constant in its arithmetic, and a
// NaN (a broken state, the guards' business) was never a minimum or a maximum of the ?: scan either.
DEM_INTEGRATOR_CLONES DriftScan kick_drift_reset(ParticleArrays& p, double dt, double gravity, const double* xb,
                                                  const double* yb, int max_threads) {
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(p.size());
  const double h = 0.5 * dt;
  double *x = p.x.data(), *y = p.y.data(), *vx = p.vx.data(), *vy = p.vy.data(), *w = p.omega.data();
  double *fx = p.fx.data(), *fy = p.fy.data(), *t = p.torque.data();
  double *fxo = p.fx_old.data(), *fyo = p.fy_old.data(), *to = p.torque_old.data();
  const double *im = p.inv_mass.data(), *ij = p.inv_inertia.data(), *m = p.mass.data();
  double y_min = std::numeric_limits<double>::infinity();
  double disp_sq = 0.0;
  // No branch in the loop (a conditional reduction keeps GCC from vectorising it): without a build the scan
  // measures against the new positions themselves, and the result is set below.
  const double* xr = xb ? xb : x;
  const double* yr = xb ? yb : y;
  const int threads = loop_threads(p.size(), max_threads);
  if (threads > 1) branch_stats::record(branch_stats::Branch::kDriftThreaded, threads);
#pragma omp parallel for simd schedule(static) num_threads(threads) reduction(min : y_min) reduction(max : disp_sq) if (parallel : threads > 1)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const double ax = fx[i] * im[i], ay = fy[i] * im[i];
    x[i] += dt * (vx[i] + h * ax);
    y[i] += dt * (vy[i] + h * ay);
    vx[i] += dt * ax;
    vy[i] += dt * ay;
    w[i] += dt * t[i] * ij[i];
    fxo[i] = fx[i];
    fyo[i] = fy[i];
    to[i] = t[i];
    fx[i] = 0.0;
    fy[i] = -m[i] * gravity;
    t[i] = 0.0;
    // The scan, one test written two ways (identical results for finite values): clang 14 at -O1 and up
    // miscompiles the ?: form of a min reduction in `parallel for simd` (the minimum is lost, even at one
    // thread: exits went unhandled in the TSan build), so clang gets std::min/max; GCC vectorises only the
    // ?: form (with std::min every clone ran scalar), under this file's finite-math-only/no-signed-zeros.
    const double d2 = NeighborList::moved_sq(x[i], y[i], xr[i], yr[i]);
#if defined(__clang__)
    y_min = std::min(y_min, y[i]);
    disp_sq = std::max(disp_sq, d2);
#else
    y_min = y[i] < y_min ? y[i] : y_min;
    disp_sq = d2 > disp_sq ? d2 : disp_sq;
#endif
  }
  if (!xb) disp_sq = std::numeric_limits<double>::infinity();
  return {y_min, disp_sq};
}

DEM_INTEGRATOR_CLONES void kick(ParticleArrays& p, double dt, int max_threads) {
  const std::size_t n = p.size();
  const double h = 0.5 * dt;
  double *vx = p.vx.data(), *vy = p.vy.data(), *w = p.omega.data();
  const double *fx = p.fx.data(), *fy = p.fy.data(), *t = p.torque.data();
  const double *fxo = p.fx_old.data(), *fyo = p.fy_old.data(), *to = p.torque_old.data();
  const double *im = p.inv_mass.data(), *ij = p.inv_inertia.data();
  const int threads = loop_threads(n, max_threads);
  if (threads > 1) branch_stats::record(branch_stats::Branch::kKickThreaded, threads);
#pragma omp parallel for simd schedule(static) num_threads(threads) if (parallel : threads > 1)
  for (std::size_t i = 0; i < n; ++i) {
    vx[i] += h * (fx[i] - fxo[i]) * im[i];
    vy[i] += h * (fy[i] - fyo[i]) * im[i];
    w[i] += h * (t[i] - to[i]) * ij[i];
  }
}

void reset_forces(ParticleArrays& p, double gravity) {
  const std::size_t n = p.size();
  double *fx = p.fx.data(), *fy = p.fy.data(), *t = p.torque.data();
  double *fxo = p.fx_old.data(), *fyo = p.fy_old.data(), *to = p.torque_old.data();
  const double* m = p.mass.data();
#pragma omp simd
  for (std::size_t i = 0; i < n; ++i) {
    fxo[i] = fx[i];
    fyo[i] = fy[i];
    to[i] = t[i];
    fx[i] = 0.0;
    fy[i] = -m[i] * gravity;
    t[i] = 0.0;
  }
}

double kinetic_energy(const ParticleArrays& p) {
  double e = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double inertia = 1.0 / p.inv_inertia[i];
    e += 0.5 * p.mass[i] * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i]) + 0.5 * inertia * p.omega[i] * p.omega[i];
  }
  return e;
}

}  // namespace dem

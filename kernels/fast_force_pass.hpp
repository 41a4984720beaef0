// Owns: the fast tier's SIMD force pass, written once over the wide operations (W) of an ISA file: the force law
// of contact_model.hpp rearranged for speed (FMA, one division per normal and one per tangential force).
// Not here: the reference tier's pass (simd_force_pass.hpp, bitwise the scalar kernel), intrinsics, blocks.
//
// Same model as contact_force(), other rounding: the operation order below is not the reference's, so each
// contact's force agrees with it to a few ulp (tests/kernels/test_fast_tier.cpp states and checks the bound).
// Rearrangements, each exact in real arithmetic:
//  - n = (dx, dy) / |x_i - x_j| by one reciprocal and two products (the reference divides twice);
//  - F_t = -min(eta_t |v_t|, mu |F_n|) v_t / |v_t| = -min(eta_t, mu |F_n| / |v_t|) v_t: one division, and none
//    where v_t = 0 (there F_t = 0, as in the reference);
//  - a*b + c written as fused multiply-adds (one rounding instead of two).
// The radii come from the distance pass (ContactBlock::ri, rj: PairStages::carry_radii), the i-side fields through
// W::gather_rows (rows are sorted within a block: an ISA may read them as a window instead of a gather).
// Deterministic: the same instructions in the same order for a given input, whatever the thread count.
#pragma once
#include <cstdint>

#include "kernels/pair_pipeline.hpp"

namespace dem::kernels {
namespace {

// W adds to simd_force_pass.hpp's operations: fmadd(a, b, c) = a b + c and fnmadd(a, b, c) = c - a b (one
// rounding each), min(a, b) (both finite here), gather_rows(base, idx, n): base[idx[l]] for a sorted idx; on masks,
// and_(a, b), all_lanes(), all_of(counted, m): m holds in every lane of counted.
// The force of W::kLanes contacts: the fast law, written once for the block pass below and a fused stage
// (avx512.cpp's). ri, rj, wi, wj: radii and spins; vrx, vry: v_i - v_j; rsq, dx, dy as the distance pass made them;
// counted: the lanes whose results are used (the others may take the slower branch's values or not).
constexpr double kStickMargin = 1e-9;  // [1] relative margin of the sticking test in fast_force

template <class W>
struct FastForceConstants {
  typename W::V k_n, mu, eta_t_ratio, zero, one, stick_margin;
  explicit FastForceConstants(const ContactParams& cp)
      : k_n(W::set1(cp.k_n)), mu(W::set1(cp.mu_p)), eta_t_ratio(W::set1(cp.eta_t_ratio)), zero(W::set1(0.0)),
        one(W::set1(1.0)), stick_margin(W::set1(1.0 + kStickMargin)) {}
};
template <class W>
struct FastForce {
  typename W::V fx, fy, ti, tj;  // force on i from j; ti = -r_i (n x F_t)_z, tj = -r_j (n x F_t)_z
};

template <class W>
FastForce<W> fast_force(const FastForceConstants<W>& k, bool clip_normal, typename W::V ri, typename W::V rj,
                        typename W::V wi, typename W::V wj, typename W::V vrx, typename W::V vry, typename W::V rsq,
                        typename W::V dx, typename W::V dy, typename W::V eta_n, typename W::M counted) {
  using V = typename W::V;
  const V dist = W::sqrt(rsq);
  const V inv_dist = W::div(k.one, dist);
  const V nx = W::mul(dx, inv_dist), ny = W::mul(dy, inv_dist);
  const V delta = W::sub(W::add(ri, rj), dist);
  const V w_sum = W::fmadd(wi, ri, W::mul(wj, rj));
  // contact-point relative velocity, its normal and tangential parts
  const V ux = W::fmadd(w_sum, ny, vrx);
  const V uy = W::fnmadd(w_sum, nx, vry);
  const V vn = W::fmadd(ux, nx, W::mul(uy, ny));
  V f_n = W::fnmadd(eta_n, vn, W::mul(k.k_n, delta));
  if (clip_normal) f_n = W::select(W::lt(f_n, k.zero), k.zero, f_n);
  const V vtx = W::fnmadd(vn, nx, ux);
  const V vty = W::fnmadd(vn, ny, uy);
  const V vt_sq = W::fmadd(vtx, vtx, W::mul(vty, vty));
  const V cap = W::mul(k.mu, W::abs(f_n)), eta_t = W::mul(k.eta_t_ratio, eta_n);
  // F_t / |v_t| = min(eta_t, mu |F_n| / |v_t|), zero where v_t = 0. Where every counted lane sticks, clearly
  // (cap^2 > (1 + kStickMargin) eta_t^2 v_t^2 > 0), the min is eta_t: no square root or division needed, and the
  // same bits (a few roundings move each side by < 1e-15 relative; the margin is 1e-9, so the rounded quotient
  // below would exceed eta_t too). The divider is what the pass waits on (docs/PERFORMANCE.md, 2026-12-24).
  const typename W::M sticks = W::gt(W::mul(cap, cap), W::mul(W::mul(k.stick_margin, W::mul(eta_t, eta_t)), vt_sq));
  V ft_per_vt = eta_t;
  if (!W::all_of(counted, W::and_(sticks, W::gt(vt_sq, k.zero)))) {
    const V vt = W::sqrt(vt_sq);
    ft_per_vt = W::min(W::div_or_zero(W::gt(vt, k.zero), cap, vt), eta_t);
  }
  const V ftx = W::neg(W::mul(ft_per_vt, vtx));
  const V fty = W::neg(W::mul(ft_per_vt, vty));
  const V t_cross = W::fnmadd(ny, ftx, W::mul(nx, fty));
  return {W::fmadd(f_n, nx, ftx), W::fmadd(f_n, ny, fty), W::neg(W::mul(ri, t_cross)), W::neg(W::mul(rj, t_cross))};
}

template <class W>
void fast_contact_forces(const ForceInputs& in, const ContactParams& cp, ContactBlock& b, uint32_t nc) {
  using V = typename W::V;
  constexpr uint32_t L = W::kLanes;
  const FastForceConstants<W> k(cp);
  for (uint32_t c = 0; c < nc; c += L) {
    const uint32_t *vi = b.ci + c, *vj = b.cj + c;
    const V vrx = W::sub(W::gather_rows(in.vx, vi, in.n), W::gather(in.vx, vj));
    const V vry = W::sub(W::gather_rows(in.vy, vi, in.n), W::gather(in.vy, vj));
    // eta_n: normal_damping() of the pair, kept per list entry
    const FastForce<W> f = fast_force<W>(k, cp.clip_normal, W::load(b.ri + c), W::load(b.rj + c),
                                         W::gather_rows(in.omega, vi, in.n), W::gather(in.omega, vj), vrx, vry,
                                         W::load(b.rsq + c), W::load(b.dx + c), W::load(b.dy + c),
                                         W::gather(in.eta_n, b.ck + c), W::all_lanes());
    W::store(b.fx + c, f.fx);
    W::store(b.fy + c, f.fy);
    W::store(b.ti + c, f.ti);
    W::store(b.tj + c, f.tj);
  }
}

}  // namespace
}  // namespace dem::kernels

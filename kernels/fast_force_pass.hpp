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
// rounding each), min(a, b) (both finite here), gather_rows(base, idx, n): base[idx[l]] for a sorted idx.
template <class W>
void fast_contact_forces(const ForceInputs& in, const ContactParams& cp, ContactBlock& b, uint32_t nc) {
  using V = typename W::V;
  constexpr uint32_t L = W::kLanes;
  const V k_n = W::set1(cp.k_n), mu = W::set1(cp.mu_p), eta_t_ratio = W::set1(cp.eta_t_ratio);
  const V zero = W::set1(0.0), one = W::set1(1.0);
  for (uint32_t c = 0; c < nc; c += L) {
    const uint32_t *vi = b.ci + c, *vj = b.cj + c;
    const V ri = W::load(b.ri + c), rj = W::load(b.rj + c);
    const V wi = W::gather_rows(in.omega, vi, in.n), wj = W::gather(in.omega, vj);
    const V vrx = W::sub(W::gather_rows(in.vx, vi, in.n), W::gather(in.vx, vj));
    const V vry = W::sub(W::gather_rows(in.vy, vi, in.n), W::gather(in.vy, vj));
    const V dist = W::sqrt(W::load(b.rsq + c));
    const V inv_dist = W::div(one, dist);
    const V nx = W::mul(W::load(b.dx + c), inv_dist), ny = W::mul(W::load(b.dy + c), inv_dist);
    const V delta = W::sub(W::add(ri, rj), dist);
    const V w_sum = W::fmadd(wi, ri, W::mul(wj, rj));
    // contact-point relative velocity, its normal and tangential parts
    const V ux = W::fmadd(w_sum, ny, vrx);
    const V uy = W::fnmadd(w_sum, nx, vry);
    const V vn = W::fmadd(ux, nx, W::mul(uy, ny));
    const V eta_n = W::gather(in.eta_n, b.ck + c);  // normal_damping() of the pair, kept per list entry
    V f_n = W::fnmadd(eta_n, vn, W::mul(k_n, delta));
    if (cp.clip_normal) f_n = W::select(W::lt(f_n, zero), zero, f_n);
    const V vtx = W::fnmadd(vn, nx, ux);
    const V vty = W::fnmadd(vn, ny, uy);
    const V vt = W::sqrt(W::fmadd(vtx, vtx, W::mul(vty, vty)));
    // F_t / |v_t| = min(eta_t, mu |F_n| / |v_t|), zero where v_t = 0
    const V cap_per_vt = W::div_or_zero(W::gt(vt, zero), W::mul(mu, W::abs(f_n)), vt);
    const V ft_per_vt = W::min(cap_per_vt, W::mul(eta_t_ratio, eta_n));
    const V ftx = W::neg(W::mul(ft_per_vt, vtx));
    const V fty = W::neg(W::mul(ft_per_vt, vty));
    const V t_cross = W::fnmadd(ny, ftx, W::mul(nx, fty));
    W::store(b.fx + c, W::fmadd(f_n, nx, ftx));
    W::store(b.fy + c, W::fmadd(f_n, ny, fty));
    W::store(b.ti + c, W::neg(W::mul(ri, t_cross)));
    W::store(b.tj + c, W::neg(W::mul(rj, t_cross)));
  }
}

}  // namespace
}  // namespace dem::kernels

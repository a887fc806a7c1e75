#pragma once
// What every cone family of the primal-dual method offers, in the terms of
// Clarabel's cone trait. A family owns the blocks of one kind, their
// Nesterov-Todd scalings and their scratch, and works on its own entries of
// the concatenated ("flat") vectors s, z, lambda, ... that the method keeps:
//
//   margin(v)              smallest eigenvalue of any of its blocks at v
//   shift(v, t)            v + t e (e: each block's identity)
//   update_scaling(s, z)   W with W z = W^-T s = lambda, and lambda (the
//                          composite also scales h and r3 in the same walk)
//   mul_w_inv_t(v, out)    W^-T v (the primal side: ds~, h~, r3~, U~)
//   mul_w_inv(v, out)      W^-1 v (the dual side: dz from dz~)
//   inverse_step(ds~, dz~) 1 / (the largest alpha keeping lambda + alpha ds~
//                          and lambda + alpha dz~ in the cone), <= 0 where
//                          every alpha does
//   scaled_inverse_step(ds, dz~)  ds~ = W^-T ds and dz = W^-1 dz~, then
//                          inverse_step(ds~, dz~), in one walk
//   combined_shift(...)    xi = lambda \ (sigma mu e - lambda o lambda
//                          - ds~_a o dz~_a), Mehrotra's corrected target
//
// Measuring steps from lambda in the scaled space holds for every family:
// W^-T maps the cone onto itself, so s + alpha ds stays in it exactly when
// lambda + alpha ds~ does. Private to the solver.

namespace grasplmi::solver::detail {

/// A block's place among the families: which family, and its index there
/// (for a scalar, its entry).
struct ConeRef {
  enum Family { nonnegative, second_order, semidefinite } family;
  int index;
};

}  // namespace grasplmi::solver::detail

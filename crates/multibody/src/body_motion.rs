//! The recursive forward pass: every body's twist u and, with p' = 0, its bias acceleration
//! J̇ p (Featherstone's velocity and acceleration recursion, in body frames):
//!
//! u_b = Ad_{G⁻¹} u_parent + V_rel,  a_b = Ad_{G⁻¹} a_parent + [u_b, V_rel] + V̇_rel,
//!
//! where G = L·X(q) is the link and V_rel = Σ eᵢ(q) pᵢ the twist it adds. Only the link's own
//! small columns eᵢ are differentiated, so the cost and the size of the result grow linearly
//! along a chain, where differentiating the whole twist u_b along q' would not.

use std::collections::BTreeMap;

use poincare_cas::Expr;

use crate::equations::time_derivative;
use crate::se3::{add6, bracket};
use crate::simplify::simplify_small;
use crate::system::MultibodySystem;
use crate::system_kinematics::SystemKinematics;

/// The twist and the bias acceleration of one body frame (body axes, at its origin).
#[derive(Clone, Debug)]
pub(crate) struct BodyMotion {
    /// `u = J p`.
    pub twist: [Expr; 6],
    /// `J̇ p`, the acceleration when p' = 0.
    pub bias: [Expr; 6],
}

/// The motion of every body, parents first; `qdot` is q' = V(q) p.
pub(crate) fn body_motions(
    sys: &MultibodySystem,
    kin: &SystemKinematics,
    qdot: &[Expr],
) -> BTreeMap<u32, BodyMotion> {
    let zero = [Expr::zero(); 6];
    let mut out: BTreeMap<u32, BodyMotion> = BTreeMap::new();
    for b in &sys.order {
        let link = &kin.links[b];
        let (u_parent, a_parent) = out.get(&link.parent).map_or((zero, zero), |m| (m.twist, m.bias));
        let mut rel = zero;
        let mut rate = zero;
        for (i, e) in &link.local {
            let pi = kin.p[*i];
            for r in 0..6 {
                rel[r] = rel[r] + e[r] * pi;
                rate[r] = rate[r] + time_derivative(e[r], &kin.q, qdot) * pi;
            }
        }
        let twist = add6(&link.g.ad_inv(&u_parent), &rel).map(simplify_small);
        let carried = add6(&link.g.ad_inv(&a_parent), &bracket(&twist, &rel));
        let bias = add6(&carried, &rate).map(simplify_small);
        out.insert(*b, BodyMotion { twist, bias });
    }
    out
}

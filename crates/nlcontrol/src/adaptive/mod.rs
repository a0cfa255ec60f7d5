//! Adaptive designs for systems with uncertain parameters `θ` (the paper's `AdaptiveTracking`,
//! `ApproximateAdaptiveTracking` and the adaptive backstepping of Kanellakopoulos, Kokotović and
//! Morse).
//!
//! # Adaptive tracking ([`adaptive_tracking`])
//!
//! After R. Ghanadan and G. L. Blankenship's adaptive output tracking for invertible MIMO
//! nonlinear systems (the paper's reference \[9\]). With vector relative degree `r`, the output
//! derivatives are `y_i^(r_i) = c_i(x, θ) + D_i(x, θ) u`. The parameters must enter `c` and
//! `D` polynomially; every monomial (`p`, `p²`, `p q`, …) is one unknown `θ_k`, so that
//! `c = c0(x) + W(x) θ` and `D = D0(x) + Σ θ_k D_k(x)` (the split is found by the CAS by
//! differentiation; a parameter that enters otherwise is reported by name with the offending
//! term). The design is
//!
//! 1. `e_i^(j) = y_i^(j)(x, θ̂) − y_d,i^(j)` for `j < r_i`, the lower output derivatives
//!    evaluated with the estimates (the paper's `BuildSubRules` with its `thetarule`, callable on
//!    its own as [`build_sub_rules`] with [`AdaptiveTracking::theta_rule`]);
//! 2. `v_i = y_d,i^(r_i) − Σ_j k_ij e_i^(j)`, the gains `k_ij` from the requested poles (all with
//!    negative real part);
//! 3. the certainty-equivalence law `u = D(x, θ̂)⁺ (v − c(x, θ̂))`, the pseudoinverse numeric at
//!    run time for all but small `D` (the bearing's symbolic pseudoinverse printed to 3.87 MB);
//! 4. then `e_i^(r_i) + Σ_j k_ij e_i^(j) = Φ_i θ̃` with the regressor `Φ = W + [D_k u]` and
//!    `θ̃ = θ − θ̂`; per output the companion form `E_i' = A_i E_i + b_i Φ_i θ̃`. With
//!    `A_iᵀ P_i + P_i A_i = −I` and `V = ½ Σ E_iᵀ P_i E_i + ½ θ̃ᵀ Γ⁻¹ θ̃`, the update
//!    `θ̂' = Γ Φᵀ s`, `s_i = b_iᵀ ∂V/∂E_i = (P_i E_i)_{r_i}`, gives `V' = −½ Σ |E_i|²`.
//!
//! The last step is exact when the parameters enter only the `r_i`-th derivatives; when they
//! enter lower derivatives too (the bearing's `y''` contains `p`), those are evaluated with the
//! estimates as in the paper, and the mismatch is a perturbation that vanishes with `θ̃`.
//!
//! # Approximate adaptive tracking ([`approximate_adaptive_tracking`])
//!
//! For systems whose exact input–output linearization is ill-conditioned or non-minimum phase,
//! after Ghanadan and Blankenship's adaptive approximate tracking (the paper's reference \[10\])
//! built on the approximate input–output linearization of J. Hauser, S. Sastry and
//! P. Kokotović (IEEE TAC 37(3), 1992), whose classic example is the ball and beam: there the
//! input first appears in `y'''` with coefficient `2 B x1 x4`, which vanishes at rest, so the
//! exact relative degree is not defined at the operating point. The implemented algorithm:
//!
//! 1. robust relative degree: differentiate `y` along `f`; a decoupling row `L_g L_f^{k} h`
//!    that vanishes at the operating point (numerically, within a tolerance scaled by the
//!    system) is neglected — the term `L_g L_f^k h · u` is dropped — and differentiation goes on;
//!    the first row that does not vanish there ends the chain;
//! 2. on the approximate chain, the design of adaptive tracking above (steps 1–3): unknowns
//!    from the monomials of `c`, `D` and the lower derivatives, `v` from the poles, `u = D⁺(v − c)`;
//! 3. the update is driven by an observer of the error dynamics rather than by the errors
//!    themselves: `Ê_i' = A_i Ê_i + L_i (E_i − Ê_i)`, `L_i` placing `A_i − L_i` at the observer
//!    poles (companion form), and `θ̂' = Γ Φᵀ s`, `s_i = (P_o,i (E_i − Ê_i))_{r_i}` with
//!    `A_o,iᵀ P_o,i + P_o,i A_o,i = −I`. For the prediction error `ε = E − Ê`,
//!    `ε' = A_o ε + b Φ θ̃ + δ` with the neglected terms `δ`, so
//!    `V = ½ εᵀ P_o ε + ½ θ̃ᵀ Γ⁻¹ θ̃` has `V' = −½ |ε|² + εᵀ P_o δ`: the estimates stay bounded
//!    for small `δ`, and the tracking error is of the order of the neglected terms. The observer
//!    states `Ê` join the estimates as states of the closed loop.
//!
//! # Approximate adaptive regulation ([`approximate_adaptive_regulation`])
//!
//! The regulation version (the paper: "the regulation version of this algorithm can handle
//! parameters that do not appear linearly in the system"): the reference is zero, so the errors
//! are the outputs and their derivatives `y_i^(j)(x, θ̂)` on the robust chain, `v_i = −Σ_j k_ij
//! e_i^(j)` and `u = D(x, θ̂)⁺ (v − c(x, θ̂))`. The parameters are estimated themselves, not
//! their monomials, and may enter in any smooth way: the mismatch `c(θ) + D(θ) u − c(θ̂) −
//! D(θ̂) u` is `Φ θ̃ + O(|θ̃|²)` with the sensitivity `Φ = ∂(c + D u)/∂θ` at `θ̂`, which takes
//! the place of the regressor in the observer-driven update `θ̂' = Γ Φᵀ s`,
//! `s_i = (P_o,i (E_i − Ê_i))_{r_i}`. The quadratic remainder joins the neglected terms `δ` of
//! the Lyapunov argument above, so the result is local in the parameter error as well.
//!
//! # Adaptive backstepping ([`adaptive_backstepping`])
//!
//! I. Kanellakopoulos, P. V. Kokotović and A. S. Morse, "Systematic design of adaptive
//! controllers for feedback linearizable systems", IEEE TAC 36(11), 1991: for the parametric
//! strict-feedback form `x_i' = x_{i+1} + f_i(x_1..x_i) + φ_i(x_1..x_i)ᵀ θ` (`i < n`),
//! `x_n' = f_n(x) + φ_n(x)ᵀ θ + β(x) u`, `y = x_1`, with one estimate vector per step
//! (overparametrization); the recursion is given in the docs of [`adaptive_backstepping`].

mod approximate;
mod backstepping;
mod error_dynamics;
mod options;
mod parameters;
mod plugins;
mod reference;
mod regulation;
mod subrules;
mod tracking;

pub use approximate::{
    ApproximateAdaptiveTracking, ApproximateOptions, NeglectedTerm, approximate_adaptive_tracking,
};
pub use backstepping::{AdaptiveBackstepping, adaptive_backstepping};
pub use error_dynamics::{ErrorDynamics, error_dynamics, real_poles};
pub use options::{AdaptiveOptions, parse_numbers, parse_pole, parse_pole_lists};
pub(crate) use options::{one_or_many, pole_lists};
pub use parameters::{MAX_PARAMETER_DEGREE, Monomial, Split, monomial_expr, monomial_name, split_monomials};
pub use reference::TrackingLaw;
pub use regulation::{ApproximateAdaptiveRegulation, approximate_adaptive_regulation};
pub use subrules::build_sub_rules;
pub(crate) use tracking::output_dynamics;
pub use tracking::{
    AdaptiveSystem, AdaptiveTracking, Gain, ReturnObject, STORED_AS, TrackingOptions, TrackingOutput,
    adaptive_tracking,
};

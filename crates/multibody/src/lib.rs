//! # poincare-multibody
//!
//! Will hold joints (simple and compound, registered as `JointKind` plugins), rigid and flexible
//! bodies, trees of chains, kinematics, and the Poincaré equations
//! `q' = V(q) p`, `M(q) p' + C(q,p) p + F(q,p) = Q` with generalized forces and constraints.
//!
//! Nothing is implemented yet: this crate is a placeholder in the workspace layout.

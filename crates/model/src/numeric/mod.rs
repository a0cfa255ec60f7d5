//! Numeric linear algebra for the run time: dense LU (mass matrices, implicit stages), sparse
//! `Lᵀ L` for symmetric positive-definite mass matrices, and least-norm solves `u = D⁺ b`
//! (controllers), all allocation-free per call.

mod ltl;
mod lu;
mod pinv;

pub use ltl::SparseLtl;
pub use lu::Lu;
pub use pinv::LeastNorm;

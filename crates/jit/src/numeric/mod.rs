//! Numeric linear algebra for the run time: dense LU (mass matrices, implicit stages) and
//! least-norm solves `u = D⁺ b` (controllers), both allocation-free per call.

mod lu;
mod pinv;

pub use lu::Lu;
pub use pinv::LeastNorm;

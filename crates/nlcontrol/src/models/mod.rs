//! Worked models of the paper, reusable by tests, examples and benchmarks.

pub mod magbear;
pub mod vanderpol;
pub mod vehicle;

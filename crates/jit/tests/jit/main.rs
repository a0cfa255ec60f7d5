//! The integration tests of `jit` in one binary: one link instead of one per file.

mod backends;
mod common;
mod jit;
mod sweep;

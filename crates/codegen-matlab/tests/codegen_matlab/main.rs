//! The integration tests of `codegen-matlab` in one binary: one link instead of one per file.

mod files;
// The closed-loop fixtures of codegen-c's tests.
#[path = "../../../codegen-c/tests/codegen_c/loops/mod.rs"]
mod loops;
mod octave;
mod simulink;
mod snapshots;

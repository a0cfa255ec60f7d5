//! The integration tests of `codegen-matlab` in one binary: one link instead of one per file.

mod files;
mod octave;
mod simulink;
mod snapshots;

//! The integration tests of `codegen-c` in one binary: one link instead of one per file.

mod c_source;
mod closed_loop;
mod closed_loop_targets;
mod common;
mod fmu;
mod fortran;
mod loops;
mod mex;
mod snapshots;
mod standin_mex;

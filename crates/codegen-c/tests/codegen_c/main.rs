//! The integration tests of `codegen-c` in one binary: one link instead of one per file.

mod common;
mod loops;
mod standin_mex;
mod c_source;
mod closed_loop;
mod closed_loop_targets;
mod fmu;
mod fortran;
mod mex;
mod snapshots;

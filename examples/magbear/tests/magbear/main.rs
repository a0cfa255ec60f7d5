//! The integration tests of `magbear` in one binary: one link instead of one per file.

mod figures;
mod identify;
mod must_show;
mod octave;

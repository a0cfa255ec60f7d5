//! The integration tests of `cas` in one binary: one link instead of one per file.

mod algebra;
mod common;
mod floats;
mod matrix;
mod parse;
mod printers;
mod shared;
mod tape;

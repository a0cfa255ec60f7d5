//! The integration tests of `cas` in one binary: one link instead of one per file.

mod common;
mod algebra;
mod floats;
mod matrix;
mod parse;
mod printers;
mod shared;
mod tape;

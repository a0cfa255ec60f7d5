//! The integration tests of `sliding-mode-design` in one binary: one link instead of one per file.

mod cli;
mod closed_loop;

//! The integration tests of `cli` in one binary: one link instead of one per file.

mod cart_pole;
mod closed_loops;
mod codegen;
mod codegen_model;
mod common;
mod control;
mod dynamics;
mod error_messages;
mod expr;
mod mjcf;
mod shared_json;
mod simulate;
mod simulate_adaptive;
mod simulate_stiff;

//! Shared support of the CLI's integration tests: running the binary, and the equations
//! document of `poincare dynamics --emit json` read back with its intermediates resolved.

#![allow(dead_code)]

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use poincare_cas::Expr;
use serde::Deserialize;

/// Runs the binary: exit code, standard output, standard error (both trimmed).
pub fn poincare(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_poincare")).args(args).output().expect("run poincare");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).trim().to_string(),
        String::from_utf8_lossy(&out.stderr).trim().to_string(),
    )
}

/// A path of the repository, from its root.
pub fn repo(relative: &str) -> PathBuf {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(relative);
    path.canonicalize().unwrap_or(path)
}

/// The document with every intermediate's name replaced by its definition
/// (`poincare_cas::from_shared_json`).
#[derive(Deserialize)]
#[allow(non_snake_case)]
pub struct Resolved {
    pub parameters: Vec<Expr>,
    pub q: Vec<Expr>,
    pub p: Vec<Expr>,
    pub V: Vec<Vec<Expr>>,
    pub V_blocks: Vec<Vec<Vec<Expr>>>,
    pub X: BTreeMap<String, Vec<Vec<Expr>>>,
    pub H: BTreeMap<String, Vec<Vec<Expr>>>,
    pub M: Vec<Vec<Expr>>,
    pub C: Vec<Vec<Expr>>,
    pub Cp: Vec<Expr>,
    pub F: Vec<Expr>,
    pub Q: Vec<Expr>,
}

/// Deterministic pseudo-random numbers in `[lo, hi)` (xorshift64; no dependency for a few
/// random states).
pub struct Rng(pub u64);

impl Rng {
    /// The next number in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

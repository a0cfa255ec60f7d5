//! Shared support of the CLI's integration tests: running the binary and other programs in
//! scratch folders, trajectories read from CSV and compared, and the equations document of
//! `poincare dynamics --emit json` read back with its intermediates resolved.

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

/// A fresh directory of this test process, removed when dropped.
pub struct Scratch(pub PathBuf);

impl Scratch {
    /// `poincare-cli-<pid>-<name>` in the temporary folder, emptied.
    pub fn new(name: &str) -> Scratch {
        let dir = std::env::temp_dir().join(format!("poincare-cli-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Scratch(dir)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Runs `program args…` in `dir` (with plots off) and returns its standard output; panics
/// with both outputs when it fails.
pub fn run(program: &str, args: &[&str], dir: &Path) -> String {
    let out = Command::new(program)
        .args(args)
        .current_dir(dir)
        .env("POINCARE_NO_PLOT", "1")
        .output()
        .unwrap_or_else(|e| panic!("{program}: {e}"));
    assert!(
        out.status.success(),
        "{program} {args:?} failed:\n{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// Numbers of a CSV text, one row per line (after the header when `header`).
pub fn rows(text: &str, header: bool) -> Vec<Vec<f64>> {
    text.lines()
        .skip(usize::from(header))
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            l.split(',').map(|v| v.trim().parse().unwrap_or_else(|_| panic!("not a number: {v}"))).collect()
        })
        .collect()
}

/// The largest deviation of the trajectory `got` from `want` (same times, then every column
/// named by `header`), relative where the value exceeds 1 (absolute below); panics at `tol`
/// or beyond.
pub fn compare(what: &str, header: &[String], got: &[Vec<f64>], want: &[Vec<f64>], tol: f64) -> f64 {
    assert_eq!(got.len(), want.len(), "{what}: {} rows, simulate has {}", got.len(), want.len());
    let mut worst = (0.0f64, String::new());
    for (g, w) in got.iter().zip(want) {
        assert!((g[0] - w[0]).abs() < 1e-9, "{what}: time {} where simulate has {}", g[0], w[0]);
        assert_eq!(g.len(), w.len(), "{what}: {} columns, simulate has {}", g.len(), w.len());
        for k in 1..w.len() {
            let dev = (g[k] - w[k]).abs() / w[k].abs().max(1.0);
            if dev > worst.0 {
                worst = (dev, format!("{} at t = {}", header[k], w[0]));
            }
        }
    }
    eprintln!("{what}: largest deviation from simulate {:.2e} ({})", worst.0, worst.1);
    assert!(worst.0 < tol, "{what}: deviation {:.3e} ({})", worst.0, worst.1);
    worst.0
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

//! Test support shared by the workspace's integration tests.
//!
//! Tests that check our output with a program nobody here wrote (a C compiler, gfortran, GNU
//! Octave, SymPy, FMPy, Pinocchio) ask [`tool`] or [`python_modules`] whether it is there. On a developer machine a
//! missing tool makes the test say that it skips; with `POINCARE_REQUIRE_PEERS=1` (set by
//! `.ci/run`) it is a failure, so a CI run whose install failed cannot pass.

use std::process::Command;

/// Whether `POINCARE_REQUIRE_PEERS=1` is set: missing peers fail instead of skipping.
#[must_use]
pub fn require_peers() -> bool {
    std::env::var("POINCARE_REQUIRE_PEERS").is_ok_and(|v| v == "1")
}

/// Reports a missing peer `what` (with how to `install` it): prints that the test skips, or
/// panics under `POINCARE_REQUIRE_PEERS=1`.
///
/// # Panics
/// Under `POINCARE_REQUIRE_PEERS=1`, always.
pub fn missing(what: &str, install: &str) {
    assert!(!require_peers(), "POINCARE_REQUIRE_PEERS=1 but {what} is missing (install: {install})");
    eprintln!("SKIPPED: {what} is missing (install: {install})");
}

/// Whether the peer is usable, given whether it `works`; reports it as [`missing`] otherwise.
///
/// # Panics
/// Under `POINCARE_REQUIRE_PEERS=1` when it does not work.
#[must_use]
pub fn available(works: bool, what: &str, install: &str) -> bool {
    if !works {
        missing(what, install);
    }
    works
}

/// Whether `program args…` runs and exits successfully (for probing a tool, e.g.
/// `runs("cc", &["--version"])`).
#[must_use]
pub fn runs(program: &str, args: &[&str]) -> bool {
    Command::new(program).args(args).output().is_ok_and(|o| o.status.success())
}

/// Whether the tool `program` is usable (probed with `program --version`); reports it as
/// [`missing`] otherwise.
///
/// # Panics
/// Under `POINCARE_REQUIRE_PEERS=1` when it is not.
#[must_use]
pub fn tool(program: &str, install: &str) -> bool {
    available(runs(program, &["--version"]), program, install)
}

/// Whether `python3` can import every module of `modules`; reports the first missing one as
/// [`missing`] otherwise.
///
/// # Panics
/// Under `POINCARE_REQUIRE_PEERS=1` when one cannot be imported.
#[must_use]
pub fn python_modules(modules: &[&str], install: &str) -> bool {
    let probe = format!("import {}", modules.join(", "));
    available(runs("python3", &["-c", &probe]), &format!("python3 with {}", modules.join(", ")), install)
}

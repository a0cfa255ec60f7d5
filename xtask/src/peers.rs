//! Running a Python peer script and reading its JSON answer.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

/// What `pip install` brings the CAS peers.
pub const INSTALL_HINT: &str = "peer not installed (pip install sympy symengine)";

/// The folder of the peer scripts.
pub fn peers_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("peers")
}

/// One peer's result for one workload.
#[derive(Clone, Debug)]
pub enum PeerOutcome {
    /// Median seconds (per call for W4), the values at the check point, and how it was run.
    Measured {
        /// Median seconds.
        median_s: f64,
        /// Result values at the check point.
        values: Vec<f64>,
        /// Extra description (backend), if any.
        note: Option<String>,
    },
    /// Why there is no figure.
    Unavailable(String),
}

impl PeerOutcome {
    /// The median, if measured.
    pub fn median(&self) -> Option<f64> {
        match self {
            PeerOutcome::Measured { median_s, .. } => Some(*median_s),
            PeerOutcome::Unavailable(_) => None,
        }
    }
}

/// Runs `python3 script input` and parses its standard output as JSON.
///
/// # Errors
/// A message fit for a table cell when python3 is missing, the script fails, or its output is
/// not JSON.
pub fn run_python(script: &Path, input: &Path) -> Result<Value, String> {
    let output =
        Command::new("python3").arg(script).arg(input).output().map_err(|_| INSTALL_HINT.to_string())?;
    if !output.status.success() {
        let err = String::from_utf8_lossy(&output.stderr);
        return Err(format!("peer failed: {}", err.lines().last().unwrap_or("no message")));
    }
    serde_json::from_slice(&output.stdout).map_err(|e| format!("peer output unreadable: {e}"))
}

/// The outcome of workload `name` for `peer` in the script's answer.
pub fn outcome(answer: &Result<Value, String>, peer: &str, name: &str) -> PeerOutcome {
    let answer = match answer {
        Ok(v) => v,
        Err(msg) => return PeerOutcome::Unavailable(msg.clone()),
    };
    let p = &answer[peer];
    if p.get("missing").is_some() {
        return PeerOutcome::Unavailable(INSTALL_HINT.into());
    }
    if let Some(err) = p.get("error").and_then(Value::as_str) {
        return PeerOutcome::Unavailable(format!("peer failed: {err}"));
    }
    let w = &p[name];
    if let Some(err) = w.get("error").and_then(Value::as_str) {
        return PeerOutcome::Unavailable(format!("peer failed: {err}"));
    }
    match w.get("median_s").and_then(Value::as_f64) {
        Some(median_s) => PeerOutcome::Measured {
            median_s,
            values: w["values"]
                .as_array()
                .map_or_else(Vec::new, |a| a.iter().map(|v| v.as_f64().unwrap_or(f64::NAN)).collect()),
            note: w.get("backend").and_then(Value::as_str).map(str::to_string),
        },
        None => PeerOutcome::Unavailable(format!("{peer} gave no result for {name}")),
    }
}

/// The peer's version string, if it ran.
pub fn version(answer: &Result<Value, String>, peer: &str) -> Option<String> {
    answer.as_ref().ok()?.get(peer)?.get("version")?.as_str().map(str::to_string)
}

//! Writing trajectories: CSV and JSON here, line plots as PNG or SVG in `plot.rs`.

use std::fmt::Write as _;
use std::path::Path;

use crate::error::ModelError;
use crate::trajectory::Trajectory;

impl Trajectory {
    /// The trajectory as CSV: a header `t,<names>` and one line per recorded time
    /// (shortest round-trip formatting of each `f64`).
    pub fn to_csv(&self) -> String {
        let mut s = String::from("t");
        for n in self.names() {
            s.push(',');
            s.push_str(n);
        }
        s.push('\n');
        for k in 0..self.len() {
            let _ = write!(s, "{:?}", self.times()[k]);
            for v in self.state(k).unwrap_or(&[]) {
                let _ = write!(s, ",{v:?}");
            }
            s.push('\n');
        }
        s
    }

    /// The trajectory as JSON: `{"names": [...], "t": [...], "states": {name: [...]},
    /// "stats": {...}}` (non-finite values become `null`), with `"event": {"time": ...,
    /// "state": [...]}` when the run stopped at its stop condition.
    pub fn to_json(&self) -> String {
        let states: serde_json::Map<String, serde_json::Value> = self
            .names()
            .iter()
            .enumerate()
            .map(|(i, n)| (n.clone(), serde_json::json!(self.column_at(i))))
            .collect();
        let mut v = serde_json::json!({
            "names": self.names(),
            "t": self.times(),
            "states": states,
            "stats": self.stats,
        });
        if let Some(e) = &self.event {
            v["event"] = serde_json::json!(e);
        }
        v.to_string()
    }

    /// Writes CSV (`.csv`) or JSON (`.json`), chosen by the extension of `path`; CSV to a path
    /// that exists and is not a regular file (`/dev/null`, `/dev/stdout`, a pipe).
    ///
    /// # Errors
    /// [`ModelError::OutputRefused`] for another extension, [`ModelError::Output`] (with the
    /// system's error as its source) for an I/O failure.
    pub fn write(&self, path: &Path) -> Result<(), ModelError> {
        let special = || std::fs::metadata(path).is_ok_and(|m| !m.is_file() && !m.is_dir());
        let text = match path.extension().and_then(|e| e.to_str()) {
            Some("csv") => self.to_csv(),
            Some("json") => self.to_json(),
            _ if special() => self.to_csv(),
            _ => return Err(refused(path, "unknown extension (use .csv or .json)")),
        };
        std::fs::write(path, text)
            .map_err(|e| ModelError::Output { what: path.display().to_string(), source: e.into() })
    }
}

/// Output to `path` refused for `reason`, before anything is written.
pub(crate) fn refused(path: &Path, reason: &'static str) -> ModelError {
    ModelError::OutputRefused { what: path.display().to_string(), reason }
}

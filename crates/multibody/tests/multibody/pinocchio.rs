//! The Pinocchio peer: `tests/peers/pinocchio_urdf.py` answers JSON requests (locate the
//! robots of example-robot-data, evaluate crba, rnea, aba…). Without Pinocchio and
//! example-robot-data the checks print that they skip, unless `POINCARE_REQUIRE_PEERS=1`.

use std::io::Write;
use std::path::PathBuf;
use std::process::{Command, Stdio};

use serde_json::{Value, json};

pub(crate) const PEER: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/peers/pinocchio_urdf.py");

/// Runs the peer script on one request.
pub(crate) fn peer(request: &Value) -> Value {
    let mut child = Command::new("python3")
        .arg(PEER)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run python3");
    child.stdin.take().expect("stdin").write_all(request.to_string().as_bytes()).expect("write request");
    let out = child.wait_with_output().expect("wait for python3");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: Value = serde_json::from_slice(&out.stdout).expect("JSON from the peer");
    if let Some(e) = v.get("error") {
        panic!("Pinocchio peer: {e}");
    }
    v
}

/// Whether Pinocchio can be run; `false` after saying so (a failure under
/// `POINCARE_REQUIRE_PEERS=1`).
pub(crate) fn have_pinocchio() -> bool {
    let have = Command::new("python3")
        .args(["-c", "import pinocchio, numpy"])
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !have {
        poincare_testkit::missing("Pinocchio", "pip install pin example-robot-data");
    }
    have
}

/// The robot file under example-robot-data's robots folder, or `None` (after saying so) when
/// Pinocchio or example-robot-data is missing.
pub(crate) fn robot_file(relative: &str) -> Option<PathBuf> {
    if !have_pinocchio() {
        return None;
    }
    let v = peer(&json!({"action": "locate", "files": [relative]}));
    let path = PathBuf::from(v["paths"][0].as_str().expect("a path"));
    if path.is_file() {
        Some(path)
    } else {
        poincare_testkit::missing(&path.display().to_string(), "pip install pin example-robot-data");
        None
    }
}

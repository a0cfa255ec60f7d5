//! `[[loops]]` tables: loop closures between two frames of the tree.

use crate::error::MultibodyError;
use crate::loops::{Loop, LoopEnd, LoopKind};

use super::need;
use super::values::{Source, Value};

/// Reads one `[[loops]]` table: `name`, `kind` (`point`, `planar`, `revolute`, `weld`) and the
/// two ends `a` and `b`, each `{ body, location, orientation }` (body 0 is the base; the
/// location defaults to the body's origin, the orientation to its axes).
pub(super) fn read_loop(src: &Source<'_>, v: &Value<'_>) -> Result<Loop, MultibodyError> {
    let t = src.table(v, "a loop", Some(&["name", "kind", "a", "b"]))?;
    let name = src.string(need(src, &t, v, "name")?, "name")?;
    let kind_value = need(src, &t, v, "kind")?;
    let kind_name = src.string(kind_value, "kind")?;
    let kind = LoopKind::from_name(&kind_name).ok_or_else(|| {
        let known: Vec<&str> = LoopKind::ALL.iter().map(|k| k.name()).collect();
        src.err(
            kind_value,
            format!("loop `{name}`: unknown kind `{kind_name}` (known: {})", known.join(", ")),
        )
    })?;
    let end = |key: &str| -> Result<LoopEnd, MultibodyError> {
        let e = need(src, &t, v, key)?;
        let what = format!("loop `{name}` end {key}");
        let et = src.table(e, &what, Some(&["body", "location", "orientation"]))?;
        let body = src.uint(need(src, &et, e, "body")?, "body")?;
        let location = match et.get("location") {
            Some(l) => src.expr3(l, "location")?,
            None => [poincare_cas::Expr::zero(); 3],
        };
        let orientation = et.get("orientation").map(|o| src.matrix3(o, "orientation")).transpose()?;
        Ok(LoopEnd { body, location, orientation })
    };
    Ok(Loop::new(&name, kind, end("a")?, end("b")?))
}

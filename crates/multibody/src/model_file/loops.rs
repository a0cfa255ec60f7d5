//! `[[loops]]` tables: loop closures between two frames of the tree, in a model file (ends on
//! numbered bodies) or in a side file of a URDF robot (ends on named links).

use poincare_cas::Expr;
use poincare_cas::fixed::{Mat3, mat3_identity, mat3_mul, mat3_vec};
use toml::de::DeTable;

use crate::error::MultibodyError;
use crate::loops::{Loop, LoopEnd, LoopKind};

use super::need;
use super::values::{Source, Value};

/// Where a named link sits: its body and its frame in the body frame.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct LinkFrame {
    pub body: u32,
    pub position: [Expr; 3],
    pub rotation: Mat3,
}

/// How the ends of a loop name what they sit on.
pub(super) enum Ends<'l> {
    /// `body = n` (a model file).
    Bodies,
    /// `link = "name"` (a URDF robot's side file), resolved to a body and the link's frame.
    Links(&'l dyn Fn(&str) -> Option<LinkFrame>),
}

/// Reads one `[[loops]]` table: `name`, `kind` (`point`, `planar`, `revolute`, `weld`) and the
/// two ends `a` and `b`, each `{ body, location, orientation }` (body 0 is the base) or
/// `{ link, location, orientation }`; the location defaults to the origin, the orientation to
/// the axes of the body or link.
pub(super) fn read_loop(src: &Source<'_>, v: &Value<'_>, ends: &Ends<'_>) -> Result<Loop, MultibodyError> {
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
        let owner = match ends {
            Ends::Bodies => "body",
            Ends::Links(_) => "link",
        };
        let et = src.table(e, &what, Some(&[owner, "location", "orientation"]))?;
        let location = match et.get("location") {
            Some(l) => src.expr3(l, "location")?,
            None => [Expr::zero(); 3],
        };
        let orientation = et.get("orientation").map(|o| src.matrix3(o, "orientation")).transpose()?;
        let at = need(src, &et, e, owner)?;
        match ends {
            Ends::Bodies => Ok(LoopEnd { body: src.uint(at, "body")?, location, orientation }),
            Ends::Links(resolve) => {
                let link = src.string(at, "link")?;
                let frame = resolve(&link)
                    .ok_or_else(|| src.err(at, format!("loop `{name}` end {key}: no link `{link}`")))?;
                let offset = mat3_vec(&frame.rotation, &location);
                let location = std::array::from_fn(|i| frame.position[i] + offset[i]);
                let orientation = mat3_mul(&frame.rotation, &orientation.unwrap_or_else(mat3_identity));
                Ok(LoopEnd { body: frame.body, location, orientation: Some(orientation) })
            }
        }
    };
    Ok(Loop::new(&name, kind, end("a")?, end("b")?))
}

/// Parses a loops file: TOML whose only key is `loops`, a list of `[[loops]]` tables whose
/// ends name links (see [`read_loop`]); every error names its line.
pub(crate) fn parse_loops(
    text: &str,
    links: &dyn Fn(&str) -> Option<LinkFrame>,
) -> Result<Vec<(Loop, usize)>, MultibodyError> {
    let src = Source::new(text);
    let doc = DeTable::parse(text).map_err(|e| MultibodyError::Toml {
        line: e.span().map_or(1, |s| src.line(s.start)),
        source: Box::new(e),
    })?;
    let top = src.entries(doc.get_ref(), "the loops file", Some(&["loops"]))?;
    let Some(list) = top.get("loops") else {
        return Err(MultibodyError::Syntax { line: 1, message: "no [[loops]] in the loops file".into() });
    };
    let ends = Ends::Links(links);
    src.array(list, "loops")?.iter().map(|v| Ok((read_loop(&src, v, &ends)?, src.line_of(v)))).collect()
}

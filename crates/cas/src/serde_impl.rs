//! `serde` support: an [`Expr`] is serialized as its plain text and deserialized by the parser
//! (undefined functions allowed), so documents stay readable and independent of the store.
//!
//! [`to_shared_json`] and [`from_shared_json`] write and read whole documents whose
//! expressions keep the DAG shared: an `"intermediates"` list of `[name, definition]` pairs
//! (see [`crate::Shared`]) next to the document's own fields, which refer to those names.

use std::cell::RefCell;

use rustc_hash::FxHashMap;
use serde::de::{self, DeserializeOwned, Deserializer, Visitor};
use serde::{Deserialize, Serialize, Serializer};

use crate::parse::{ParseOptions, parse_with};
use crate::shared::{Shared, resolve};
use crate::store::Expr;

/// What serializing or deserializing an `Expr` does on this thread.
enum Mode {
    /// Plain text, parsed back as it is.
    Plain,
    /// First pass of [`to_shared_json`]: record every expression, write placeholders.
    Collect(Vec<Expr>),
    /// Second pass: write each expression over the intermediates' names.
    Write(FxHashMap<Expr, Expr>),
    /// [`from_shared_json`]: replace the intermediates' names by their values.
    Read(FxHashMap<Expr, Expr>),
}

thread_local! {
    static MODE: RefCell<Mode> = const { RefCell::new(Mode::Plain) };
}

/// Sets the mode for one pass and puts `Plain` back however the pass ends.
struct ModeGuard;

impl ModeGuard {
    fn set(mode: Mode) -> ModeGuard {
        MODE.with(|m| *m.borrow_mut() = mode);
        ModeGuard
    }

    fn take() -> Mode {
        MODE.with(|m| std::mem::replace(&mut *m.borrow_mut(), Mode::Plain))
    }
}

impl Drop for ModeGuard {
    fn drop(&mut self) {
        MODE.with(|m| *m.borrow_mut() = Mode::Plain);
    }
}

impl Serialize for Expr {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let written = MODE.with(|m| match &mut *m.borrow_mut() {
            Mode::Collect(roots) => {
                roots.push(*self);
                Some(Expr::zero())
            }
            Mode::Write(names) => Some(names.get(self).copied().unwrap_or(*self)),
            Mode::Plain | Mode::Read(_) => None,
        });
        serializer.collect_str(&written.unwrap_or(*self))
    }
}

struct ExprVisitor;

impl Visitor<'_> for ExprVisitor {
    type Value = Expr;

    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("an expression in plain syntax")
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<Expr, E> {
        let e = parse_with(v, &ParseOptions { allow_undefined_functions: true }).map_err(E::custom)?;
        MODE.with(|m| match &*m.borrow() {
            Mode::Read(values) => resolve(e, values).map_err(E::custom),
            _ => Ok(e),
        })
    }
}

impl<'de> Deserialize<'de> for Expr {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Expr, D::Error> {
        deserializer.deserialize_str(ExprVisitor)
    }
}

/// JSON of `value` with its expressions' common subexpressions written once, as
/// `"intermediates": [[name, definition], …]` beside the fields of `value` (or beside
/// `"value"` when `value` is not a JSON object). Its length grows with the DAG, not with the
/// printed trees.
///
/// # Errors
/// Those of `serde_json` for `value`.
///
/// # Example
/// ```
/// # use poincare_cas::{Expr, to_shared_json, from_shared_json};
/// let (x, y) = (Expr::symbol("x"), Expr::symbol("y"));
/// let s = (x * y + 1).cos();
/// let doc = to_shared_json(&vec![s * x, s * y, s + 2]).unwrap();
/// assert_eq!(doc, r#"{"intermediates":[["_1","cos(x*y + 1)"]],"value":["_1*x","_1*y","_1 + 2"]}"#);
/// assert_eq!(from_shared_json::<Vec<Expr>>(&doc).unwrap(), vec![s * x, s * y, s + 2]);
/// ```
pub fn to_shared_json<T: Serialize + ?Sized>(value: &T) -> Result<String, serde_json::Error> {
    shared_document(value).and_then(|doc| serde_json::to_string(&doc))
}

/// [`to_shared_json`], indented for reading (small documents: designs, analyses).
///
/// # Errors
/// Those of `serde_json` for `value`.
pub fn to_shared_json_pretty<T: Serialize + ?Sized>(value: &T) -> Result<String, serde_json::Error> {
    shared_document(value).and_then(|doc| serde_json::to_string_pretty(&doc))
}

/// The document of [`to_shared_json`]: `"intermediates"` first, then the fields of `value`.
fn shared_document<T: Serialize + ?Sized>(value: &T) -> Result<serde_json::Value, serde_json::Error> {
    let roots = {
        let _guard = ModeGuard::set(Mode::Collect(Vec::new()));
        serde_json::to_value(value)?;
        match ModeGuard::take() {
            Mode::Collect(roots) => roots,
            _ => Vec::new(),
        }
    };
    let shared = Shared::new(&roots);
    let names: FxHashMap<Expr, Expr> = roots.iter().copied().zip(shared.outputs.iter().copied()).collect();
    let body = {
        let _guard = ModeGuard::set(Mode::Write(names));
        serde_json::to_value(value)?
    };
    let intermediates: Vec<[String; 2]> =
        shared.intermediates.iter().map(|(n, d)| [n.to_string(), d.to_string()]).collect();
    let mut doc = serde_json::Map::new();
    doc.insert("intermediates".into(), serde_json::to_value(intermediates)?);
    match body {
        serde_json::Value::Object(fields) if !fields.contains_key("intermediates") => doc.extend(fields),
        other => {
            doc.insert("value".into(), other);
        }
    }
    Ok(serde_json::Value::Object(doc))
}

/// Reads a document written by [`to_shared_json`] (or a plain one, without intermediates).
///
/// # Errors
/// Malformed JSON, an intermediate that is not a `[name, definition]` pair of a symbol and an
/// expression, or the errors of `T`'s deserializer.
pub fn from_shared_json<T: DeserializeOwned>(text: &str) -> Result<T, serde_json::Error> {
    use serde::de::Error;
    let mut doc: serde_json::Value = serde_json::from_str(text)?;
    let Some(fields) = doc.as_object_mut() else {
        return serde_json::from_value(doc);
    };
    let Some(list) = fields.remove("intermediates") else {
        return serde_json::from_value(doc);
    };
    let pairs: Vec<(String, String)> = serde_json::from_value(list)?;
    let mut values: FxHashMap<Expr, Expr> = FxHashMap::default();
    for (name, def) in pairs {
        let sym = Expr::symbol(&name);
        if parse_with(&name, &ParseOptions::default()).ok() != Some(sym) {
            return Err(serde_json::Error::custom(format!("intermediate name '{name}' is not a symbol")));
        }
        let e = parse_with(&def, &ParseOptions { allow_undefined_functions: true })
            .map_err(|e| serde_json::Error::custom(format!("intermediate {name}: {e}")))?;
        let v = resolve(e, &values)
            .map_err(|e| serde_json::Error::custom(format!("intermediate {name}: {e}")))?;
        values.insert(sym, v);
    }
    let body = match fields.remove("value") {
        Some(v) if fields.is_empty() => v,
        Some(v) => {
            fields.insert("value".into(), v);
            doc
        }
        None => doc,
    };
    let _guard = ModeGuard::set(Mode::Read(values));
    serde_json::from_value(body)
}

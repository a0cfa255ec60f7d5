//! `serde` support: an [`Expr`] is serialized as its plain text and deserialized by the parser
//! (undefined functions allowed), so documents stay readable and independent of the store.

use serde::de::{self, Deserializer, Visitor};
use serde::{Deserialize, Serialize, Serializer};

use crate::parse::{ParseOptions, parse_with};
use crate::store::Expr;

impl Serialize for Expr {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_str(self)
    }
}

struct ExprVisitor;

impl Visitor<'_> for ExprVisitor {
    type Value = Expr;

    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("an expression in plain syntax")
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<Expr, E> {
        parse_with(v, &ParseOptions { allow_undefined_functions: true }).map_err(E::custom)
    }
}

impl<'de> Deserialize<'de> for Expr {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Expr, D::Error> {
        deserializer.deserialize_str(ExprVisitor)
    }
}

//! Serializable results (control designs) as Python objects: a `serde` serializer that builds
//! a plain tree without the GIL, in which expressions (written by `Expr` through
//! `collect_str`) are told apart from other text and come back as `poincare.Expr`.

use std::fmt::Display;

use poincare_cas::{ParseOptions, parse_with};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use serde::ser::{self, Serialize};

use crate::expr::PyExpr;

/// A serialized value.
pub(crate) enum Value {
    /// `None`.
    Null,
    /// A boolean.
    Bool(bool),
    /// An integer.
    Int(i128),
    /// A float.
    Float(f64),
    /// Text that is not an expression.
    Str(String),
    /// An expression, parsed back from its plain text.
    Expr(poincare_cas::Expr),
    /// A list.
    List(Vec<Value>),
    /// A dict with text keys.
    Map(Vec<(String, Value)>),
}

/// A serialization failure.
#[derive(Debug)]
pub(crate) struct Failure(String);

impl Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Failure {}

impl ser::Error for Failure {
    fn custom<T: Display>(msg: T) -> Self {
        Failure(msg.to_string())
    }
}

/// Serializes `v` into a [`Value`].
pub(crate) fn to_value<T: Serialize + ?Sized>(v: &T) -> Result<Value, Failure> {
    v.serialize(ToValue)
}

/// Converts a [`Value`] to Python objects.
pub(crate) fn to_py(py: Python<'_>, v: Value) -> PyResult<Py<PyAny>> {
    Ok(match v {
        Value::Null => py.None(),
        Value::Bool(b) => b.into_pyobject(py)?.to_owned().into_any().unbind(),
        Value::Int(i) => i.into_pyobject(py)?.into_any().unbind(),
        Value::Float(x) => x.into_pyobject(py)?.into_any().unbind(),
        Value::Str(s) => s.into_pyobject(py)?.into_any().unbind(),
        Value::Expr(e) => Py::new(py, PyExpr::from(e))?.into_any(),
        Value::List(items) => {
            let list = PyList::empty(py);
            for item in items {
                list.append(to_py(py, item)?)?;
            }
            list.into_any().unbind()
        }
        Value::Map(entries) if is_matrix(&entries) => {
            let mut it = entries.into_iter();
            let (rows, cols, data) = match (it.next(), it.next(), it.next()) {
                (Some((_, Value::Int(r))), Some((_, Value::Int(c))), Some((_, Value::List(d)))) => (r, c, d),
                _ => unreachable!("checked by is_matrix"),
            };
            let data: Vec<poincare_cas::Expr> = data
                .into_iter()
                .map(|v| match v {
                    Value::Expr(e) => e,
                    Value::Int(i) => poincare_cas::Expr::int(i as i64),
                    Value::Float(x) => poincare_cas::Expr::float(x),
                    _ => unreachable!("checked by is_matrix"),
                })
                .collect();
            let m =
                poincare_cas::Matrix::new(rows as usize, cols as usize, data).map_err(crate::errors::cas)?;
            Py::new(py, crate::matrix::PyMatrix::from(m))?.into_any()
        }
        Value::Map(entries) => {
            let d = PyDict::new(py);
            for (k, item) in entries {
                d.set_item(k, to_py(py, item)?)?;
            }
            d.into_any().unbind()
        }
    })
}

/// Whether a map is a serialized `Matrix`: `rows`, `cols` and the `entries` by rows.
fn is_matrix(entries: &[(String, Value)]) -> bool {
    matches!(entries, [(r, Value::Int(rows)), (c, Value::Int(cols)), (e, Value::List(data))]
        if r == "rows" && c == "cols" && e == "entries"
            && *rows >= 0 && *cols >= 0 && (*rows * *cols) as usize == data.len()
            && i64::try_from(*rows).is_ok() && i64::try_from(*cols).is_ok()
            && data.iter().all(|v| matches!(v, Value::Expr(_) | Value::Int(_) | Value::Float(_))))
}

struct ToValue;

/// A sequence being built.
struct Seq(Vec<Value>, Option<&'static str>);

/// A map being built.
struct Map(Vec<(String, Value)>, Option<String>, Option<&'static str>);

fn key_of(v: Value) -> Result<String, Failure> {
    match v {
        Value::Str(s) => Ok(s),
        Value::Expr(e) => Ok(e.to_string()),
        Value::Int(i) => Ok(i.to_string()),
        Value::Bool(b) => Ok(b.to_string()),
        _ => Err(Failure("a map key that is not text".into())),
    }
}

fn tagged(variant: &'static str, v: Value) -> Value {
    Value::Map(vec![(variant.to_string(), v)])
}

impl ser::Serializer for ToValue {
    type Ok = Value;
    type Error = Failure;
    type SerializeSeq = Seq;
    type SerializeTuple = Seq;
    type SerializeTupleStruct = Seq;
    type SerializeTupleVariant = Seq;
    type SerializeMap = Map;
    type SerializeStruct = Map;
    type SerializeStructVariant = Map;

    fn serialize_bool(self, v: bool) -> Result<Value, Failure> {
        Ok(Value::Bool(v))
    }
    fn serialize_i8(self, v: i8) -> Result<Value, Failure> {
        Ok(Value::Int(v.into()))
    }
    fn serialize_i16(self, v: i16) -> Result<Value, Failure> {
        Ok(Value::Int(v.into()))
    }
    fn serialize_i32(self, v: i32) -> Result<Value, Failure> {
        Ok(Value::Int(v.into()))
    }
    fn serialize_i64(self, v: i64) -> Result<Value, Failure> {
        Ok(Value::Int(v.into()))
    }
    fn serialize_u8(self, v: u8) -> Result<Value, Failure> {
        Ok(Value::Int(v.into()))
    }
    fn serialize_u16(self, v: u16) -> Result<Value, Failure> {
        Ok(Value::Int(v.into()))
    }
    fn serialize_u32(self, v: u32) -> Result<Value, Failure> {
        Ok(Value::Int(v.into()))
    }
    fn serialize_u64(self, v: u64) -> Result<Value, Failure> {
        Ok(Value::Int(v.into()))
    }
    fn serialize_f32(self, v: f32) -> Result<Value, Failure> {
        Ok(Value::Float(v.into()))
    }
    fn serialize_f64(self, v: f64) -> Result<Value, Failure> {
        Ok(Value::Float(v))
    }
    fn serialize_char(self, v: char) -> Result<Value, Failure> {
        Ok(Value::Str(v.to_string()))
    }
    fn serialize_str(self, v: &str) -> Result<Value, Failure> {
        Ok(Value::Str(v.to_string()))
    }
    /// `Expr` writes itself with `collect_str`: read the text back as the same expression.
    fn collect_str<T: Display + ?Sized>(self, v: &T) -> Result<Value, Failure> {
        let text = v.to_string();
        let opts = ParseOptions { allow_undefined_functions: true };
        match parse_with(&text, &opts) {
            Ok(e) => Ok(Value::Expr(e)),
            Err(_) => Ok(Value::Str(text)),
        }
    }
    fn serialize_bytes(self, v: &[u8]) -> Result<Value, Failure> {
        Ok(Value::List(v.iter().map(|b| Value::Int((*b).into())).collect()))
    }
    fn serialize_none(self) -> Result<Value, Failure> {
        Ok(Value::Null)
    }
    fn serialize_some<T: Serialize + ?Sized>(self, v: &T) -> Result<Value, Failure> {
        v.serialize(self)
    }
    fn serialize_unit(self) -> Result<Value, Failure> {
        Ok(Value::Null)
    }
    fn serialize_unit_struct(self, _: &'static str) -> Result<Value, Failure> {
        Ok(Value::Null)
    }
    fn serialize_unit_variant(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
    ) -> Result<Value, Failure> {
        Ok(Value::Str(variant.to_string()))
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        v: &T,
    ) -> Result<Value, Failure> {
        v.serialize(self)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        v: &T,
    ) -> Result<Value, Failure> {
        Ok(tagged(variant, v.serialize(ToValue)?))
    }
    fn serialize_seq(self, len: Option<usize>) -> Result<Seq, Failure> {
        Ok(Seq(Vec::with_capacity(len.unwrap_or(0)), None))
    }
    fn serialize_tuple(self, len: usize) -> Result<Seq, Failure> {
        Ok(Seq(Vec::with_capacity(len), None))
    }
    fn serialize_tuple_struct(self, _: &'static str, len: usize) -> Result<Seq, Failure> {
        Ok(Seq(Vec::with_capacity(len), None))
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        len: usize,
    ) -> Result<Seq, Failure> {
        Ok(Seq(Vec::with_capacity(len), Some(variant)))
    }
    fn serialize_map(self, _: Option<usize>) -> Result<Map, Failure> {
        Ok(Map(Vec::new(), None, None))
    }
    fn serialize_struct(self, _: &'static str, _: usize) -> Result<Map, Failure> {
        Ok(Map(Vec::new(), None, None))
    }
    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        _: usize,
    ) -> Result<Map, Failure> {
        Ok(Map(Vec::new(), None, Some(variant)))
    }
}

impl Seq {
    fn push<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Failure> {
        self.0.push(v.serialize(ToValue)?);
        Ok(())
    }
    fn done(self) -> Value {
        match self.1 {
            Some(variant) => tagged(variant, Value::List(self.0)),
            None => Value::List(self.0),
        }
    }
}

impl ser::SerializeSeq for Seq {
    type Ok = Value;
    type Error = Failure;
    fn serialize_element<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Failure> {
        self.push(v)
    }
    fn end(self) -> Result<Value, Failure> {
        Ok(self.done())
    }
}

impl ser::SerializeTuple for Seq {
    type Ok = Value;
    type Error = Failure;
    fn serialize_element<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Failure> {
        self.push(v)
    }
    fn end(self) -> Result<Value, Failure> {
        Ok(self.done())
    }
}

impl ser::SerializeTupleStruct for Seq {
    type Ok = Value;
    type Error = Failure;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Failure> {
        self.push(v)
    }
    fn end(self) -> Result<Value, Failure> {
        Ok(self.done())
    }
}

impl ser::SerializeTupleVariant for Seq {
    type Ok = Value;
    type Error = Failure;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Failure> {
        self.push(v)
    }
    fn end(self) -> Result<Value, Failure> {
        Ok(self.done())
    }
}

impl Map {
    fn done(self) -> Value {
        match self.2 {
            Some(variant) => tagged(variant, Value::Map(self.0)),
            None => Value::Map(self.0),
        }
    }
}

impl ser::SerializeMap for Map {
    type Ok = Value;
    type Error = Failure;
    fn serialize_key<T: Serialize + ?Sized>(&mut self, k: &T) -> Result<(), Failure> {
        self.1 = Some(key_of(k.serialize(ToValue)?)?);
        Ok(())
    }
    fn serialize_value<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Failure> {
        let k = self.1.take().ok_or_else(|| Failure("a map value without a key".into()))?;
        self.0.push((k, v.serialize(ToValue)?));
        Ok(())
    }
    fn end(self) -> Result<Value, Failure> {
        Ok(self.done())
    }
}

impl ser::SerializeStruct for Map {
    type Ok = Value;
    type Error = Failure;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, k: &'static str, v: &T) -> Result<(), Failure> {
        self.0.push((k.to_string(), v.serialize(ToValue)?));
        Ok(())
    }
    fn end(self) -> Result<Value, Failure> {
        Ok(self.done())
    }
}

impl ser::SerializeStructVariant for Map {
    type Ok = Value;
    type Error = Failure;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, k: &'static str, v: &T) -> Result<(), Failure> {
        self.0.push((k.to_string(), v.serialize(ToValue)?));
        Ok(())
    }
    fn end(self) -> Result<Value, Failure> {
        Ok(self.done())
    }
}

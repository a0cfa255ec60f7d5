//! Open design results: what a design outside the built-in kinds returns, stored as
//! [`Analysis::Plugin`](crate::Analysis::Plugin) next to the built-in variants.

use std::any::Any;
use std::fmt;

use serde::de::{DeserializeOwned, Error as _};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::design::design_by_name;

/// A design's own kind of result: printable, serializable to JSON (erased) and clonable.
///
/// Every `Serialize + Clone + Display + Debug + Send + Sync + 'static` type implements it, so a
/// plugin derives `Serialize`, `Deserialize` and `Clone` on its result struct and writes a
/// `Display`. Expressions inside keep the DAG sharing of
/// [`Analysis::to_json`](crate::Analysis::to_json) when they serialize with serde.
pub trait DesignResult: fmt::Display + fmt::Debug + Send + Sync + 'static {
    /// The result as JSON.
    ///
    /// # Errors
    /// Those of the result's `Serialize`.
    fn to_json(&self) -> Result<serde_json::Value, serde_json::Error>;
    /// A boxed copy.
    fn clone_box(&self) -> Box<dyn DesignResult>;
    /// The result as [`Any`], to downcast to its concrete type.
    fn as_any(&self) -> &dyn Any;
}

impl<T> DesignResult for T
where
    T: Serialize + Clone + fmt::Display + fmt::Debug + Send + Sync + 'static,
{
    fn to_json(&self) -> Result<serde_json::Value, serde_json::Error> {
        serde_json::to_value(self)
    }
    fn clone_box(&self) -> Box<dyn DesignResult> {
        Box::new(self.clone())
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
}

/// Reads a plugin's result of type `T` back from its JSON, boxed: what a design's
/// [`Design::read_result`](crate::Design::read_result) usually returns.
///
/// # Errors
/// Those of `T`'s `Deserialize`.
pub fn read_result<T: DesignResult + DeserializeOwned>(
    value: serde_json::Value,
) -> Result<Box<dyn DesignResult>, serde_json::Error> {
    Ok(Box::new(serde_json::from_value::<T>(value)?))
}

/// The result of a design plugin with the registered name of the design that made it.
///
/// Serialized as `{ "design": name, "value": the result's JSON }` (with `"kind": "plugin"`
/// inside an [`Analysis`](crate::Analysis)); read back through the registered design's
/// [`Design::read_result`](crate::Design::read_result), so the design must be linked into the
/// program that reads it.
pub struct PluginResult {
    design: String,
    result: Box<dyn DesignResult>,
}

impl PluginResult {
    /// The result `result` of the design registered as `design`.
    ///
    /// # Example
    /// ```
    /// use poincare_nlcontrol::PluginResult;
    /// let r = PluginResult::new("demo", 42_i32);
    /// assert_eq!((r.design(), r.downcast_ref::<i32>()), ("demo", Some(&42)));
    /// assert_eq!(r.to_string(), "42");
    /// ```
    pub fn new(design: &str, result: impl DesignResult) -> PluginResult {
        PluginResult { design: design.to_string(), result: Box::new(result) }
    }

    /// The name of the design that made the result.
    pub fn design(&self) -> &str {
        &self.design
    }

    /// The result.
    pub fn result(&self) -> &dyn DesignResult {
        self.result.as_ref()
    }

    /// The result as its concrete type, if it is a `T`.
    pub fn downcast_ref<T: 'static>(&self) -> Option<&T> {
        self.result.as_any().downcast_ref::<T>()
    }
}

impl Clone for PluginResult {
    fn clone(&self) -> PluginResult {
        PluginResult { design: self.design.clone(), result: self.result.clone_box() }
    }
}

impl fmt::Debug for PluginResult {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("PluginResult").field("design", &self.design).field("result", &self.result).finish()
    }
}

impl fmt::Display for PluginResult {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(self.result.as_ref(), f)
    }
}

/// Equal when made by the same design and equal as JSON.
impl PartialEq for PluginResult {
    fn eq(&self, other: &PluginResult) -> bool {
        self.design == other.design
            && matches!((self.result.to_json(), other.result.to_json()), (Ok(a), Ok(b)) if a == b)
    }
}

#[derive(Serialize)]
struct Written<'a> {
    design: &'a str,
    value: serde_json::Value,
}

#[derive(Deserialize)]
struct Read {
    design: String,
    value: serde_json::Value,
}

impl Serialize for PluginResult {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::Error;
        let value = self.result.to_json().map_err(S::Error::custom)?;
        Written { design: &self.design, value }.serialize(serializer)
    }
}

impl<'de> Deserialize<'de> for PluginResult {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<PluginResult, D::Error> {
        let Read { design, value } = Read::deserialize(deserializer)?;
        let plugin = design_by_name(&design).map_err(D::Error::custom)?;
        let result = plugin.read_result(value).map_err(D::Error::custom)?;
        Ok(PluginResult { design, result })
    }
}

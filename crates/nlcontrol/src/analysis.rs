//! The results stored on a [`crate::System`], one variant per kind of analysis or design.

use serde::{Deserialize, Serialize};

use crate::adaptive::{
    AdaptiveBackstepping, AdaptiveTracking, ApproximateAdaptiveRegulation, ApproximateAdaptiveTracking,
};
use crate::design::{
    DynamicExtension, InversionResults, IoLinearization, LocalZeroDynamics, NormalCoordinates, PluginResult,
    StateLinearization, ZeroDynamics,
};
use crate::error::NlError;
use crate::linear::LinearModel;
use crate::relative_degree::{Decoupling, RelativeDegrees, Structure};

/// One stored result; serialized with a `kind` tag and expressions in plain syntax.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Analysis {
    /// Relative degree of every output.
    VectorRelativeDegree(RelativeDegrees),
    /// Decoupling matrix and drift terms.
    Decoupling(Decoupling),
    /// Controllability, observability, involutivity, feedback linearizability.
    Structure(Structure),
    /// Input–output linearizing law.
    IoLinearization(IoLinearization),
    /// Normal-form coordinates.
    NormalCoordinates(NormalCoordinates),
    /// Zero dynamics on the zero-output manifold.
    ZeroDynamics(ZeroDynamics),
    /// Zero dynamics as a truncated series around an operating point.
    LocalZeroDynamics(LocalZeroDynamics),
    /// Exact state linearization of a single-input system.
    StateLinearization(StateLinearization),
    /// Right inverse by Hirschorn's or Singh's algorithm (`D`, `c`, `K`, `z`).
    Inversion(InversionResults),
    /// Dynamic extension making the decoupling matrix nonsingular.
    DynamicExtension(DynamicExtension),
    /// Jacobian linearization at an operating point.
    Linearization(LinearModel),
    /// Adaptive tracking after Ghanadan and Blankenship (the paper's `AdaptiveTracking`).
    AdaptiveTracking(Box<AdaptiveTracking>),
    /// Approximate adaptive tracking (the paper's `ApproximateAdaptiveTracking`).
    ApproximateAdaptiveTracking(Box<ApproximateAdaptiveTracking>),
    /// Approximate adaptive regulation (the regulation version of the paper's
    /// `ApproximateAdaptiveTracking`).
    ApproximateAdaptiveRegulation(Box<ApproximateAdaptiveRegulation>),
    /// Adaptive backstepping after Kanellakopoulos, Kokotović and Morse.
    AdaptiveBackstepping(Box<AdaptiveBackstepping>),
    /// The result of a design plugin of its own kind (`{ "kind": "plugin", "design": …,
    /// "value": … }`).
    Plugin(PluginResult),
}

/// What `poincare control design` writes: the method name and its result.
#[derive(Serialize)]
struct DesignReport<'a> {
    method: &'a str,
    result: &'a Analysis,
}

/// [`DesignReport`] read back.
#[derive(Deserialize)]
struct OwnedDesignReport {
    method: String,
    result: Analysis,
}

impl Analysis {
    /// JSON of the result, expressions in plain syntax over shared intermediates
    /// (see [`poincare_cas::to_shared_json_pretty`]).
    ///
    /// # Errors
    /// [`NlError::Json`] if serialization fails.
    pub fn to_json(&self) -> Result<String, NlError> {
        poincare_cas::to_shared_json_pretty(self).map_err(NlError::json("the analysis"))
    }

    /// JSON `{ "intermediates": …, "method": …, "result": … }` (see
    /// [`poincare_cas::to_shared_json`]).
    ///
    /// # Errors
    /// [`NlError::Json`] if serialization fails.
    pub fn to_design_json(&self, method: &str) -> Result<String, NlError> {
        poincare_cas::to_shared_json_pretty(&DesignReport { method, result: self })
            .map_err(NlError::json(format!("the design report of {method}")))
    }

    /// Reads a result written by [`Analysis::to_json`].
    ///
    /// # Errors
    /// [`NlError::Json`] with the parser's error as the source.
    pub fn from_json(text: &str) -> Result<Analysis, NlError> {
        poincare_cas::from_shared_json(text).map_err(NlError::json("the analysis"))
    }

    /// Reads `{ "method": …, "result": … }` written by [`Analysis::to_design_json`] (what
    /// `poincare control design` prints) into the method name and the result.
    ///
    /// # Errors
    /// [`NlError::Json`] with the parser's error as the source.
    ///
    /// # Example
    /// ```
    /// use poincare_cas::Expr;
    /// use poincare_nlcontrol::{Analysis, Generic, make_system};
    /// let [x, u] = ["x", "u"].map(Expr::symbol);
    /// let sys = make_system().states(&[x]).inputs(&[u]).full_f(&[-x + u]).h(&[x]).build().unwrap();
    /// let rd = Analysis::VectorRelativeDegree(sys.vector_relative_degree(&Generic::default()));
    /// let (method, back) = Analysis::from_design_json(&rd.to_design_json("rd").unwrap()).unwrap();
    /// assert_eq!((method.as_str(), back), ("rd", rd));
    /// ```
    pub fn from_design_json(text: &str) -> Result<(String, Analysis), NlError> {
        let r: OwnedDesignReport =
            poincare_cas::from_shared_json(text).map_err(NlError::json("the design report"))?;
        Ok((r.method, r.result))
    }
}

//! The results stored on a [`crate::System`], one variant per kind of analysis or design.

use serde::{Deserialize, Serialize};

use crate::design::{
    DynamicExtension, InversionResults, IoLinearization, LocalZeroDynamics, NormalCoordinates,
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
}

/// What `poincare control design` writes: the method name and its result.
#[derive(Serialize)]
struct DesignReport<'a> {
    method: &'a str,
    result: &'a Analysis,
}

impl Analysis {
    /// Pretty JSON of the result (expressions in plain syntax).
    ///
    /// # Errors
    /// [`NlError::ModelFile`] if serialization fails.
    pub fn to_json(&self) -> Result<String, NlError> {
        serde_json::to_string_pretty(self).map_err(|e| NlError::ModelFile { detail: e.to_string() })
    }

    /// Pretty JSON `{ "method": …, "result": … }`.
    ///
    /// # Errors
    /// [`NlError::ModelFile`] if serialization fails.
    pub fn to_design_json(&self, method: &str) -> Result<String, NlError> {
        serde_json::to_string_pretty(&DesignReport { method, result: self })
            .map_err(|e| NlError::ModelFile { detail: e.to_string() })
    }
}

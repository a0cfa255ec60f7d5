//! The results stored on a [`crate::System`], one variant per kind of analysis or design.

use serde::{Deserialize, Serialize};

use crate::design::{
    DynamicExtension, InversionResults, IoLinearization, LocalZeroDynamics, NormalCoordinates,
    StateLinearization, ZeroDynamics,
};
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

//! Nonlinear designs, each a [`Design`] plugin registered with `inventory` and found by name.
//!
//! A plugin in another crate registers with
//! `poincare_nlcontrol::inventory::submit! { poincare_nlcontrol::DesignRegistration { … } }`;
//! that crate must be referenced from the final binary (`use my_designs as _;`) or the linker
//! may drop the registration.

mod dynamic_extension;
mod inversion;
mod io_linearize;
mod manifold;
mod normal_form;
mod state_linearize;
mod zero_dynamics;

use std::collections::BTreeMap;
use std::sync::LazyLock;

use poincare_cas::Expr;
use serde::{Deserialize, Serialize};

use crate::adaptive::AdaptiveOptions;
use crate::analysis::Analysis;
use crate::error::NlError;
use crate::system::System;
use crate::zero_test::{Generic, ZeroTest};

pub use dynamic_extension::{DynamicExtension, ExtensionRound, dynamic_extension};
pub use inversion::{InversionResults, hirschorn, singh};
pub use io_linearize::{IoLinearization, PseudoInverse, SYMBOLIC_INVERSE_LIMIT, io_linearize};
pub use normal_form::{NormalCoordinates, normal_coordinates};
pub use state_linearize::{
    DEFAULT_ANSATZ_DEGREE, MAX_ANSATZ_TERMS, StateLinearization, state_linearize, state_linearize_with_degree,
};
pub use zero_dynamics::{
    LocalZeroDynamics, MAX_ZERO_DYNAMICS_ORDER, ZeroDynamics, local_zero_dynamics, zero_dynamics,
};

/// Options of the designs: those every design may read, and the parameters of the adaptive
/// designs (poles, gains) in [`DesignOptions::adaptive`]. A design ignores the options it does
/// not use; build them with `..Default::default()` so that new options keep old code working.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct DesignOptions {
    /// Series order for local designs (`local_zero_dynamics`, default 3), and the degree bound of
    /// the polynomial ansatz of `state_linearize` (default [`DEFAULT_ANSATZ_DEGREE`]).
    pub order: Option<usize>,
    /// Operating point `(state, value)`; states not listed are 0.
    pub point: Vec<(Expr, Expr)>,
    /// Complementary coordinates of the normal form: state symbols, or any expressions of the
    /// states (for `local_zero_dynamics`); chosen automatically when empty.
    pub eta: Vec<Expr>,
    /// Parameters of `adaptive_tracking`, `approximate_adaptive_tracking` and
    /// `adaptive_backstepping`; they report a missing one as [`NlError::MissingOption`].
    pub adaptive: AdaptiveOptions,
}

/// A nonlinear design applied to a [`System`].
pub trait Design: Send + Sync {
    /// The registered name (`"io_linearize"`, `"singh"`, …).
    fn name(&self) -> &'static str;
    /// One line on what it computes.
    fn description(&self) -> &'static str;
    /// Runs the design with the given zero test.
    ///
    /// # Errors
    /// When the design does not apply to the system; [`NlError::MissingOption`] when it needs
    /// an option that `opts` does not give (the adaptive designs' poles and gains).
    fn run(&self, sys: &System, opts: &DesignOptions, zt: &dyn ZeroTest) -> Result<Analysis, NlError>;
}

/// The registration of a design plugin.
pub struct DesignRegistration {
    /// Name looked up by [`design_by_name`].
    pub name: &'static str,
    /// Builds the plugin.
    pub constructor: fn() -> Box<dyn Design>,
}

inventory::collect!(DesignRegistration);

type Registry = Result<BTreeMap<&'static str, fn() -> Box<dyn Design>>, NlError>;

static REGISTRY: LazyLock<Registry> = LazyLock::new(|| {
    let mut map: BTreeMap<&'static str, fn() -> Box<dyn Design>> = BTreeMap::new();
    for r in inventory::iter::<DesignRegistration> {
        if let Some(prev) = map.insert(r.name, r.constructor) {
            return Err(NlError::DuplicateDesign {
                name: r.name.into(),
                first: prev().description().into(),
                second: (r.constructor)().description().into(),
            });
        }
    }
    Ok(map)
});

/// The registered design names, sorted.
///
/// # Errors
/// [`NlError::DuplicateDesign`] when two plugins share a name.
pub fn design_names() -> Result<Vec<&'static str>, NlError> {
    Ok(REGISTRY.as_ref().map_err(Clone::clone)?.keys().copied().collect())
}

/// The design registered as `name`.
///
/// # Errors
/// [`NlError::UnknownDesign`] with the sorted known names, or [`NlError::DuplicateDesign`].
///
/// # Example
/// ```
/// let d = poincare_nlcontrol::design_by_name("io_linearize").unwrap();
/// assert_eq!(d.name(), "io_linearize");
/// assert!(poincare_nlcontrol::design_by_name("nope").is_err());
/// ```
pub fn design_by_name(name: &str) -> Result<Box<dyn Design>, NlError> {
    let map = REGISTRY.as_ref().map_err(Clone::clone)?;
    map.get(name).map(|c| c()).ok_or_else(|| NlError::UnknownDesign {
        name: name.into(),
        known: map.keys().copied().collect::<Vec<_>>().join(", "),
    })
}

/// Runs the design `name` with the generic zero test and stores its result on `sys` under that
/// name (the seed's adaptive functions return the system with the results appended; here they
/// are stored, see [`System::get_results`]); returns the result.
///
/// # Errors
/// As [`design_by_name`] and the design itself ([`NlError::MissingOption`] for a parameter the
/// design needs and that is not given).
///
/// # Example
/// ```
/// use poincare_cas::Expr;
/// use poincare_nlcontrol::adaptive::AdaptiveOptions;
/// use poincare_nlcontrol::{Analysis, DesignOptions, apply_design, make_system};
/// let [x1, x2, u, th] = ["x1", "x2", "u", "th"].map(Expr::symbol);
/// let mut sys = make_system().states(&[x1, x2]).inputs(&[u]).parameters(&[th])
///     .full_f(&[x2, th * x1.powi(2) + u]).h(&[x1]).build().unwrap();
/// let adaptive = AdaptiveOptions { poles: vec![vec![(-1.0).into(), (-2.0).into()]], gain: vec![5.0], ..Default::default() };
/// apply_design(&mut sys, "adaptive_tracking", &DesignOptions { adaptive, ..Default::default() }).unwrap();
/// let Analysis::AdaptiveTracking(at) = sys.get_results("adaptive_tracking").unwrap() else { panic!() };
/// assert_eq!(at.theta, vec![th]);
/// ```
pub fn apply_design(sys: &mut System, name: &str, opts: &DesignOptions) -> Result<Analysis, NlError> {
    let d = design_by_name(name)?;
    let result = d.run(sys, opts, &Generic::default())?;
    sys.store(name, result.clone());
    Ok(result)
}

/// Names fresh symbols `prefix1, prefix2, …` that clash with no symbol of the system (an
/// underscore is appended to the prefix until they are free).
pub(crate) fn fresh_symbols(sys: &System, prefix: &str, count: usize) -> Vec<Expr> {
    let used: Vec<Expr> =
        sys.x().iter().chain(sys.u()).chain(sys.theta()).chain(sys.constants()).copied().collect();
    let mut p = prefix.to_string();
    loop {
        let cand: Vec<Expr> = (1..=count).map(|i| Expr::symbol(&format!("{p}{i}"))).collect();
        if cand.iter().all(|c| !used.contains(c)) {
            return cand;
        }
        p.push('_');
    }
}

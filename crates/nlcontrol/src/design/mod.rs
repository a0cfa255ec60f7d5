//! Nonlinear designs, each a [`Design`] plugin registered with
//! [`register_design!`](crate::register_design) and found by name in the workspace's one plugin
//! registry ([`poincare_cas::Registry`]).
//!
//! A plugin in another crate implements [`Design`] (its name is [`Design::name`], written
//! once), may return its own kind of result ([`Analysis::Plugin`] holding a [`PluginResult`])
//! and read its own options from the `[design]` table ([`Design::own_options`],
//! [`DesignOptions::own_options`]), and registers with
//! `poincare_nlcontrol::register_design!(MyDesign);`. Two designs registered under one name
//! make that name an error naming both registrants; the other designs stay usable. The plugin
//! crate must be referenced from the final binary (`use my_designs as _;`) or the linker may
//! drop the registration; `examples/sliding-mode-design` is such a crate.

mod dynamic_extension;
mod inversion;
mod io_linearize;
mod manifold;
mod normal_form;
mod plugin_result;
mod state_linearize;
mod zero_dynamics;

use std::collections::BTreeMap;
use std::sync::LazyLock;

use poincare_cas::{Entry, Expr, Registry, RegistryError, Site};
use serde::de::DeserializeOwned;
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
pub use plugin_result::{DesignResult, PluginResult, read_result};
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
    /// The keys of the `[design]` table beyond the options above: a plugin design's own
    /// options ([`Design::own_options`]), read with [`DesignOptions::own_options`].
    pub own: serde_json::Map<String, serde_json::Value>,
    /// The line of each key of [`DesignOptions::own`] in its system file, for error messages.
    #[serde(skip)]
    pub own_lines: BTreeMap<String, usize>,
}

/// The keys of the `[design]` table that every design shares.
pub const SHARED_DESIGN_KEYS: [&str; 8] =
    ["method", "order", "point", "eta", "poles", "observer_poles", "gain", "step_gains"];

impl DesignOptions {
    /// The design's own options, deserialized from [`DesignOptions::own`] (give the options
    /// struct `#[serde(deny_unknown_fields)]` and defaults as it needs).
    ///
    /// # Errors
    /// [`NlError::InvalidOwnOptions`] with the deserializer's error as its source, charged to
    /// `method`.
    ///
    /// # Example
    /// ```
    /// # use poincare_nlcontrol::DesignOptions;
    /// #[derive(serde::Deserialize)]
    /// struct Mine { width: f64 }
    /// let mut opts = DesignOptions::default();
    /// opts.own.insert("width".into(), 0.5.into());
    /// assert_eq!(opts.own_options::<Mine>("mine").unwrap().width, 0.5);
    /// ```
    pub fn own_options<T: DeserializeOwned>(&self, method: &str) -> Result<T, NlError> {
        serde_json::from_value(serde_json::Value::Object(self.own.clone())).map_err(|e| {
            NlError::InvalidOwnOptions {
                method: method.to_string(),
                value: serde_json::Value::Object(self.own.clone()).to_string(),
                source: e.into(),
            }
        })
    }

    /// Refuses keys of [`DesignOptions::own`] that `design` does not read (none, without a
    /// design): catches typos in the `[design]` table.
    ///
    /// # Errors
    /// [`NlError::UnknownOption`] naming the first such key and the keys allowed.
    pub fn check_own_options(&self, design: Option<&dyn Design>) -> Result<(), NlError> {
        let own: &[&str] = design.map(|d| d.own_options()).unwrap_or(&[]);
        match self.own.keys().find(|k| !own.contains(&k.as_str())) {
            None => Ok(()),
            Some(key) => Err(NlError::UnknownOption {
                option: key.clone(),
                line: self.own_lines.get(key).copied(),
                method: design.map_or_else(|| "the design".to_string(), |d| d.name().to_string()),
                known: SHARED_DESIGN_KEYS
                    .iter()
                    .chain(own)
                    .map(|k| format!("`{k}`"))
                    .collect::<Vec<_>>()
                    .join(", "),
            }),
        }
    }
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
    /// The keys of the `[design]` table this design reads beyond [`SHARED_DESIGN_KEYS`] (its
    /// own options, in [`DesignOptions::own`]); by default none, and any other key is refused.
    fn own_options(&self) -> &'static [&'static str] {
        &[]
    }
    /// The shared options of [`SHARED_DESIGN_KEYS`] (besides `method`) that this design reads:
    /// `order`, `point`, `eta`, `poles`, `observer_poles`, `gain`, `step_gains`. A front end
    /// refuses one given for a design that does not read it (`--gain` to `io_linearize`)
    /// rather than ignore it. By default `None`: not declared, nothing is refused.
    fn reads(&self) -> Option<&'static [&'static str]> {
        None
    }
    /// Reads back a [`PluginResult`] this design made, from the JSON of its result (usually
    /// [`read_result::<MyResult>`](read_result)). By default: refused.
    ///
    /// # Errors
    /// When `value` is not such a result, or the design does not read results back.
    fn read_result(&self, value: serde_json::Value) -> Result<Box<dyn DesignResult>, serde_json::Error> {
        use serde::de::Error;
        let _ = value;
        Err(serde_json::Error::custom(format!("design `{}` does not read its results back", self.name())))
    }
}

/// The registration of a design plugin, as [`register_design!`](crate::register_design)
/// writes it.
pub struct DesignRegistration {
    /// The design.
    pub design: &'static dyn Design,
    /// Where it was registered.
    pub site: Site,
}

inventory::collect!(DesignRegistration);

/// Registers a design (a constant value of a type implementing [`Design`]) under its
/// [`Design::name`], recording the calling module, file and line for the error on a duplicate
/// name.
#[macro_export]
macro_rules! register_design {
    ($design:expr $(,)?) => {
        $crate::inventory::submit! {
            $crate::DesignRegistration { design: &$design, site: $crate::__registration_site!() }
        }
    };
}

static REGISTRY: LazyLock<Registry<&'static dyn Design>> = LazyLock::new(|| {
    Registry::new(inventory::iter::<DesignRegistration>.into_iter().map(|r| Entry {
        name: r.design.name(),
        item: r.design,
        site: r.site,
    }))
});

/// The registered design names, sorted (a name registered twice is listed once).
pub fn design_names() -> Vec<&'static str> {
    REGISTRY.names()
}

/// The design registered as `name`.
///
/// # Errors
/// [`NlError::UnknownDesign`] with the sorted known names, or [`NlError::DuplicateDesign`]
/// naming both registrants when two plugins share the name.
///
/// # Example
/// ```
/// let d = poincare_nlcontrol::design_by_name("io_linearize").unwrap();
/// assert_eq!(d.name(), "io_linearize");
/// assert!(poincare_nlcontrol::design_by_name("nope").is_err());
/// ```
pub fn design_by_name(name: &str) -> Result<&'static dyn Design, NlError> {
    REGISTRY.get(name).copied().map_err(|e| match e {
        RegistryError::Unknown { name, known } => NlError::UnknownDesign { name, known },
        RegistryError::Duplicate { name, first, second } => {
            NlError::DuplicateDesign { name, registrants: Box::new([first, second]) }
        }
    })
}

/// Runs the design `name` with the generic zero test and stores its result on `sys` under that
/// name (the paper's adaptive functions return the system with the results appended; here they
/// are stored, see [`System::get_results`]); returns the result.
///
/// # Errors
/// As [`design_by_name`], [`DesignOptions::check_own_options`] and the design itself
/// ([`NlError::MissingOption`] for a parameter the design needs and that is not given).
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
    opts.check_own_options(Some(d))?;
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

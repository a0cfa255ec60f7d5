//! A sliding-mode controller design for `poincare-nlcontrol`, written the way a third-party
//! crate adds a design: implement [`Design`], return a result of its own kind
//! ([`SlidingMode`] inside a [`PluginResult`]), read its own options from the `[design]` table,
//! and register with [`poincare_nlcontrol::register_design!`] (the name is [`Design::name`],
//! written once).
//!
//! For a single-input single-output system `x' = f(x) + g(x) u`, `y = h(x)` of relative degree
//! `r`, the design returns the sliding variable `s = (d/dt + λ)^(r-1) y` and the law
//!
//! ```text
//! u = ( -k tanh(s/φ) - L_f^r h - Σ_{i<r-1} C(r-1, i) λ^(r-1-i) L_f^(i+1) h ) / (L_g L_f^(r-1) h)
//! ```
//!
//! which gives `s' = -k tanh(s/φ)`: `s` reaches the boundary layer and stays there against
//! any matched disturbance smaller than `k`, and on it `y` decays with the poles `-λ`. The law
//! divides by `L_g L_f^(r-1) h`, which must not vanish where the system runs.
//!
//! Options, in the `[design]` table of a system file:
//!
//! ```toml
//! [design]
//! method = "sliding_mode"
//! lambda = 2.0           # pole of the surface (> 0)
//! switching_gain = 1.5   # k (> 0): the disturbance bound it rejects
//! boundary_layer = 0.05  # φ (> 0, default 0.05): width of the smoothed switching
//! ```
//!
//! The final program must reference this crate (`use sliding_mode_design as _;`) or the linker
//! may drop the registration; this crate's binary does, and runs the `poincare` command line:
//! `cargo run -p sliding-mode-design -- control design systems/pendulum.toml`.
//!
//! ```
//! use poincare_cas::Expr;
//! use poincare_nlcontrol::{Analysis, DesignOptions, apply_design, make_system};
//! use sliding_mode_design::SlidingMode;
//!
//! let [x1, x2, u] = ["x1", "x2", "u"].map(Expr::symbol);
//! let mut sys = make_system().states(&[x1, x2]).inputs(&[u]).full_f(&[x2, -x1.sin() + u]).h(&[x1]).build().unwrap();
//! let mut opts = DesignOptions::default();
//! opts.own.insert("lambda".into(), 2.0.into());
//! opts.own.insert("switching_gain".into(), 1.0.into());
//! let Analysis::Plugin(result) = apply_design(&mut sys, "sliding_mode", &opts).unwrap() else { panic!() };
//! let sm = result.downcast_ref::<SlidingMode>().unwrap();
//! assert_eq!(sm.relative_degree, 2);
//! // s = y' + λ y = x2 + 2 x1
//! assert_eq!(sm.surface.eval(&[(x1, 1.0), (x2, 3.0)]).unwrap(), 5.0);
//! ```

mod result;

use poincare_cas::Expr;
use poincare_nlcontrol::{
    Analysis, Design, DesignOptions, DesignResult, NlError, PluginResult, System, ZeroTest, lie_derivative,
    read_result,
};
use serde::Deserialize;

pub use result::SlidingMode;

/// The registered name.
pub const NAME: &str = "sliding_mode";

/// The design's own options (the `[design]` keys beyond the shared ones).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SlidingModeOptions {
    /// Pole `λ > 0` of the sliding surface.
    pub lambda: f64,
    /// Switching gain `k > 0`.
    pub switching_gain: f64,
    /// Boundary-layer width `φ > 0`.
    #[serde(default = "default_boundary_layer")]
    pub boundary_layer: f64,
}

fn default_boundary_layer() -> f64 {
    0.05
}

impl SlidingModeOptions {
    /// Refuses non-positive or non-finite values.
    fn check(&self) -> Result<(), NlError> {
        let values = [
            ("lambda", self.lambda),
            ("switching_gain", self.switching_gain),
            ("boundary_layer", self.boundary_layer),
        ];
        match values.iter().find(|(_, v)| !(v.is_finite() && *v > 0.0)) {
            Some((name, v)) => Err(NlError::InvalidOption {
                option: (*name).to_string(),
                value: v.to_string(),
                reason: format!("{NAME} needs a finite positive value"),
            }),
            None => Ok(()),
        }
    }
}

/// The sliding-mode design plugin.
pub struct SlidingModeDesign;

impl Design for SlidingModeDesign {
    fn name(&self) -> &'static str {
        NAME
    }
    fn description(&self) -> &'static str {
        "sliding-mode regulator s = (d/dt + lambda)^(r-1) y, s' = -k tanh(s/phi) (lambda, switching_gain, boundary_layer)"
    }
    fn run(&self, sys: &System, opts: &DesignOptions, zt: &dyn ZeroTest) -> Result<Analysis, NlError> {
        let own: SlidingModeOptions = opts.own_options(NAME)?;
        own.check()?;
        Ok(Analysis::Plugin(PluginResult::new(NAME, sliding_mode(sys, &own, zt)?)))
    }
    fn own_options(&self) -> &'static [&'static str] {
        &["lambda", "switching_gain", "boundary_layer"]
    }
    fn read_result(&self, value: serde_json::Value) -> Result<Box<dyn DesignResult>, serde_json::Error> {
        read_result::<SlidingMode>(value)
    }
}

poincare_nlcontrol::register_design!(SlidingModeDesign);

fn not_applicable(reason: String) -> NlError {
    NlError::NotApplicable { method: NAME.into(), reason }
}

/// The sliding-mode regulator of a single-input single-output system of finite relative degree.
///
/// # Errors
/// [`NlError::NotApplicable`] for several inputs or outputs, or an infinite relative degree;
/// [`NlError::Cas`] if the law cannot be formed.
pub fn sliding_mode(
    sys: &System,
    opts: &SlidingModeOptions,
    zt: &dyn ZeroTest,
) -> Result<SlidingMode, NlError> {
    if sys.u().len() != 1 || sys.h().len() != 1 {
        return Err(not_applicable(format!(
            "needs one input and one output, the system has {} and {}",
            sys.u().len(),
            sys.h().len()
        )));
    }
    let Some(r) = sys.vector_relative_degree(zt).degrees[0] else {
        return Err(not_applicable("the output has no finite relative degree".into()));
    };
    let (x, f, h) = (sys.x(), sys.f(), sys.h()[0]);
    let g = sys.g().col_vec(0).unwrap_or_default();
    // y^(i) = L_f^i h for i < r, and L_f^r h.
    let lf: Vec<Expr> = (0..=r).map(|i| lie_derivative(f, h, x, i)).collect();
    let decoupling = lie_derivative(&g, lf[r - 1], x, 1);
    let lambda = Expr::float(opts.lambda);
    let coefficient =
        |i: usize| Expr::int(binomial(r - 1, i)) * lambda.powi(i64::try_from(r - 1 - i).unwrap_or(0));
    let surface = Expr::add_all((0..r).map(|i| coefficient(i) * lf[i]));
    let along = Expr::add_all((0..r - 1).map(|i| coefficient(i) * lf[i + 1]));
    let switching = Expr::float(opts.switching_gain) * (surface / Expr::float(opts.boundary_layer)).tanh();
    let law = (-switching - lf[r] - along).try_div(decoupling)?;
    Ok(SlidingMode {
        relative_degree: r,
        output_derivatives: lf[..r].to_vec(),
        decoupling,
        surface,
        law,
        lambda: opts.lambda,
        switching_gain: opts.switching_gain,
        boundary_layer: opts.boundary_layer,
    })
}

/// `C(n, k)`.
fn binomial(n: usize, k: usize) -> i64 {
    (0..k).fold(1i64, |c, i| c * (n - i) as i64 / (i + 1) as i64)
}

//! What a simulation of a control system is built from besides the system ([`LoopRequest`]:
//! the law, its options, values by name, inputs and references), what it builds
//! ([`SystemLoop`]) and why it may not ([`LoopError`]). [`crate::system_loop`] and
//! [`crate::loop_from_file`] do the building.

use nalgebra::Complex;
use poincare_cas::Expr;
use poincare_model::{ModelError, NamedValue, OdeModel, ValueError, ValueSource};
use thiserror::Error;

use crate::closed_loop::{ClosedLoopDesign, ControlLaw};
use crate::design::DesignOptions;
use crate::error::NlError;

/// Options of a control law that replace, key by key, those of the design options (a system
/// file's `[design]` table); `None` keeps the design's.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LawOptions {
    /// Error-dynamics poles ([`crate::adaptive::AdaptiveOptions::poles`]).
    pub poles: Option<Vec<Vec<Complex<f64>>>>,
    /// Observer poles of the approximate laws.
    pub observer_poles: Option<Vec<Vec<Complex<f64>>>>,
    /// Adaptation gain.
    pub gain: Option<Vec<f64>>,
    /// The gains of adaptive backstepping.
    pub step_gains: Option<Vec<f64>>,
}

impl LawOptions {
    /// The name of the first option given (`poles`, `observer_poles`, `gain`, `step_gains`).
    pub fn first_given(&self) -> Option<&'static str> {
        self.given().first().copied()
    }

    /// The names of the options given, in the order of [`LawOptions::first_given`].
    pub fn given(&self) -> Vec<&'static str> {
        [
            ("poles", self.poles.is_some()),
            ("observer_poles", self.observer_poles.is_some()),
            ("gain", self.gain.is_some()),
            ("step_gains", self.step_gains.is_some()),
        ]
        .into_iter()
        .filter_map(|(name, given)| given.then_some(name))
        .collect()
    }

    /// `design` with the options given here in place of its own.
    ///
    /// # Example
    /// ```
    /// use poincare_nlcontrol::{DesignOptions, LawOptions};
    /// let mut design = DesignOptions::default();
    /// design.adaptive.gain = vec![5.0];
    /// design.adaptive.step_gains = vec![1.0];
    /// let law = LawOptions { gain: Some(vec![2.0]), ..LawOptions::default() };
    /// let merged = law.over(&design);
    /// assert_eq!((merged.adaptive.gain, merged.adaptive.step_gains), (vec![2.0], vec![1.0]));
    /// ```
    pub fn over(&self, design: &DesignOptions) -> DesignOptions {
        let mut d = design.clone();
        let a = &mut d.adaptive;
        if let Some(p) = &self.poles {
            a.poles.clone_from(p);
        }
        if let Some(p) = &self.observer_poles {
            a.observer_poles.clone_from(p);
        }
        if let Some(g) = &self.gain {
            a.gain.clone_from(g);
        }
        if let Some(g) = &self.step_gains {
            a.step_gains.clone_from(g);
        }
        d
    }
}

/// What a run of a system is built from besides the system and its design options.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LoopRequest {
    /// The control law closing the loop; `None` for the open loop.
    pub law: Option<ControlLaw>,
    /// The law's options over the design options.
    pub options: LawOptions,
    /// Values by name: states, parameters and constants (every one needs a value); with an
    /// [`ValueSource::Override`], also a constant input of the open loop; in a closed loop a
    /// name of an [`ValueSource::Initial`] or [`ValueSource::Override`] value that is no state
    /// or parameter is an estimate's initial value.
    pub values: Vec<NamedValue>,
    /// Initial values of the closed loop's estimates by name (each must be one); an estimate's
    /// value among `values` replaces the one given here.
    pub estimates: Vec<(String, f64)>,
    /// Open loop: inputs by name as expressions of `t`, the states, the parameters and the
    /// constants (inputs not given are held at their value, zero by default).
    pub inputs: Vec<(String, Expr)>,
    /// Closed loop: references by output label, expressions of `t`, the parameters and the
    /// constants (zero for outputs not given).
    pub references: Vec<(String, Expr)>,
}

/// A system's loop under a control law with its initial state.
#[derive(Clone, Debug, PartialEq)]
pub struct ClosedLoopRun {
    /// The loop ([`ClosedLoopDesign::spec`] carries the parameters' values).
    pub design: ClosedLoopDesign,
    /// The initial state `[x(0); θ̂(0)]`.
    pub z0: Vec<f64>,
    /// The reference of each output, `None` where none was given (it is then zero).
    pub references: Vec<Option<Expr>>,
}

/// A system's open loop `x' = f + g u` as an ODE.
#[derive(Clone, Debug, PartialEq)]
pub struct OpenLoopRun {
    /// The ODE: inputs given as expressions are substituted, the others are parameters.
    pub model: OdeModel,
    /// The initial state.
    pub x0: Vec<f64>,
    /// Every parameter of `model` with its value: the system's parameters, its constants,
    /// then the held inputs.
    pub parameters: Vec<(Expr, f64)>,
    /// Each input with what it is: its expression, or its own symbol when held.
    pub inputs: Vec<(Expr, Expr)>,
}

/// What [`crate::system_loop`] builds.
#[derive(Clone, Debug, PartialEq)]
pub enum SystemLoop {
    /// Under a control law.
    Closed(ClosedLoopRun),
    /// Without one.
    Open(OpenLoopRun),
}

/// Why a loop cannot be built, naming the culprit.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum LoopError {
    /// The system file does not make a system or design options.
    #[error(transparent)]
    System(#[from] NlError),
    /// A value that names nothing it may name, or a parameter or constant without a value.
    #[error(transparent)]
    Values(#[from] ValueError),
    /// An input given for a name that is no input.
    #[error("input `{name}`: not an input (inputs: {})", inputs.join(", "))]
    NotAnInput {
        /// The name given.
        name: String,
        /// The system's inputs.
        inputs: Vec<String>,
    },
    /// An input expression with a symbol that is not the time, a state or a parameter.
    #[error("input `{name}`: unknown symbol `{symbol}` (allowed: t, the states and the parameters)")]
    InputSymbol {
        /// The input.
        name: String,
        /// The stranger.
        symbol: String,
    },
    /// A reference for a label that is no output.
    #[error("reference `{label}`: not an output (outputs: {})", outputs.join(", "))]
    NotAnOutput {
        /// The label given.
        label: String,
        /// The system's output labels.
        outputs: Vec<String>,
    },
    /// A reference with a symbol that is not the time or a parameter.
    #[error("reference of `{output}`: unknown symbol `{symbol}` (allowed: t and the parameters)")]
    ReferenceSymbol {
        /// The output.
        output: String,
        /// The stranger.
        symbol: String,
    },
    /// A law option for the open loop.
    #[error("the option `{option}` needs a control law")]
    OptionWithoutLaw {
        /// The option (`poles`, `observer_poles`, `gain`, `step_gains`).
        option: &'static str,
    },
    /// A law option the chosen law does not read.
    #[error("the option `{option}` is not read by `{law}` (it reads {})", list_or_none(reads))]
    OptionNotRead {
        /// The option (`poles`, `observer_poles`, `gain`, `step_gains`).
        option: &'static str,
        /// The law.
        law: crate::ControlLaw,
        /// The options it reads.
        reads: &'static [&'static str],
    },
    /// A reference for the open loop.
    #[error("the reference of `{output}` needs a control law")]
    ReferenceWithoutLaw {
        /// The output label.
        output: String,
    },
    /// An input given for a closed loop, whose inputs the law sets.
    #[error("input `{name}`: the inputs are set by the control law")]
    InputWithLaw {
        /// The input.
        name: String,
    },
    /// An initial value for a name that is no state, parameter or estimate of the loop.
    #[error(
        "`{name}` is neither a parameter, a state nor an estimate of the loop (estimates: {})",
        names(estimates)
    )]
    NotAnEstimate {
        /// The name given.
        name: String,
        /// The value given.
        value: f64,
        /// Where it was given; `None` for [`LoopRequest::estimates`].
        origin: Option<ValueSource>,
        /// The loop's estimates.
        estimates: Vec<String>,
    },
    /// The law does not apply, or lacks or cannot read an option.
    #[error("{law}: {source}")]
    Design {
        /// The law.
        law: ControlLaw,
        /// The design's error.
        source: NlError,
    },
    /// The open loop's ODE does not validate.
    #[error(transparent)]
    Model(#[from] ModelError),
}

fn names(list: &[String]) -> String {
    if list.is_empty() { "none".into() } else { list.join(", ") }
}

/// `a, b` or `none`.
fn list_or_none(names: &[&str]) -> String {
    if names.is_empty() { "none".into() } else { names.join(", ") }
}

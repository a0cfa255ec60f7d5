//! The options that choose and shape a control law, shared by `poincare simulate` and
//! `poincare codegen` (the file's `[simulate]` and `[design]` tables fill in what is not given).

/// `--law` and its options.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct LawArgs {
    /// Close the loop with a control law (control-system files): `io_linearize`,
    /// `adaptive_tracking`, `approximate_adaptive_tracking`, `adaptive_backstepping` or
    /// `approximate_adaptive_regulation`.
    #[arg(long)]
    pub law: Option<String>,
    /// Closed-loop poles, comma separated: `--poles -2,-3` (`;` between the outputs:
    /// `-1,-2;-3`); default: `poles` of `[simulate]`, then of `[design]`.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub poles: Vec<String>,
    /// Poles of the error observer of the approximate laws, written as `--poles` (default:
    /// `observer_poles` of `[design]`).
    #[arg(long, allow_hyphen_values = true)]
    pub observer_poles: Option<String>,
    /// Adaptation gain of the adaptive laws: one value, or one per unknown (`1,10`; default:
    /// `gain` of `[design]`).
    #[arg(long, allow_hyphen_values = true)]
    pub gain: Option<String>,
    /// The gains c_i of `adaptive_backstepping`, one per state (`1,2,3`; default:
    /// `step_gains` of `[design]`).
    #[arg(long, allow_hyphen_values = true)]
    pub step_gains: Option<String>,
    /// A reference for an output, an expression of t: `--reference y="sin(t)"` (default 0).
    #[arg(long = "reference", allow_hyphen_values = true)]
    pub reference: Vec<String>,
}

impl LawArgs {
    /// The first of these options that is given (its flag), for files that take no law.
    pub fn first_given(&self) -> Option<&'static str> {
        [
            ("--law", self.law.is_some()),
            ("--poles", !self.poles.is_empty()),
            ("--observer-poles", self.observer_poles.is_some()),
            ("--gain", self.gain.is_some()),
            ("--step-gains", self.step_gains.is_some()),
            ("--reference", !self.reference.is_empty()),
        ]
        .into_iter()
        .find_map(|(flag, given)| given.then_some(flag))
    }
}

/// The command-line flag of a law or design option: `step_gains` → `--step-gains`.
pub(crate) fn flag_of(option: &str) -> String {
    format!("--{}", option.replace('_', "-"))
}

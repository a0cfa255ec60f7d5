//! The options of a control law from the command line (`--poles`, `--observer-poles`,
//! `--gain`, `--step-gains`) and `poles` of `[simulate]`, read as the library's
//! [`LawOptions`]; a value that does not read names its flag.

use poincare_nlcontrol::LawOptions;
use poincare_nlcontrol::adaptive::{parse_numbers, parse_pole_lists};

use crate::error::CliError;
use crate::law_args::LawArgs;

/// The law options of the flags, `--poles` before `poles` of `[simulate]` (`table_poles`).
pub(crate) fn law_options(control: &LawArgs, table_poles: &[f64]) -> Result<LawOptions, CliError> {
    let flag = |f: &'static str| CliError::system_argument(f);
    let poles = if !control.poles.is_empty() {
        Some(parse_pole_lists(&control.poles.join(","), "poles").map_err(flag("--poles"))?)
    } else if !table_poles.is_empty() {
        let text: Vec<String> = table_poles.iter().map(f64::to_string).collect();
        Some(parse_pole_lists(&text.join(","), "poles").map_err(flag("--poles"))?)
    } else {
        None
    };
    let read = |text: Option<&str>, option: &str, name: &'static str| {
        text.map(|t| parse_numbers(t, option).map_err(flag(name))).transpose()
    };
    Ok(LawOptions {
        poles,
        observer_poles: control
            .observer_poles
            .as_deref()
            .map(|t| parse_pole_lists(t, "observer_poles").map_err(flag("--observer-poles")))
            .transpose()?,
        gain: read(control.gain.as_deref(), "gain", "--gain")?,
        step_gains: read(control.step_gains.as_deref(), "step_gains", "--step-gains")?,
    })
}

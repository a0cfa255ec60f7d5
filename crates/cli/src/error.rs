//! Errors of the command line: each prints as one line.

use thiserror::Error;

/// What went wrong, with the culprit named.
#[derive(Debug, Error)]
pub enum CliError {
    /// An error of the expression engine, with the argument it came from.
    #[error("{what}: {source}")]
    Cas {
        /// Which argument.
        what: String,
        /// The engine's error.
        source: poincare_cas::CasError,
    },
    /// A malformed `name=value` binding or list.
    #[error("bad argument `{arg}`: {why}")]
    BadArgument {
        /// The argument as given.
        arg: String,
        /// Why it is wrong.
        why: String,
    },
    /// A file that cannot be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file, as given.
        path: String,
        /// The system's error.
        source: std::io::Error,
    },
    /// A trajectory or a plot that cannot be written.
    #[error("{path}: {}", output_reason(source))]
    Output {
        /// The file, as given.
        path: String,
        /// The writer's error.
        source: Box<poincare_model::ModelError>,
    },
    /// A multibody model file that does not read or derive (the error names the line).
    #[error("{file}: {source}")]
    Model {
        /// The model file.
        file: String,
        /// The multibody error.
        source: Box<poincare_multibody::MultibodyError>,
    },
    /// A control-system file that does not read, or a design on it that does not apply.
    #[error("{file}: {source}")]
    System {
        /// The system file.
        file: String,
        /// The control error.
        source: Box<poincare_nlcontrol::NlError>,
    },
    /// A model that does not validate or compile, or values that do not fit it.
    #[error("{file}: {source}")]
    Jit {
        /// The file the model came from.
        file: String,
        /// The runtime's error.
        source: Box<poincare_jit::JitError>,
    },
    /// A feature of a file or option that the command does not support.
    #[error("{file}: {what}")]
    Unsupported {
        /// The file (or option) concerned.
        file: String,
        /// What is not supported, and what to do instead.
        what: String,
    },
    /// A control law the command does not know.
    #[error("unknown control law `{name}` (known: {known})")]
    UnknownLaw {
        /// The name given.
        name: String,
        /// The known laws, comma separated.
        known: String,
    },
    /// A closed-loop pole that is not a real negative number.
    #[error("pole `{pole}` is not real and negative (the error dynamics would not decay)")]
    Pole {
        /// The pole as given.
        pole: String,
    },
    /// A control law that does not apply to the system of a file.
    #[error("{file}: {law}: {why}")]
    Law {
        /// The system file.
        file: String,
        /// The law.
        law: String,
        /// Why it does not apply.
        why: String,
    },
    /// An integration that stopped early: the cause, where it happened and what was written.
    #[error("{file}: simulation failed: {source}{at}{written}")]
    Simulation {
        /// The simulated file.
        file: String,
        /// The solver's error.
        source: Box<poincare_model::ModelError>,
        /// ` at x = …` naming the state where the right-hand side failed, or empty.
        at: String,
        /// `; partial trajectory: wrote …` for each file written, or empty.
        written: String,
    },
}

impl CliError {
    /// Wraps an engine error with the name of the argument it came from.
    pub fn cas(what: impl Into<String>) -> impl FnOnce(poincare_cas::CasError) -> CliError {
        let what = what.into();
        move |source| CliError::Cas { what, source }
    }

    /// Wraps a model or compilation error with the name of the file the model came from.
    pub fn jit<E: Into<poincare_jit::JitError>>(file: &str) -> impl Fn(E) -> CliError + '_ {
        move |source| CliError::Jit { file: file.to_string(), source: Box::new(source.into()) }
    }

    /// Wraps a control error with the name of the system file.
    pub fn system(file: &str) -> impl Fn(poincare_nlcontrol::NlError) -> CliError + '_ {
        move |source| CliError::System { file: file.to_string(), source: Box::new(source) }
    }

    /// Wraps a multibody error with the name of the model file.
    pub fn model(file: &str) -> impl Fn(poincare_multibody::MultibodyError) -> CliError + '_ {
        move |source| CliError::Model { file: file.to_string(), source: Box::new(source) }
    }
}

/// Why an output could not be written, without the path [`CliError::Output`] already names.
fn output_reason(e: &poincare_model::ModelError) -> String {
    match e {
        poincare_model::ModelError::Output { message, .. } => message.clone(),
        other => other.to_string(),
    }
}

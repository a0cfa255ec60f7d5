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
    /// A file (or a table of one) that is not valid TOML or does not have the fields it must:
    /// the TOML reader's message on one line, after the line and column it points at.
    #[error("bad argument `{arg}`: {}{}", poincare_model::position_prefix(*position), one_line(source.message()))]
    Toml {
        /// The file as given, or the file and its table (`model.toml [simulate]`).
        arg: String,
        /// The line and column (from 1) where the reader stopped, when it says.
        position: Option<(usize, usize)>,
        /// The TOML reader's error.
        source: Box<toml::de::Error>,
    },
    /// A file or flag whose value the control library refuses (an option that does not read,
    /// a system file that does not read or a design that does not apply to it).
    #[error("bad argument `{arg}`: {source}")]
    SystemArgument {
        /// The argument as given: the system file or the flag.
        arg: String,
        /// The control error.
        source: Box<poincare_nlcontrol::NlError>,
    },
    /// A multibody model file, or the state `--at` gives, that the multibody library refuses.
    #[error("{}", culprit("bad argument `", arg, "`: ", &source.to_string()))]
    ModelArgument {
        /// The argument as given: the model file or `--at`.
        arg: String,
        /// The multibody error (which names the joint or body and the line).
        source: Box<poincare_multibody::MultibodyError>,
    },
    /// A model file whose code cannot be generated or written, or `[simulate]` settings the C
    /// generator refuses.
    #[error("bad argument `{arg}`: {source}")]
    CodegenArgument {
        /// The argument as given: the model file, or the file and its `[simulate]` table.
        arg: String,
        /// The generator's error.
        source: Box<poincare_codegen_c::CodegenError>,
    },
    /// A model file whose MATLAB code cannot be generated or written.
    #[error("bad argument `{arg}`: {source}")]
    MatlabArgument {
        /// The model file as given.
        arg: String,
        /// The generator's error.
        source: Box<poincare_codegen_matlab::MatlabError>,
    },
    /// An output directory or file, given on the command line or inside it, that cannot be
    /// created or written.
    #[error("bad argument `{path}`: {source}")]
    Unwritable {
        /// The directory or file.
        path: String,
        /// The system's error.
        source: std::io::Error,
    },
    /// A multibody model that does not make an ODE to simulate (constraints, no coordinates).
    #[error("{file}: {source}")]
    Ode {
        /// The model file.
        file: String,
        /// Why it does not.
        source: Box<poincare_multibody::OdeError>,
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
    #[error("{}", culprit("", file, ": ", &source.to_string()))]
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

    /// Charges a control error to the argument (a file or a flag) whose value it refuses.
    pub fn system_argument(arg: impl Into<String>) -> impl FnOnce(poincare_nlcontrol::NlError) -> CliError {
        let arg = arg.into();
        move |source| CliError::SystemArgument { arg, source: Box::new(source) }
    }

    /// Charges a multibody error to the argument (a model file or `--at`) it refuses.
    pub fn model_argument(
        arg: impl Into<String>,
    ) -> impl FnOnce(poincare_multibody::MultibodyError) -> CliError {
        let arg = arg.into();
        move |source| CliError::ModelArgument { arg, source: Box::new(source) }
    }

    /// Wraps a multibody error with the name of the model file.
    pub fn model(file: &str) -> impl Fn(poincare_multibody::MultibodyError) -> CliError + '_ {
        move |source| CliError::Model { file: file.to_string(), source: Box::new(source) }
    }
}

/// A message that may span lines (the TOML reader's can) on one line.
fn one_line(message: &str) -> String {
    message.trim().replace('\n', " ")
}

/// `{before}{file}{after}{message}`; where the message already starts with `{file}:` (an MJCF
/// error says `file:line: <element>: ...`) the file is not named twice.
fn culprit(before: &str, file: &str, after: &str, message: &str) -> String {
    match message.strip_prefix(file) {
        Some(rest) if rest.starts_with(':') && before.is_empty() => message.to_string(),
        Some(rest) if rest.starts_with(':') => format!("{}: {message}", before.trim_end_matches(" `")),
        _ => format!("{before}{file}{after}{message}"),
    }
}

/// Why an output could not be written, without the path [`CliError::Output`] already names.
fn output_reason(e: &poincare_model::ModelError) -> String {
    match e {
        poincare_model::ModelError::Output { source, .. } => source.to_string(),
        poincare_model::ModelError::Plot { source, .. } => source.to_string(),
        poincare_model::ModelError::OutputRefused { reason, .. } => (*reason).to_string(),
        other => other.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use std::error::Error;
    use std::path::PathBuf;

    use clap::Parser;
    use poincare_multibody::MultibodyError;
    use poincare_nlcontrol::NlError;

    use super::CliError;

    /// A file of the repository, by its path from the root.
    fn repo(relative: &str) -> String {
        let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
        root.join(relative).display().to_string()
    }

    /// The error of the command line `args` (after the program name).
    fn error_of(args: &[&str]) -> CliError {
        let cli = crate::Cli::try_parse_from(std::iter::once("poincare").chain(args.iter().copied()))
            .unwrap_or_else(|e| panic!("{args:?}: {e}"));
        match crate::dispatch(cli) {
            Ok(out) => panic!("{args:?} succeeded: {out}"),
            Err(e) => e,
        }
    }

    /// The source of `e`, as a `T` (held as it is or boxed).
    fn source_of<T: Error + 'static>(e: &CliError) -> &T {
        let source = e.source().unwrap_or_else(|| panic!("no source: {e:?}"));
        let boxed = source.downcast_ref::<Box<T>>().map(|b| &**b);
        boxed.or_else(|| source.downcast_ref::<T>()).unwrap_or_else(|| panic!("{e:?}"))
    }

    #[test]
    fn a_refused_design_or_option_keeps_the_control_error_as_its_source() {
        let vdp = repo("crates/nlcontrol/examples/systems/vanderpol.toml");
        let e = error_of(&["control", "design", &vdp, "--method", "nope"]);
        assert!(matches!(&e, CliError::SystemArgument { arg, .. } if arg == "nope"), "{e:?}");
        let source: &NlError = source_of(&e);
        assert!(matches!(source, NlError::UnknownDesign { name, .. } if name == "nope"), "{source:?}");
        assert_eq!(e.to_string(), format!("bad argument `nope`: {source}"));

        let e = error_of(&["control", "design", &vdp, "--method", "adaptive_tracking", "--poles", "-1,fast"]);
        assert!(matches!(&e, CliError::SystemArgument { arg, .. } if arg == "--poles"), "{e:?}");
        assert!(matches!(source_of::<NlError>(&e), NlError::InvalidOption { .. }), "{e:?}");

        let missing = repo("crates/cli/no/such/system.toml");
        let e = error_of(&["control", "analyze", &missing]);
        let NlError::Io { source: io, .. } = source_of::<NlError>(&e) else { panic!("{e:?}") };
        assert_eq!(io.kind(), std::io::ErrorKind::NotFound);
    }

    #[test]
    fn a_refused_model_file_keeps_the_multibody_error_as_its_source() {
        let missing = repo("crates/cli/no/such/model.toml");
        let e = error_of(&["dynamics", &missing]);
        assert!(matches!(&e, CliError::ModelArgument { arg, .. } if *arg == missing), "{e:?}");
        assert!(matches!(source_of::<MultibodyError>(&e), MultibodyError::Io { .. }), "{e:?}");
    }

    #[test]
    fn a_malformed_toml_file_keeps_the_toml_error_as_its_source() {
        let dir = std::env::temp_dir().join(format!("poincare-cli-toml-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("broken.toml");
        std::fs::write(&file, "[[state]]\nname = \"x\"\nrhs = = 1\n").unwrap();
        let shown = file.display().to_string();
        let e = error_of(&["simulate", &shown, "--tf", "1"]);
        let CliError::Toml { arg, position, .. } = &e else { panic!("{e:?}") };
        assert_eq!((arg.as_str(), *position), (shown.as_str(), Some((3, 7))));
        let toml: &toml::de::Error = source_of(&e);
        assert_eq!(e.to_string(), format!("bad argument `{shown}`: line 3, column 7: {}", toml.message()));

        // A typo in the [simulate] table is located in the file too.
        let model = dir.join("model.toml");
        let pendulum = std::fs::read_to_string(repo("docs/examples/double_pendulum.toml")).unwrap();
        let text = pendulum.replace("[simulate]", "[simulate]\npionts = 60");
        let line = 1 + text.lines().position(|l| l.starts_with("pionts")).unwrap();
        std::fs::write(&model, text).unwrap();
        let shown = model.display().to_string();
        let e = error_of(&["simulate", &shown, "--tf", "1"]);
        let CliError::Toml { arg, position, .. } = &e else { panic!("{e:?}") };
        assert_eq!((arg.clone(), *position), (format!("{shown} [simulate]"), Some((line, 1))));
        let toml: &toml::de::Error = source_of(&e);
        assert!(toml.message().starts_with("unknown field `pionts`"), "{toml}");
        assert_eq!(
            e.to_string(),
            format!("bad argument `{shown} [simulate]`: line {line}, column 1: {}", toml.message())
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn an_unwritable_trajectory_keeps_the_system_error_as_its_source() {
        let model = repo("docs/examples/double_pendulum.toml");
        let out = format!("{}/no/such/dir/t.csv", env!("CARGO_MANIFEST_DIR"));
        let e = error_of(&["simulate", &model, "--tf", "0.1", "--out", &out]);
        let CliError::Output { path, source } = &e else { panic!("{e:?}") };
        assert_eq!(*path, out);
        let poincare_model::ModelError::Output { source: io, .. } = &**source else { panic!("{e:?}") };
        assert_eq!(io.kind(), std::io::ErrorKind::NotFound);
        assert_eq!(e.to_string(), format!("{out}: {}", io.get()));
    }

    #[test]
    fn an_unwritable_output_directory_keeps_the_system_error_as_its_source() {
        let model = repo("docs/examples/double_pendulum.toml");
        let out = format!("{}/Cargo.toml/gen", env!("CARGO_MANIFEST_DIR"));
        let e = error_of(&["codegen", "c", &model, "-o", &out]);
        assert!(matches!(&e, CliError::Unwritable { path, .. } if *path == out), "{e:?}");
        let io: &std::io::Error = source_of(&e);
        assert_eq!(e.to_string(), format!("bad argument `{out}`: {io}"));
    }
}

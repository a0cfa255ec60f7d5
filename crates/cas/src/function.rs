//! Registered functions: the plugin mechanism for elementary (and user-added) functions.
//!
//! Every function known to the engine is one [`Function`] value registered with
//! [`register_function!`](crate::register_function), which records where it was registered.
//! A crate outside this workspace can add its own:
//!
//! ```
//! use poincare_cas::{Expr, Function, register_function};
//!
//! fn sq_deriv(args: &[Expr], _i: usize) -> Expr { 2 * args[0] }
//! register_function!(Function::new("mysq", 1, |a| a[0] * a[0], sq_deriv).c_name("mysq").matlab_name("mysq"));
//!
//! let x = Expr::symbol("x");
//! let e = Expr::call("mysq", &[x.sin()]).unwrap();
//! assert_eq!(e.diff(x), 2 * x.sin() * x.cos());
//! ```
//!
//! Two registrations of one name make that name an error ([`CasError::DuplicateFunction`],
//! naming both sites); the other functions stay usable, and the methods `x.sin()`, … keep this
//! crate's own definitions. A plugin crate must be referenced from the final binary
//! (`use my_functions as _;`), or the linker may drop its registrations.

use std::sync::LazyLock;

use crate::error::CasError;
use crate::registry::{Entry, Registry, RegistryError, Site};
use crate::store::Expr;

/// Description of a function: name, arity, derivative, numeric value and spellings.
pub struct Function {
    /// Name used by the parser and the plain printer.
    pub name: &'static str,
    /// Number of arguments.
    pub arity: usize,
    /// `f64` evaluation.
    pub eval: fn(&[f64]) -> f64,
    /// Partial derivative with respect to argument `i`, at `args`.
    pub derivative: fn(&[Expr], usize) -> Expr,
    /// Exact folding on construction (`sin(0) = 0`, `sin(-x) = -sin(x)`); `None` keeps the call.
    pub fold: fn(&[Expr]) -> Option<Expr>,
    /// Whether the function is smooth (infinitely differentiable, real) at numeric arguments;
    /// Taylor expansion refuses points where it is not. By default: where `eval` is finite.
    pub smooth: fn(&[f64]) -> bool,
    /// Spelling in C (`<math.h>`).
    pub c_name: &'static str,
    /// Spelling in MATLAB/Octave.
    pub matlab_name: &'static str,
    /// Spelling in LaTeX (`\sin`).
    pub latex_name: &'static str,
}

fn no_fold(_: &[Expr]) -> Option<Expr> {
    None
}

/// The default smoothness test: nothing beyond the finite arguments and value that
/// [`Function::is_smooth_at`] requires. Functions with kinks, branch cuts or singular
/// derivatives at finite values set their own with [`Function::smooth`].
fn finite_value(_: &[f64]) -> bool {
    true
}

impl Function {
    /// A function with the same spelling everywhere and no folding rule.
    pub const fn new(
        name: &'static str,
        arity: usize,
        eval: fn(&[f64]) -> f64,
        derivative: fn(&[Expr], usize) -> Expr,
    ) -> Self {
        Function {
            name,
            arity,
            eval,
            derivative,
            fold: no_fold,
            smooth: finite_value,
            c_name: name,
            matlab_name: name,
            latex_name: name,
        }
    }

    /// Sets the C spelling.
    #[must_use]
    pub const fn c_name(mut self, s: &'static str) -> Self {
        self.c_name = s;
        self
    }

    /// Sets the MATLAB spelling.
    #[must_use]
    pub const fn matlab_name(mut self, s: &'static str) -> Self {
        self.matlab_name = s;
        self
    }

    /// Sets the LaTeX spelling.
    #[must_use]
    pub const fn latex_name(mut self, s: &'static str) -> Self {
        self.latex_name = s;
        self
    }

    /// Sets the smoothness test (for example `|a| a[0] != 0.0` for `abs`): whether the function
    /// is infinitely differentiable at finite arguments where its value is finite.
    #[must_use]
    pub const fn smooth(mut self, f: fn(&[f64]) -> bool) -> Self {
        self.smooth = f;
        self
    }

    /// Whether the function is smooth at `args`: every argument and the value are finite and
    /// the function's own test passes.
    pub fn is_smooth_at(&self, args: &[f64]) -> bool {
        args.iter().all(|a| a.is_finite()) && (self.eval)(args).is_finite() && (self.smooth)(args)
    }

    /// Sets the folding rule.
    #[must_use]
    pub const fn fold(mut self, f: fn(&[Expr]) -> Option<Expr>) -> Self {
        self.fold = f;
        self
    }
}

/// The registration of a [`Function`], as [`register_function!`](crate::register_function)
/// writes it.
pub struct FunctionRegistration {
    /// The function.
    pub function: Function,
    /// Where it was registered.
    pub site: Site,
}

inventory::collect!(FunctionRegistration);

/// Registers a [`Function`] (an expression of that type) under its name, recording the
/// calling module, file and line for the error on a duplicate name.
#[macro_export]
macro_rules! register_function {
    ($function:expr $(,)?) => {
        $crate::inventory::submit! {
            $crate::FunctionRegistration { function: $function, site: $crate::__registration_site!() }
        }
    };
}

/// Index of a registered function (stable within a process).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct FuncId(pub(crate) u16);

static REGISTRY: LazyLock<Registry<&'static Function>> = LazyLock::new(|| {
    Registry::new(inventory::iter::<FunctionRegistration>.into_iter().map(|r| Entry {
        name: r.function.name,
        item: &r.function,
        site: r.site,
    }))
});

impl FuncId {
    /// Looks a function up by name.
    ///
    /// # Errors
    /// [`CasError::UnknownFunction`] (with the sorted list of known names), or
    /// [`CasError::DuplicateFunction`] naming both registrants when two plugins registered
    /// the same name.
    pub fn lookup(name: &str) -> Result<FuncId, CasError> {
        match REGISTRY.index_of(name) {
            Ok(i) => Ok(FuncId(i as u16)),
            Err(RegistryError::Unknown { name, known }) => Err(CasError::UnknownFunction { name, known }),
            Err(RegistryError::Duplicate { name, first, second }) => {
                Err(CasError::DuplicateFunction { name, registrants: Box::new([first, second]) })
            }
        }
    }

    /// The function's description.
    pub fn get(self) -> &'static Function {
        REGISTRY.entries()[self.0 as usize].item
    }

    /// The function's name.
    pub fn name(self) -> &'static str {
        self.get().name
    }
}

/// Names of all registered functions, sorted.
pub fn known_functions() -> Vec<&'static str> {
    REGISTRY.names()
}

/// Looks up a builtin that is known to exist (used internally by the elementary helpers): this
/// crate's own registration, even when a plugin registered the name again.
pub(crate) fn builtin(name: &'static str) -> FuncId {
    let own = REGISTRY
        .entries()
        .iter()
        .position(|e| e.name == name && e.site.module.split("::").next() == Some(env!("CARGO_CRATE_NAME")));
    // Every builtin is registered in `elementary.rs`; index 0 is unreachable.
    FuncId(own.unwrap_or(0) as u16)
}

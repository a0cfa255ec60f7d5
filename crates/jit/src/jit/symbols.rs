//! The run-time functions compiled code calls: the C math library by symbol, plus the few
//! helpers defined here in Rust.
//!
//! A call instruction names its target through the registered function's C spelling
//! ([`poincare_cas::Function::c_name`]). Only the built-in functions of `poincare-cas`, whose
//! `eval` is exactly the C library function of that name, call the symbol directly; every
//! other registered function goes through [`poincare_call1`]/[`poincare_call2`], which call
//! its `eval`. Compiled code therefore gives the interpreter's numbers bit for bit.

use poincare_cas::{Function, pow_f64};

// The platform's C math library (the same functions `f64::sin` and friends call at run time).
mod libm {
    unsafe extern "C" {
        pub fn sin(x: f64) -> f64;
        pub fn cos(x: f64) -> f64;
        pub fn tan(x: f64) -> f64;
        pub fn asin(x: f64) -> f64;
        pub fn acos(x: f64) -> f64;
        pub fn atan(x: f64) -> f64;
        pub fn exp(x: f64) -> f64;
        pub fn log(x: f64) -> f64;
        pub fn sinh(x: f64) -> f64;
        pub fn cosh(x: f64) -> f64;
        pub fn tanh(x: f64) -> f64;
        pub fn atan2(y: f64, x: f64) -> f64;
    }
}

/// `sign(x)`: `1`, `-1`, `0` (for `±0`), or NaN, as the built-in `sign` evaluates.
pub extern "C" fn poincare_sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else if x == 0.0 {
        0.0
    } else {
        f64::NAN
    }
}

/// `b ^ e` with a run-time exponent, exactly as [`pow_f64`] (the tape's `Pow`).
pub extern "C" fn poincare_pow(b: f64, e: f64) -> f64 {
    pow_f64(b, e)
}

/// Calls a registered one-argument function's `eval` (`f` is a `&'static Function`).
pub extern "C" fn poincare_call1(f: *const Function, a: f64) -> f64 {
    // SAFETY: compiled code passes the address of a registered `&'static Function`.
    let f = unsafe { &*f };
    (f.eval)(&[a])
}

/// Calls a registered two-argument function's `eval` (`f` is a `&'static Function`).
pub extern "C" fn poincare_call2(f: *const Function, a: f64, b: f64) -> f64 {
    // SAFETY: as in `poincare_call1`.
    let f = unsafe { &*f };
    (f.eval)(&[a, b])
}

/// How a call is emitted.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Callee {
    /// A native instruction (`fabs`, `sqrt`).
    Abs,
    /// Call the C symbol of this name with the function's arguments.
    Symbol(&'static str),
    /// Call `poincare_call1`/`poincare_call2` with the function's address.
    Trampoline,
}

/// The built-in functions of `poincare-cas` whose `eval` is the C function of the same
/// spelling: `(name, c_name)`.
const DIRECT: &[(&str, &str)] = &[
    ("sin", "sin"),
    ("cos", "cos"),
    ("tan", "tan"),
    ("asin", "asin"),
    ("acos", "acos"),
    ("atan", "atan"),
    ("exp", "exp"),
    ("log", "log"),
    ("sinh", "sinh"),
    ("cosh", "cosh"),
    ("tanh", "tanh"),
    ("atan2", "atan2"),
    ("sign", "poincare_sign"),
];

/// How to call `f`.
pub(crate) fn callee(f: &'static Function) -> Callee {
    if f.name == "abs" && f.c_name == "fabs" {
        return Callee::Abs;
    }
    match DIRECT.iter().find(|(n, c)| *n == f.name && *c == f.c_name) {
        Some(&(_, c)) => Callee::Symbol(c),
        None => Callee::Trampoline,
    }
}

/// Every symbol compiled code may call, with its address.
pub(crate) fn all_symbols() -> Vec<(&'static str, *const u8)> {
    let u = |f: unsafe extern "C" fn(f64) -> f64| f as *const u8;
    vec![
        ("sin", u(libm::sin)),
        ("cos", u(libm::cos)),
        ("tan", u(libm::tan)),
        ("asin", u(libm::asin)),
        ("acos", u(libm::acos)),
        ("atan", u(libm::atan)),
        ("exp", u(libm::exp)),
        ("log", u(libm::log)),
        ("sinh", u(libm::sinh)),
        ("cosh", u(libm::cosh)),
        ("tanh", u(libm::tanh)),
        ("atan2", libm::atan2 as unsafe extern "C" fn(f64, f64) -> f64 as *const u8),
        ("poincare_sign", poincare_sign as extern "C" fn(f64) -> f64 as *const u8),
        ("poincare_pow", poincare_pow as extern "C" fn(f64, f64) -> f64 as *const u8),
        ("poincare_call1", poincare_call1 as extern "C" fn(*const Function, f64) -> f64 as *const u8),
        ("poincare_call2", poincare_call2 as extern "C" fn(*const Function, f64, f64) -> f64 as *const u8),
    ]
}

/// Number of `f64` arguments of a symbol (the trampolines also take a pointer first).
pub(crate) fn symbol_arity(name: &str) -> usize {
    match name {
        "atan2" | "poincare_pow" | "poincare_call2" => 2,
        _ => 1,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_direct_callee_is_a_declared_symbol() {
        let declared: Vec<&str> = all_symbols().into_iter().map(|(name, _)| name).collect();
        for (_, c) in DIRECT {
            assert!(declared.contains(c), "{c} is called but not declared");
        }
        for helper in ["poincare_pow", "poincare_call1", "poincare_call2"] {
            assert!(declared.contains(&helper), "{helper}");
        }
    }
}

//! Dynamic extension (the dynamic extension algorithm of Descusse and Moog; Isidori §5.4,
//! Nijmeijer–van der Schaft §8.2): integrators are added until the decoupling matrix of the
//! extended system has full row rank, so that input–output linearization applies.
//!
//! One round, on a system whose decoupling matrix `D(x)` has rank `ρ` below the number of
//! outputs: a regular static feedback `u = β(x) ũ`, computed from `D` by column operations
//! with the zero test deciding the pivots, brings `D β` to the form `[L | 0]` in which `ρ`
//! pivot rows each contain one transformed input `ũ_k` only, the dependent rows only those
//! `ũ_k` (`k < ρ`), and `ũ_{ρ+1}, …` appear nowhere. The `ũ_k` occurring in a dependent row
//! are delayed by one integrator each (`ũ_k = ζ_k`, `ζ_k' = w_k`); the rounds repeat on the
//! extended system until its decoupling matrix has full row rank, at most `n` rounds. When
//! `β` is a permutation the transformed inputs are the original input symbols, reordered.

mod column_reduction;

use poincare_cas::{Expr, Matrix};
use serde::{Deserialize, Serialize};

use crate::analysis::Analysis;
use crate::design::{Design, DesignOptions, fresh_symbols};
use crate::error::NlError;
use crate::system::{System, make_system};
use crate::zero_test::ZeroTest;

use column_reduction::reduce_columns;

/// The extended system and what was added.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DynamicExtension {
    /// Integrator states added, over all rounds.
    pub added_states: Vec<Expr>,
    /// The input each added state replaces (a transformed input `ũ_k`, or an original input
    /// when no transformation was needed).
    pub delayed_inputs: Vec<Expr>,
    /// The extended system (inputs: the new integrator inputs, then the undelayed inputs).
    pub extended: Box<System>,
    /// Vector relative degree of the extended system.
    pub r: Vec<usize>,
    /// The rounds of the algorithm, in order.
    #[serde(default)]
    pub rounds: Vec<ExtensionRound>,
    /// The original inputs as functions of the extended state and the extended system's
    /// inputs: driving the extended system and feeding these to the original one gives the
    /// same state trajectory.
    #[serde(default)]
    pub input_map: Vec<Expr>,
}

/// One round: the feedback `inputs = β · transformed_inputs`, then one integrator on each
/// delayed transformed input.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ExtensionRound {
    /// Rank of the decoupling matrix before the round.
    pub rank: usize,
    /// The inputs of the system entering the round.
    pub inputs: Vec<Expr>,
    /// `β(x)`, `m × m`, regular.
    pub feedback: Matrix,
    /// `ũ`, with `inputs = β ũ`.
    pub transformed_inputs: Vec<Expr>,
    /// The `ũ_k` delayed.
    pub delayed: Vec<Expr>,
    /// The integrator states `ζ_k = ũ_k`.
    pub added_states: Vec<Expr>,
    /// The integrator inputs `w_k = ζ_k'`.
    pub new_inputs: Vec<Expr>,
}

/// Fresh symbols for `current` that are not among `avoid` either (the original inputs, which
/// leave the system when delayed but still name the original input in `input_map`).
fn fresh(current: &System, avoid: &[Expr], prefix: &str, count: usize) -> Vec<Expr> {
    let mut p = prefix.to_string();
    loop {
        let cand = fresh_symbols(current, &p, count);
        if cand.iter().all(|c| !avoid.contains(c)) {
            return cand;
        }
        p.push('_');
    }
}

/// One integrator on each input in `which`: `u_j = ζ_j`, `ζ_j' = w_j`. Returns the extended
/// system, the `ζ` and the `w`.
fn extend(
    sys: &System,
    which: &[usize],
    round: usize,
    avoid: &[Expr],
) -> Result<(System, Vec<Expr>, Vec<Expr>), NlError> {
    let zeta = fresh(sys, avoid, &format!("zeta{round}_"), which.len());
    let w = fresh(sys, avoid, &format!("w{round}_"), which.len());
    let (n, m) = (sys.n(), sys.m());
    let g = sys.g();
    let mut f: Vec<Expr> = sys.f().to_vec();
    for (k, &j) in which.iter().enumerate() {
        for (i, fi) in f.iter_mut().enumerate() {
            *fi = *fi + g[(i, j)] * zeta[k];
        }
    }
    f.extend(std::iter::repeat_n(Expr::zero(), which.len()));
    // Input matrix: the integrators' unit columns, then the undelayed columns of g.
    let kept: Vec<usize> = (0..m).filter(|j| !which.contains(j)).collect();
    let integrators = Matrix::zeros(n, which.len()).vstack(&Matrix::identity(which.len()))?;
    let undelayed =
        g.select(&(0..n).collect::<Vec<_>>(), &kept)?.vstack(&Matrix::zeros(which.len(), kept.len()))?;
    let gm = integrators.hstack(&undelayed)?;
    let inputs: Vec<Expr> = w.iter().copied().chain(kept.iter().map(|&j| sys.u()[j])).collect();
    let mut x = sys.x().to_vec();
    x.extend(&zeta);
    let ext = rebuild(sys, &x, &inputs, &f, gm)?;
    Ok((ext, zeta, w))
}

/// `sys` with new states, inputs, drift and input matrix (outputs, parameters, constants kept).
fn rebuild(sys: &System, x: &[Expr], u: &[Expr], f: &[Expr], g: Matrix) -> Result<System, NlError> {
    let names: Vec<&str> = sys.y().iter().map(String::as_str).collect();
    make_system()
        .states(x)
        .inputs(u)
        .output_names(&names)
        .parameters(sys.theta())
        .constants(sys.constants())
        .f(f)
        .g(g)
        .h(sys.h())
        .build()
}

/// Extends until the decoupling matrix has full row rank (see the module documentation).
///
/// # Errors
/// [`NlError::NoRelativeDegree`] when an output of the system (or of an extension) has no
/// finite relative degree; [`NlError::NotApplicable`] when there are more outputs than inputs,
/// when the decoupling matrix already has full row rank, or when `n` rounds do not reach full
/// rank (the system is then not right-invertible, as far as the zero test can tell).
///
/// # Example
/// ```
/// # use poincare_cas::Expr;
/// use poincare_nlcontrol::{Generic, dynamic_extension, make_system};
/// // The unicycle with outputs (x, y): the speed v needs an integrator.
/// let [x, y, th, v, om] = ["x", "y", "th", "v", "om"].map(Expr::symbol);
/// let sys = make_system()
///     .states(&[x, y, th])
///     .inputs(&[v, om])
///     .full_f(&[v * th.cos(), v * th.sin(), om])
///     .h(&[x, y])
///     .build()
///     .unwrap();
/// let ext = dynamic_extension(&sys, &Generic::default()).unwrap();
/// assert_eq!(ext.delayed_inputs, vec![v]);
/// assert_eq!(ext.r, vec![2, 2]);
/// ```
pub fn dynamic_extension(sys: &System, zt: &dyn ZeroTest) -> Result<DynamicExtension, NlError> {
    let na = |reason: String| NlError::NotApplicable { method: "dynamic_extension".into(), reason };
    let p = sys.h().len();
    if p > sys.m() {
        return Err(na(format!(
            "{p} outputs but {} inputs: the decoupling matrix cannot have full row rank",
            sys.m()
        )));
    }
    let mut current = sys.clone();
    let mut rounds: Vec<ExtensionRound> = Vec::new();
    let mut input_map: Vec<Expr> = sys.u().to_vec();
    for round in 0..=sys.n() {
        let dec = current.decoupling(zt)?;
        if dec.rank == p {
            if round == 0 {
                return Err(na("the decoupling matrix already has full row rank".into()));
            }
            return Ok(DynamicExtension {
                added_states: rounds.iter().flat_map(|r| r.added_states.clone()).collect(),
                delayed_inputs: rounds.iter().flat_map(|r| r.delayed.clone()).collect(),
                extended: Box::new(current),
                r: dec.r,
                rounds,
                input_map,
            });
        }
        if round == sys.n() {
            break;
        }
        let red = reduce_columns(&dec.D, zt)?;
        let rho = red.pivot_rows.len();
        // Transformed inputs appearing in a dependent row come too early: delay them.
        let delay: Vec<usize> = (0..rho)
            .filter(|&k| (0..p).any(|i| !red.pivot_rows.contains(&i) && !zt.is_zero(red.reduced[(i, k)])))
            .collect();
        if delay.is_empty() {
            return Err(na(format!(
                "round {round}: the decoupling matrix has rank {rho} < {p} but no transformed input \
                 appears in a dependent row"
            )));
        }
        let m = current.m();
        let transformed: Vec<Expr> = match red.permutation() {
            Some(perm) => perm.iter().map(|&i| current.u()[i]).collect(),
            None => fresh(&current, sys.u(), &format!("ut{round}_"), m),
        };
        let beta = red.beta;
        let tilde = rebuild(&current, current.x(), &transformed, current.f(), current.g().mul(&beta)?)?;
        let (ext, zeta, w) = extend(&tilde, &delay, round, sys.u())?;
        // The original inputs: u = β ũ, then ũ_k = ζ_k for the delayed ones.
        let u_of_tilde: Vec<(Expr, Expr)> =
            current.u().iter().copied().zip(beta.mul_vec(&transformed)?).collect();
        let delayed: Vec<Expr> = delay.iter().map(|&k| transformed[k]).collect();
        let tilde_to_zeta: Vec<(Expr, Expr)> = delayed.iter().copied().zip(zeta.iter().copied()).collect();
        input_map = input_map.iter().map(|e| e.subs(&u_of_tilde).subs(&tilde_to_zeta)).collect();
        rounds.push(ExtensionRound {
            rank: rho,
            inputs: current.u().to_vec(),
            feedback: beta,
            transformed_inputs: transformed,
            delayed,
            added_states: zeta,
            new_inputs: w,
        });
        current = ext;
    }
    Err(na(format!(
        "{} rounds of input transformation and delay did not give a decoupling matrix of full row \
         rank; the system may not be right-invertible",
        sys.n()
    )))
}

struct DynExt;

impl Design for DynExt {
    fn name(&self) -> &'static str {
        "dynamic_extension"
    }
    fn reads(&self) -> Option<&'static [&'static str]> {
        Some(&[])
    }
    fn description(&self) -> &'static str {
        "dynamic extension: input transformation and integrators until the decoupling matrix has full rank"
    }
    fn run(&self, sys: &System, _: &DesignOptions, zt: &dyn ZeroTest) -> Result<Analysis, NlError> {
        dynamic_extension(sys, zt).map(Analysis::DynamicExtension)
    }
}

crate::register_design!(DynExt);

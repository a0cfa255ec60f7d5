//! The steering vehicle of the paper ("Example: Steering Vehicle"), written from the paper's
//! reduced equations with tire mass `m2 = 0` and axis slope `s = 0`:
//! `q' = V(q) p`, `M p' + C p = Q`, `q = (θ, x, y, δ)`, `p = (ωθ, vx, vy, ωδ)`, with
//! `M = [[Izz+Jzz, 0, 0, Izz], [0, m1, 0, 0], [0, 0, m1, 0], [Izz, 0, 0, Izz]]`,
//! `C p = (0, −m1 vy ωθ, m1 vx ωθ, 0)` and generalized forces from the lateral tire forces
//! `−κ atan(v_y/v_x)` at the front contact (in the wheel frame, steered by `δ`, at distance
//! `a` ahead of the centre of mass) and the rear contact (distance `b` behind), the rear drive
//! force `F` and the steering torque `T`.
//!
//! The paper prints `C p` with the opposite sign; the sign here is the one of the body-frame
//! Newton equations and of the multibody crate's derivation from the paper's joint and body data
//! (checked in `tests/nlcontrol/vehicle_multibody.rs`). On the zero dynamics `ωθ = 0`, so the paper's zero
//! dynamics do not depend on it.
//!
//! The heading and position `(θ, x, y)` enter neither the velocity equations nor the outputs,
//! so [`system`] leaves them out (five states); [`full_system`] keeps them (eight states).
//!
//! [`from_dynamics`] derives the same reduced model from the multibody crate's equations of the
//! paper's joint and body data instead; the hand-written one stays as an independent check.
//! [`from_dynamics_with_slope`] keeps the axis slope `s` symbolic, and
//! [`linearized_zero_dynamics_in_slope`] gives the paper's printed linearized zero dynamics in
//! `s` (to first order).

use poincare_cas::{Expr, Matrix};

use crate::design::{DesignOptions, local_zero_dynamics};
use crate::error::NlError;
use crate::from_dynamics::{DynamicsSpec, system_from_multibody};
use crate::system::{System, make_system};
use crate::zero_test::Generic;

/// The symbols: states, inputs and constants of the reduced model.
struct Symbols {
    delta: Expr,
    wth: Expr,
    vx: Expr,
    vy: Expr,
    wdel: Expr,
    t: Expr,
    f: Expr,
    a: Expr,
    b: Expr,
    m1: Expr,
    izz: Expr,
    jzz: Expr,
    kappa: Expr,
    vd: Expr,
}

fn symbols() -> Symbols {
    let s = Expr::symbol;
    Symbols {
        delta: s("delta"),
        wth: s("wth"),
        vx: s("vx"),
        vy: s("vy"),
        wdel: s("wdel"),
        t: s("T"),
        f: s("F"),
        a: s("a"),
        b: s("b"),
        m1: s("m1"),
        izz: s("Izz"),
        jzz: s("Jzz"),
        kappa: s("kappa"),
        vd: s("Vd"),
    }
}

/// `(δ', ωθ', vx', vy', ωδ')` as a full right-hand side in the inputs `(T, F)`.
fn velocity_rhs(s: &Symbols) -> Vec<Expr> {
    let (cd, sd) = (s.delta.cos(), s.delta.sin());
    let front_v = s.vy + s.a * s.wth;
    let v4x = cd * s.vx + sd * front_v;
    let v4y = -sd * s.vx + cd * front_v;
    let ff = -s.kappa * (v4y / v4x).atan();
    let fr = -s.kappa * ((s.vy - s.b * s.wth) / s.vx).atan();
    let q_th = s.a * cd * ff - s.b * fr;
    let q_vx = -sd * ff + s.f;
    let q_vy = cd * ff + fr;
    let q_del = s.t;
    vec![
        s.wdel,
        (q_th - q_del) / s.jzz,
        (q_vx + s.m1 * s.vy * s.wth) / s.m1,
        (q_vy - s.m1 * s.vx * s.wth) / s.m1,
        (q_del - q_th) / s.jzz + q_del / s.izz,
    ]
}

fn outputs(s: &Symbols, wd: Option<Expr>) -> Vec<Expr> {
    let y2 = match wd {
        Some(w) => s.wth - w,
        None => s.wth,
    };
    vec![s.vx.powi(2) + s.vy.powi(2) - s.vd.powi(2), y2]
}

/// The reduced model, states `(delta, wth, vx, vy, wdel)`, inputs `(T, F)`, outputs
/// `y1 = vx² + vy² − Vd²`, `y2 = wth − wd` (`straight`: `wd = 0`, the paper's straight path).
///
/// # Errors
/// Never for this fixed model; the `Result` comes from the validating builder.
///
/// # Example
/// ```
/// let sys = poincare_nlcontrol::models::vehicle::system(true).unwrap();
/// assert_eq!((sys.n(), sys.m(), sys.h().len()), (5, 2, 2));
/// ```
pub fn system(straight: bool) -> Result<System, NlError> {
    let s = symbols();
    let wd = Expr::symbol("wd");
    let mut constants = vec![s.a, s.b, s.m1, s.izz, s.jzz, s.kappa, s.vd];
    if !straight {
        constants.push(wd);
    }
    make_system()
        .states(&[s.delta, s.wth, s.vx, s.vy, s.wdel])
        .inputs(&[s.t, s.f])
        .constants(&constants)
        .full_f(&velocity_rhs(&s))
        .h(&outputs(&s, (!straight).then_some(wd)))
        .build()
}

/// The model with the configuration `(theta, x, y)` as well (eight states).
///
/// # Errors
/// Never for this fixed model.
///
/// # Example
/// ```
/// assert_eq!(poincare_nlcontrol::models::vehicle::full_system().unwrap().n(), 8);
/// ```
pub fn full_system() -> Result<System, NlError> {
    let s = symbols();
    let [theta, x, y] = ["theta", "x", "y"].map(Expr::symbol);
    let mut rhs =
        vec![s.wth, theta.cos() * s.vx - theta.sin() * s.vy, theta.sin() * s.vx + theta.cos() * s.vy];
    rhs.extend(velocity_rhs(&s));
    make_system()
        .states(&[theta, x, y, s.delta, s.wth, s.vx, s.vy, s.wdel])
        .inputs(&[s.t, s.f])
        .constants(&[s.a, s.b, s.m1, s.izz, s.jzz, s.kappa, s.vd])
        .full_f(&rhs)
        .h(&outputs(&s, None))
        .build()
}

/// The substitutions, inputs, outputs and ignored coordinates that turn the multibody
/// steering vehicle into the reduced control model (`m2 = 0`, `s = 0`, inputs `(T, F)`,
/// `y1 = vx² + vy² − Vd²`, `y2 = wth − wd`, heading and position left out).
pub fn dynamics_spec(straight: bool) -> DynamicsSpec {
    let s = symbols();
    let wd = Expr::symbol("wd");
    let zero = Expr::zero();
    DynamicsSpec {
        outputs: outputs(&s, (!straight).then_some(wd)),
        output_names: Vec::new(),
        inputs: vec![s.t, s.f],
        parameters: Vec::new(),
        substitutions: vec![(Expr::symbol("m2"), zero), (Expr::symbol("s"), zero)],
        ignore: ["theta", "x", "y"].map(Expr::symbol).to_vec(),
    }
}

/// The reduced model (states `(delta, wth, vx, vy, wdel)`) derived from the multibody
/// equations of [`poincare_multibody::models::steering_vehicle`] with [`dynamics_spec`].
///
/// # Errors
/// Never for this fixed model; the `Result` comes from the derivation and the builder.
///
/// # Example
/// ```
/// let sys = poincare_nlcontrol::models::vehicle::from_dynamics(true).unwrap();
/// assert_eq!((sys.n(), sys.m(), sys.h().len()), (5, 2, 2));
/// ```
pub fn from_dynamics(straight: bool) -> Result<System, NlError> {
    let mb = poincare_multibody::models::steering_vehicle()?;
    system_from_multibody(&mb, &dynamics_spec(straight))
}

/// [`dynamics_spec`] with the steering axis slope `s` kept symbolic (only `m2 = 0`): the
/// front contact then lies `s R / 2` ahead of the steering axis and moves with `ω_δ`.
pub fn dynamics_spec_with_slope(straight: bool) -> DynamicsSpec {
    let mut spec = dynamics_spec(straight);
    spec.substitutions.retain(|(k, _)| *k != Expr::symbol("s"));
    spec
}

/// The reduced model derived from the multibody equations with the slope `s` symbolic
/// ([`dynamics_spec_with_slope`]); `s` and the wheel radius `R` are among its constants.
///
/// # Errors
/// Never for this fixed model; the `Result` comes from the derivation and the builder.
///
/// # Example
/// ```
/// use poincare_cas::Expr;
/// let sys = poincare_nlcontrol::models::vehicle::from_dynamics_with_slope(true).unwrap();
/// assert!(sys.constants().contains(&Expr::symbol("s")));
/// ```
pub fn from_dynamics_with_slope(straight: bool) -> Result<System, NlError> {
    let mb = poincare_multibody::models::steering_vehicle()?;
    system_from_multibody(&mb, &dynamics_spec_with_slope(straight))
}

/// The linearized zero dynamics `∂w'/∂w` of the straight path (`vx = Vd`,
/// `w = (δ, ω_δ, v_y)`) with the slope `s` symbolic, expanded to first order in `s` and
/// simplified: the matrix the paper prints,
///
/// ```text
/// [ 0              1                    0                          ]
/// [ κ(2a+Rs)/2Izz  aκRs/(2 Izz Vd)      (2κ(b−a) − κRs)/(2 Izz Vd) ]
/// [ κ/m1           κRs/(2 m1 Vd)        −2κ/(m1 Vd)                ]
/// ```
///
/// up to terms of order `s²`. The exact entries (from [`from_dynamics_with_slope`]) carry
/// `sqrt(1 + s²)` and the inertia `Ixx` of the tilted wheel; both enter at order `s²` only.
///
/// # Errors
/// Never for this fixed model; the `Result` comes from the derivation, the zero dynamics and
/// the series.
///
/// # Example
/// ```
/// use poincare_cas::Expr;
/// let lin = poincare_nlcontrol::models::vehicle::linearized_zero_dynamics_in_slope().unwrap();
/// let [kappa, m1, vd] = ["kappa", "m1", "Vd"].map(Expr::symbol);
/// assert_eq!(lin[(2, 2)], -2 * kappa / (m1 * vd));
/// ```
pub fn linearized_zero_dynamics_in_slope() -> Result<Matrix, NlError> {
    let sys = from_dynamics_with_slope(true)?;
    let sym = Expr::symbol;
    let opts = DesignOptions {
        order: Some(1),
        point: vec![(sym("vx"), sym("Vd"))],
        eta: vec![sym("delta"), sym("wdel"), sym("vy")],
        ..Default::default()
    };
    let lz = local_zero_dynamics(&sys, &opts, &Generic::default())?;
    let s = sym("s");
    let entries: Vec<Expr> = lz
        .linear
        .as_slice()
        .iter()
        .map(|e| e.series(&[s], &[Expr::zero()], 1).map(Expr::simplify))
        .collect::<Result<_, _>>()?;
    let cols = lz.linear.cols();
    Ok(Matrix::from_fn(lz.linear.rows(), cols, |i, j| entries[i * cols + j]))
}

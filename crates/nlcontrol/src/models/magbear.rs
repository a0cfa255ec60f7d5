//! The conical magnetic bearing of `docs/benchmarks/magbear.md` (the paper's "Application:
//! Adaptive Control of a Conical Magnetic Bearing"): 18 states, 8 inputs, 5 outputs, rotor spin
//! `p` as the uncertain parameter, every other value numeric as in the benchmark table.

use poincare_cas::Expr;

use crate::error::NlError;
use crate::system::{System, make_system};

/// Bias voltages `V0_i`.
pub const BIAS: [f64; 8] =
    [43.284433, 44.208506, 43.284433, 44.208506, 44.208506, 44.208506, 44.208506, 44.208506];

/// Equilibrium fluxes `x11..x18` (Wb).
pub const FLUX_EQ: [f64; 8] =
    [0.002061, 0.002105, 0.002061, 0.002105, 0.002105, 0.002105, 0.002105, 0.002105];

/// The numeric constants of the benchmark.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Params {
    /// Gap coefficient `k = 1/(μ0 A)`.
    pub k: f64,
    /// Nominal gap `D0`.
    pub d0: f64,
    /// `h`.
    pub h: f64,
    /// `σ`.
    pub sigma: f64,
    /// Rotor mass `m`.
    pub m: f64,
    /// Gravity `g` (negative: along −x1, −x2).
    pub g: f64,
    /// `l`.
    pub l: f64,
    /// `Jx`.
    pub jx: f64,
    /// `Jy`.
    pub jy: f64,
    /// `α`.
    pub alpha: f64,
    /// `β`.
    pub beta: f64,
    /// `γ`.
    pub gamma: f64,
    /// Coil turns `N`.
    pub n: f64,
    /// `ran = 2R/(μ0 A N)`.
    pub ran: f64,
}

impl Default for Params {
    /// The values of the benchmark table.
    fn default() -> Self {
        let mu0 = 4.0e-7 * std::f64::consts::PI;
        let (a, n, d0, h) = (1.0e-3, 200.0, 5.0e-4, 0.01);
        let sigma = std::f64::consts::PI / 12.0;
        let k = 1.0 / (mu0 * a);
        let m = 2.0
            * sigma.cos()
            * k
            * (1.0 + 2.0 * d0 / (std::f64::consts::PI * h))
            * (0.002105f64.powi(2) - 0.002061f64.powi(2))
            / 9.81;
        let r = 43.284433 / (d0 * 0.002061) * mu0 * a * n / 2.0;
        Params {
            k,
            d0,
            h,
            sigma,
            m,
            g: -9.81,
            l: 0.2,
            jx: 0.037,
            jy: 0.635,
            alpha: 1.0e3,
            beta: 1.0e4,
            gamma: 10.0,
            n,
            ran: 2.0 * r / (mu0 * a * n),
        }
    }
}

/// The states `x1..x18`.
pub fn states() -> Vec<Expr> {
    Expr::symbols("x", 18)
}

/// The inputs `u1..u8`.
pub fn inputs() -> Vec<Expr> {
    Expr::symbols("u", 8)
}

/// The 18 right-hand sides `x' = f(x, u; p)`.
pub fn rhs(par: &Params) -> Vec<Expr> {
    let x = states();
    let u = inputs();
    let p = Expr::symbol("p");
    let c = Expr::float;
    let cs = par.sigma.cos();
    let mg = par.m * par.g / 2.0;
    let h1 = (par.l * par.l / par.jy + 1.0 / par.m) * cs;
    let h2 = (par.l * par.l / par.jy - 1.0 / par.m) * cs;
    // Magnet i: flux x(10+i), gap D0 + s_i x(j_i).
    let gap_axis = [0usize, 0, 1, 1, 2, 2, 3, 3];
    let sign = [1.0, -1.0, 1.0, -1.0, 1.0, -1.0, 1.0, -1.0];
    let gap = |i: usize| c(par.d0) + c(sign[i]) * x[gap_axis[i]];
    let force: Vec<Expr> = (0..8)
        .map(|i| c(par.k) * x[10 + i].powi(2) * (1 + c(2.0 / (std::f64::consts::PI * par.h)) * gap(i)))
        .collect();
    let a2m = c(par.alpha / (2.0 * par.m));
    let gyro = c(par.jx / (2.0 * par.jy)) * p;
    let (f, h1, h2, cs, mg) = (&force, c(h1), c(h2), c(cs), c(mg));
    let mut out = vec![x[5], x[6], x[7], x[8], x[9]];
    out.push(
        a2m * (x[0] + x[1]) - gyro * (x[7] - x[8]) - h1 * ((f[0] - f[1]) * cs - mg)
            + h2 * ((f[2] - f[3]) * cs - mg),
    );
    out.push(
        a2m * (x[0] + x[1]) + gyro * (x[7] - x[8]) - h1 * ((f[2] - f[3]) * cs - mg)
            + h2 * ((f[0] - f[1]) * cs - mg),
    );
    out.push(a2m * (x[2] + x[3]) + gyro * (x[5] - x[6]) - h1 * (f[4] - f[5]) * cs + h2 * (f[6] - f[7]) * cs);
    out.push(a2m * (x[2] + x[3]) - gyro * (x[5] - x[6]) - h1 * (f[6] - f[7]) * cs + h2 * (f[4] - f[5]) * cs);
    out.push(
        c(-par.beta / par.m) * x[4] - c(2.0 * par.gamma / par.m) * x[9]
            + c(par.sigma.sin() / par.m) * ((f[0] + f[1] + f[4] + f[5]) - (f[2] + f[3] + f[6] + f[7])),
    );
    for i in 0..8 {
        out.push((c(BIAS[i]) + u[i] - c(par.ran) * gap(i) * x[10 + i]) * c(1.0 / par.n));
    }
    out
}

/// The bearing as a [`System`]: `g` split off the full right-hand side, outputs `x1..x5`,
/// parameter `p`.
///
/// # Errors
/// Never for this fixed model; the `Result` comes from the validating builder.
///
/// # Example
/// ```
/// let sys = poincare_nlcontrol::models::magbear::system().unwrap();
/// assert_eq!((sys.n(), sys.m(), sys.h().len()), (18, 8, 5));
/// ```
pub fn system() -> Result<System, NlError> {
    let x = states();
    make_system()
        .states(&x)
        .inputs(&inputs())
        .parameters(&[Expr::symbol("p")])
        .full_f(&rhs(&Params::default()))
        .h(&x[..5])
        .build()
}

/// The equilibrium: gaps and rates 0, fluxes [`FLUX_EQ`], with the spin `p`.
pub fn equilibrium(p: f64) -> Vec<(Expr, f64)> {
    let x = states();
    let mut point: Vec<(Expr, f64)> = (0..10).map(|i| (x[i], 0.0)).collect();
    point.extend((0..8).map(|i| (x[10 + i], FLUX_EQ[i])));
    point.push((Expr::symbol("p"), p));
    point
}

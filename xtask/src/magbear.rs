//! The conical magnetic bearing of `docs/benchmarks/magbear.md`: 18 states, 8 inputs,
//! 5 outputs, every physical parameter a symbol.
//!
//! This file depends only on `poincare_cas`, so the criterion benches of `poincare-cas`
//! include it as well.

use poincare_cas::Expr;

/// The bearing's right-hand side `x' = f(x) + Σ gᵢ(x) uᵢ` and its symbols.
pub struct Model {
    /// `x1' … x18'`.
    pub rhs: Vec<Expr>,
    /// `x1 … x18`: gaps, their rates, magnet fluxes.
    pub states: Vec<Expr>,
    /// `u1 … u8`: coil voltage deviations.
    pub inputs: Vec<Expr>,
    /// `y = (x1, …, x5)`.
    pub outputs: Vec<Expr>,
    /// Every parameter symbol, in the order of [`nominal_values`].
    pub params: Vec<Expr>,
}

/// Names of the parameters; `V01 … V08` are the bias voltages.
const PARAM_NAMES: [&str; 25] = [
    "mu0", "A", "N", "D0", "h", "sigma", "k", "m", "g", "R", "l", "Jx", "Jy", "alpha", "beta", "gamma", "p",
    "V01", "V02", "V03", "V04", "V05", "V06", "V07", "V08",
];

/// Bias voltages `V0₁ … V0₈` [V].
const V0: [f64; 8] = [43.284433, 44.208506, 43.284433, 44.208506, 44.208506, 44.208506, 44.208506, 44.208506];

/// Equilibrium fluxes [Wb].
pub const EQUILIBRIUM_FLUX: [f64; 8] =
    [0.002061, 0.002105, 0.002061, 0.002105, 0.002105, 0.002105, 0.002105, 0.002105];

/// Magnet `i` has gap `D0 + sᵢ·x(jᵢ)`: `(jᵢ, sᵢ)` with `jᵢ` 1-based.
const GAPS: [(usize, i64); 8] = [(1, 1), (1, -1), (2, 1), (2, -1), (3, 1), (3, -1), (4, 1), (4, -1)];

/// Builds the model.
pub fn model() -> Model {
    let x = Expr::symbols("x", 18);
    let u = Expr::symbols("u", 8);
    let params: Vec<Expr> = PARAM_NAMES.iter().map(|n| Expr::symbol(n)).collect();
    let s = |name: &str| Expr::symbol(name);
    let (mu0, a_area, n_turns, d0, h, sigma, k, m, g) =
        (s("mu0"), s("A"), s("N"), s("D0"), s("h"), s("sigma"), s("k"), s("m"), s("g"));
    let (r, l, jx, jy, alpha, beta, gamma, p) =
        (s("R"), s("l"), s("Jx"), s("Jy"), s("alpha"), s("beta"), s("gamma"), s("p"));
    let pi = Expr::pi();

    let gap: Vec<Expr> = GAPS.iter().map(|&(j, sign)| d0 + sign * x[j - 1]).collect();
    let force: Vec<Expr> = (0..8).map(|i| k * x[10 + i].powi(2) * (1 + 2 * gap[i] / (pi * h))).collect();
    let f = |i: usize| force[i - 1];
    let cs = sigma.cos();
    let mg = m * g / 2;
    let h1 = (l.powi(2) / jy + 1 / m) * cs;
    let h2 = (l.powi(2) / jy - 1 / m) * cs;
    let ran = 2 * r / (mu0 * a_area * n_turns);
    let stiff = alpha / (2 * m);
    let gyro = p * jx / (2 * jy);
    let xs = |i: usize| x[i - 1];

    let mut rhs: Vec<Expr> = (6..=10).map(xs).collect();
    rhs.push(
        stiff * (xs(1) + xs(2)) - gyro * (xs(8) - xs(9)) - h1 * ((f(1) - f(2)) * cs - mg)
            + h2 * ((f(3) - f(4)) * cs - mg),
    );
    rhs.push(
        stiff * (xs(1) + xs(2)) + gyro * (xs(8) - xs(9)) - h1 * ((f(3) - f(4)) * cs - mg)
            + h2 * ((f(1) - f(2)) * cs - mg),
    );
    rhs.push(
        stiff * (xs(3) + xs(4)) + gyro * (xs(6) - xs(7)) - h1 * (f(5) - f(6)) * cs + h2 * (f(7) - f(8)) * cs,
    );
    rhs.push(
        stiff * (xs(3) + xs(4)) - gyro * (xs(6) - xs(7)) - h1 * (f(7) - f(8)) * cs + h2 * (f(5) - f(6)) * cs,
    );
    rhs.push(
        -beta / m * xs(5) - 2 * gamma / m * xs(10)
            + sigma.sin() / m * ((f(1) + f(2) + f(5) + f(6)) - (f(3) + f(4) + f(7) + f(8))),
    );
    for i in 0..8 {
        let v0 = params[17 + i];
        rhs.push((v0 + u[i] - ran * gap[i] * x[10 + i]) / n_turns);
    }
    Model { rhs, states: x.clone(), inputs: u, outputs: x[..5].to_vec(), params }
}

/// The nominal parameter values of `magbear.md`, in the order of [`Model::params`].
pub fn nominal_values() -> Vec<f64> {
    use std::f64::consts::PI;
    let (mu0, area, n_turns, d0, h) = (4.0 * PI * 1e-7, 1.0e-3, 200.0, 5.0e-4, 0.01);
    let sigma = PI / 12.0;
    let k = 1.0 / (mu0 * area);
    let m = 2.0 * sigma.cos() * k * (1.0 + 2.0 * d0 / (PI * h)) * (0.002105f64.powi(2) - 0.002061f64.powi(2))
        / 9.81;
    let r = 43.284433 / (d0 * 0.002061) * mu0 * area * n_turns / 2.0;
    let mut v =
        vec![mu0, area, n_turns, d0, h, sigma, k, m, -9.81, r, 0.2, 0.037, 0.635, 1.0e3, 1.0e4, 10.0, 1.0e4];
    v.extend(V0);
    v
}

/// The equilibrium state: gaps and rates zero, fluxes at [`EQUILIBRIUM_FLUX`].
pub fn equilibrium() -> Vec<f64> {
    let mut x = vec![0.0; 10];
    x.extend(EQUILIBRIUM_FLUX);
    x
}

#[cfg(test)]
mod tests {
    #[test]
    fn equilibrium_is_an_equilibrium() {
        let m = super::model();
        assert_eq!((m.rhs.len(), m.states.len(), m.inputs.len(), m.params.len()), (18, 18, 8, 25));
        let mut values: Vec<(poincare_cas::Expr, f64)> =
            m.states.iter().copied().zip(super::equilibrium()).collect();
        values.extend(m.params.iter().copied().zip(super::nominal_values()));
        values.extend(m.inputs.iter().map(|u| (*u, 0.0)));
        for (i, f) in m.rhs.iter().enumerate() {
            let v = f.eval(&values).unwrap();
            assert!(v.abs() < 2e-9, "x{}' = {v} at the equilibrium", i + 1);
        }
        assert!((super::nominal_values()[7] - 29.6398).abs() < 1e-3);
        assert!((super::nominal_values()[9] - 5.27829).abs() < 1e-4);
    }

    #[test]
    fn rhs_is_affine_in_the_inputs() {
        let m = super::model();
        for (i, u) in m.inputs.iter().enumerate() {
            let g: Vec<poincare_cas::Expr> = m.rhs.iter().map(|f| f.diff(*u)).collect();
            for (j, gj) in g.iter().enumerate() {
                let want = if j == 10 + i {
                    poincare_cas::Expr::symbol("N").powi(-1)
                } else {
                    poincare_cas::Expr::zero()
                };
                assert_eq!(*gj, want);
            }
        }
    }
}

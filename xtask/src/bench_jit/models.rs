//! The models of `bench-jit`: small explicit ODEs, the magnetic-bearing plant, and two
//! multibody systems in first-order form with their mass matrix (the steering vehicle and
//! n-link spatial pendulum chains), every parameter given a numeric value.

use poincare_cas::{Expr, free_symbols_all};
use poincare_model::{MassBlock, OdeModel};
use poincare_multibody::{FirstOrder, create_model_sim, models};
use poincare_nlcontrol::models::magbear;

/// The plane pendulum `θ'' = −(g/L) sin θ`.
pub fn pendulum() -> OdeModel {
    let (t, th, w) = (Expr::symbol("t"), Expr::symbol("theta"), Expr::symbol("omega"));
    let (g, l) = (Expr::symbol("g"), Expr::symbol("L"));
    OdeModel::builder(t)
        .name("pendulum")
        .state(th, w)
        .state(w, -(g / l) * th.sin())
        .parameter(g, Some(9.81))
        .parameter(l, Some(1.0))
        .initial(th, 1.0)
        .initial(w, 0.0)
        .build()
        .expect("pendulum model")
}

/// `n` masses joined by springs with a sine nonlinearity and damping, ends fixed.
pub fn spring_chain(n: usize) -> OdeModel {
    let t = Expr::symbol("t");
    let q = Expr::symbols("q", n);
    let v = Expr::symbols("v", n);
    let (k, c) = (Expr::symbol("k"), Expr::symbol("c"));
    let mut b = OdeModel::builder(t).name("chain");
    for i in 0..n {
        b = b.state(q[i], v[i]).initial(q[i], (i as f64 * 0.7).sin() * 0.3);
    }
    for i in 0..n {
        let left = if i == 0 { q[i] } else { q[i] - q[i - 1] };
        let right = if i + 1 == n { -q[i] } else { q[i + 1] - q[i] };
        b = b.state(v[i], k * (right.sin() - left.sin()) - c * v[i]).initial(v[i], 0.0);
    }
    b.parameter(k, Some(4.0)).parameter(c, Some(0.1)).build().expect("chain model")
}

/// The bearing plant (18 states, 8 inputs) near its equilibrium, spin `p = 1e4`.
pub fn magbear_plant() -> OdeModel {
    let t = Expr::symbol("t");
    let x = magbear::states();
    let rhs = magbear::rhs(&magbear::Params::default());
    let mut b = OdeModel::builder(t).name("magbear").states(&x, &rhs);
    for u in magbear::inputs() {
        b = b.input(u);
    }
    for (i, s) in x.iter().enumerate() {
        let v = if i >= 10 {
            magbear::FLUX_EQ[i - 10]
        } else if i < 5 {
            1e-5 * (i as f64 + 1.0)
        } else {
            0.0
        };
        b = b.initial(*s, v);
    }
    b.parameter(Expr::symbol("p"), Some(1.0e4)).build().expect("magbear model")
}

/// `q' = V p`, `M p' = Q − C p − F` of `fo` as an [`OdeModel`] with the mass block, the
/// parameters found by name in `values`.
fn first_order_model(
    name: &str,
    fo: &FirstOrder,
    values: &[(String, f64)],
    x0: &[f64],
) -> Result<OdeModel, String> {
    let t = Expr::symbol("t");
    let mut b = OdeModel::builder(t).name(name).states(&fo.q, &fo.q_dot).states(&fo.p, &fo.rhs);
    let mut all = fo.q_dot.clone();
    all.extend(&fo.rhs);
    all.extend(fo.m.as_slice());
    let states: Vec<Expr> = fo.q.iter().chain(&fo.p).copied().collect();
    for s in free_symbols_all(&all) {
        if s == t || states.contains(&s) {
            continue;
        }
        let v = values.iter().find(|(n, _)| s.as_symbol() == Some(n)).map(|(_, v)| *v);
        b = b.parameter(s, Some(v.ok_or_else(|| format!("{name}: no value for parameter {s}"))?));
    }
    for (s, v) in states.iter().zip(x0) {
        b = b.initial(*s, *v);
    }
    b.mass_block(MassBlock::new(fo.q.len(), fo.m.clone())).build().map_err(|e| e.to_string())
}

/// The paper's steering vehicle (4 coordinates, 8 states), straight ahead at 10 m/s (the tire
/// law needs `v_x ≠ 0`), drive force 300 N and steering torque 5 N·m.
pub fn steering_vehicle() -> Result<OdeModel, String> {
    let sys = models::steering_vehicle().map_err(|e| e.to_string())?;
    let eq = create_model_sim(&sys).map_err(|e| e.to_string())?;
    let fo = FirstOrder::new(&eq);
    let nq = fo.q.len();
    let x0: Vec<f64> = (0..nq + fo.p.len()).map(|i| if i == nq + 1 { 10.0 } else { 0.0 }).collect();
    let values: Vec<(String, f64)> =
        models::STEERING_VEHICLE_VALUES.iter().map(|(n, v)| (n.to_string(), *v)).collect();
    first_order_model("steering_vehicle", &fo, &values, &x0)
}

/// The data of link `i` (1-based) of the benchmark's pendulum chains.
#[derive(Clone, Copy, Debug)]
pub struct Link {
    /// Mass.
    pub m: f64,
    /// Length (com at the middle, next joint at the end).
    pub l: f64,
    /// Principal inertia about the com, body axes.
    pub inertia: [f64; 3],
    /// Joint axis: `'y'` for odd `i`, `'x'` for even `i` (as `models::pendulum_chain`).
    pub axis: char,
}

/// Link `i` (1-based): masses, lengths and inertias vary along the chain so that no two
/// links are alike.
pub fn link(i: usize) -> Link {
    let k = i as f64;
    let m = 1.0 + 0.1 * k;
    let l = 0.5 + 0.05 * (k % 3.0);
    Link {
        m,
        l,
        inertia: [m * l * l / 12.0 + 0.01, m * l * l / 12.0 + 0.02, 0.005 + 0.001 * k],
        axis: if i % 2 == 1 { 'y' } else { 'x' },
    }
}

/// The n-link spatial pendulum chain of `models::pendulum_chain(n)` with the values of
/// [`link`], `g = 9.81`, started from `qᵢ = 0.3 sin(0.7 i)` at rest.
pub fn pendulum_chain(n: usize) -> Result<OdeModel, String> {
    let sys = models::pendulum_chain(n).map_err(|e| e.to_string())?;
    let eq = create_model_sim(&sys).map_err(|e| e.to_string())?;
    let fo = FirstOrder::new(&eq);
    let mut values = vec![("g".to_string(), 9.81)];
    for i in 1..=n {
        let d = link(i);
        values.push((format!("m{i}"), d.m));
        values.push((format!("l{i}"), d.l));
        for (axis, v) in ["x", "y", "z"].iter().zip(d.inertia) {
            values.push((format!("I{axis}{i}"), v));
        }
    }
    let x0: Vec<f64> =
        (0..2 * n).map(|i| if i < n { 0.3 * (0.7 * (i + 1) as f64).sin() } else { 0.0 }).collect();
    first_order_model(&format!("pendulum_chain_{n}"), &fo, &values, &x0)
}

/// The argument vector `[t, x, u, θ]` of `m` at its initial state, zero inputs and default
/// parameters.
pub fn model_inputs(m: &OdeModel) -> Result<Vec<f64>, String> {
    let mut v = vec![0.0];
    v.extend(m.initial_state(&[]).map_err(|e| e.to_string())?);
    v.extend(vec![0.0; m.n_inputs()]);
    v.extend(m.parameter_values(&[]).map_err(|e| e.to_string())?);
    Ok(v)
}

#[cfg(test)]
mod tests {
    use poincare_jit::CompiledModel;
    use poincare_model::OdeSystem;

    use super::*;

    /// One link about y is a compound pendulum: `(I_y + m l²/4) q'' = −m g (l/2) sin q`.
    #[test]
    fn one_link_chain_is_a_compound_pendulum() {
        let m = pendulum_chain(1).unwrap();
        let p = m.parameter_values(&[]).unwrap();
        let mut sys = CompiledModel::new(&m, false).unwrap().bind(&[], &p).unwrap();
        let (q, w) = (0.8, -0.3);
        let mut dx = [0.0; 2];
        sys.rhs(0.0, &[q, w], &mut dx).unwrap();
        let d = link(1);
        let want = -d.m * 9.81 * d.l / 2.0 * q.sin() / (d.inertia[1] + d.m * d.l * d.l / 4.0);
        assert!((dx[0] - w).abs() < 1e-15);
        assert!((dx[1] - want).abs() < 1e-12 * want.abs(), "{} vs {want}", dx[1]);
    }

    #[test]
    fn steering_vehicle_has_values_for_every_parameter() {
        let m = steering_vehicle().unwrap();
        assert_eq!((m.n_states(), m.mass().map(|b| b.size())), (8, Some(4)));
        let p = m.parameter_values(&[]).unwrap();
        let mut sys = CompiledModel::new(&m, false).unwrap().bind(&[], &p).unwrap();
        let mut dx = [0.0; 8];
        sys.rhs(0.0, &m.initial_state(&[]).unwrap(), &mut dx).unwrap();
        assert!(dx.iter().all(|v| v.is_finite()));
        // Straight ahead: the drive force accelerates, the steering torque turns the wheels.
        assert!(dx[5] > 0.0 && dx[7] != 0.0, "{dx:?}");
    }
}

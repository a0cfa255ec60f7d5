//! Cross-check of the hand-written steering vehicle (`models::vehicle`) against the equations
//! derived by the multibody crate from the paper's joint and body data, with tire mass
//! `m2 = 0` and axis slope `s = 0`: `p' = M⁻¹(Q − C p − F)` solved numerically at random states
//! must equal the velocity part of the model's right-hand side.

use nalgebra::{DMatrix, DVector};
use poincare_cas::{Expr, eval_all};
use poincare_multibody::{create_model_sim, models::steering_vehicle};
use poincare_nlcontrol::models::vehicle;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rustc_hash::FxHashMap;

#[test]
fn hand_written_vehicle_matches_the_multibody_equations() {
    let eq = create_model_sim(&steering_vehicle().unwrap()).unwrap();
    let model = vehicle::system(true).unwrap();
    let s = Expr::symbol;
    let fixed = [(s("m2"), 0.0), (s("s"), 0.0)];
    let mut rng = StdRng::seed_from_u64(42);
    let n = eq.p.len();
    for _ in 0..5 {
        let mut vals: FxHashMap<Expr, f64> = fixed.iter().copied().collect();
        for name in
            ["a", "b", "m1", "Izz", "Jzz", "kappa", "Vd", "R", "g", "Jxx", "Jyy", "Ixx", "Iyy", "T", "F"]
        {
            vals.insert(s(name), rng.random_range(0.5..2.0));
        }
        for name in ["theta", "x", "y", "delta", "wth", "vy", "wdel"] {
            vals.insert(s(name), rng.random_range(-0.3..0.3));
        }
        vals.insert(s("vx"), rng.random_range(2.0..4.0));
        let m = DMatrix::from_row_slice(n, n, &eval_all(eq.m.as_slice(), &vals).unwrap());
        let rhs: Vec<f64> = eval_all(&eq.q_forces, &vals)
            .unwrap()
            .iter()
            .zip(eval_all(&eq.cp, &vals).unwrap())
            .zip(eval_all(&eq.f, &vals).unwrap())
            .map(|((q, c), f)| q - c - f)
            .collect();
        let pdot = m.lu().solve(&DVector::from_vec(rhs)).expect("M is invertible");
        // Multibody p = (wth, vx, vy, wdel); the model's states are (delta, wth, vx, vy, wdel).
        let ours = eval_all(&model.rhs(), &vals).unwrap();
        let pairs = [(0, 1), (1, 2), (2, 3), (3, 4)];
        assert_eq!(eq.p, ["wth", "vx", "vy", "wdel"].map(s).to_vec());
        for (i, j) in pairs {
            assert!(
                (pdot[i] - ours[j]).abs() <= 1e-9 * (1.0 + ours[j].abs()),
                "{}: multibody {} vs model {}",
                eq.p[i],
                pdot[i],
                ours[j]
            );
        }
    }
}

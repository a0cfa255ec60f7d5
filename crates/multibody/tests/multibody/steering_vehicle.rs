//! The paper's steering vehicle: with m2 = 0 and s = 0 the derived V and M are the paper's
//! printed matrices exactly; the velocity-product term is settled by Newton–Euler; the tire
//! forces agree with a hand computation; the model file gives the same equations as the Rust
//! builder.

use poincare_cas::{Expr, subs_all};
use poincare_multibody::{Equations, create_model_sim, load_model, models, simplify};
use rustc_hash::FxHashMap;

fn sym(s: &str) -> Expr {
    Expr::symbol(s)
}

/// V, M (as rows), C p and F with m2 = 0, s = 0, simplified.
type Reduced = (Vec<Vec<Expr>>, Vec<Vec<Expr>>, Vec<Expr>, Vec<Expr>);

fn reduced(eq: &Equations) -> Reduced {
    let pairs = [(sym("m2"), Expr::zero()), (sym("s"), Expr::zero())];
    let mat = |m: &poincare_cas::Matrix| -> Vec<Vec<Expr>> {
        (0..m.rows()).map(|i| (0..m.cols()).map(|j| simplify(m[(i, j)].subs(&pairs))).collect()).collect()
    };
    let vec = |v: &[Expr]| -> Vec<Expr> { subs_all(v, &pairs).into_iter().map(simplify).collect() };
    (mat(&eq.v), mat(&eq.m), vec(&eq.cp), vec(&eq.f))
}

#[test]
fn paper_matrices_exactly() {
    let eq = create_model_sim(&models::steering_vehicle().unwrap()).unwrap();
    assert_eq!(eq.q, vec![sym("theta"), sym("x"), sym("y"), sym("delta")]);
    assert_eq!(eq.p, vec![sym("wth"), sym("vx"), sym("vy"), sym("wdel")]);
    let (v, m, cp, f) = reduced(&eq);
    let (z, o, th) = (Expr::zero(), Expr::one(), sym("theta"));
    assert_eq!(
        v,
        vec![
            vec![o, z, z, z],
            vec![z, th.cos(), -th.sin(), z],
            vec![z, th.sin(), th.cos(), z],
            vec![z, z, z, o]
        ]
    );
    let (izz, jzz, m1) = (sym("Izz"), sym("Jzz"), sym("m1"));
    assert_eq!(
        m,
        vec![vec![izz + jzz, z, z, izz], vec![z, m1, z, z], vec![z, z, m1, z], vec![izz, z, z, izz]]
    );
    // V is already exact in general (V does not depend on s or m2).
    assert_eq!(eq.v_blocks.len(), 2);
    assert_eq!(eq.v_blocks[1][(0, 0)], o);
    // Newton–Euler for body 1 in its own frame: m1 (v' + ω × v) with ω = (0, 0, wth) and
    // v = (vx, vy, 0) gives m1 (−vy wth, vx wth): row 2 is −m1 vy wth. The paper prints
    // +m1 vy wth in row 2 and −m1 vx wth in row 3, the opposite sign.
    let (wth, vx, vy) = (sym("wth"), sym("vx"), sym("vy"));
    assert_eq!(cp, vec![z, -(m1 * vy * wth), m1 * vx * wth, z]);
    assert_ne!(cp[1], m1 * vy * wth);
    // Planar motion: gravity does no work.
    assert_eq!(f, vec![z; 4]);
}

#[test]
fn tire_forces_agree_with_a_hand_computation() {
    let eq = create_model_sim(&models::steering_vehicle().unwrap()).unwrap();
    let pairs = [(sym("m2"), Expr::zero()), (sym("s"), Expr::zero())];
    let q = subs_all(&eq.q_forces, &pairs);
    let vals = [
        ("theta", 0.4),
        ("x", 1.0),
        ("y", -2.0),
        ("delta", 0.15),
        ("wth", 0.3),
        ("vx", 8.0),
        ("vy", 0.4),
        ("wdel", 0.2),
        ("a", 1.2),
        ("b", 1.5),
        ("R", 0.3),
        ("kappa", 5e4),
        ("F", 900.0),
        ("T", 12.0),
    ];
    let pt: FxHashMap<Expr, f64> = vals.iter().map(|(n, v)| (sym(n), *v)).collect();
    let got = poincare_cas::eval_all(&q, &pt).unwrap();
    let v = |n: &str| pt[&sym(n)];
    let (w, vx, vy, d, a, b, k) = (v("wth"), v("vx"), v("vy"), v("delta"), v("a"), v("b"), v("kappa"));
    // Rear contact (−b, 0, −R) on body 1: velocity (vx, vy − b w); force (F, −k atan(vy/vx)).
    let fy3 = -k * ((vy - b * w) / vx).atan();
    // Front contact on body 2 (turned by δ): velocity Rz(δ)ᵀ (vx, vy + a w); lateral force in
    // the wheel frame, turned back into body 1.
    let (c, s) = (d.cos(), d.sin());
    let (ux, uy) = (c * vx + s * (vy + a * w), -s * vx + c * (vy + a * w));
    let fy4 = -k * (uy / ux).atan();
    let (fx4b, fy4b) = (-s * fy4, c * fy4);
    let want = [-b * fy3 + a * fy4b, v("F") + fx4b, fy3 + fy4b, v("T")];
    for i in 0..4 {
        approx::assert_relative_eq!(got[i], want[i], max_relative = 1e-12, epsilon = 1e-9);
    }
}

#[test]
fn model_file_gives_the_builder_equations() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/steering_vehicle.toml");
    let (sys, params) = load_model(&path).unwrap();
    assert!(params.contains(&sym("kappa")));
    let from_file = create_model_sim(&sys).unwrap();
    let from_rust = create_model_sim(&models::steering_vehicle().unwrap()).unwrap();
    assert_eq!(from_file, from_rust);
}

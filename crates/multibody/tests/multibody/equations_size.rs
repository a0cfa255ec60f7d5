//! The equations of long chains grow as the recursive algorithms do (DAG nodes at most n²), and
//! the recursions that keep them small agree with the direct computations at random points.

use poincare_cas::{Expr, Matrix};
use poincare_multibody::{
    Emit, Equations, EquationsOptions, EquationsReport, MultibodySystem, Part, create_model_sim,
    create_model_sim_with, models, parse_urdf,
};

use crate::common::{ev, ev_v, random_state};

/// DAG nodes of every expression of the JSON document.
fn document_nodes(eq: &Equations) -> usize {
    let mut all: Vec<Expr> = eq.v.as_slice().to_vec();
    eq.v_blocks.iter().chain(eq.x.values()).chain(eq.h.values()).for_each(|m| all.extend(m.as_slice()));
    all.extend(eq.m.as_slice());
    all.extend(eq.c.as_slice());
    all.extend(eq.cp.iter().chain(&eq.f).chain(&eq.q_forces));
    Expr::dag_size_all(&all)
}

#[test]
fn the_equations_of_a_rotated_chain_grow_at_most_as_n_squared() {
    let sizes: Vec<(f64, f64)> = [25, 50, 100]
        .iter()
        .map(|&n| {
            let eq = create_model_sim(&models::rotated_chain(n, 1).unwrap()).unwrap();
            (n as f64, document_nodes(&eq) as f64)
        })
        .collect();
    // Least-squares slope in log–log.
    let pts: Vec<(f64, f64)> = sizes.iter().map(|(n, s)| (n.ln(), s.ln())).collect();
    let (mx, my) = (pts.iter().map(|p| p.0).sum::<f64>() / 3.0, pts.iter().map(|p| p.1).sum::<f64>() / 3.0);
    let k = pts.iter().map(|(x, y)| (x - mx) * (y - my)).sum::<f64>()
        / pts.iter().map(|(x, _)| (x - mx).powi(2)).sum::<f64>();
    assert!(k <= 2.2, "DAG nodes {sizes:?} grow as n^{k:.2}");
}

/// `Vᵀ ∂U/∂q + ∂D/∂p` from the potential and the dissipation, the direct form of F.
fn f_by_gradient(eq: &Equations) -> Vec<Expr> {
    let grad: Vec<Expr> = eq.q.iter().map(|q| eq.potential_energy.diff(*q)).collect();
    let vt = eq.v.transpose().mul_vec(&grad).unwrap();
    vt.iter().zip(&eq.p).map(|(g, p)| *g + eq.dissipation.diff(*p)).collect()
}

/// A tree of rigid bodies with every kind of link: a branching URDF robot with rotated
/// placements, a prismatic joint and a floating base.
const TREE: &str = r#"<robot name="tree">
<link name="base"><inertial><origin xyz="0.1 0 0.05"/><mass value="3.0"/><inertia ixx="0.3" ixy="0.01" ixz="0" iyy="0.2" iyz="0.02" izz="0.25"/></inertial></link>
<link name="a"><inertial><origin xyz="0 0.1 0.2"/><mass value="1.2"/><inertia ixx="0.02" ixy="0" ixz="0.001" iyy="0.03" iyz="0" izz="0.01"/></inertial></link>
<link name="b"><inertial><origin xyz="0.05 0 0.1"/><mass value="0.7"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.005"/></inertial></link>
<link name="c"><inertial><origin xyz="0 0 0.15"/><mass value="0.9"/><inertia ixx="0.012" ixy="0.001" ixz="0" iyy="0.011" iyz="0" izz="0.004"/></inertial></link>
<joint name="ja" type="revolute"><parent link="base"/><child link="a"/><origin xyz="0.2 0.1 0.3" rpy="0.3 -0.7 1.1"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
<joint name="jb" type="prismatic"><parent link="a"/><child link="b"/><origin xyz="0 0.2 0.4" rpy="1.2 0.1 -0.4"/><axis xyz="0.6 0 0.8"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
<joint name="jc" type="revolute"><parent link="base"/><child link="c"/><origin xyz="-0.2 0 0.3" rpy="-0.5 0.9 0.2"/><axis xyz="1 0 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
</robot>"#;

fn tree(floating: bool) -> MultibodySystem {
    let opts = poincare_multibody::UrdfOptions { floating_base: floating, ..Default::default() };
    parse_urdf(TREE, &opts).unwrap().0
}

#[test]
fn gravity_by_the_backward_pass_is_the_gradient_of_the_potential() {
    let systems = [
        ("rotated chain", models::rotated_chain(6, 3).unwrap()),
        ("pendulum chain", models::pendulum_chain(4).unwrap()),
        ("URDF tree", tree(false)),
        ("URDF tree, floating base", tree(true)),
    ];
    for (name, sys) in systems {
        let eq = create_model_sim(&sys).unwrap();
        let direct = f_by_gradient(&eq);
        let all: Vec<Expr> = eq.f.iter().chain(&direct).copied().collect();
        for seed in 0..4 {
            let (pt, ..) = random_state(&sys, &all, seed);
            let (a, b) = (ev_v(&eq.f, &pt), ev_v(&direct, &pt));
            let scale = 1.0 + b.amax();
            assert!((&a - &b).amax() <= 1e-12 * scale, "{name}, seed {seed}: F {a} against the gradient {b}");
        }
    }
}

#[test]
fn c_from_the_rows_it_holds_is_half_the_derivative_of_cp() {
    for (name, sys) in [("URDF tree", tree(true)), ("pendulum chain", models::pendulum_chain(3).unwrap())] {
        let eq = create_model_sim(&sys).unwrap();
        let n = eq.p.len();
        let direct = Matrix::from_fn(n, n, |i, j| eq.cp[i].diff(eq.p[j]) / 2);
        let all: Vec<Expr> = eq.c.as_slice().iter().chain(direct.as_slice()).copied().collect();
        let (pt, ..) = random_state(&sys, &all, 7);
        for i in 0..n {
            for j in 0..n {
                let (a, b) = (ev(eq.c[(i, j)], &pt), ev(direct[(i, j)], &pt));
                assert!((a - b).abs() <= 1e-12 * (1.0 + b.abs()), "{name}: C[{i},{j}] = {a}, ½∂Cp/∂p = {b}");
                assert_eq!(eq.c[(i, j)].is_zero(), direct[(i, j)].is_zero(), "{name}: C[{i},{j}]");
            }
        }
        // C p is C times p.
        let cp = eq.c.mul_vec(&eq.p).unwrap();
        let (a, b) = (ev_v(&cp, &pt), ev_v(&eq.cp, &pt));
        assert!((&a - &b).amax() <= 1e-12 * (1.0 + b.amax()), "{name}: C p {a} against Cp {b}");
    }
}

#[test]
fn equations_without_c_are_the_same_equations() {
    let sys = models::rotated_chain(5, 2).unwrap();
    let (all, lean) = (
        create_model_sim(&sys).unwrap(),
        create_model_sim_with(&sys, EquationsOptions { matrix_c: false }).unwrap(),
    );
    assert_eq!((lean.m, lean.cp, lean.f, lean.q_forces), (all.m, all.cp, all.f, all.q_forces));
    assert_eq!((lean.c.rows(), lean.c.cols()), (0, 0));
}

#[test]
fn a_document_of_some_parts_holds_those_parts_with_the_same_text() {
    let eq = create_model_sim(&models::rotated_chain(4, 5).unwrap()).unwrap();
    let whole = EquationsReport::new(&eq, &[]);
    let some = EquationsReport::with_parts(&eq, &[], &[Part::Q, Part::M, Part::Cp, Part::F]);
    let json: serde_json::Value = serde_json::from_str(&some.render(Emit::Json)).unwrap();
    let keys: Vec<&str> = json.as_object().unwrap().keys().map(String::as_str).collect();
    assert_eq!(keys, ["intermediates", "parameters", "M", "Cp", "F", "Q"]);
    // The same values: every intermediate evaluated in order, then the entries.
    let state: Vec<(Expr, f64)> =
        eq.q.iter().chain(&eq.p).enumerate().map(|(i, s)| (*s, 0.1 + 0.13 * i as f64)).collect();
    let values = |r: &EquationsReport, entries: Vec<&String>| -> Vec<f64> {
        let mut known = state.clone();
        for [name, def] in &r.intermediates {
            let v = poincare_cas::parse(def).unwrap().eval(&known).unwrap();
            known.push((Expr::symbol(name), v));
        }
        entries.iter().map(|e| poincare_cas::parse(e).unwrap().eval(&known).unwrap()).collect()
    };
    fn pick(r: &EquationsReport) -> Vec<&String> {
        r.Cp.iter().chain(r.M.iter().flatten()).chain(&r.F).collect()
    }
    let (a, b) = (values(&some, pick(&some)), values(&whole, pick(&whole)));
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        assert!((x - y).abs() <= 1e-12 * (1.0 + y.abs()), "{x} against {y}");
    }
}

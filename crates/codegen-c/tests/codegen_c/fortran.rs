//! The Fortran 90 program, compiled with gfortran when installed.

use crate::common;

use poincare_cas::{Expr, Function, Matrix};
use poincare_codegen_c::{
    CodegenError, CodegenOptions, emit_fortran, fortran_available, simulate_c, simulate_fortran,
};
use poincare_model::{
    InterpretedModel, MassBlock, Method, OdeModel, OutputTimes, SolverOptions, Trajectory, simulate,
};

fn gfortran() -> Option<CodegenOptions> {
    let opts = CodegenOptions::new();
    poincare_testkit::available(fortran_available(&opts), "gfortran", "apt-get install gfortran")
        .then_some(opts)
}

#[test]
fn fortran_pendulum_matches_small_angle_closed_form() {
    let Some(opts) = gfortran() else { return };
    let (g, l, q0) = (9.81, 1.3, 1e-3);
    let opts = opts.rtol(1e-11).atol(1e-15).n_output(40);
    let tr = simulate_fortran(&common::pendulum(), &[q0, 0.0], &[g, l], 4.0, &opts).unwrap();
    assert_eq!(tr.names(), ["q", "p"]);
    assert_eq!(tr.len(), 41);
    let w = (g / l).sqrt();
    for (t, x) in tr.rows() {
        assert!((x[0] - q0 * (w * t).cos()).abs() < 2e-9, "t={t}");
    }
}

#[test]
fn fortran_and_c_agree_on_a_mass_matrix_model_with_every_function() {
    let Some(opts) = gfortran() else { return };
    let [t, q, v, w, m, u] = ["t", "q", "v", "w", "m", "u"].map(Expr::symbol);
    let mm = Matrix::from_rows(vec![vec![m + q.cos().powi(2), q.sin()], vec![q.sin(), m + 1]]).unwrap();
    let f1 = -q.sin() + u.tanh() - (v.abs() + 1).pow(Expr::rational(3, 2).unwrap()) + (v * w).atan2(m);
    let f2 = -(w * 0.5) * (q * q + 1).sqrt() + (q.cosh() - q.sinh()).log() + (v - 0.1).sign() * 0.01;
    let model = OdeModel::builder(t)
        .states(&[q, v, w], &[v + (t * 0.1).exp() * 0.01, f1, f2])
        .input(u)
        .parameter(m, Some(2.0))
        .mass_block(MassBlock::new(1, mm))
        .build()
        .unwrap();
    let opts = opts.rtol(1e-10).atol(1e-12).n_output(20).inputs(vec![0.3]);
    let x0 = [0.4, 0.0, 0.2];
    let f = simulate_fortran(&model, &x0, &[1.5], 3.0, &opts).unwrap();
    let c = simulate_c(&model, &x0, &[1.5], 3.0, &opts).unwrap();
    assert_eq!(f.len(), c.len());
    for (xf, xc) in f.rows().map(|r| r.1).zip(c.rows().map(|r| r.1)) {
        for (a, b) in xf.iter().zip(xc) {
            // Same method and step control: only rounding (and libm) separates the two.
            assert!((a - b).abs() < 1e-8, "{a} vs {b}");
        }
    }
}

fn odd_deriv(_: &[Expr], _: usize) -> Expr {
    Expr::int(1)
}

poincare_cas::register_function!(Function::new("fortranless", 1, |a| a[0], odd_deriv));

#[test]
fn functions_without_fortran_spelling_are_errors() {
    let [t, x] = ["t", "x"].map(Expr::symbol);
    let model = OdeModel::builder(t).state(x, Expr::call("fortranless", &[x]).unwrap()).build().unwrap();
    let err = emit_fortran(&model, &CodegenOptions::new()).unwrap_err();
    assert!(
        matches!(err, CodegenError::UnsupportedFunction { ref name, language: "Fortran" } if name == "fortranless")
    );
}

/// A torso turning about z that carries two two-link arms: the arms do not couple, so the
/// mass matrix of the tree has structural zeros (and its `Lᵀ L` factor no fill).
const TWO_ARMS: &str = r#"<robot name="two_arms">
  <link name="base"/>
  <link name="torso"><inertial><origin xyz="0 0 0.3"/><mass value="5"/>
    <inertia ixx="0.3" iyy="0.3" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="l_upper"><inertial><origin xyz="0 0 -0.2"/><mass value="1.5"/>
    <inertia ixx="0.03" iyy="0.03" izz="0.005" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="l_lower"><inertial><origin xyz="0.05 0 -0.2"/><mass value="1"/>
    <inertia ixx="0.02" iyy="0.025" izz="0.004" ixy="0.001" ixz="0" iyz="0"/></inertial></link>
  <link name="r_upper"><inertial><origin xyz="0 0 -0.25"/><mass value="1.2"/>
    <inertia ixx="0.03" iyy="0.03" izz="0.005" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="r_lower"><inertial><origin xyz="0 0.02 -0.15"/><mass value="0.8"/>
    <inertia ixx="0.01" iyy="0.012" izz="0.003" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="waist" type="continuous"><parent link="base"/><child link="torso"/>
    <axis xyz="0 0 1"/></joint>
  <joint name="l_shoulder" type="continuous"><parent link="torso"/><child link="l_upper"/>
    <origin xyz="0 0.25 0.5"/><axis xyz="0 1 0"/></joint>
  <joint name="l_elbow" type="continuous"><parent link="l_upper"/><child link="l_lower"/>
    <origin xyz="0 0 -0.4"/><axis xyz="0 1 0"/></joint>
  <joint name="r_shoulder" type="continuous"><parent link="torso"/><child link="r_upper"/>
    <origin xyz="0 -0.25 0.5"/><axis xyz="1 0 0"/></joint>
  <joint name="r_elbow" type="continuous"><parent link="r_upper"/><child link="r_lower"/>
    <origin xyz="0 0 -0.5"/><axis xyz="0 1 0"/></joint>
</robot>
"#;

/// `q' = V p`, `M p' = Q − C p − F` of a multibody system with its mass block, every other
/// symbol a parameter: `values` gives those named there, the rest (the joint torques) are 0.
fn multibody_ode(sys: &poincare_multibody::MultibodySystem, name: &str, values: &[(&str, f64)]) -> OdeModel {
    let eq = poincare_multibody::create_model_sim(sys).unwrap();
    let fo = poincare_multibody::FirstOrder::new(&eq);
    let t = Expr::symbol("t");
    let mut states = fo.q.clone();
    states.extend_from_slice(&fo.p);
    let mut all = fo.q_dot.clone();
    all.extend_from_slice(&fo.rhs);
    all.extend_from_slice(fo.m.as_slice());
    let mut b = OdeModel::builder(t)
        .name(name)
        .states(&fo.q, &fo.q_dot)
        .states(&fo.p, &fo.rhs)
        .mass_block(MassBlock::new(fo.q.len(), fo.m.clone()));
    for s in poincare_cas::free_symbols_all(&all) {
        if s != t && !states.contains(&s) {
            let v = values.iter().find(|(n, _)| s.as_symbol() == Some(n)).map_or(0.0, |v| v.1);
            b = b.parameter(s, Some(v));
        }
    }
    b.build().unwrap()
}

/// The trajectory of `poincare_model::simulate` (interpreted, Dormand–Prince) at the `n + 1`
/// output times of the generated drivers.
fn reference(model: &OdeModel, x0: &[f64], params: &[f64], tf: f64, opts: &CodegenOptions) -> Trajectory {
    let mut sys = InterpretedModel::new(model, false).unwrap().bind(&[], params).unwrap();
    let solver = SolverOptions {
        rtol: opts.rtol,
        atol: opts.atol,
        output: OutputTimes::linspace(0.0, tf, opts.n_output),
        ..SolverOptions::default()
    };
    simulate(&mut sys, Method::Dopri5, 0.0, x0, tf, &solver, None).unwrap()
}

/// The largest absolute difference between two trajectories at the same times.
fn max_difference(a: &Trajectory, b: &Trajectory) -> f64 {
    assert_eq!(a.len(), b.len());
    let mut worst = 0.0f64;
    for ((ta, xa), (tb, xb)) in a.rows().zip(b.rows()) {
        assert!((ta - tb).abs() < 1e-12, "times {ta} and {tb}");
        for (u, v) in xa.iter().zip(xb) {
            worst = worst.max((u - v).abs());
        }
    }
    worst
}

/// Fortran, C and `poincare_model::simulate` on `model`: the largest differences Fortran–C and
/// Fortran–simulate, which the callers bound.
fn three_ways(model: &OdeModel, x0: &[f64], tf: f64, opts: &CodegenOptions, what: &str) -> (f64, f64) {
    let params: Vec<f64> = model.parameter_defaults().iter().map(|v| v.unwrap()).collect();
    let f = simulate_fortran(model, x0, &params, tf, opts).unwrap();
    let c = simulate_c(model, x0, &params, tf, opts).unwrap();
    let r = reference(model, x0, &params, tf, opts);
    let (fc, fr, cr) = (max_difference(&f, &c), max_difference(&f, &r), max_difference(&c, &r));
    eprintln!(
        "{what}: max |Fortran - C| = {fc:.2e}, |Fortran - simulate| = {fr:.2e}, |C - simulate| = {cr:.2e}"
    );
    (fc, fr)
}

/// The numbers of the C table `static const int <name>[n] = {...};`.
fn c_table(code: &str, name: &str) -> Vec<usize> {
    let line = code.lines().find(|l| l.contains(&format!(" {name}["))).unwrap();
    let body = &line[line.find('{').unwrap() + 1..line.rfind('}').unwrap()];
    body.split(',').map(|v| v.trim().parse().unwrap()).collect()
}

/// The numbers the Fortran `data <name>(a:b) / ... /` statements give the array `name`.
fn f90_data(code: &str, name: &str) -> Vec<usize> {
    let prefix = format!("data {name}(");
    code.lines()
        .filter_map(|l| l.trim().strip_prefix(prefix.as_str()))
        .flat_map(|l| {
            let list = &l[l.find('/').unwrap() + 1..l.rfind('/').unwrap()];
            list.split(',').map(|v| v.trim().parse::<usize>().unwrap()).collect::<Vec<_>>()
        })
        .collect()
}

/// The mass matrix of `model` at `(x, params)`, row-major.
fn mass_at(model: &OdeModel, x: &[f64], params: &[f64]) -> Vec<f64> {
    let mut values: Vec<(Expr, f64)> = model.states().iter().copied().zip(x.iter().copied()).collect();
    values.extend(model.parameters().iter().copied().zip(params.iter().copied()));
    let m = model.mass().unwrap().matrix();
    m.as_slice().iter().map(|e| e.eval(&values).unwrap()).collect()
}

#[test]
fn fortran_forward_dynamics_of_a_branched_robot_agree_with_c_and_simulate() {
    let Some(opts) = gfortran() else { return };
    let urdf = poincare_multibody::parse_urdf_model(TWO_ARMS, &Default::default()).unwrap();
    let model = multibody_ode(&urdf.system, "two_arms", &[]);
    let src = emit_fortran(&model, &opts).unwrap();
    // Five coordinates, the arms uncoupled: 6 entries below the diagonal where a dense factor
    // has 10, the same pattern the C code eliminates over.
    assert!(
        src.code.contains("call poincare_ltl_solve(5, ltl_start, ltl_cols"),
        "the tree is solved by L^T L"
    );
    assert!(src.code.contains("integer, save :: ltl_start(6), ltl_cols(6)"), "pattern of the two arms");
    let c = poincare_codegen_c::emit_c(&model, &opts).unwrap();
    let c_cols = c_table(&c.code, "poincare_ltl_cols");
    assert_eq!(c_cols.len(), 6);
    assert_eq!(f90_data(&src.code, "ltl_cols"), c_cols.iter().map(|i| i + 1).collect::<Vec<_>>());
    assert_eq!(
        f90_data(&src.code, "ltl_start"),
        c_table(&c.code, "poincare_ltl_start").iter().map(|i| i + 1).collect::<Vec<_>>()
    );
    let mut x0 = vec![0.0; 10];
    x0[..5].copy_from_slice(&[0.3, 0.8, -0.5, 0.6, 1.1]);
    x0[5..].copy_from_slice(&[1.5, -1.0, 2.0, 0.5, -0.7]);
    // M is positive definite at the start, so the runs take the L^T L path.
    let m = mass_at(&model, &x0, &[]);
    assert!(poincare_model::SparseLtl::new(5, |i, j| m[i * 5 + j] != 0.0).factor(&m));
    let opts = opts.rtol(1e-11).atol(1e-12).n_output(25);
    let (fc, fr) = three_ways(&model, &x0, 2.0, &opts, "two-arm robot");
    assert!(fc < 1e-9, "Fortran and C differ by {fc:e}");
    assert!(fr < 1e-7, "Fortran and simulate differ by {fr:e}");
}

#[test]
fn fortran_falls_back_to_lu_where_the_mass_matrix_is_not_positive_definite() {
    let Some(opts) = gfortran() else { return };
    // A three-link chain whose first link has a negative mass and inertia: M is symmetric
    // (tried by L^T L) but indefinite; the elimination from the last row up gets through
    // rows 3 and 2 and fails at row 1, with M partly overwritten, so every call ends in LU on
    // M evaluated again. The other links' positive block keeps M regular along the run.
    let sys = poincare_multibody::models::pendulum_chain(3).unwrap();
    let mut values = vec![("g", 9.81)];
    let props = [(-0.1, 0.8, -6.0), (0.7, 0.5, 0.5), (0.5, 0.6, 0.4)];
    let names: Vec<[String; 5]> =
        (1..=3).map(|i| ["m", "l", "Ix", "Iy", "Iz"].map(|n| format!("{n}{i}"))).collect();
    for (n, (m, l, inertia)) in names.iter().zip(props) {
        values.extend([(n[0].as_str(), m), (n[1].as_str(), l)]);
        values.extend(n[2..].iter().map(|s| (s.as_str(), inertia)));
    }
    let model = multibody_ode(&sys, "negative_mass_chain", &values);
    let params: Vec<f64> = model.parameter_defaults().iter().map(|v| v.unwrap()).collect();
    let x0 = [0.4, -0.3, 0.2, 0.0, 0.5, -0.2];
    let m = mass_at(&model, &x0, &params);
    assert!(!poincare_model::SparseLtl::new(3, |_, _| true).factor(&m), "M must not be positive definite");
    let trailing = [m[4], m[5], m[7], m[8]];
    assert!(poincare_model::SparseLtl::new(2, |_, _| true).factor(&trailing), "rows 3 and 2 are eliminated");
    assert!(emit_fortran(&model, &opts).unwrap().code.contains("call poincare_ltl_solve(3"));
    let opts = opts.rtol(1e-11).atol(1e-12).n_output(20);
    let (fc, fr) = three_ways(&model, &x0, 0.5, &opts, "negative-mass chain");
    assert!(fc < 1e-9, "Fortran and C differ by {fc:e}");
    assert!(fr < 1e-7, "Fortran and simulate differ by {fr:e}");
}

#[test]
fn fortran_solves_constant_mass_blocks_exactly() {
    let Some(opts) = gfortran() else { return };
    // M [a'; b'] = [1; 0]: indefinite [[1, 2], [2, 1]] (L^T L fails, LU gives a' = -1/3,
    // b' = 2/3), and the diagonal diag(2, 4), whose factor has no entry below the diagonal.
    let [t, a, b] = ["t", "a", "b"].map(Expr::symbol);
    let opts = opts.rtol(1e-11).atol(1e-14).n_output(4);
    for (rows, want) in [([[1, 2], [2, 1]], [-1.0 / 3.0, 2.0 / 3.0]), ([[2, 0], [0, 4]], [0.5, 0.0])] {
        let mm = Matrix::from_rows(rows.iter().map(|r| r.iter().map(|&v| Expr::int(v)).collect()).collect())
            .unwrap();
        let model = OdeModel::builder(t)
            .states(&[a, b], &[Expr::one(), Expr::zero()])
            .mass_block(MassBlock::new(0, mm))
            .build()
            .unwrap();
        assert!(emit_fortran(&model, &opts).unwrap().code.contains("poincare_ltl_solve(2"));
        let tr = simulate_fortran(&model, &[0.0, 0.0], &[], 1.0, &opts).unwrap();
        let (tf, last) = tr.last().unwrap();
        assert_eq!(tf, 1.0);
        for (x, w) in last.iter().zip(want) {
            assert!((x - w).abs() < 1e-12, "M = {rows:?}: {last:?}");
        }
    }
}

//! Golden text of the generated C, Fortran, MEX and FMU model descriptions, on the pendulum
//! ODE and a small adaptive closed loop. The snapshots under `tests/snapshots/` are the
//! reviewed output; a change in what the generators write shows up as a diff there (`insta`
//! fails on a mismatch, and never writes new snapshots, when `CI` is set). The numbers these
//! files compute are checked by running them in the other test files.

use crate::common;
use crate::loops;

use poincare_cas::{Expr, Matrix};
use poincare_codegen_c::{
    CodegenOptions, emit_c, emit_closed_loop_c, emit_closed_loop_fmu_sources, emit_closed_loop_fortran,
    emit_closed_loop_mex, emit_fmu_sources, emit_fortran, emit_mex,
};
use poincare_model::{MassBlock, OdeModel};

/// `[x, w, â](0)` of [`loops::wide`].
const WIDE_Z0: [f64; 3] = [0.5, 0.0, 0.2];

#[test]
fn pendulum_c() {
    let src = emit_c(&common::pendulum(), &CodegenOptions::new()).unwrap();
    assert_eq!(src.file_name, "pendulum.c");
    insta::assert_snapshot!(src.code);
}

#[test]
fn pendulum_fortran() {
    let src = emit_fortran(&common::pendulum(), &CodegenOptions::new()).unwrap();
    assert_eq!(src.file_name, "pendulum.f90");
    insta::assert_snapshot!(src.code);
}

/// `M(a) [a', b', c']ᵀ = f` with the symmetric pattern of a tree whose root `a` carries two
/// uncoupled branches `b` and `c`: the sparse `Lᵀ L` tables and its LU fallback.
#[test]
fn tree_mass_fortran() {
    let [t, a, b, c, k] = ["t", "a", "b", "c", "k"].map(Expr::symbol);
    let z = Expr::zero();
    let mm = Matrix::from_rows(vec![
        vec![Expr::int(3) + a.cos(), a.cos() * 0.5, a.sin() * 0.2],
        vec![a.cos() * 0.5, Expr::int(2), z],
        vec![a.sin() * 0.2, z, Expr::int(1)],
    ])
    .unwrap();
    let model = OdeModel::builder(t)
        .name("tree mass")
        .states(&[a, b, c], &[-(k * a), b.sin(), -c])
        .parameter(k, Some(2.0))
        .mass_block(MassBlock::new(0, mm))
        .initial(a, 0.1)
        .initial(b, 0.0)
        .initial(c, 0.0)
        .build()
        .unwrap();
    let src = emit_fortran(&model, &CodegenOptions::new()).unwrap();
    assert!(src.code.contains("integer, save :: ltl_start(4), ltl_cols(2)"));
    insta::assert_snapshot!(src.code);
}

#[test]
fn pendulum_mex() {
    let src = emit_mex(&common::pendulum(), &CodegenOptions::new()).unwrap();
    assert_eq!(src.file_name, "pendulum_mex.c");
    insta::assert_snapshot!(src.code);
}

#[test]
fn pendulum_fmu_model_description() {
    let fmu = emit_fmu_sources(&common::pendulum(), &CodegenOptions::new()).unwrap();
    assert!(fmu.model_description.contains(&format!("guid=\"{}\"", fmu.guid)));
    insta::assert_snapshot!(fmu.model_description);
}

#[test]
fn closed_loop_c() {
    let src = emit_closed_loop_c(&loops::wide(), &CodegenOptions::new()).unwrap();
    insta::assert_snapshot!(src.code);
}

#[test]
fn closed_loop_fortran() {
    let src = emit_closed_loop_fortran(&loops::wide(), &CodegenOptions::new()).unwrap();
    insta::assert_snapshot!(src.code);
}

#[test]
fn closed_loop_mex() {
    let src = emit_closed_loop_mex(&loops::wide(), &CodegenOptions::new()).unwrap();
    insta::assert_snapshot!(src.code);
}

#[test]
fn closed_loop_fmu_model_description() {
    let fmu = emit_closed_loop_fmu_sources(&loops::wide(), &WIDE_Z0, &CodegenOptions::new()).unwrap();
    insta::assert_snapshot!(fmu.model_description);
}

/// The GUID is a hash of the model: generating twice gives the same description, so the
/// snapshots above hold on every run and machine, and another model gets another GUID.
#[test]
fn fmu_guid_is_reproducible() {
    let a = emit_fmu_sources(&common::pendulum(), &CodegenOptions::new()).unwrap();
    let b = emit_fmu_sources(&common::pendulum(), &CodegenOptions::new()).unwrap();
    assert_eq!(a, b);
    let (t, x) = (Expr::symbol("t"), Expr::symbol("x"));
    let decay = OdeModel::builder(t).name("pendulum").state(x, -x).initial(x, 1.0).build().unwrap();
    let other = emit_fmu_sources(&decay, &CodegenOptions::new()).unwrap();
    assert_ne!(other.guid, a.guid);
}

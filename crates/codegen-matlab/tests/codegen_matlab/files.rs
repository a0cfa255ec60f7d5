//! Writing the generated files: a failure names the path and keeps the system's error.

use std::error::Error as _;

use poincare_cas::Expr;
use poincare_codegen_matlab::{MatlabError, MatlabOptions, ode_function};
use poincare_model::OdeModel;

#[test]
fn an_unwritable_directory_is_an_io_error_with_its_path_and_source() {
    let (t, x) = (Expr::symbol("t"), Expr::symbol("x"));
    let model = OdeModel::builder(t).name("decay").state(x, -x).build().unwrap();
    let files = ode_function(&model, &MatlabOptions::default()).unwrap();
    // A regular file where the output directory should be: it cannot be created.
    let blocker = std::env::temp_dir().join(format!("poincare-matlab-blocker-{}", std::process::id()));
    std::fs::write(&blocker, "").unwrap();
    let dir = blocker.join("out");
    let err = files.write_to(&dir).unwrap_err();
    std::fs::remove_file(&blocker).unwrap();
    let message = err.to_string();
    let MatlabError::Io { path, source } = &err else { panic!("not an I/O error: {err}") };
    assert_eq!(path, &dir);
    assert_eq!(message, format!("cannot write `{}`: {source}", dir.display()));
    let chained =
        err.source().and_then(|s| s.downcast_ref::<std::io::Error>()).expect("the io::Error is the source");
    assert_eq!(chained.kind(), source.kind());
}

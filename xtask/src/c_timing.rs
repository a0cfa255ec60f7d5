//! Time per call of a model's generated C right-hand side: `poincare_codegen_c::emit_c`'s
//! `rhs` (with its in-file LU solve of a mass block) compiled with `cc -O2` into a small
//! timing harness.
//!
//! The harness changes one state by a few ulps-sized steps at every call, so the compiler
//! cannot hoist the evaluation out of the loop, and sums every derivative into a checksum it
//! prints. Before timing it prints the derivatives at the unperturbed point, which the
//! caller compares with its own evaluation.

use std::path::PathBuf;
use std::process::Command;

use poincare_codegen_c::{CodegenOptions, emit_c};
use poincare_model::OdeModel;

/// The measured C right-hand side.
#[derive(Clone, Debug)]
pub struct CRhsTiming {
    /// Median over 5 batches (each about 0.1 s) of the nanoseconds per call.
    pub ns_per_call: f64,
    /// `rhs(t, x, u, θ)` at the unperturbed point.
    pub dx: Vec<f64>,
}

/// The perturbation of state `perturb` at call `i`: the same sequence in the harness and in
/// the Rust timing loops, so both evaluate the same points.
pub fn perturbation(i: u64) -> f64 {
    1e-12 * (i & 7) as f64
}

/// A temporary folder removed on drop.
pub struct TempDir(pub PathBuf);

impl TempDir {
    /// Creates `<tmp>/<prefix>_<pid>`.
    ///
    /// # Errors
    /// The I/O error as text.
    pub fn new(prefix: &str) -> Result<TempDir, String> {
        let dir = TempDir(std::env::temp_dir().join(format!("{prefix}_{}", std::process::id())));
        std::fs::create_dir_all(&dir.0).map_err(|e| e.to_string())?;
        Ok(dir)
    }
}

/// Writes `harness` (C source) into `dir`, compiles it with `cc -O2 … -lm`, runs it and
/// returns its standard output.
///
/// # Errors
/// A message fit for a table cell when `cc` fails (its first error line) or the program exits
/// with a failure (its standard error).
pub fn build_and_run(dir: &TempDir, harness: &str) -> Result<String, String> {
    let h = dir.0.join("harness.c");
    std::fs::write(&h, harness).map_err(|e| e.to_string())?;
    let exe = dir.0.join("harness");
    let st = Command::new("cc")
        .args(["-O2", "-o"])
        .arg(&exe)
        .arg(&h)
        .arg("-lm")
        .output()
        .map_err(|e| e.to_string())?;
    if !st.status.success() {
        let err = String::from_utf8_lossy(&st.stderr);
        let line = err.lines().find(|l| l.contains("error")).or_else(|| err.lines().next());
        return Err(format!("cc failed: {}", line.unwrap_or("")));
    }
    let run = Command::new(&exe).output().map_err(|e| e.to_string())?;
    if !run.status.success() {
        return Err(format!("harness failed: {}", String::from_utf8_lossy(&run.stderr).trim()));
    }
    Ok(String::from_utf8_lossy(&run.stdout).into_owned())
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Builds and runs the harness for `model` at `args = [t, x, u, θ]` (the model's
/// [`OdeModel::input_layout`]), perturbing state `perturb`.
///
/// # Errors
/// A message fit for a table cell when `cc` is missing or fails, or the harness output is
/// unreadable.
pub fn c_rhs_per_call(model: &OdeModel, args: &[f64], perturb: usize) -> Result<CRhsTiming, String> {
    let (nx, nu, np) = (model.n_states(), model.n_inputs(), model.n_parameters());
    if args.len() != 1 + nx + nu + np || perturb >= nx {
        return Err(format!("harness arguments: {} values for {} inputs", args.len(), 1 + nx + nu + np));
    }
    if Command::new("cc").arg("--version").output().is_err() {
        return Err("no cc".into());
    }
    let src = emit_c(model, &CodegenOptions::new()).map_err(|e| e.to_string())?;
    let dir = TempDir::new("poincare_c_timing")?;
    let c_path = src.write_to(&dir.0).map_err(|e| e.to_string())?;
    let list = |v: &[f64]| {
        if v.is_empty() {
            "0".to_string()
        } else {
            v.iter().map(|x| format!("{x:.17e}")).collect::<Vec<_>>().join(", ")
        }
    };
    let harness = format!(
        r#"#define POINCARE_NO_MAIN
#include "{src}"
#include <time.h>
static double x[POINCARE_NX_ALLOC] = {{{x}}};
static double u[POINCARE_NU_ALLOC] = {{{u}}};
static double par[POINCARE_NP_ALLOC] = {{{p}}};
static double dx[POINCARE_NX_ALLOC];
static double acc = 0.0;
static double now(void) {{ struct timespec a; clock_gettime(CLOCK_MONOTONIC, &a); return a.tv_sec + 1e-9 * a.tv_nsec; }}
static void batch(long n) {{
  const double x0 = x[{k}];
  for (long i = 0; i < n; i++) {{
    x[{k}] = x0 + 1e-12 * (double)(i & 7);
    rhs({t:.17e}, x, u, par, dx);
    for (int j = 0; j < POINCARE_NX; j++) acc += dx[j];
  }}
  x[{k}] = x0;
}}
static int cmp(const void *a, const void *b) {{ double d = *(const double *)a - *(const double *)b; return (d > 0) - (d < 0); }}
int main(void) {{
  rhs({t:.17e}, x, u, par, dx);
  for (int j = 0; j < POINCARE_NX; j++) printf("%.17e ", dx[j]);
  printf("\n");
  long calib = 0; double start = now();
  while (now() - start < 0.02) {{ batch(16); calib += 16; }}
  long n = (long)(0.1 / ((now() - start) / calib)); if (n < 1) n = 1;
  double times[5];
  for (int b = 0; b < 5; b++) {{ double a = now(); batch(n); times[b] = (now() - a) / n * 1e9; }}
  qsort(times, 5, sizeof times[0], cmp);
  printf("%.9e %.17e\n", times[2], acc);
  return 0;
}}
"#,
        src = c_path.display(),
        t = args[0],
        x = list(&args[1..1 + nx]),
        u = list(&args[1 + nx..1 + nx + nu]),
        p = list(&args[1 + nx + nu..]),
        k = perturb,
    );
    let text = build_and_run(&dir, &harness)?;
    let mut lines = text.lines();
    let dx: Vec<f64> = lines
        .next()
        .unwrap_or("")
        .split_whitespace()
        .map(|v| v.parse().map_err(|_| format!("harness printed `{v}`")))
        .collect::<Result<_, _>>()?;
    let ns_per_call = lines
        .next()
        .and_then(|l| l.split_whitespace().next())
        .and_then(|v| v.parse().ok())
        .ok_or("harness gave no timing")?;
    if dx.len() != nx {
        return Err(format!("harness printed {} derivatives for {nx} states", dx.len()));
    }
    Ok(CRhsTiming { ns_per_call, dx })
}

/// Largest entrywise difference of `a` and `b` relative to the largest magnitude in `b`.
pub fn max_rel_diff(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(f64::MIN_POSITIVE);
    if a.len() != b.len() {
        return f64::INFINITY;
    }
    let d = a
        .iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, |m: f64, d| if d.is_nan() { f64::INFINITY } else { m.max(d) });
    d / scale
}

#[cfg(test)]
mod tests {
    use poincare_cas::{Expr, Tape};

    use super::*;

    #[test]
    fn relative_difference() {
        assert_eq!(max_rel_diff(&[1.0, 2.0], &[1.0, 4.0]), 0.5);
        assert_eq!(max_rel_diff(&[1.0], &[1.0, 2.0]), f64::INFINITY);
        assert_eq!(max_rel_diff(&[f64::NAN], &[1.0]), f64::INFINITY);
    }

    #[test]
    fn harness_derivatives_match_the_interpreter() {
        if Command::new("cc").arg("--version").output().is_err() {
            eprintln!("skipped: no cc");
            return;
        }
        let (t, x, v, k) = (Expr::symbol("t"), Expr::symbol("x"), Expr::symbol("v"), Expr::symbol("k"));
        let model = OdeModel::builder(t)
            .name("osc")
            .state(x, v)
            .state(v, -k * x.sin() + t.cos())
            .parameter(k, Some(3.0))
            .build()
            .unwrap();
        let args = [0.25, 0.7, -0.2, 3.0];
        let c = c_rhs_per_call(&model, &args, 0).unwrap();
        let tape = Tape::compile(model.rhs(), &model.input_layout()).unwrap();
        let mut out = [0.0; 2];
        tape.eval(&args, &mut vec![0.0; tape.scratch_len()], &mut out).unwrap();
        assert!(max_rel_diff(&c.dx, &out) < 1e-15, "{:?} vs {out:?}", c.dx);
        assert!(c.ns_per_call > 0.0 && c.ns_per_call.is_finite());
    }
}

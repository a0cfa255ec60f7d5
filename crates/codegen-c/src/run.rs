//! Compiling generated sources with the system compilers, running the programs, and reading
//! their CSV output back.

use std::path::Path;
use std::process::Command;

use poincare_model::Trajectory;

use crate::error::CodegenError;

/// Reads the CSV written by the generated drivers (a header `t,<names>` and one row of
/// numbers per output time) into the model crate's [`Trajectory`], the type the numeric
/// runtime returns, with its CSV/JSON writers and plots; the solver statistics stay zero, the
/// steps being taken in the compiled program.
///
/// # Errors
/// [`CodegenError::BadOutput`] naming the first malformed line.
///
/// # Example
/// ```
/// # use poincare_codegen_c::read_trajectory;
/// let tr = read_trajectory("t,x\n0,1\n0.5,0.25\n").unwrap();
/// assert_eq!(tr.times(), &[0.0, 0.5]);
/// assert_eq!(tr.column("x"), Some(vec![1.0, 0.25]));
/// assert!(read_trajectory("t,x\n0,oops\n").is_err());
/// ```
pub fn read_trajectory(text: &str) -> Result<Trajectory, CodegenError> {
    let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty());
    let bad = |line: usize, detail: String| CodegenError::BadOutput { line: line + 1, detail };
    let (_, header) = lines.next().ok_or_else(|| bad(0, "no header".into()))?;
    let mut cols = header.split(',').map(str::trim);
    if cols.next() != Some("t") {
        return Err(bad(0, format!("header `{header}` does not start with `t`")));
    }
    let names: Vec<String> = cols.map(str::to_string).collect();
    let n = names.len();
    let mut tr = Trajectory::new(names);
    for (k, line) in lines {
        let row: Vec<f64> = line
            .split(',')
            .map(|f| f.trim().parse::<f64>().map_err(|_| bad(k, format!("`{f}` is not a number"))))
            .collect::<Result<_, _>>()?;
        if row.len() != n + 1 {
            return Err(bad(k, format!("{} fields, the header has {}", row.len(), n + 1)));
        }
        tr.push(row[0], &row[1..]);
    }
    Ok(tr)
}

/// Runs `compiler args...` in `dir`; a nonzero exit becomes [`CodegenError::CompileFailed`]
/// carrying the compiler's diagnostics.
pub(crate) fn compile(compiler: &str, args: &[&str], dir: &Path) -> Result<(), CodegenError> {
    let out = Command::new(compiler)
        .args(args)
        .current_dir(dir)
        .output()
        .map_err(|source| CodegenError::CompilerMissing { compiler: compiler.to_string(), source })?;
    if out.status.success() {
        return Ok(());
    }
    let mut stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    stderr.push_str(&String::from_utf8_lossy(&out.stdout));
    Err(CodegenError::CompileFailed { command: format!("{compiler} {}", args.join(" ")), stderr })
}

/// Whether `compiler --version` runs.
pub(crate) fn compiler_available(compiler: &str) -> bool {
    Command::new(compiler).arg("--version").output().is_ok_and(|o| o.status.success())
}

/// Runs `program args...` in `dir` and returns its standard output; a nonzero exit becomes
/// [`CodegenError::RunFailed`].
pub(crate) fn run_program(program: &Path, args: &[&str], dir: &Path) -> Result<String, CodegenError> {
    let out = Command::new(program)
        .args(args)
        .current_dir(dir)
        .output()
        .map_err(CodegenError::io("run", program))?;
    if !out.status.success() {
        return Err(CodegenError::RunFailed {
            status: out.status,
            stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
        });
    }
    Ok(String::from_utf8_lossy(&out.stdout).into_owned())
}

/// A fresh temporary directory (removed when dropped).
pub(crate) fn temp_dir() -> Result<tempfile::TempDir, CodegenError> {
    tempfile::Builder::new()
        .prefix("poincare-codegen-")
        .tempdir()
        .map_err(CodegenError::io("create a temporary directory", &std::env::temp_dir()))
}

/// Reads a text file.
pub(crate) fn read_text(path: &Path) -> Result<String, CodegenError> {
    std::fs::read_to_string(path).map_err(CodegenError::io("read", path))
}

/// Writes a text file.
pub(crate) fn write_text(path: &Path, text: &str) -> Result<(), CodegenError> {
    std::fs::write(path, text).map_err(CodegenError::io("write", path))
}

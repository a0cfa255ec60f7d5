//! Compiling generated sources with the system compilers, running the programs, and reading
//! their CSV output back.

use std::path::Path;
use std::process::Command;

use crate::error::CodegenError;

/// A simulated trajectory: the state at each output time.
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    /// The state names, in model order.
    pub names: Vec<String>,
    /// The output times.
    pub t: Vec<f64>,
    /// `x[k]` is the state at `t[k]`.
    pub x: Vec<Vec<f64>>,
}

impl Trajectory {
    /// The time series of the state called `name`.
    ///
    /// # Example
    /// ```
    /// # use poincare_codegen_c::Trajectory;
    /// let tr = Trajectory { names: vec!["q".into()], t: vec![0.0, 1.0], x: vec![vec![2.0], vec![3.0]] };
    /// assert_eq!(tr.series("q"), Some(vec![2.0, 3.0]));
    /// assert_eq!(tr.series("p"), None);
    /// ```
    pub fn series(&self, name: &str) -> Option<Vec<f64>> {
        let i = self.names.iter().position(|n| n == name)?;
        Some(self.x.iter().map(|row| row[i]).collect())
    }

    /// Reads the CSV written by the generated drivers: a header `t,<names>` and one row of
    /// numbers per output time.
    ///
    /// # Errors
    /// [`CodegenError::BadOutput`] naming the first malformed line.
    ///
    /// # Example
    /// ```
    /// # use poincare_codegen_c::Trajectory;
    /// let tr = Trajectory::from_csv("t,x\n0,1\n0.5,0.25\n").unwrap();
    /// assert_eq!(tr.t, vec![0.0, 0.5]);
    /// assert!(Trajectory::from_csv("t,x\n0,oops\n").is_err());
    /// ```
    pub fn from_csv(text: &str) -> Result<Trajectory, CodegenError> {
        let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty());
        let bad = |line: usize, detail: String| CodegenError::BadOutput { line: line + 1, detail };
        let (_, header) = lines.next().ok_or_else(|| bad(0, "no header".into()))?;
        let mut cols = header.split(',').map(str::trim);
        if cols.next() != Some("t") {
            return Err(bad(0, format!("header `{header}` does not start with `t`")));
        }
        let names: Vec<String> = cols.map(str::to_string).collect();
        let (mut t, mut x) = (Vec::new(), Vec::new());
        for (k, line) in lines {
            let row: Vec<f64> = line
                .split(',')
                .map(|f| f.trim().parse::<f64>().map_err(|_| bad(k, format!("`{f}` is not a number"))))
                .collect::<Result<_, _>>()?;
            if row.len() != names.len() + 1 {
                return Err(bad(k, format!("{} fields, the header has {}", row.len(), names.len() + 1)));
            }
            t.push(row[0]);
            x.push(row[1..].to_vec());
        }
        Ok(Trajectory { names, t, x })
    }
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
            status: out.status.to_string(),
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

/// The same trajectory as the numeric runtime's type (for its CSV/JSON writers and plots);
/// solver statistics stay zero, the steps being taken in the compiled program.
///
/// # Example
/// ```
/// # use poincare_codegen_c::Trajectory;
/// let tr = Trajectory { names: vec!["q".into()], t: vec![0.0, 1.0], x: vec![vec![2.0], vec![3.0]] };
/// let jt: poincare_model::Trajectory = tr.into();
/// assert_eq!(jt.len(), 2);
/// assert_eq!(jt.last(), Some((1.0, &[3.0][..])));
/// ```
impl From<Trajectory> for poincare_model::Trajectory {
    fn from(tr: Trajectory) -> Self {
        let mut out = poincare_model::Trajectory::new(tr.names);
        for (t, x) in tr.t.iter().zip(&tr.x) {
            out.push(*t, x);
        }
        out
    }
}

//! Settings of code generation and of the compile-and-run loop.

use crate::error::CodegenError;

/// How code is generated and, for the `simulate_*` functions, compiled and run.
///
/// The tolerances, end time and output count are also the defaults baked into the
/// generated drivers (each can be overridden on the driver's command line).
///
/// # Example
/// ```
/// use poincare_codegen_c::CodegenOptions;
///
/// let opts = CodegenOptions::new().rtol(1e-10).atol(1e-12).n_output(200);
/// assert_eq!(opts.n_output, 200);
/// assert!(opts.validate().is_ok());
/// assert!(CodegenOptions::new().rtol(-1.0).validate().is_err());
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct CodegenOptions {
    /// Largest number of tape operations printed into one function; larger tapes are split
    /// into several functions sharing a value buffer.
    pub max_ops_per_function: usize,
    /// Relative error tolerance of the adaptive integrator.
    pub rtol: f64,
    /// Absolute error tolerance of the adaptive integrator.
    pub atol: f64,
    /// Default end time of the driver.
    pub tf: f64,
    /// Number of equal output intervals on `[t0, tf]` (ignored when `output_times` is set).
    pub n_output: usize,
    /// Explicit output times for `simulate_*` (nondecreasing, not before 0).
    pub output_times: Option<Vec<f64>>,
    /// Constant input values for `simulate_*` (zeros when empty).
    pub inputs: Vec<f64>,
    /// The C compiler command.
    pub c_compiler: String,
    /// The Fortran compiler command.
    pub fortran_compiler: String,
}

impl Default for CodegenOptions {
    fn default() -> Self {
        CodegenOptions {
            max_ops_per_function: 2000,
            rtol: 1e-8,
            atol: 1e-10,
            tf: 10.0,
            n_output: 100,
            output_times: None,
            inputs: Vec::new(),
            c_compiler: "cc".to_string(),
            fortran_compiler: "gfortran".to_string(),
        }
    }
}

impl CodegenOptions {
    /// The defaults: 2000 operations per function, `rtol = 1e-8`, `atol = 1e-10`,
    /// `tf = 10`, 100 output intervals, `cc` and `gfortran`.
    pub fn new() -> Self {
        Self::default()
    }

    /// Sets the largest number of operations per generated function.
    #[must_use]
    pub fn max_ops_per_function(mut self, n: usize) -> Self {
        self.max_ops_per_function = n;
        self
    }

    /// Sets the relative tolerance.
    #[must_use]
    pub fn rtol(mut self, v: f64) -> Self {
        self.rtol = v;
        self
    }

    /// Sets the absolute tolerance.
    #[must_use]
    pub fn atol(mut self, v: f64) -> Self {
        self.atol = v;
        self
    }

    /// Sets the default end time.
    #[must_use]
    pub fn tf(mut self, v: f64) -> Self {
        self.tf = v;
        self
    }

    /// Sets the number of equal output intervals.
    #[must_use]
    pub fn n_output(mut self, n: usize) -> Self {
        self.n_output = n;
        self
    }

    /// Sets explicit output times.
    #[must_use]
    pub fn output_times(mut self, times: Vec<f64>) -> Self {
        self.output_times = Some(times);
        self
    }

    /// Sets constant input values.
    #[must_use]
    pub fn inputs(mut self, u: Vec<f64>) -> Self {
        self.inputs = u;
        self
    }

    /// Sets the C compiler command.
    #[must_use]
    pub fn c_compiler(mut self, cmd: &str) -> Self {
        self.c_compiler = cmd.to_string();
        self
    }

    /// Sets the Fortran compiler command.
    #[must_use]
    pub fn fortran_compiler(mut self, cmd: &str) -> Self {
        self.fortran_compiler = cmd.to_string();
        self
    }

    /// Checks the values: positive operation limit, finite nonnegative tolerances not both
    /// zero, finite `tf >= 0`, at least one output interval, valid output times.
    ///
    /// # Errors
    /// [`CodegenError::InvalidOption`] naming the first bad option.
    pub fn validate(&self) -> Result<(), CodegenError> {
        let bad = |name: &'static str, detail: String| Err(CodegenError::InvalidOption { name, detail });
        if self.max_ops_per_function == 0 {
            return bad("max_ops_per_function", "must be at least 1".into());
        }
        for (name, v) in [("rtol", self.rtol), ("atol", self.atol)] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(name, format!("{v} is not a finite nonnegative number"));
            }
        }
        if self.rtol + self.atol <= 0.0 {
            return bad("rtol", "rtol and atol are both zero".into());
        }
        if !(self.tf.is_finite() && self.tf >= 0.0) {
            return bad("tf", format!("{} is not a finite nonnegative time", self.tf));
        }
        if self.n_output == 0 {
            return bad("n_output", "must be at least 1".into());
        }
        if let Some(times) = &self.output_times {
            let mut prev = 0.0;
            for &t in times {
                if !(t.is_finite() && t >= prev) {
                    return bad("output_times", format!("{t} is not finite, or before 0 or its predecessor"));
                }
                prev = t;
            }
            if times.is_empty() {
                return bad("output_times", "no times given".into());
            }
        }
        Ok(())
    }
}

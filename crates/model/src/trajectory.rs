//! [`Trajectory`]: the result of a simulation, and the counters of the solver that made it.

use serde::Serialize;

/// Work done by a solver.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct SolverStats {
    /// Accepted steps.
    pub steps: usize,
    /// Rejected steps.
    pub rejected: usize,
    /// Right-hand-side evaluations.
    pub rhs_evals: usize,
    /// Jacobian evaluations (analytic or by finite differences).
    pub jacobian_evals: usize,
    /// LU factorizations.
    pub factorizations: usize,
}

/// Where a run stopped at the zero crossing of its stop condition
/// ([`SolverOptions::stop_when`](crate::SolverOptions::stop_when)).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StopEvent {
    /// The located time of the crossing.
    pub time: f64,
    /// The state there (also the last row of the trajectory).
    pub state: Vec<f64>,
}

/// States at a sequence of increasing times.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Trajectory {
    names: Vec<String>,
    times: Vec<f64>,
    /// Row-major: the state at `times[k]` is `values[k * n..(k + 1) * n]`.
    values: Vec<f64>,
    /// Solver counters.
    pub stats: SolverStats,
    /// The event the run stopped at, if it stopped at one.
    pub event: Option<StopEvent>,
}

impl Trajectory {
    /// An empty trajectory of states named `names`.
    ///
    /// # Example
    /// ```
    /// # use poincare_model::Trajectory;
    /// let mut tr = Trajectory::new(vec!["x".into()]);
    /// tr.push(0.0, &[1.0]);
    /// assert_eq!(tr.column("x").unwrap(), vec![1.0]);
    /// ```
    pub fn new(names: Vec<String>) -> Trajectory {
        Trajectory {
            names,
            times: Vec::new(),
            values: Vec::new(),
            stats: SolverStats::default(),
            event: None,
        }
    }

    /// Appends the state `x` at time `t` (`x` has one entry per name).
    pub fn push(&mut self, t: f64, x: &[f64]) {
        debug_assert_eq!(x.len(), self.names.len());
        self.times.push(t);
        self.values.extend_from_slice(x);
    }

    /// State names.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Number of recorded times.
    pub fn len(&self) -> usize {
        self.times.len()
    }

    /// Whether nothing is recorded.
    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }

    /// The recorded times.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// The state at the `k`-th recorded time.
    pub fn state(&self, k: usize) -> Option<&[f64]> {
        let n = self.names.len();
        self.values.get(k * n..(k + 1) * n)
    }

    /// The last recorded time and state.
    pub fn last(&self) -> Option<(f64, &[f64])> {
        let k = self.times.len().checked_sub(1)?;
        Some((self.times[k], self.state(k)?))
    }

    /// The recorded `(time, state)` pairs in order.
    ///
    /// # Example
    /// ```
    /// # use poincare_model::Trajectory;
    /// let mut tr = Trajectory::new(vec!["x".into(), "y".into()]);
    /// tr.push(0.0, &[1.0, 2.0]);
    /// tr.push(0.5, &[3.0, 4.0]);
    /// let rows: Vec<(f64, &[f64])> = tr.rows().collect();
    /// assert_eq!(rows, [(0.0, &[1.0, 2.0][..]), (0.5, &[3.0, 4.0][..])]);
    /// ```
    pub fn rows(&self) -> impl Iterator<Item = (f64, &[f64])> + '_ {
        let n = self.names.len();
        self.times.iter().enumerate().map(move |(k, t)| (*t, &self.values[k * n..(k + 1) * n]))
    }

    /// All values of the state named `name`.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let i = self.names.iter().position(|n| n == name)?;
        Some(self.values.iter().skip(i).step_by(self.names.len().max(1)).copied().collect())
    }

    /// All values of the `i`-th state.
    pub fn column_at(&self, i: usize) -> Vec<f64> {
        if i >= self.names.len() {
            return Vec::new();
        }
        self.values.iter().skip(i).step_by(self.names.len()).copied().collect()
    }
}

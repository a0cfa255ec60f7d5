//! Recording output (every step, or a grid by dense output), stopping at an event, and
//! building the failure errors that carry the trajectory so far.

use super::event::Locator;
use super::{OutputTimes, SolverOptions};
use crate::error::ModelError;
use crate::trajectory::{StopEvent, Trajectory};

/// Collects the trajectory while a solver runs.
pub(super) struct Recorder {
    traj: Trajectory,
    grid: Option<Vec<f64>>,
    next: usize,
    buf: Vec<f64>,
    max_abs: f64,
    event: Option<Locator>,
    x_event: Vec<f64>,
}

impl Recorder {
    /// # Errors
    /// The stop condition's: a symbol that is neither the time nor a state, a bad tolerance,
    /// or its evaluation at the initial point.
    pub(super) fn new(
        names: Vec<String>,
        t0: f64,
        x0: &[f64],
        opts: &SolverOptions,
    ) -> Result<Recorder, ModelError> {
        let mut event = match &opts.stop_when {
            Some(stop) => Some(Locator::new(stop, &names)?),
            None => None,
        };
        if let Some(e) = &mut event {
            e.start(t0, x0)?;
        }
        let mut traj = Trajectory::new(names);
        let grid = match &opts.output {
            OutputTimes::Steps => {
                traj.push(t0, x0);
                None
            }
            OutputTimes::Grid(g) => Some(g.clone()),
        };
        let n = x0.len();
        let mut rec = Recorder {
            traj,
            grid,
            next: 0,
            buf: vec![0.0; n],
            max_abs: opts.max_abs,
            event,
            x_event: vec![0.0; n],
        };
        if let Some(g) = &rec.grid {
            while rec.next < g.len() && g[rec.next] <= t0 {
                if g[rec.next] == t0 {
                    rec.traj.push(t0, x0);
                }
                rec.next += 1;
            }
        }
        Ok(rec)
    }

    /// Records the accepted step from `t_old` to `t_new` (state `y_new`); `interp(θ, out)`
    /// gives the state at `t_old + θ (t_new − t_old)`. Returns `true` when the stop condition
    /// crossed zero in the step: the trajectory then ends at the located event (recorded in
    /// [`Trajectory::event`]) and the solver stops.
    ///
    /// # Errors
    /// An evaluation failure of the stop condition, with the trajectory so far.
    pub(super) fn step(
        &mut self,
        t_old: f64,
        t_new: f64,
        y_new: &[f64],
        interp: &mut dyn FnMut(f64, &mut [f64]),
    ) -> Result<bool, ModelError> {
        if let Some(ev) = &mut self.event {
            let found = ev.check(t_old, t_new, y_new, interp, &mut self.x_event);
            match found {
                Ok(Some(te)) => {
                    let xe = std::mem::take(&mut self.x_event);
                    if let Some(g) = &self.grid {
                        while self.next < g.len() && g[self.next] < te {
                            interp((g[self.next] - t_old) / (t_new - t_old), &mut self.buf);
                            self.traj.push(g[self.next], &self.buf);
                            self.next += 1;
                        }
                    }
                    self.traj.push(te, &xe);
                    self.traj.event = Some(StopEvent { time: te, state: xe });
                    return Ok(true);
                }
                Ok(None) => {}
                Err(e) => {
                    let y = y_new.to_vec();
                    return Err(self.rhs_failed(t_new, &y, e));
                }
            }
        }
        self.record(t_old, t_new, y_new, interp);
        Ok(false)
    }

    fn record(&mut self, t_old: f64, t_new: f64, y_new: &[f64], interp: &mut dyn FnMut(f64, &mut [f64])) {
        match &self.grid {
            None => self.traj.push(t_new, y_new),
            Some(g) => {
                while self.next < g.len() && g[self.next] <= t_new {
                    let tg = g[self.next];
                    if tg == t_new {
                        self.traj.push(tg, y_new);
                    } else {
                        interp((tg - t_old) / (t_new - t_old), &mut self.buf);
                        self.traj.push(tg, &self.buf);
                    }
                    self.next += 1;
                }
            }
        }
    }

    pub(super) fn stats(&mut self) -> &mut crate::trajectory::SolverStats {
        &mut self.traj.stats
    }

    pub(super) fn finish(self) -> Trajectory {
        self.traj
    }

    fn name(&self, i: usize) -> String {
        self.traj.names().get(i).cloned().unwrap_or_else(|| format!("x{i}"))
    }

    /// The blow-up error, if a state of `y` (at `t`) exceeds the bound; the step is recorded
    /// first (with every-step output it already is).
    pub(super) fn check_blow_up(&mut self, t: f64, y: &[f64]) -> Result<(), ModelError> {
        let Some(i) = y.iter().position(|v| v.is_nan() || v.abs() > self.max_abs) else { return Ok(()) };
        if self.grid.is_some() {
            self.traj.push(t, y);
        }
        let value = y[i];
        let state = self.name(i);
        Err(ModelError::BlowUp { time: t, state, value, partial: Box::new(self.take()) })
    }

    pub(super) fn non_finite(&mut self, t: f64, i: usize) -> ModelError {
        ModelError::NonFinite { time: t, state: self.name(i), partial: Box::new(self.take()) }
    }

    pub(super) fn too_small(&mut self, t: f64, h: f64, i: usize) -> ModelError {
        ModelError::StepSizeTooSmall { time: t, step: h, state: self.name(i), partial: Box::new(self.take()) }
    }

    /// A failure of the system itself (a singular mass matrix, a rank-deficient law) at the
    /// last accepted step `(t, y)`.
    pub(super) fn rhs_failed(&mut self, t: f64, y: &[f64], source: ModelError) -> ModelError {
        ModelError::RhsFailed {
            time: t,
            state: y.to_vec(),
            source: Box::new(source),
            partial: Box::new(self.take()),
        }
    }

    #[cfg(feature = "stiff")]
    pub(super) fn solver_failed(
        &mut self,
        method: &'static str,
        t: f64,
        source: crate::shared_error::ExternalError,
    ) -> ModelError {
        ModelError::SolverFailed { method, time: t, source, partial: Box::new(self.take()) }
    }

    pub(super) fn too_many(&mut self, t: f64) -> ModelError {
        let steps = self.traj.stats.steps;
        ModelError::TooManySteps { time: t, steps, partial: Box::new(self.take()) }
    }

    fn take(&mut self) -> Trajectory {
        std::mem::replace(&mut self.traj, Trajectory::new(Vec::new()))
    }
}

/// The first non-finite entry.
pub(super) fn first_non_finite(v: &[f64]) -> Option<usize> {
    v.iter().position(|x| !x.is_finite())
}

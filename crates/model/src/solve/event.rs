//! Stopping at the zero crossing of an expression of the time and the states: the sign of
//! `g(t, x)` is checked after every accepted step, and a crossing is located on the method's
//! dense output by the Illinois variant of regula falsi (bisection-safe). Where `g` is NaN or
//! infinite at a step's end (`log(x)` once `x < 0`), the last point of the step where it is
//! finite is found by bisection on the dense output and a crossing before it is located
//! there; a condition that is not finite at the start, or that stops being finite without
//! crossing, ends the run with an error naming it and the time, never silently.

use poincare_cas::Expr;

use super::{Crossing, StopWhen};
use crate::backend::{Backend, Interpreter};
use crate::error::ModelError;

/// The compiled event function and the sign it had at the last accepted step.
pub(super) struct Locator {
    /// The condition, for messages.
    text: String,
    g: <Interpreter as Backend>::Evaluator,
    args: Vec<f64>,
    out: [f64; 1],
    direction: Crossing,
    tol: f64,
    g_old: f64,
}

impl Locator {
    /// Compiles `stop.expr` over `[time, states]` (the states named `names`).
    ///
    /// # Errors
    /// [`ModelError::UnknownSymbol`] naming a symbol that is neither the time nor a state,
    /// [`ModelError::InvalidOption`] for a tolerance that is not positive.
    pub(super) fn new(stop: &StopWhen, names: &[String]) -> Result<Locator, ModelError> {
        if stop.tol.is_nan() || stop.tol <= 0.0 {
            return Err(ModelError::InvalidOption {
                name: "stop_when tolerance",
                detail: format!("{} (need a positive time tolerance)", stop.tol),
            });
        }
        let mut layout = vec![stop.time];
        layout.extend(names.iter().map(|n| Expr::symbol(n)));
        let context = || format!("the stop condition `{}`", stop.expr);
        if let Some(s) = stop.expr.free_symbols().into_iter().find(|s| !layout.contains(s)) {
            return Err(ModelError::UnknownSymbol { name: s.to_string(), context: context() });
        }
        let g = Interpreter::compile(&[stop.expr], &layout)?;
        let args = vec![0.0; layout.len()];
        Ok(Locator {
            text: stop.expr.to_string(),
            g,
            args,
            out: [0.0],
            direction: stop.direction,
            tol: stop.tol,
            g_old: f64::NAN,
        })
    }

    fn eval(&mut self, t: f64, x: &[f64]) -> Result<f64, ModelError> {
        self.args[0] = t;
        self.args[1..].copy_from_slice(x);
        self.g.eval(&self.args, &mut self.out)?;
        Ok(self.out[0])
    }

    /// Sets the sign at the initial point.
    ///
    /// # Errors
    /// [`ModelError::StopNotFinite`] when the condition is not finite there: its crossings
    /// could not be told from the start.
    pub(super) fn start(&mut self, t0: f64, x0: &[f64]) -> Result<(), ModelError> {
        self.g_old = self.eval(t0, x0)?;
        if !self.g_old.is_finite() {
            return Err(self.not_finite(t0, self.g_old));
        }
        Ok(())
    }

    fn not_finite(&self, time: f64, value: f64) -> ModelError {
        ModelError::StopNotFinite { condition: self.text.clone(), time, value }
    }

    fn crosses(&self, before: f64, after: f64) -> bool {
        let rising = before < 0.0 && after >= 0.0;
        let falling = before > 0.0 && after <= 0.0;
        match self.direction {
            Crossing::Rising => rising,
            Crossing::Falling => falling,
            Crossing::Either => rising || falling,
        }
    }

    /// Checks the accepted step from `t_old` to `t_new` (state `y_new`); `interp(θ, out)`
    /// gives the state at `t_old + θ (t_new − t_old)`. Returns the located event time and
    /// writes its state into `x_event`, or `None` when `g` does not cross in the step.
    pub(super) fn check(
        &mut self,
        t_old: f64,
        t_new: f64,
        y_new: &[f64],
        interp: &mut dyn FnMut(f64, &mut [f64]),
        x_event: &mut [f64],
    ) -> Result<Option<f64>, ModelError> {
        let h = t_new - t_old;
        let mut g_new = self.eval(t_new, y_new)?;
        // The end of the bracket in θ: the step's end, or the last point of it where the
        // condition is finite (log(x) once x < 0): a crossing before it is located there.
        let mut end = 1.0f64;
        if !g_new.is_finite() {
            let (mut a, mut b, mut ga) = (0.0f64, 1.0f64, self.g_old);
            while (b - a) * h.abs() > self.tol && b - a > f64::EPSILON {
                let m = 0.5 * (a + b);
                interp(m, x_event);
                let g = self.eval(t_old + m * h, x_event)?;
                if g.is_finite() {
                    (a, ga) = (m, g);
                } else {
                    b = m;
                }
            }
            if a == 0.0 || !self.crosses(self.g_old, ga) {
                return Err(self.not_finite(t_old + b * h, g_new));
            }
            (end, g_new) = (a, ga);
        }
        let g_old = std::mem::replace(&mut self.g_old, g_new);
        if !self.crosses(g_old, g_new) {
            return Ok(None);
        }
        // Bracket [a, b] in θ with g(a) on the old side and g(b) on the new side.
        let (mut a, mut b, mut ga, mut gb) = (0.0f64, end, g_old, g_new);
        let mut side = 0i8;
        for _ in 0..200 {
            if (b - a) * h.abs() <= self.tol || gb == 0.0 {
                break;
            }
            let mut th = if ga.is_finite() && gb.is_finite() && gb != ga {
                b - gb * (b - a) / (gb - ga)
            } else {
                0.5 * (a + b)
            };
            if !(th > a && th < b) {
                th = 0.5 * (a + b);
            }
            interp(th, x_event);
            let g = self.eval(t_old + th * h, x_event)?;
            if self.crosses(ga, g) {
                (b, gb) = (th, g);
                // Illinois: halve the stale end's value when the same end is kept twice.
                if side == -1 {
                    ga *= 0.5;
                }
                side = -1;
            } else {
                (a, ga) = (th, g);
                if side == 1 {
                    gb *= 0.5;
                }
                side = 1;
            }
        }
        let t_event = if b >= 1.0 { t_new } else { t_old + b * h };
        if b >= 1.0 {
            x_event.copy_from_slice(y_new);
        } else {
            interp(b, x_event);
        }
        Ok(Some(t_event))
    }
}

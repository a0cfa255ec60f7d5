//! The Rosenbrock 2(3) pair of MATLAB's `ode23s` (Shampine & Reichelt, 1997): L-stable,
//! one LU of `W = I − h d J` per step, an order-3 error estimate and the method's own
//! continuous extension for output between steps.

use super::record::{Recorder, first_non_finite};
use super::{Progress, SolverOptions, error_norm, h_floor};
use crate::error::ModelError;
use crate::numeric::Lu;
use crate::system::OdeSystem;
use crate::trajectory::Trajectory;

/// Finite-difference Jacobian `∂f/∂x` (row-major) and `∂f/∂t` at `(t, y)` with `f0 = f(t, y)`.
pub(super) fn fd_jacobian(
    sys: &mut dyn OdeSystem,
    t: f64,
    y: &mut [f64],
    f0: &[f64],
    tmp: &mut [f64],
    dfdx: &mut [f64],
    dfdt: &mut [f64],
) -> Result<(), ModelError> {
    let n = y.len();
    let sq = f64::EPSILON.sqrt();
    for j in 0..n {
        let yj = y[j];
        let d = sq * yj.abs().max(1e-5);
        y[j] = yj + d;
        let d = y[j] - yj;
        let evaluated = sys.rhs(t, y, tmp);
        y[j] = yj;
        evaluated?;
        for i in 0..n {
            dfdx[i * n + j] = (tmp[i] - f0[i]) / d;
        }
    }
    let dt = sq * t.abs().max(1.0);
    sys.rhs(t + dt, y, tmp)?;
    for i in 0..n {
        dfdt[i] = (tmp[i] - f0[i]) / dt;
    }
    Ok(())
}

pub(super) fn run(
    sys: &mut dyn OdeSystem,
    t0: f64,
    x0: &[f64],
    tf: f64,
    opts: &SolverOptions,
    mut progress: Option<Progress>,
) -> Result<Trajectory, ModelError> {
    let n = x0.len();
    let d = 1.0 / (2.0 + std::f64::consts::SQRT_2);
    let e32 = 6.0 + std::f64::consts::SQRT_2;
    let mut rec = Recorder::new(sys.state_names(), t0, x0, opts)?;
    let mut y = x0.to_vec();
    let [mut f0, mut f1, mut f2, mut k1, mut k2, mut k3, mut ynew, mut err, mut tmp, mut dfdt] =
        std::array::from_fn(|_| vec![0.0; n]);
    let mut dfdx = vec![0.0; n * n];
    let mut w = vec![0.0; n * n];
    let mut lu = Lu::new(n);
    let mut h = super::start(sys, &mut rec, t0, &y, &mut f0, tf, 2, opts)?;
    let mut t = t0;
    let mut need_jac = true;
    let mut nan_state: Option<usize> = None;
    while t < tf {
        h = super::next_step(&mut rec, t, h, tf, opts)?;
        if need_jac {
            if !sys.jacobian(t, &y, &mut dfdx, &mut dfdt).map_err(|e| rec.rhs_failed(t, &y, e))? {
                fd_jacobian(sys, t, &mut y, &f0, &mut tmp, &mut dfdx, &mut dfdt)
                    .map_err(|e| rec.rhs_failed(t, &y, e))?;
                rec.stats().rhs_evals += n + 1;
            }
            rec.stats().jacobian_evals += 1;
            need_jac = false;
        }
        for i in 0..n {
            for j in 0..n {
                w[i * n + j] = if i == j { 1.0 } else { 0.0 } - h * d * dfdx[i * n + j];
            }
        }
        rec.stats().factorizations += 1;
        if lu.factor(&w, "Rosenbrock iteration matrix", t).is_err() {
            rec.stats().rejected += 1;
            h *= 0.5;
            if h < h_floor(t) {
                return Err(rec.too_small(t, h, 0));
            }
            continue;
        }
        let hd = h * d;
        for i in 0..n {
            k1[i] = f0[i] + hd * dfdt[i];
        }
        lu.solve(&mut k1);
        for i in 0..n {
            tmp[i] = y[i] + 0.5 * h * k1[i];
        }
        sys.rhs(t + 0.5 * h, &tmp, &mut f1).map_err(|e| rec.rhs_failed(t, &y, e))?;
        for i in 0..n {
            k2[i] = f1[i] - k1[i];
        }
        lu.solve(&mut k2);
        for i in 0..n {
            k2[i] += k1[i];
            ynew[i] = y[i] + h * k2[i];
        }
        let t_new = t + h;
        sys.rhs(t_new, &ynew, &mut f2).map_err(|e| rec.rhs_failed(t, &y, e))?;
        for i in 0..n {
            k3[i] = f2[i] - e32 * (k2[i] - f1[i]) - 2.0 * (k1[i] - f0[i]) + hd * dfdt[i];
        }
        lu.solve(&mut k3);
        rec.stats().rhs_evals += 2;
        for i in 0..n {
            err[i] = h / 6.0 * (k1[i] - 2.0 * k2[i] + k3[i]);
        }
        let (e, worst) = error_norm(&err, &y, &ynew, opts);
        if e.is_finite() && e <= 1.0 && first_non_finite(&f2).is_none() {
            // A constrained system moves the new point back onto its constraints.
            if sys.project(t_new, &mut ynew).map_err(|e| rec.rhs_failed(t, &y, e))? {
                sys.rhs(t_new, &ynew, &mut f2).map_err(|e| rec.rhs_failed(t, &y, e))?;
                rec.stats().rhs_evals += 1;
            }
            let c = 1.0 - 2.0 * d;
            let mut interp = |s: f64, out: &mut [f64]| {
                let (p1, p2) = (s * (1.0 - s) / c, s * (s - 2.0 * d) / c);
                for i in 0..out.len() {
                    out[i] = y[i] + h * (p1 * k1[i] + p2 * k2[i]);
                }
                // Points between steps go onto the constraints too (a failure there leaves the
                // interpolated point; the next step's projection reports it).
                let _ = sys.project(t + s * h, out);
            };
            let stopped = rec.step(t, t_new, &ynew, &mut interp)?;
            rec.stats().steps += 1;
            if stopped {
                return Ok(rec.finish());
            }
            t = if t_new >= tf { tf } else { t_new };
            std::mem::swap(&mut y, &mut ynew);
            std::mem::swap(&mut f0, &mut f2);
            need_jac = true;
            rec.check_blow_up(t, &y)?;
            if let Some(p) = progress.as_mut() {
                p(t);
            }
            h *= (0.8 * e.max(1e-10).powf(-1.0 / 3.0)).clamp(0.2, 5.0);
            nan_state = None;
        } else {
            rec.stats().rejected += 1;
            if e.is_finite() && first_non_finite(&f2).is_none() {
                h *= (0.8 * e.powf(-1.0 / 3.0)).clamp(0.2, 1.0);
            } else {
                nan_state = Some(first_non_finite(&f2).or(first_non_finite(&ynew)).unwrap_or(worst));
                h *= 0.2;
            }
            if h < h_floor(t) {
                return Err(match nan_state {
                    Some(i) => rec.non_finite(t, i),
                    None => rec.too_small(t, h, worst),
                });
            }
        }
    }
    Ok(rec.finish())
}

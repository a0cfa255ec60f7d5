//! Dormand–Prince 5(4) with the 4th-order dense output of Hairer's `DOPRI5` (`contd5`).

use super::record::{Recorder, first_non_finite};
use super::{Progress, SolverOptions, error_norm, h_floor};
use crate::error::ModelError;
use crate::system::OdeSystem;
use crate::trajectory::Trajectory;

const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

pub(super) fn run(
    sys: &mut dyn OdeSystem,
    t0: f64,
    x0: &[f64],
    tf: f64,
    opts: &SolverOptions,
    mut progress: Option<Progress>,
) -> Result<Trajectory, ModelError> {
    let n = x0.len();
    let mut rec = Recorder::new(sys.state_names(), t0, x0, opts)?;
    let mut y = x0.to_vec();
    let [mut k1, mut k2, mut k3, mut k4, mut k5, mut k6, mut k7, mut yt, mut ynew, mut err] =
        std::array::from_fn(|_| vec![0.0; n]);
    let mut rcont: [Vec<f64>; 5] = std::array::from_fn(|_| vec![0.0; n]);
    let mut h = super::start(sys, &mut rec, t0, &y, &mut k1, tf, 5, opts)?;
    let mut t = t0;
    let mut last_rejected = false;
    let mut nan_state: Option<usize> = None;
    while t < tf {
        h = super::next_step(&mut rec, t, h, tf, opts)?;
        let stage = |yt: &mut [f64], y: &[f64], terms: &[(f64, &[f64])]| {
            for i in 0..y.len() {
                let mut s = 0.0;
                for (a, k) in terms {
                    s += a * k[i];
                }
                yt[i] = y[i] + h * s;
            }
        };
        stage(&mut yt, &y, &[(A21, &k1)]);
        sys.rhs(t + C2 * h, &yt, &mut k2).map_err(|e| rec.rhs_failed(t, &y, e))?;
        stage(&mut yt, &y, &[(A31, &k1), (A32, &k2)]);
        sys.rhs(t + C3 * h, &yt, &mut k3).map_err(|e| rec.rhs_failed(t, &y, e))?;
        stage(&mut yt, &y, &[(A41, &k1), (A42, &k2), (A43, &k3)]);
        sys.rhs(t + C4 * h, &yt, &mut k4).map_err(|e| rec.rhs_failed(t, &y, e))?;
        stage(&mut yt, &y, &[(A51, &k1), (A52, &k2), (A53, &k3), (A54, &k4)]);
        sys.rhs(t + C5 * h, &yt, &mut k5).map_err(|e| rec.rhs_failed(t, &y, e))?;
        stage(&mut yt, &y, &[(A61, &k1), (A62, &k2), (A63, &k3), (A64, &k4), (A65, &k5)]);
        let t_new = t + h;
        sys.rhs(t_new, &yt, &mut k6).map_err(|e| rec.rhs_failed(t, &y, e))?;
        stage(&mut ynew, &y, &[(A71, &k1), (A73, &k3), (A74, &k4), (A75, &k5), (A76, &k6)]);
        sys.rhs(t_new, &ynew, &mut k7).map_err(|e| rec.rhs_failed(t, &y, e))?;
        rec.stats().rhs_evals += 6;
        for i in 0..n {
            err[i] = h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
        }
        let (e, worst) = error_norm(&err, &y, &ynew, opts);
        if e.is_finite() && e <= 1.0 && first_non_finite(&k7).is_none() {
            // A constrained system moves the new point back onto its constraints; the dense
            // output then interpolates between projected points.
            if sys.project(t_new, &mut ynew).map_err(|e| rec.rhs_failed(t, &y, e))? {
                sys.rhs(t_new, &ynew, &mut k7).map_err(|e| rec.rhs_failed(t, &y, e))?;
                rec.stats().rhs_evals += 1;
            }
            for i in 0..n {
                let ydiff = ynew[i] - y[i];
                let bspl = h * k1[i] - ydiff;
                rcont[0][i] = y[i];
                rcont[1][i] = ydiff;
                rcont[2][i] = bspl;
                rcont[3][i] = ydiff - h * k7[i] - bspl;
                rcont[4][i] =
                    h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
            }
            let mut interp = |th: f64, out: &mut [f64]| {
                let th1 = 1.0 - th;
                for i in 0..out.len() {
                    out[i] = rcont[0][i]
                        + th * (rcont[1][i] + th1 * (rcont[2][i] + th * (rcont[3][i] + th1 * rcont[4][i])));
                }
                // Points between steps go onto the constraints too (a failure there leaves the
                // interpolated point; the next step's projection reports it).
                let _ = sys.project(t + th * h, out);
            };
            let stopped = rec.step(t, t_new, &ynew, &mut interp)?;
            rec.stats().steps += 1;
            if stopped {
                return Ok(rec.finish());
            }
            t = if t_new >= tf { tf } else { t_new };
            std::mem::swap(&mut y, &mut ynew);
            std::mem::swap(&mut k1, &mut k7);
            rec.check_blow_up(t, &y)?;
            if let Some(p) = progress.as_mut() {
                p(t);
            }
            let mut fac = (0.9 * e.max(1e-10).powf(-0.2)).clamp(0.2, 10.0);
            if last_rejected {
                fac = fac.min(1.0);
            }
            h *= fac;
            last_rejected = false;
            nan_state = None;
        } else {
            rec.stats().rejected += 1;
            if !e.is_finite() || first_non_finite(&k7).is_some() {
                nan_state = Some(first_non_finite(&k7).or(first_non_finite(&ynew)).unwrap_or(worst));
                h *= 0.2;
            } else {
                h *= (0.9 * e.powf(-0.2)).clamp(0.2, 1.0);
            }
            last_rejected = true;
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

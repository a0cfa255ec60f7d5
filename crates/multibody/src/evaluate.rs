//! The equations at one numeric state: `M`, `C p`, `F`, `Q` and the forward dynamics
//! `p' = M⁻¹ (Q − C p − F)`, evaluated through one shared tape; for a model with constraints
//! the constrained forward dynamics and the multipliers, from the KKT system
//! `[M Aᵀ; A 0] [p'; −λ] = [Q − C p − F; −Ȧ p]`.

use nalgebra::{DMatrix, DVector};
use poincare_cas::{Expr, Tape, free_symbols_all};
use serde::Serialize;

use crate::constraints::MultiplierEquations;
use crate::equations::Equations;
use crate::error::MultibodyError;

/// A state whose constraint residual (`|φ|` or `|A p|`) exceeds this is refused by
/// [`Equations::at_point_constrained`]: the multipliers there would mean nothing.
pub const AT_POINT_RESIDUAL: f64 = 1e-8;

/// Numeric values of the equations at a state (the `--at` output of `poincare dynamics`).
#[derive(Clone, Debug, PartialEq, Serialize)]
#[allow(non_snake_case)]
pub struct PointValues {
    /// The inertia matrix, by rows.
    pub M: Vec<Vec<f64>>,
    /// `C(q, p) p`.
    pub Cp: Vec<f64>,
    /// `F(q, p)`.
    pub F: Vec<f64>,
    /// The generalized forces `Q`.
    pub Q: Vec<f64>,
    /// The forward dynamics: the solution of `M p' = Q − C p − F` (with constraints, of
    /// `M p' = Q − C p − F + Aᵀ λ`, `A p' = −Ȧ p`).
    pub pdot: Vec<f64>,
    /// The constraint rows' names (empty without constraints).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub constraints: Vec<String>,
    /// Their multipliers `λ`, in that order.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub lambda: Vec<f64>,
}

impl PointValues {
    /// Pretty JSON `{"M": [[…]], "Cp": […], "F": […], "Q": […], "pdot": […]}`.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default()
    }
}

impl Equations {
    /// Evaluates `M`, `C p`, `F`, `Q` and `p'` with every symbol given a value.
    ///
    /// # Errors
    /// [`MultibodyError::MissingValues`] listing every symbol without a value (coordinates,
    /// velocities, parameters, inputs), [`MultibodyError::SingularMass`] when `M` cannot be
    /// factored at that state, and the evaluation's errors.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::Expr;
    /// # use poincare_multibody::{create_model_sim, models};
    /// let eq = create_model_sim(&models::pendulum_chain(1).unwrap()).unwrap();
    /// let s = |n: &str| Expr::symbol(n);
    /// let v = [(s("q1"), 0.3), (s("w1"), 0.0), (s("m1"), 1.0), (s("l1"), 1.0), (s("g"), 9.81),
    ///          (s("Ix1"), 0.1), (s("Iy1"), 0.1), (s("Iz1"), 0.1)];
    /// let at = eq.at_point(&v).unwrap();
    /// // A pendulum about y with its com at l/2: (I + m l²/4) q'' = −m g (l/2) sin q.
    /// assert!((at.pdot[0] + 9.81 * 0.5 * 0.3f64.sin() / 0.35).abs() < 1e-12);
    /// ```
    pub fn at_point(&self, values: &[(Expr, f64)]) -> Result<PointValues, MultibodyError> {
        self.evaluate(None, values)
    }

    /// As [`Equations::at_point`] for a model with constraints (`mult` from
    /// [`multiplier_form`](crate::multiplier_form)): `p'` and the multipliers `λ` solve the KKT
    /// system at the state, which must be on the constraints.
    ///
    /// # Errors
    /// As [`Equations::at_point`]; [`MultibodyError::OffConstraint`] naming the row whose
    /// residual (`|φ|` or `|A p|`) exceeds [`AT_POINT_RESIDUAL`];
    /// [`MultibodyError::SingularMass`] when the KKT matrix is singular there.
    pub fn at_point_constrained(
        &self,
        mult: &MultiplierEquations,
        values: &[(Expr, f64)],
    ) -> Result<PointValues, MultibodyError> {
        self.evaluate(Some(mult), values)
    }

    fn evaluate(
        &self,
        mult: Option<&MultiplierEquations>,
        values: &[(Expr, f64)],
    ) -> Result<PointValues, MultibodyError> {
        let n = self.p.len();
        let mut roots: Vec<Expr> = self.m.as_slice().to_vec();
        roots.extend(self.cp.iter().chain(&self.f).chain(&self.q_forces).copied());
        let k = mult.map_or(0, |c| c.names.len());
        if let Some(c) = mult {
            roots.extend_from_slice(c.a.as_slice());
            roots.extend_from_slice(&c.a_dot_p);
            roots.extend(c.phi.iter().map(|f| f.unwrap_or_else(Expr::zero)));
        }
        let missing: Vec<String> = free_symbols_all(&roots)
            .into_iter()
            .filter(|s| values.iter().all(|(v, _)| v != s))
            .map(|s| s.to_string())
            .collect();
        if !missing.is_empty() {
            return Err(MultibodyError::MissingValues { names: missing });
        }
        let inputs: Vec<Expr> = values.iter().map(|v| v.0).collect();
        let tape = Tape::compile(&roots, &inputs)?;
        let x: Vec<f64> = values.iter().map(|v| v.1).collect();
        let (mut scratch, mut out) = (vec![0.0; tape.scratch_len()], vec![0.0; roots.len()]);
        tape.eval(&x, &mut scratch, &mut out)?;
        let (m, rest) = out.split_at(n * n);
        let (cp, rest) = rest.split_at(n);
        let (f, rest) = rest.split_at(n);
        let (q, rest) = rest.split_at(n);
        let m_rows: Vec<Vec<f64>> =
            (0..n).map(|i| (0..n).map(|j| m[i * self.m.cols() + j]).collect()).collect();
        let mm = DMatrix::from_fn(n, n, |i, j| m_rows[i][j]);
        let rhs = DVector::from_fn(n, |i, _| q[i] - cp[i] - f[i]);
        let finite = |v: DVector<f64>| Some(v).filter(|v| v.iter().all(|x| x.is_finite()));
        let (pdot, lambda) = match mult {
            None => {
                let pdot = mm.clone().cholesky().map(|c| c.solve(&rhs)).or_else(|| mm.lu().solve(&rhs));
                (pdot.and_then(finite).ok_or(MultibodyError::SingularMass)?, Vec::new())
            }
            Some(c) => {
                let (a, rest) = rest.split_at(k * n);
                let (adp, phi) = rest.split_at(k);
                let p: Vec<f64> =
                    self.p.iter().map(|s| values.iter().find(|v| v.0 == *s).map_or(0.0, |v| v.1)).collect();
                for i in 0..k {
                    let ap: f64 = (0..n).map(|j| a[i * n + j] * p[j]).sum();
                    for (what, r) in [("|φ|", phi[i].abs()), ("|A p|", ap.abs())] {
                        if r.is_nan() || r > AT_POINT_RESIDUAL {
                            return Err(MultibodyError::OffConstraint {
                                row: c.names[i].clone(),
                                what,
                                residual: r,
                            });
                        }
                    }
                }
                let kkt = DMatrix::from_fn(n + k, n + k, |i, j| match (i < n, j < n) {
                    (true, true) => mm[(i, j)],
                    (true, false) => a[(j - n) * n + i],
                    (false, true) => a[(i - n) * n + j],
                    (false, false) => 0.0,
                });
                let b = DVector::from_fn(n + k, |i, _| if i < n { rhs[i] } else { -adp[i - n] });
                let z = kkt.lu().solve(&b).and_then(finite).ok_or(MultibodyError::SingularMass)?;
                // [p'; −λ] with the KKT matrix as written: M p' + Aᵀ (−λ) = rhs.
                (z.rows(0, n).into_owned(), (0..k).map(|i| -z[n + i]).collect())
            }
        };
        Ok(PointValues {
            M: m_rows,
            Cp: cp.to_vec(),
            F: f.to_vec(),
            Q: q.to_vec(),
            pdot: pdot.iter().copied().collect(),
            constraints: mult.map_or_else(Vec::new, |c| c.names.clone()),
            lambda,
        })
    }
}

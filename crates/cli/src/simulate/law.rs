//! The input–output linearizing law of `--law io_linearize`: for output `i` of relative
//! degree `r_i`,
//!
//! ```text
//! v_i = y_d,i^(r_i) − Σ_{j<r_i} k_ij (L_f^j h_i − y_d,i^(j)),    u = D⁺ (v − c),
//! ```
//!
//! with `k_ij` the coefficients of `Π_{k<r_i} (s − p_k)` over the first `r_i` poles, so that
//! the tracking error obeys `e^(r_i) + Σ_j k_ij e^(j) = 0`.

use poincare_cas::Expr;
use poincare_nlcontrol::{Decoupling, System};

use crate::error::CliError;

/// The laws `--law` accepts.
pub(crate) const LAWS: &[&str] = &["io_linearize"];

/// Reads poles given as text, each a finite negative number.
pub(crate) fn parse_poles(given: &[String]) -> Result<Vec<f64>, CliError> {
    given
        .iter()
        .map(|text| match text.trim().parse::<f64>() {
            Ok(p) if p.is_finite() && p < 0.0 => Ok(p),
            _ => Err(CliError::Pole { pole: text.trim().to_string() }),
        })
        .collect()
}

/// The coefficients `k_0, …, k_{r−1}` of `Π (s − p_k) = s^r + k_{r−1} s^{r−1} + … + k_0`.
pub(crate) fn gains(poles: &[f64]) -> Vec<f64> {
    // Coefficients from the constant term up; the leading one stays 1.
    let mut c = vec![1.0];
    for &p in poles {
        let mut next = vec![0.0; c.len() + 1];
        for (i, &ci) in c.iter().enumerate() {
            next[i + 1] += ci;
            next[i] -= p * ci;
        }
        c = next;
    }
    c.pop();
    c
}

/// The new inputs `v_i(t, x)` of the law, one per output, for references `y_d,i(t)`
/// (`None`: zero).
pub(crate) fn new_inputs(
    sys: &System,
    d: &Decoupling,
    poles: &[f64],
    references: &[Option<Expr>],
    t: Expr,
) -> Vec<Expr> {
    d.r.iter()
        .enumerate()
        .map(|(i, &r)| {
            let k = gains(&poles[..r]);
            let yd = references[i].unwrap_or_else(Expr::zero);
            let mut v = yd.diff_n(t, r);
            let mut phi = sys.h()[i];
            for (j, kj) in k.iter().enumerate() {
                v = v - Expr::float(*kj) * (phi - yd.diff_n(t, j));
                phi = sys.lie_derivative(phi, 1);
            }
            v
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gains_are_the_characteristic_polynomial() {
        // (s + 2)(s + 3) = s² + 5 s + 6.
        assert_eq!(gains(&[-2.0, -3.0]), vec![6.0, 5.0]);
        // (s + 1)³ = s³ + 3 s² + 3 s + 1.
        assert_eq!(gains(&[-1.0, -1.0, -1.0]), vec![1.0, 3.0, 3.0]);
        assert_eq!(gains(&[-4.0]), vec![4.0]);
    }

    #[test]
    fn poles_must_be_negative_numbers() {
        assert_eq!(parse_poles(&["-2".into(), " -3.5".into()]).unwrap(), vec![-2.0, -3.5]);
        for bad in ["1", "0", "-1+2i", "nan", "-inf"] {
            let e = parse_poles(&[bad.into()]).unwrap_err().to_string();
            assert!(e.contains(&format!("`{bad}`")), "{e}");
        }
    }
}

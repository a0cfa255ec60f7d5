//! Fixed-size helpers for 3-vectors and 3×3 matrices of expressions (positions, angular
//! velocities, rotations, inertia tensors), as plain arrays: the shapes are part of the types,
//! so none of these operations can fail. [`Matrix::from_mat3`] and [`Matrix::to_mat3`] convert
//! to and from the general [`Matrix`].
//!
//! # Example
//! ```
//! # use poincare_cas::Expr;
//! use poincare_cas::fixed::{cross, dot, mat3_vec, skew};
//! let (x, y) = (Expr::symbol("x"), Expr::symbol("y"));
//! let (a, b) = ([x, Expr::zero(), Expr::zero()], [Expr::zero(), y, Expr::zero()]);
//! assert_eq!(cross(&a, &b), [Expr::zero(), Expr::zero(), x * y]);
//! assert_eq!(mat3_vec(&skew(&a), &b), cross(&a, &b));
//! assert!(dot(&a, &b).is_zero());
//! ```

use crate::error::CasError;
use crate::matrix::{Matrix, shape};
use crate::store::Expr;

/// A 3-vector of expressions.
pub type Vec3 = [Expr; 3];

/// A 3×3 matrix of expressions, rows first (`m[i][j]` is row `i`, column `j`).
pub type Mat3 = [[Expr; 3]; 3];

/// The zero 3-vector.
pub fn vec3_zero() -> Vec3 {
    [Expr::zero(); 3]
}

/// The 3×3 identity.
pub fn mat3_identity() -> Mat3 {
    let (o, z) = (Expr::one(), Expr::zero());
    [[o, z, z], [z, o, z], [z, z, o]]
}

/// The cross product `a × b`.
pub fn cross(a: &Vec3, b: &Vec3) -> Vec3 {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

/// The dot product `a · b`.
pub fn dot(a: &Vec3, b: &Vec3) -> Expr {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The sum `a + b`.
pub fn add3(a: &Vec3, b: &Vec3) -> Vec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// The product `a · k` with a scalar.
pub fn scale3(a: &Vec3, k: Expr) -> Vec3 {
    [a[0] * k, a[1] * k, a[2] * k]
}

/// The skew-symmetric matrix `[w]×` with `[w]× v = w × v`.
pub fn skew(w: &Vec3) -> Mat3 {
    let z = Expr::zero();
    [[z, -w[2], w[1]], [w[2], z, -w[0]], [-w[1], w[0], z]]
}

/// The product `a · b`.
pub fn mat3_mul(a: &Mat3, b: &Mat3) -> Mat3 {
    std::array::from_fn(|i| {
        std::array::from_fn(|j| a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j])
    })
}

/// The product `a · v`.
pub fn mat3_vec(a: &Mat3, v: &Vec3) -> Vec3 {
    std::array::from_fn(|i| a[i][0] * v[0] + a[i][1] * v[1] + a[i][2] * v[2])
}

/// The transpose (for a rotation, its inverse).
pub fn mat3_transpose(a: &Mat3) -> Mat3 {
    std::array::from_fn(|i| std::array::from_fn(|j| a[j][i]))
}

/// The sum `a + b`.
pub fn mat3_add(a: &Mat3, b: &Mat3) -> Mat3 {
    std::array::from_fn(|i| std::array::from_fn(|j| a[i][j] + b[i][j]))
}

/// The product `a · k` with a scalar.
pub fn mat3_scale(a: &Mat3, k: Expr) -> Mat3 {
    std::array::from_fn(|i| std::array::from_fn(|j| a[i][j] * k))
}

/// The rotation by `theta` about the unit axis `w` (Rodrigues' formula
/// `I + sin θ [w]× + (1 − cos θ) [w]×²`).
///
/// # Example
/// ```
/// # use poincare_cas::Expr;
/// use poincare_cas::fixed::rotation_about;
/// let t = Expr::symbol("t");
/// let rz = rotation_about(&[Expr::zero(), Expr::zero(), Expr::one()], t);
/// assert_eq!(rz[0][1], -t.sin());
/// assert_eq!(rz[2][2], Expr::one());
/// ```
pub fn rotation_about(w: &Vec3, theta: Expr) -> Mat3 {
    let k = skew(w);
    let k2 = mat3_mul(&k, &k);
    mat3_add(&mat3_add(&mat3_identity(), &mat3_scale(&k, theta.sin())), &mat3_scale(&k2, 1 - theta.cos()))
}

impl Matrix {
    /// The `3 × 3` matrix with the entries of `m`.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Matrix, fixed::mat3_identity};
    /// assert_eq!(Matrix::from_mat3(&mat3_identity()), Matrix::identity(3));
    /// ```
    pub fn from_mat3(m: &Mat3) -> Matrix {
        Matrix::from_fn(3, 3, |i, j| m[i][j])
    }

    /// The entries of a `3 × 3` matrix as a [`Mat3`].
    ///
    /// # Errors
    /// [`CasError::Dimension`] when the matrix is not `3 × 3`.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::Matrix;
    /// assert!(Matrix::identity(3).to_mat3().is_ok());
    /// assert!(Matrix::identity(2).to_mat3().is_err());
    /// ```
    pub fn to_mat3(&self) -> Result<Mat3, CasError> {
        if self.shape() != (3, 3) {
            return Err(CasError::Dimension {
                op: "Matrix::to_mat3",
                detail: format!("{} is not 3x3", shape(self.rows, self.cols)),
            });
        }
        Ok(std::array::from_fn(|i| std::array::from_fn(|j| self.at(i, j))))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_about_z_is_orthogonal_and_conversions_round_trip() {
        let t = Expr::symbol("t");
        let z = [Expr::zero(), Expr::zero(), Expr::one()];
        let r = rotation_about(&z, t);
        let rtr = mat3_mul(&mat3_transpose(&r), &r);
        for (i, row) in rtr.iter().enumerate() {
            for (j, e) in row.iter().enumerate() {
                let want = if i == j { Expr::one() } else { Expr::zero() };
                assert_eq!(e.trig_normal(400), want, "entry ({i}, {j})");
            }
        }
        assert_eq!(Matrix::from_mat3(&r).to_mat3().unwrap(), r);
        let e = Matrix::zeros(3, 2).to_mat3().unwrap_err().to_string();
        assert_eq!(e, "dimension mismatch in Matrix::to_mat3: 3x2 is not 3x3");
    }

    #[test]
    fn vector_identities() {
        let a = Expr::symbols("a", 3);
        let b = Expr::symbols("b", 3);
        let (a, b) = ([a[0], a[1], a[2]], [b[0], b[1], b[2]]);
        let c = cross(&a, &b);
        assert!(dot(&c, &a).expand().is_zero());
        assert_eq!(add3(&c, &cross(&b, &a)), vec3_zero());
        assert_eq!(mat3_vec(&mat3_scale(&mat3_identity(), Expr::int(2)), &a), scale3(&a, Expr::int(2)));
    }
}

//! Rigid motions as `(R, d)` pairs of expressions, twist exponentials and adjoint maps.
//!
//! Twists are `(ω; v)` 6-vectors in the frame that moves (body twists, `X⁻¹Ẋ`).

use poincare_cas::{Expr, Matrix};

use poincare_cas::fixed::{
    Mat3, Vec3, add3, cross, dot, mat3_add, mat3_identity, mat3_mul, mat3_scale, mat3_transpose, mat3_vec,
    rotation_about, scale3, vec3_zero,
};

use crate::simplify::{is_identically_zero, simplify};

/// A rigid motion `x ↦ R x + d`.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub(crate) struct Transform {
    pub r: Mat3,
    pub d: Vec3,
}

impl Transform {
    pub fn identity() -> Transform {
        Transform { r: mat3_identity(), d: vec3_zero() }
    }

    pub fn translation(d: Vec3) -> Transform {
        Transform { r: mat3_identity(), d }
    }

    /// `self · o`.
    pub fn compose(&self, o: &Transform) -> Transform {
        Transform { r: mat3_mul(&self.r, &o.r), d: add3(&mat3_vec(&self.r, &o.d), &self.d) }
    }

    pub fn map_entries(&self, f: impl Fn(Expr) -> Expr) -> Transform {
        Transform { r: self.r.map(|row| row.map(&f)), d: self.d.map(&f) }
    }

    pub fn simplified(&self) -> Transform {
        self.map_entries(simplify)
    }

    /// The point `R x + d`.
    pub fn apply(&self, x: &Vec3) -> Vec3 {
        add3(&mat3_vec(&self.r, x), &self.d)
    }

    /// `Ad_{self⁻¹}`: a twist of the parent frame seen in this (child) frame,
    /// `(ω, v) ↦ (Rᵀω, Rᵀ(v + ω × d))`.
    pub fn ad_inv(&self, tw: &[Expr]) -> [Expr; 6] {
        let rt = mat3_transpose(&self.r);
        let w = [tw[0], tw[1], tw[2]];
        let v = [tw[3], tw[4], tw[5]];
        let wc = mat3_vec(&rt, &w);
        let vc = mat3_vec(&rt, &add3(&v, &cross(&w, &self.d)));
        [wc[0], wc[1], wc[2], vc[0], vc[1], vc[2]]
    }

    /// `Ad_{self⁻¹}ᵀ`: a wrench `(τ, f)` at this (child) frame's origin, in its axes, as the
    /// equivalent wrench at the parent origin in parent axes, `(Rτ + d × Rf, Rf)`.
    pub fn wrench_to_parent(&self, wr: &[Expr; 6]) -> [Expr; 6] {
        let tau = mat3_vec(&self.r, &[wr[0], wr[1], wr[2]]);
        let f = mat3_vec(&self.r, &[wr[3], wr[4], wr[5]]);
        let t = add3(&tau, &cross(&self.d, &f));
        [t[0], t[1], t[2], f[0], f[1], f[2]]
    }

    /// `Ad_{self⁻¹}` applied to every column of a 6×n matrix (read as [`twist_columns`]); zero
    /// columns (those of the joints below or beside a body) are skipped, they stay zero.
    pub fn ad_inv_mat(&self, m: &Matrix) -> Matrix {
        let mut out = Matrix::zeros(6, m.cols());
        for (j, col) in twist_columns(m).iter().enumerate() {
            if col.iter().all(|e| e.is_zero()) {
                continue;
            }
            for (i, e) in self.ad_inv(col).into_iter().enumerate() {
                out[(i, j)] = e;
            }
        }
        out
    }

    /// The 4×4 homogeneous matrix `[R d; 0 1]`.
    pub fn homogeneous(&self) -> Matrix {
        Matrix::from_fn(4, 4, |i, j| match (i, j) {
            (3, 3) => Expr::one(),
            (3, _) => Expr::zero(),
            (_, 3) => self.d[i],
            _ => self.r[i][j],
        })
    }
}

/// The Lie bracket of twists `[a, b] = ad_a b = (ωa × ωb, ωa × vb + va × ωb)`.
pub(crate) fn bracket(a: &[Expr; 6], b: &[Expr; 6]) -> [Expr; 6] {
    let (wa, va) = ([a[0], a[1], a[2]], [a[3], a[4], a[5]]);
    let (wb, vb) = ([b[0], b[1], b[2]], [b[3], b[4], b[5]]);
    let w = cross(&wa, &wb);
    let v = add3(&cross(&wa, &vb), &cross(&va, &wb));
    [w[0], w[1], w[2], v[0], v[1], v[2]]
}

/// `a + b` for 6-vectors.
pub(crate) fn add6(a: &[Expr; 6], b: &[Expr; 6]) -> [Expr; 6] {
    std::array::from_fn(|i| a[i] + b[i])
}

/// `aᵀ b` for 6-vectors (a twist paired with a wrench).
pub(crate) fn dot6(a: &[Expr; 6], b: &[Expr; 6]) -> Expr {
    Expr::add_all((0..6).map(|i| a[i] * b[i]))
}

/// The norm of `w`, exactly one when it is identically one (so that normalized symbolic axes
/// such as `(−s, 0, 1)/√(1+s²)` give plain `sin`/`cos` rotations).
fn norm(w: &Vec3) -> Expr {
    let n2 = simplify(dot(w, w));
    if n2.is_one() || is_identically_zero(n2 - 1) { Expr::one() } else { n2.sqrt() }
}

/// `exp(ξ̂ q)` for a twist `ξ = (ω; v)` with `ω ≠ 0` (a rotation or screw).
pub(crate) fn twist_exp(xi: &[Expr], q: Expr) -> Transform {
    let w = [xi[0], xi[1], xi[2]];
    let v = [xi[3], xi[4], xi[5]];
    let n = norm(&w);
    let (wu, vu, th) = if n.is_one() {
        (w, v, q)
    } else {
        let inv = 1 / n;
        (scale3(&w, inv), scale3(&v, inv), q * n)
    };
    let r = rotation_about(&wu, th);
    // d = (I − R)(ω × v) + ω ωᵀv θ  (unit ω).
    let wxv = cross(&wu, &vu);
    let d = if vu.iter().all(|e| e.is_zero()) {
        vec3_zero()
    } else {
        let i_minus_r = mat3_add(&mat3_identity(), &mat3_scale(&r, Expr::int(-1)));
        add3(&mat3_vec(&i_minus_r, &wxv), &scale3(&wu, dot(&wu, &vu) * th))
    };
    Transform { r, d }
}

/// The columns of a 6×n joint or twist map as twists `(ω; v)`. A matrix with other than 6
/// rows is read as far as it goes, missing entries as zeros (every caller passes a 6×n map).
pub(crate) fn twist_columns(m: &Matrix) -> Vec<[Expr; 6]> {
    (0..m.cols()).map(|j| std::array::from_fn(|i| m.get(i, j).unwrap_or_else(Expr::zero))).collect()
}

/// Whether the rotation part of a twist is exactly zero (a pure translation).
pub(crate) fn is_translation(xi: &[Expr]) -> bool {
    xi[..3].iter().all(|e| e.is_zero())
}

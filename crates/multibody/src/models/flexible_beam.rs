//! A two-mode flexible beam on a revolute joint (floating-frame formulation).

use poincare_cas::{Expr, Matrix, Node};

use crate::body::Body;
use crate::error::MultibodyError;
use crate::joint::Joint;
use crate::system::MultibodySystem;

/// `∫₀ᴸ e ds` for `e` a polynomial in `s` (after expansion) with coefficients free of `s`.
fn integrate_poly(e: Expr, s: Expr, l: Expr) -> Expr {
    let term = |k: Expr| -> Expr {
        let (mut power, mut rest) = (0i64, Vec::new());
        let factors: Vec<Expr> = match k.node() {
            Node::Mul(c, fs) => std::iter::once(Expr::num(c.clone())).chain(fs.iter().copied()).collect(),
            _ => vec![k],
        };
        for f in factors {
            let (b, x) = f.as_base_exp();
            match (b == s, x.as_number().and_then(|n| n.as_i64())) {
                (true, Some(n)) => power += n,
                _ => rest.push(f),
            }
        }
        Expr::mul_all(rest) * l.powi(power + 1) / (power + 1)
    };
    match e.expand().node() {
        Node::Add(c, terms) => {
            Expr::num(c.clone()) * l + Expr::add_all(terms.iter().map(|(k, t)| term(*t).scale(k)))
        }
        _ => term(e.expand()),
    }
}

/// A uniform beam of length `L` and mass `m` along the body x axis, on a revolute joint
/// about z (`th`, `wth`), bending in the body's y direction with the assumed modes
/// φ₁ = (s/L)², φ₂ = (s/L)³ (coordinates `x1`, `x2`, rates `v1`, `v2`). M(x) is
/// ∫ρ AᵀA ds with A = [−r̂, I, e_y φᵀ] and r(s) = (s, φ·x, 0); K = EI ∫ φ''φ''ᵀ ds; B = beta·K.
/// The tip is terminal node 2 (location (L, x1 + x2, 0), small rotation about z of
/// (2 x1 + 3 x2)/L). Gravity (0, −g, 0) acts in the plane of motion.
///
/// # Errors
/// None in practice; the builders' checks run anyway.
///
/// # Example
/// ```
/// let sys = poincare_multibody::models::flexible_beam().unwrap();
/// assert_eq!(sys.q().len(), 3);
/// ```
pub fn flexible_beam() -> Result<MultibodySystem, MultibodyError> {
    let sym = Expr::symbol;
    let (s, l, m, ei, beta) = (sym("s"), sym("L"), sym("m"), sym("EI"), sym("beta"));
    let (z, o) = (Expr::zero(), Expr::one());
    let rho = m / l;
    let phi = [(s / l).powi(2), (s / l).powi(3)];
    let x = [sym("x1"), sym("x2")];
    let w = phi[0] * x[0] + phi[1] * x[1];
    // Velocity of the point at s: A (ω; v; x') with A = [−r̂, I, e_y φᵀ], r = (s, w, 0).
    let r = [s, w, z];
    let minus_rhat = [[z, r[2], -r[1]], [-r[2], z, r[0]], [r[1], -r[0], z]];
    let a = Matrix::from_fn(3, 8, |i, j| match j {
        0..=2 => minus_rhat[i][j],
        3..=5 => {
            if i == j - 3 {
                o
            } else {
                z
            }
        }
        _ => {
            if i == 1 {
                phi[j - 6]
            } else {
                z
            }
        }
    });
    let mm = Matrix::from_fn(8, 8, |i, j| {
        let integrand = Expr::add_all((0..3).map(|k| a[(k, i)] * a[(k, j)])) * rho;
        integrate_poly(integrand, s, l)
    });
    let d2: Vec<Expr> = phi.iter().map(|f| f.diff(s).diff(s)).collect();
    let k = Matrix::from_fn(2, 2, |i, j| integrate_poly(d2[i] * d2[j] * ei, s, l));
    let bm = Matrix::from_fn(2, 2, |i, j| k[(i, j)] * beta);
    let c_com = Matrix::from_fn(3, 3, |i, j| match (i, j) {
        (0, 0) => l / 2,
        (1, 1..=2) => integrate_poly(phi[j - 1] * rho, s, l) / m,
        _ => z,
    });
    let tip = Matrix::from_rows(vec![
        vec![z, z, z],
        vec![z, z, z],
        vec![z, 2 / l, 3 / l],
        vec![l, z, z],
        vec![z, o, o],
        vec![z, z, z],
    ])?;
    let body = Body::flexible(1, &["x1", "x2"], &["v1", "v2"])
        .mass(m)
        .c_com(c_com)
        .mass_matrix(mm)
        .stiffness(k)
        .damping(bm)
        .outboard(2, tip)
        .build()?;
    MultibodySystem::builder()
        .joint(Joint::revolute(1, [z, z, o], "th", "wth")?)
        .body(body)
        .chain(&[(1, 1)])
        .gravity([z, -sym("g"), z])
        .build()
}

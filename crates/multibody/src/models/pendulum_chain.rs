//! An n-link spatial pendulum chain, the scaling workload.

use poincare_cas::Expr;

use crate::body::Body;
use crate::error::MultibodyError;
use crate::joint::Joint;
use crate::system::MultibodySystem;

/// `n` links hanging along −z, joint i a revolute about y (i odd) or x (i even) at the end of
/// link i−1, link i with mass `mi`, length `li`, com at its middle and inertia
/// `diag(Ixi, Iyi, Izi)`; coordinates `qi`, quasi-velocities `wi`; the end of the last link is
/// terminal node `n+1`; gravity (0, 0, −g).
///
/// # Errors
/// [`MultibodyError::BodyData`] for `n = 0`.
///
/// # Example
/// ```
/// let sys = poincare_multibody::models::pendulum_chain(3).unwrap();
/// assert_eq!(sys.p().len(), 3);
/// ```
pub fn pendulum_chain(n: usize) -> Result<MultibodySystem, MultibodyError> {
    if n == 0 {
        return Err(MultibodyError::BodyData {
            body: 1,
            detail: "a pendulum chain needs at least one link".into(),
        });
    }
    let z = Expr::zero();
    let mut b = MultibodySystem::builder().gravity([z, z, -Expr::symbol("g")]);
    let mut chain = Vec::new();
    for i in 1..=n {
        let axis = if i % 2 == 1 { [z, Expr::one(), z] } else { [Expr::one(), z, z] };
        let k = i as u32;
        b = b.joint(Joint::revolute(k, axis, &format!("q{i}"), &format!("w{i}"))?);
        let l = Expr::symbol(&format!("l{i}"));
        let body = Body::rigid(k)
            .mass(Expr::symbol(&format!("m{i}")))
            .com([z, z, -l / 2])
            .inertia_diag([format!("Ix{i}"), format!("Iy{i}"), format!("Iz{i}")].map(|s| Expr::symbol(&s)))
            .outboard(k + 1, [z, z, -l])
            .build()?;
        b = b.body(body);
        chain.push((k, k));
    }
    b.chain(&chain).build()
}

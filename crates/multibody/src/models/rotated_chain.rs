//! An n-link chain with rotated joint placements and float data, as real robot descriptions
//! are: the swell workload.

use poincare_cas::Expr;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

use crate::body::Body;
use crate::error::MultibodyError;
use crate::joint::Joint;
use crate::system::MultibodySystem;

/// A rotation matrix from roll, pitch and yaw (URDF's convention, `Rz·Ry·Rx`).
fn rpy(r: f64, p: f64, y: f64) -> [[f64; 3]; 3] {
    let (sr, cr, sp, cp, sy, cy) = (r.sin(), r.cos(), p.sin(), p.cos(), y.sin(), y.cos());
    [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
}

fn floats<const N: usize>(v: [f64; N]) -> [Expr; N] {
    v.map(Expr::float)
}

/// `n` revolute joints about z, each placed on the previous link at a random float location
/// with a random rotation (angles in ±π), links with random float masses, centres of mass and
/// symmetric positive-definite inertias (a random rotation of random principal moments);
/// gravity (0, 0, −9.81). Coordinates `qi`, quasi-velocities `wi`. The same `seed` gives the
/// same chain.
///
/// # Errors
/// [`MultibodyError::BodyData`] for `n = 0`.
///
/// # Example
/// ```
/// let sys = poincare_multibody::models::rotated_chain(3, 7).unwrap();
/// assert_eq!(sys.p().len(), 3);
/// ```
pub fn rotated_chain(n: usize, seed: u64) -> Result<MultibodySystem, MultibodyError> {
    if n == 0 {
        return Err(MultibodyError::BodyData {
            body: 1,
            detail: "a rotated chain needs at least one link".into(),
        });
    }
    let mut rng = StdRng::seed_from_u64(seed);
    let mut angle = || rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
    let mut rotations: Vec<[[f64; 3]; 3]> = Vec::new();
    for _ in 0..=2 * n {
        rotations.push(rpy(angle(), angle(), angle()));
    }
    let mut rng = StdRng::seed_from_u64(seed.wrapping_add(1));
    let z = Expr::zero();
    let mut b = MultibodySystem::builder().gravity([z, z, Expr::float(-9.81)]);
    let orientation = |r: &[[f64; 3]; 3]| r.map(floats);
    b = b.base_joint_location(1, [z, z, z], Some(orientation(&rotations[0])));
    let mut chain = Vec::new();
    for i in 1..=n {
        let k = i as u32;
        b = b.joint(Joint::revolute(k, [z, z, Expr::one()], &format!("q{i}"), &format!("w{i}"))?);
        let mut u = |lo: f64, hi: f64| rng.random_range(lo..hi);
        let location = [u(-0.3, 0.3), u(-0.3, 0.3), u(0.1, 0.5)];
        let com = [u(-0.1, 0.1), u(-0.1, 0.1), u(0.0, 0.3)];
        let moments = [u(0.01, 0.1), u(0.01, 0.1), u(0.01, 0.1)];
        let mass = u(0.5, 5.0);
        let r = &rotations[i];
        let mut inertia = [[0.0; 3]; 3];
        for a in 0..3 {
            for c in a..3 {
                // Computed once per pair, so the float matrix is exactly symmetric.
                inertia[a][c] = (0..3).map(|j| r[a][j] * moments[j] * r[c][j]).sum();
                inertia[c][a] = inertia[a][c];
            }
        }
        let body = Body::rigid(k)
            .mass(Expr::float(mass))
            .com(floats(com))
            .inertia(inertia.map(floats))
            .outboard_oriented(k + 1, floats(location), Some(orientation(&rotations[n + i])))
            .build()?;
        b = b.body(body);
        chain.push((k, k));
    }
    b.chain(&chain).build()
}

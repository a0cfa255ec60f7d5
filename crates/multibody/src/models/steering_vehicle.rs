//! The paper's steering vehicle (Fig. 5) with the paper's own joint and body data.

use poincare_cas::{Expr, Matrix};

use crate::body::Body;
use crate::error::MultibodyError;
use crate::joint::Joint;
use crate::system::{Force, MultibodySystem};

fn sym(s: &str) -> Expr {
    Expr::symbol(s)
}

/// Numeric values (SI) of the steering vehicle's symbols for simulations: a 1.2 t car with
/// 1.2/1.4 m axle distances, tire stiffness 4e4 N/rad, drive force 300 N and steering torque
/// 5 N·m (the paper prints none).
pub const STEERING_VEHICLE_VALUES: &[(&str, f64)] = &[
    ("a", 1.2),
    ("b", 1.4),
    ("R", 0.3),
    ("s", 0.05),
    ("m1", 1200.0),
    ("m2", 20.0),
    ("Jxx", 400.0),
    ("Jyy", 1500.0),
    ("Jzz", 1800.0),
    ("Ixx", 1.0),
    ("Iyy", 1.5),
    ("Izz", 2.0),
    ("kappa", 4.0e4),
    ("g", 9.81),
    ("F", 300.0),
    ("T", 5.0),
];

/// The paper's local velocity names of node `k`: `wkx, wky, wkz, vkx, vky, vkz`.
fn velocity_names(k: u32) -> [Expr; 6] {
    ["wx", "wy", "wz", "vx", "vy", "vz"].map(|c| sym(&format!("{}{k}{}", &c[..1], &c[1..])))
}

/// The steering vehicle: joint 1 planar (r = {3}, q = {theta, x, y}, p = {wth, vx, vy}, the
/// paper's H1), joint 2 revolute about (−s/√(1+s²), 0, 1/√(1+s²)); body 1 with com 0, joint 2
/// at (a, 0, 0) and terminal node 3 at (−b, 0, −R); body 2 with com (sR/2, 0, −R/2) and node 4
/// at (sR/2, 0, −R); tire forces `−kappa*atan(vy/vx)` at nodes 3 and 4, drive force F at node
/// 3, steering torque T on joint 2; gravity (0, 0, −g).
///
/// # Errors
/// None in practice (the data are fixed); the builders' checks run anyway.
///
/// # Example
/// ```
/// let sys = poincare_multibody::models::steering_vehicle().unwrap();
/// assert_eq!(sys.q().len(), 4);
/// ```
pub fn steering_vehicle() -> Result<MultibodySystem, MultibodyError> {
    let (z, o) = (Expr::zero(), Expr::one());
    let h1 = Matrix::from_rows(vec![
        vec![z, z, z],
        vec![z, z, z],
        vec![o, z, z],
        vec![z, o, z],
        vec![z, z, o],
        vec![z, z, z],
    ])?;
    let j1 = Joint::new(
        1,
        vec![3],
        h1,
        vec![sym("theta"), sym("x"), sym("y")],
        vec![sym("wth"), sym("vx"), sym("vy")],
    )?;
    let s = sym("s");
    let n = (1 + s.powi(2)).sqrt();
    let j2 = Joint::revolute(2, [-s / n, z, 1 / n], "delta", "wdel")?;
    let (a, b, r) = (sym("a"), sym("b"), sym("R"));
    let body1 = Body::rigid(1)
        .mass(sym("m1"))
        .inertia_diag([sym("Jxx"), sym("Jyy"), sym("Jzz")])
        .outboard(2, [a, z, z])
        .outboard(3, [-b, z, -r])
        .build()?;
    let body2 = Body::rigid(2)
        .mass(sym("m2"))
        .com([s * r / 2, z, -r / 2])
        .inertia_diag([sym("Ixx"), sym("Iyy"), sym("Izz")])
        .outboard(4, [s * r / 2, z, -r])
        .build()?;
    let kappa = sym("kappa");
    let front = Force::Wrench {
        node: 4,
        wrench: [z, z, z, z, -kappa * (sym("v4y") / sym("v4x")).atan(), z],
        velocity_names: Some(velocity_names(4)),
    };
    let rear = Force::Wrench {
        node: 3,
        wrench: [z, z, z, sym("F"), -kappa * (sym("v3y") / sym("v3x")).atan(), z],
        velocity_names: Some(velocity_names(3)),
    };
    MultibodySystem::builder()
        .joint(j1)
        .joint(j2)
        .body(body1)
        .body(body2)
        .chain(&[(1, 1), (2, 2)])
        .gravity([z, z, -sym("g")])
        .force(front)
        .force(rear)
        .force(Force::Joint { joint: 2, values: vec![sym("T")] })
        .build()
}

//! The 13-DOF tracked vehicle of `docs/benchmarks/tracked-vehicle.md`: a hull that bounces,
//! pitches and rolls, and ten trailing road-wheel arms on torsion bars.

use poincare_cas::{Expr, Matrix};

use crate::body::Body;
use crate::error::MultibodyError;
use crate::joint::Joint;
use crate::system::{Force, MultibodySystem, SystemBuilder};
use crate::system_kinematics::SystemKinematics;

/// Numeric values (SI) of the benchmark's symbols.
pub const TRACKED_VEHICLE_VALUES: &[(&str, f64)] = &[
    ("m_h", 11_000.0),
    ("Ixx", 6_000.0),
    ("Iyy", 22_000.0),
    ("Izz", 25_000.0),
    ("m_w", 110.0),
    ("J_w", 3.0),
    ("L_a", 0.35),
    ("r_w", 0.30),
    ("b", 2.2),
    ("k_t", 2.0e4),
    ("a_0", 0.9),
    ("k_c", 1.5e6),
    ("c_c", 1.5e4),
    ("g", 9.81),
    ("U", 5.0),
    ("eps_c", 1.0e-3),
];

/// Pivot x positions of wheels 1..5 (left) and 6..10 (right).
const PIVOT_X: [f64; 5] = [1.32, 0.66, 0.0, -0.66, -1.32];
/// Pivot height in the hull frame.
const PIVOT_Z: f64 = -0.45;

/// The tracked vehicle, derived symbolically (q = zh, th, ph, a1..a10).
///
/// Joint 1 (hull, from the base) is compound: prismatic along z (`zh`, `vzh`), revolute about
/// y (`th`, `wth`), revolute about x (`ph`, `wph`). Joints 2..11 are revolutes about −y at the
/// pivots, so that the arm angle `ai` (from the hull's −x axis, trailing) puts the wheel
/// centre at `L_a (−cos ai, 0, −sin ai)` from the pivot. Each arm+wheel has mass `m_w` at the
/// wheel centre (terminal node 100+i) and inertia diag(J_w/2, J_w, J_w/2) (a thin disc about
/// its axle). Torsion bars are the potential ½ k_t (ai − a_0)². Ground contact at each wheel
/// centre is a vertical force `(k_c d + c_c d') (1 + tanh(d/eps_c))/2` with penetration
/// `d = zeta(xw + U t) + r_w − zw` (base-frame wheel centre `xw`, `zw`; `zeta` an undefined
/// function of the terrain, `t` time): the smooth one-sided switch is the tanh step of width
/// `eps_c` (1 mm). Gravity (0, 0, −g).
///
/// # Errors
/// None in practice; the builders' checks run anyway.
///
/// # Example
/// ```
/// let sys = poincare_multibody::models::tracked_vehicle().unwrap();
/// assert_eq!(sys.q().len(), 13);
/// ```
pub fn tracked_vehicle() -> Result<MultibodySystem, MultibodyError> {
    let sym = Expr::symbol;
    let (z, o) = (Expr::zero(), Expr::one());
    let col = |v: [Expr; 6]| Matrix::column(&v);
    let hull_joint = Joint::builder(1)
        .kind("compound")
        .simple(col([z, z, z, z, z, o]))
        .simple(col([z, o, z, z, z, z]))
        .simple(col([o, z, z, z, z, z]))
        .q_names(&["zh", "th", "ph"])
        .p_names(&["vzh", "wth", "wph"])
        .build()?;
    let mut hull = Body::rigid(1).mass(sym("m_h")).inertia_diag([sym("Ixx"), sym("Iyy"), sym("Izz")]);
    let mut wheels = Vec::new();
    for i in 1..=10u32 {
        let side = if i <= 5 { 1 } else { -1 };
        let px = Expr::float(PIVOT_X[((i - 1) % 5) as usize]);
        hull = hull.outboard(i + 1, [px, sym("b") * side / 2, Expr::float(PIVOT_Z)]);
        let la = sym("L_a");
        let jw = sym("J_w");
        let arm = Body::rigid(i + 1)
            .mass(sym("m_w"))
            .com([-la, z, z])
            .inertia_diag([jw / 2, jw, jw / 2])
            .outboard(100 + i, [-la, z, z])
            .build()?;
        wheels.push((Joint::revolute(i + 1, [z, -o, z], &format!("a{i}"), &format!("wa{i}"))?, arm));
    }
    let mut b = MultibodySystem::builder().gravity([z, z, -sym("g")]).joint(hull_joint).body(hull.build()?);
    for (i, (j, arm)) in wheels.into_iter().enumerate() {
        let k = i as u32 + 2;
        let a = sym(&format!("a{}", i + 1));
        b = b
            .joint(j)
            .body(arm)
            .chain(&[(1, 1), (k, k)])
            .potential(sym("k_t") * (a - sym("a_0")).powi(2) / 2);
    }
    // The contact forces need the wheel centres' frames: derive the kinematics once.
    let plain = b.clone().build()?;
    let kin = SystemKinematics::new(&plain)?;
    b = contact_forces(b, &plain, &kin)?;
    b.build()
}

fn contact_forces(
    mut b: SystemBuilder,
    sys: &MultibodySystem,
    kin: &SystemKinematics,
) -> Result<SystemBuilder, MultibodyError> {
    let sym = Expr::symbol;
    let (t, u) = (sym("t"), sym("U"));
    let p = kin.p().to_vec();
    for i in 1..=10u32 {
        let node = 100 + i;
        let x = kin.node_configuration(sys, node)?;
        let jac = kin.node_jacobian(sys, node)?;
        let (xw, zw) = (x[(0, 3)], x[(2, 3)]);
        // Base-frame velocity of the wheel centre: R · (node-frame v).
        let v_node: Vec<Expr> =
            (3..6).map(|r| Expr::add_all((0..p.len()).map(|c| jac[(r, c)] * p[c]))).collect();
        let v_base: Vec<Expr> =
            (0..3).map(|r| Expr::add_all((0..3).map(|c| x[(r, c)] * v_node[c]))).collect();
        let arg = xw + u * t;
        let zeta = Expr::undefined_function("zeta", &[arg]);
        let d = zeta + sym("r_w") - zw;
        let d_dot = zeta.diff(t) / u * (v_base[0] + u) - v_base[2];
        let step = (1 + (d / sym("eps_c")).tanh()) / 2;
        let fz = (sym("k_c") * d + sym("c_c") * d_dot) * step;
        // Vertical force in the base frame, expressed in the node frame: Rᵀ (0, 0, fz).
        let f: Vec<Expr> = (0..3).map(|r| x[(2, r)] * fz).collect();
        let z = Expr::zero();
        b = b.force(Force::Wrench { node, wrench: [z, z, z, f[0], f[1], f[2]], velocity_names: None });
    }
    Ok(b)
}

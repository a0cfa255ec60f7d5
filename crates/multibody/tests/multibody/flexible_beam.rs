//! The two-mode flexible beam against Lagrange's equations computed here from the beam's
//! kinetic energy ½∫ρ|ṙ|² ds, potential −∫ρ g·r ds and strain ½EI∫w''² ds, all by Gauss
//! quadrature and finite differences (independent of the floating-frame derivation).

use poincare_cas::{Expr, eval_all};
use poincare_multibody::{create_model_sim, models};
use rustc_hash::FxHashMap;

const GAUSS: [(f64, f64); 5] = [
    (-0.906_179_845_938_664, 0.236_926_885_056_189_1),
    (-0.538_469_310_105_683, 0.478_628_670_499_366_5),
    (0.0, 0.568_888_888_888_888_9),
    (0.538_469_310_105_683, 0.478_628_670_499_366_5),
    (0.906_179_845_938_664, 0.236_926_885_056_189_1),
];

struct Beam {
    l: f64,
    m: f64,
    ei: f64,
    beta: f64,
    g: f64,
}

impl Beam {
    /// Base-frame position of the point at s and its derivatives in (th, x1, x2).
    fn r_and_jac(&self, q: &[f64; 3], s: f64) -> ([f64; 2], [[f64; 3]; 2]) {
        let (phi1, phi2) = ((s / self.l).powi(2), (s / self.l).powi(3));
        let w = phi1 * q[1] + phi2 * q[2];
        let (c, sn) = (q[0].cos(), q[0].sin());
        let r = [c * s - sn * w, sn * s + c * w];
        let jac = [[-sn * s - c * w, -sn * phi1, -sn * phi2], [c * s - sn * w, c * phi1, c * phi2]];
        (r, jac)
    }

    fn integrate(&self, f: impl Fn(f64) -> f64) -> f64 {
        GAUSS.iter().map(|(x, w)| w * f(self.l * (x + 1.0) / 2.0)).sum::<f64>() * self.l / 2.0
    }

    fn mass_matrix(&self, q: &[f64; 3]) -> [[f64; 3]; 3] {
        let rho = self.m / self.l;
        std::array::from_fn(|i| {
            std::array::from_fn(|j| {
                self.integrate(|s| {
                    let (_, jac) = self.r_and_jac(q, s);
                    rho * (jac[0][i] * jac[0][j] + jac[1][i] * jac[1][j])
                })
            })
        })
    }

    fn stiffness(&self) -> [[f64; 2]; 2] {
        let d2 = |s: f64| [2.0 / self.l.powi(2), 6.0 * s / self.l.powi(3)];
        std::array::from_fn(|i| std::array::from_fn(|j| self.integrate(|s| self.ei * d2(s)[i] * d2(s)[j])))
    }

    /// M q'' + (Ṁ q' − ½ q'ᵀ ∂M/∂q q') + ∂U/∂q + K x + β K x'.
    fn lagrange(&self, q: &[f64; 3], qd: &[f64; 3], qdd: &[f64; 3]) -> [f64; 3] {
        let h = 1e-6;
        let m = self.mass_matrix(q);
        let shift = |k: usize, d: f64| {
            let mut x = *q;
            x[k] += d;
            x
        };
        let dm: Vec<[[f64; 3]; 3]> = (0..3)
            .map(|k| {
                let (a, b) = (self.mass_matrix(&shift(k, h)), self.mass_matrix(&shift(k, -h)));
                std::array::from_fn(|i| std::array::from_fn(|j| (a[i][j] - b[i][j]) / (2.0 * h)))
            })
            .collect();
        let rho = self.m / self.l;
        let k = self.stiffness();
        std::array::from_fn(|i| {
            let inertia: f64 = (0..3).map(|j| m[i][j] * qdd[j]).sum();
            let mdot: f64 = (0..3).map(|j| (0..3).map(|k| dm[k][i][j] * qd[k]).sum::<f64>() * qd[j]).sum();
            let quad: f64 =
                (0..3).map(|j| (0..3).map(|l| dm[i][j][l] * qd[j] * qd[l]).sum::<f64>()).sum::<f64>() / 2.0;
            // U = ∫ρ g y ds (gravity −g along the base y axis).
            let grav = self.integrate(|s| rho * self.g * self.r_and_jac(q, s).1[1][i]);
            let elastic = if i == 0 {
                0.0
            } else {
                (0..2).map(|j| k[i - 1][j] * (q[1 + j] + self.beta * qd[1 + j])).sum()
            };
            inertia + mdot - quad + grav + elastic
        })
    }
}

#[test]
fn beam_equations_match_lagrange() {
    let sys = models::flexible_beam().unwrap();
    let eq = create_model_sim(&sys).unwrap();
    assert_eq!(eq.q.len(), 3);
    let beam = Beam { l: 1.3, m: 2.1, ei: 40.0, beta: 0.05, g: 9.81 };
    let states = [
        ([0.3, 0.02, -0.01], [0.7, -0.3, 0.5], [0.2, 1.1, -0.4]),
        ([-1.1, -0.05, 0.03], [-0.4, 0.9, 0.1], [0.5, -0.2, 0.8]),
    ];
    for (q, qd, qdd) in states {
        let mut pt: FxHashMap<Expr, f64> =
            [("L", beam.l), ("m", beam.m), ("EI", beam.ei), ("beta", beam.beta), ("g", beam.g)]
                .iter()
                .map(|(n, v)| (Expr::symbol(n), *v))
                .collect();
        for (i, n) in ["th", "x1", "x2"].iter().enumerate() {
            pt.insert(Expr::symbol(n), q[i]);
        }
        for (i, n) in ["wth", "v1", "v2"].iter().enumerate() {
            pt.insert(Expr::symbol(n), qd[i]);
        }
        let m = eval_all(eq.m.as_slice(), &pt).unwrap();
        let mref = beam.mass_matrix(&q);
        for i in 0..3 {
            for j in 0..3 {
                approx::assert_relative_eq!(m[3 * i + j], mref[i][j], max_relative = 1e-10, epsilon = 1e-12);
            }
        }
        let cp = eval_all(&eq.cp, &pt).unwrap();
        let f = eval_all(&eq.f, &pt).unwrap();
        let want = beam.lagrange(&q, &qd, &qdd);
        for i in 0..3 {
            let got = (0..3).map(|j| m[3 * i + j] * qdd[j]).sum::<f64>() + cp[i] + f[i];
            approx::assert_relative_eq!(got, want[i], max_relative = 1e-6, epsilon = 1e-6);
        }
    }
    // Strain and dissipation appear in F, velocity products in C p.
    assert!(eq.potential_energy.depends_on(Expr::symbol("EI")));
    assert!(eq.dissipation.depends_on(Expr::symbol("beta")));
}

#[test]
fn beam_tip_position_is_affine_in_the_modes() {
    let sys = models::flexible_beam().unwrap();
    let kin = poincare_multibody::SystemKinematics::new(&sys).unwrap();
    let tip = kin.node_position(&sys, 2).unwrap();
    let pt: FxHashMap<Expr, f64> = [("L", 1.5), ("th", 0.4), ("x1", 0.1), ("x2", -0.03)]
        .iter()
        .map(|(n, v)| (Expr::symbol(n), *v))
        .collect();
    let got = eval_all(&tip, &pt).unwrap();
    let (c, s, w) = (0.4f64.cos(), 0.4f64.sin(), 0.1 - 0.03);
    approx::assert_relative_eq!(got[0], c * 1.5 - s * w, max_relative = 1e-12);
    approx::assert_relative_eq!(got[1], s * 1.5 + c * w, max_relative = 1e-12);
}

#[test]
fn a_body_on_the_beam_tip_moves_with_the_tip_frame() {
    use poincare_multibody::{Body, Joint, MultibodySystem, SystemKinematics};
    let beam = models::flexible_beam().unwrap();
    let (z, c) = (Expr::zero(), Expr::symbol("c"));
    let tip_mass = Body::rigid(2).mass(Expr::symbol("mt")).com([c, z, z]).build().unwrap();
    let sys = MultibodySystem::builder()
        .joint(beam.joint(1).unwrap().clone())
        .joint(Joint::revolute(2, [z, z, Expr::one()], "d", "wd").unwrap())
        .body(beam.body(1).unwrap().clone())
        .body(tip_mass)
        .chain(&[(1, 1), (2, 2)])
        .build()
        .unwrap();
    let eq = create_model_sim(&sys).unwrap();
    let kin = SystemKinematics::new(&sys).unwrap();
    let com = kin.point_position(2, [c, z, z]).unwrap();
    // At zero deformation (rates free) the tip frame is exactly the affine frame, so the
    // kinetic energy of the tip mass is ½ mt |d/dt com|², with q' = p (V = I here).
    let names = ["th", "x1", "x2", "d"];
    let rates = [0.4, -0.7, 0.3, 1.2];
    let q0 = [0.3, 0.0, 0.0, -0.5];
    let base: Vec<(&str, f64)> =
        vec![("L", 1.2), ("m", 0.0), ("EI", 1.0), ("beta", 0.0), ("mt", 0.9), ("c", 0.25)];
    let at = |t: f64| -> FxHashMap<Expr, f64> {
        let mut pt: FxHashMap<Expr, f64> = base.iter().map(|(n, v)| (Expr::symbol(n), *v)).collect();
        for i in 0..4 {
            pt.insert(Expr::symbol(names[i]), q0[i] + t * rates[i]);
        }
        for (n, r) in ["wth", "v1", "v2", "wd"].iter().zip(rates) {
            pt.insert(Expr::symbol(n), r);
        }
        pt
    };
    let h = 1e-6;
    let (a, b) = (eval_all(&com, &at(h)).unwrap(), eval_all(&com, &at(-h)).unwrap());
    let speed2: f64 = (0..3).map(|k| ((a[k] - b[k]) / (2.0 * h)).powi(2)).sum();
    let ke = eval_all(&[eq.kinetic_energy], &at(0.0)).unwrap()[0];
    approx::assert_relative_eq!(ke, 0.5 * 0.9 * speed2, max_relative = 1e-7);
}

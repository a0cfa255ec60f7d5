//! SymPy mechanics (Kane's method) on the 3-link spatial pendulum chain agrees with the
//! derived M and C p + F. Skipped, with a message, when `python3 -c "import sympy"` fails (a failure under
//! `POINCARE_REQUIRE_PEERS=1`).

use std::process::Command;

use poincare_cas::{Expr, eval_all};
use poincare_multibody::{create_model_sim, models};
use rustc_hash::FxHashMap;

const SCRIPT: &str = r#"
import json, sympy as sp
from sympy.physics.mechanics import ReferenceFrame, Point, RigidBody, KanesMethod, inertia, dynamicsymbols
q = dynamicsymbols('q1:4'); u = dynamicsymbols('u1:4')
m = sp.symbols('m1:4'); l = sp.symbols('l1:4'); g = sp.symbols('g')
Ix = sp.symbols('Ix1:4'); Iy = sp.symbols('Iy1:4'); Iz = sp.symbols('Iz1:4')
N = ReferenceFrame('N'); O = Point('O'); O.set_vel(N, 0)
frames, bodies, loads = [], [], []
parent, origin = N, O
for i in range(3):
    axis = parent.y if i % 2 == 0 else parent.x
    A = ReferenceFrame('A%d' % (i + 1)); A.orient_axis(parent, axis, q[i])
    A.set_ang_vel(parent, u[i] * axis)
    C = origin.locatenew('C%d' % (i + 1), -l[i] / 2 * A.z)
    C.v2pt_theory(origin, N, A)
    bodies.append(RigidBody('B%d' % (i + 1), C, A, m[i], (inertia(A, Ix[i], Iy[i], Iz[i]), C)))
    loads.append((C, -m[i] * g * N.z))
    nxt = origin.locatenew('O%d' % (i + 2), -l[i] * A.z); nxt.v2pt_theory(origin, N, A)
    parent, origin = A, nxt
kane = KanesMethod(N, q_ind=q, u_ind=u, kd_eqs=[q[i].diff() - u[i] for i in range(3)])
kane.kanes_equations(bodies, loads)
vals = {g: 9.81}
for i in range(3):
    vals.update({m[i]: 1.0 + 0.3 * i, l[i]: 0.8 - 0.1 * i, Ix[i]: 0.05 + 0.01 * i, Iy[i]: 0.07 + 0.02 * i, Iz[i]: 0.03 + 0.01 * i,
                 q[i]: 0.4 - 0.5 * i, u[i]: -0.3 + 0.45 * i})
M = kane.mass_matrix.subs(vals).evalf(); f = kane.forcing.subs(vals).evalf()
print(json.dumps({"M": [[float(M[i, j]) for j in range(3)] for i in range(3)], "forcing": [float(f[i]) for i in range(3)]}))
"#;

fn numbers_after(text: &str, key: &str, count: usize) -> Vec<f64> {
    let start = text.find(key).unwrap_or_else(|| panic!("{key} missing in {text}")) + key.len();
    text[start..]
        .split(|c: char| !(c.is_ascii_digit() || "-+.eE".contains(c)))
        .filter(|s| !s.is_empty() && s.parse::<f64>().is_ok())
        .take(count)
        .map(|s| s.parse().unwrap_or(f64::NAN))
        .collect()
}

#[test]
fn three_link_chain_agrees_with_sympy_kane() {
    if !poincare_testkit::python_modules(&["sympy"], "pip install sympy") {
        return;
    }
    let out = Command::new("python3").args(["-c", SCRIPT]).output().expect("run python3");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout).to_string();
    let m_ref = numbers_after(&text, "\"M\":", 9);
    let f_ref = numbers_after(&text, "\"forcing\":", 3);
    let eq = create_model_sim(&models::pendulum_chain(3).unwrap()).unwrap();
    let mut pt: FxHashMap<Expr, f64> = FxHashMap::default();
    pt.insert(Expr::symbol("g"), 9.81);
    for i in 0..3 {
        let k = i as f64;
        for (name, v) in [
            ("m", 1.0 + 0.3 * k),
            ("l", 0.8 - 0.1 * k),
            ("Ix", 0.05 + 0.01 * k),
            ("Iy", 0.07 + 0.02 * k),
            ("Iz", 0.03 + 0.01 * k),
            ("q", 0.4 - 0.5 * k),
            ("w", -0.3 + 0.45 * k),
        ] {
            pt.insert(Expr::symbol(&format!("{name}{}", i + 1)), v);
        }
    }
    let m = eval_all(eq.m.as_slice(), &pt).unwrap();
    for (a, b) in m.iter().zip(&m_ref) {
        approx::assert_relative_eq!(*a, *b, max_relative = 1e-9, epsilon = 1e-12);
    }
    let cp = eval_all(&eq.cp, &pt).unwrap();
    let f = eval_all(&eq.f, &pt).unwrap();
    for i in 0..3 {
        approx::assert_relative_eq!(-(cp[i] + f[i]), f_ref[i], max_relative = 1e-9, epsilon = 1e-12);
    }
}

//! Numeric multibody dynamics written independently of the crate's derivation: joint
//! configurations by matrix exponentials of the raw H columns, recursive Newton–Euler and the
//! composite-rigid-body algorithm in body frames, all in `nalgebra` floats. Only the crate's
//! input data (H, q, p, bodies, tree) are read.

#![allow(dead_code, non_snake_case)]

use nalgebra::{DMatrix, DVector, Matrix3, Matrix4, Matrix6, Vector3, Vector6};
use poincare_cas::{Expr, eval_all};
use poincare_multibody::MultibodySystem;
use rand::{Rng, SeedableRng};
use rustc_hash::FxHashMap;

pub type Point = FxHashMap<Expr, f64>;

pub fn ev(e: Expr, pt: &Point) -> f64 {
    eval_all(&[e], pt).unwrap_or_else(|err| panic!("cannot evaluate {e}: {err}"))[0]
}

pub fn ev_m(m: &poincare_cas::Matrix, pt: &Point) -> DMatrix<f64> {
    DMatrix::from_fn(m.rows(), m.cols(), |i, j| ev(m[(i, j)], pt))
}

pub fn ev_v(v: &[Expr], pt: &Point) -> DVector<f64> {
    DVector::from_iterator(v.len(), v.iter().map(|e| ev(*e, pt)))
}

pub fn hat(w: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -w.z, w.y, w.z, 0.0, -w.x, -w.y, w.x, 0.0)
}

fn twist_hat(xi: &Vector6<f64>) -> Matrix4<f64> {
    let mut m = Matrix4::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&hat(&Vector3::new(xi[0], xi[1], xi[2])));
    m.fixed_view_mut::<3, 1>(0, 3).copy_from(&Vector3::new(xi[3], xi[4], xi[5]));
    m
}

/// Matrix exponential by scaling and squaring of a Taylor series.
fn expm4(a: &Matrix4<f64>) -> Matrix4<f64> {
    let n = a.norm();
    let s = if n > 0.5 { (n / 0.5).log2().ceil() as i32 } else { 0 };
    let b = a / 2f64.powi(s);
    let (mut term, mut sum) = (Matrix4::identity(), Matrix4::identity());
    for k in 1..25 {
        term = term * b / k as f64;
        sum += term;
    }
    for _ in 0..s {
        sum = sum * sum;
    }
    sum
}

/// `(ω, v) ↦ (Rᵀω, Rᵀ(v + ω × d))`: a parent-frame twist seen in the child frame `g`.
pub fn ad_inv(g: &Matrix4<f64>) -> Matrix6<f64> {
    let rt = g.fixed_view::<3, 3>(0, 0).transpose();
    let d = Vector3::new(g[(0, 3)], g[(1, 3)], g[(2, 3)]);
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&rt);
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(&rt);
    m.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-rt * hat(&d)));
    m
}

/// The Lie bracket matrix ad_V.
fn ad(v: &Vector6<f64>) -> Matrix6<f64> {
    let w = hat(&Vector3::new(v[0], v[1], v[2]));
    let u = hat(&Vector3::new(v[3], v[4], v[5]));
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&w);
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(&w);
    m.fixed_view_mut::<3, 3>(3, 0).copy_from(&u);
    m
}

/// Numeric data of one tree joint.
struct NumJoint {
    blocks: Vec<DMatrix<f64>>,
    q_idx: Vec<usize>,
}

pub struct NumSystem {
    order: Vec<u32>,
    parent: FxHashMap<u32, u32>,
    place: FxHashMap<u32, Matrix4<f64>>,
    joints: FxHashMap<u32, NumJoint>,
    inertia: FxHashMap<u32, Matrix6<f64>>,
    com: FxHashMap<u32, (f64, Vector3<f64>)>,
    gravity: Vector3<f64>,
    pub n: usize,
}

fn v3(e: &[Expr], pt: &Point) -> Vector3<f64> {
    Vector3::new(ev(e[0], pt), ev(e[1], pt), ev(e[2], pt))
}

impl NumSystem {
    /// Reads the raw data of a rigid-body system at parameter values `pt`.
    pub fn new(sys: &MultibodySystem, pt: &Point) -> NumSystem {
        let q_all = sys.q();
        let (mut parent, mut place, mut joints, mut inertia, mut com) = (
            FxHashMap::default(),
            FxHashMap::default(),
            FxHashMap::default(),
            FxHashMap::default(),
            FxHashMap::default(),
        );
        for &b in sys.body_order() {
            let (j, pb) = sys.parent(b).unwrap();
            parent.insert(b, pb);
            let out = if pb == 0 {
                sys.base_outboard().iter().find(|o| o.number() == j)
            } else {
                sys.body(pb).unwrap().outboard().iter().find(|o| o.number() == j)
            };
            let mut l = Matrix4::identity();
            if let Some(o) = out {
                let loc = o.location();
                l.fixed_view_mut::<3, 1>(0, 3).copy_from(&Vector3::new(
                    ev(loc[(0, 0)], pt),
                    ev(loc[(1, 0)], pt),
                    ev(loc[(2, 0)], pt),
                ));
                if let Some(r) = o.orientation() {
                    for i in 0..3 {
                        for k in 0..3 {
                            l[(i, k)] = ev(r[i][k], pt);
                        }
                    }
                }
            }
            place.insert(b, l);
            let joint = sys.joint(j).unwrap();
            let h = joint.h();
            let mut blocks = Vec::new();
            let mut c0 = 0;
            for &r in joint.r() {
                blocks.push(DMatrix::from_fn(6, r, |i, k| ev(h[(i, c0 + k)], pt)));
                c0 += r;
            }
            let q_idx = joint.q().iter().map(|x| q_all.iter().position(|y| y == x).unwrap()).collect();
            joints.insert(b, NumJoint { blocks, q_idx });
            let body = sys.body(b).unwrap();
            let (c, i) = body.rigid_data().expect("rigid bodies only");
            let c = v3(&c, pt);
            let m = ev(body.mass(), pt);
            let ic = Matrix3::from_fn(|r, k| ev(i[r][k], pt));
            // Spatial inertia at the body origin: Tᵀ diag(I, mE) T with v_c = v − ĉ ω.
            let mut t = Matrix6::identity();
            t.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-hat(&c)));
            let mut d = Matrix6::zeros();
            d.fixed_view_mut::<3, 3>(0, 0).copy_from(&ic);
            d.fixed_view_mut::<3, 3>(3, 3).copy_from(&(Matrix3::identity() * m));
            inertia.insert(b, t.transpose() * d * t);
            com.insert(b, (m, c));
        }
        let g = sys.gravity();
        NumSystem {
            order: sys.body_order().to_vec(),
            parent,
            place,
            joints,
            inertia,
            com,
            gravity: v3(&g, pt),
            n: q_all.len(),
        }
    }

    /// X of each simple joint of body b's inboard joint: translations first, then exponentials.
    fn simple_xs(&self, b: u32, q: &DVector<f64>) -> Vec<Matrix4<f64>> {
        let j = &self.joints[&b];
        let mut k = 0;
        j.blocks
            .iter()
            .map(|h| {
                let mut t = Matrix4::<f64>::identity();
                let mut rot = Matrix4::<f64>::identity();
                for c in 0..h.ncols() {
                    let xi = Vector6::from_iterator(h.column(c).iter().copied());
                    let qk = q[j.q_idx[k + c]];
                    if xi.fixed_rows::<3>(0).norm() == 0.0 {
                        for r in 0..3 {
                            t[(r, 3)] += xi[3 + r] * qk;
                        }
                    } else {
                        rot *= expm4(&(twist_hat(&xi) * qk));
                    }
                }
                k += h.ncols();
                t * rot
            })
            .collect()
    }

    /// S(q) of body b's joint: block j seen through the simple joints after it.
    fn s_mat(&self, b: u32, q: &DVector<f64>) -> DMatrix<f64> {
        let xs = self.simple_xs(b, q);
        let j = &self.joints[&b];
        let n: usize = j.blocks.iter().map(|h| h.ncols()).sum();
        let mut s = DMatrix::zeros(6, n);
        let mut c0 = 0;
        for (k, h) in j.blocks.iter().enumerate() {
            let after = xs[k + 1..].iter().fold(Matrix4::identity(), |a, x| a * x);
            let a = ad_inv(&after);
            let a = DMatrix::from_fn(6, 6, |r, c| a[(r, c)]);
            s.view_mut((0, c0), (6, h.ncols())).copy_from(&(a * h));
            c0 += h.ncols();
        }
        s
    }

    fn joint_x(&self, b: u32, q: &DVector<f64>) -> Matrix4<f64> {
        self.simple_xs(b, q).iter().fold(Matrix4::identity(), |a, x| a * x)
    }

    /// q' from p: each simple joint's own twist per unit rate, W = H⁺J, q' = W⁻¹ p.
    pub fn qdot(&self, q: &DVector<f64>, p: &DVector<f64>) -> DVector<f64> {
        let mut qd = DVector::zeros(self.n);
        let h = 1e-6;
        for &b in &self.order {
            let j = &self.joints[&b];
            let mut c0 = 0;
            for (k, hb) in j.blocks.iter().enumerate() {
                let r = hb.ncols();
                let x0 = self.simple_xs(b, q)[k];
                let mut jac = DMatrix::zeros(6, r);
                for c in 0..r {
                    let (mut qp, mut qm) = (q.clone(), q.clone());
                    qp[j.q_idx[c0 + c]] += h;
                    qm[j.q_idx[c0 + c]] -= h;
                    let dx = (self.simple_xs(b, &qp)[k] - self.simple_xs(b, &qm)[k]) / (2.0 * h);
                    let tw = x0.try_inverse().unwrap() * dx;
                    let col =
                        Vector6::new(tw[(2, 1)], tw[(0, 2)], tw[(1, 0)], tw[(0, 3)], tw[(1, 3)], tw[(2, 3)]);
                    jac.set_column(c, &col);
                }
                let w = hb.clone().pseudo_inverse(1e-12).unwrap() * jac;
                let pk = DVector::from_iterator(r, (0..r).map(|c| p[j.q_idx[c0 + c]]));
                let qk = w.lu().solve(&pk).unwrap();
                for c in 0..r {
                    qd[j.q_idx[c0 + c]] = qk[c];
                }
                c0 += r;
            }
        }
        qd
    }

    fn p_of(&self, b: u32, v: &DVector<f64>) -> DVector<f64> {
        let j = &self.joints[&b];
        DVector::from_iterator(j.q_idx.len(), j.q_idx.iter().map(|&i| v[i]))
    }

    /// Recursive Newton–Euler: the generalized force that produces p' at (q, p), gravity included.
    pub fn rnea(&self, q: &DVector<f64>, p: &DVector<f64>, pdot: &DVector<f64>) -> DVector<f64> {
        let qd = self.qdot(q, p);
        let h = 1e-6;
        let (mut vel, mut acc, mut frame, mut lx) =
            (FxHashMap::default(), FxHashMap::default(), FxHashMap::default(), FxHashMap::default());
        let mut force: FxHashMap<u32, Vector6<f64>> = FxHashMap::default();
        for &b in &self.order {
            let pb = self.parent[&b];
            let g = self.place[&b] * self.joint_x(b, q);
            let a = ad_inv(&g);
            let (vp, ap, fp) = if pb == 0 {
                (Vector6::zeros(), Vector6::zeros(), Matrix4::identity())
            } else {
                (vel[&pb], acc[&pb], frame[&pb])
            };
            let s = self.s_mat(b, q);
            let sdot = (self.s_mat(b, &(q + &qd * h)) - self.s_mat(b, &(q - &qd * h))) / (2.0 * h);
            let (pj, pdj) = (self.p_of(b, p), self.p_of(b, pdot));
            let sp = Vector6::from_iterator((&s * &pj).iter().copied());
            let v = a * vp + sp;
            let acc_b = a * ap - ad(&sp) * (a * vp)
                + Vector6::from_iterator((&sdot * &pj + &s * &pdj).iter().copied());
            let fr: Matrix4<f64> = fp * g;
            let m = self.inertia[&b];
            let (mass, c) = self.com[&b];
            let rt = fr.fixed_view::<3, 3>(0, 0).transpose();
            let fg = rt * self.gravity * mass;
            // Gravity at the com as a wrench about the body origin: (c × f; f).
            let t = c.cross(&fg);
            let wg = Vector6::new(t.x, t.y, t.z, fg.x, fg.y, fg.z);
            let f = m * acc_b - ad(&v).transpose() * (m * v) - wg;
            vel.insert(b, v);
            acc.insert(b, acc_b);
            frame.insert(b, fr);
            lx.insert(b, a);
            force.insert(b, f);
        }
        let mut tau = DVector::zeros(self.n);
        for &b in self.order.iter().rev() {
            let f = force[&b];
            let s = self.s_mat(b, q);
            let t = s.transpose() * DVector::from_iterator(6, f.iter().copied());
            for (k, &i) in self.joints[&b].q_idx.iter().enumerate() {
                tau[i] = t[k];
            }
            let pb = self.parent[&b];
            if pb != 0 {
                let up = lx[&b].transpose() * f;
                *force.get_mut(&pb).unwrap() += up;
            }
        }
        tau
    }

    /// Composite-rigid-body algorithm for M(q).
    pub fn crba(&self, q: &DVector<f64>) -> DMatrix<f64> {
        let mut ic: FxHashMap<u32, Matrix6<f64>> = self.inertia.clone();
        let lx: FxHashMap<u32, Matrix6<f64>> =
            self.order.iter().map(|&b| (b, ad_inv(&(self.place[&b] * self.joint_x(b, q))))).collect();
        for &b in self.order.iter().rev() {
            let pb = self.parent[&b];
            if pb != 0 {
                let add = lx[&b].transpose() * ic[&b] * lx[&b];
                *ic.get_mut(&pb).unwrap() += add;
            }
        }
        let mut m = DMatrix::zeros(self.n, self.n);
        for &i in &self.order {
            let si = self.s_mat(i, q);
            let ici = DMatrix::from_fn(6, 6, |r, c| ic[&i][(r, c)]);
            let mut f = &ici * &si;
            let qi = &self.joints[&i].q_idx;
            let mut j = i;
            loop {
                let sj = self.s_mat(j, q);
                let blk = sj.transpose() * &f;
                let qj = &self.joints[&j].q_idx;
                for (a, &ra) in qj.iter().enumerate() {
                    for (c, &cc) in qi.iter().enumerate() {
                        m[(ra, cc)] = blk[(a, c)];
                        m[(cc, ra)] = blk[(a, c)];
                    }
                }
                let pj = self.parent[&j];
                if pj == 0 {
                    break;
                }
                let l = DMatrix::from_fn(6, 6, |r, c| lx[&j][(r, c)]);
                f = l.transpose() * f;
                j = pj;
            }
        }
        m
    }
}

/// Random values in [0.5, 1.5) for every parameter of the equations, and a random state.
pub fn random_state(
    sys: &MultibodySystem,
    exprs: &[Expr],
    seed: u64,
) -> (Point, DVector<f64>, DVector<f64>, DVector<f64>) {
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let (q, p) = (sys.q(), sys.p());
    let mut pt: Point = FxHashMap::default();
    for s in poincare_cas::free_symbols_all(exprs) {
        pt.insert(s, rng.random_range(0.5..1.5));
    }
    let qv = DVector::from_fn(q.len(), |_, _| rng.random_range(-1.0..1.0));
    let pv = DVector::from_fn(q.len(), |_, _| rng.random_range(-1.0..1.0));
    let pd = DVector::from_fn(q.len(), |_, _| rng.random_range(-1.0..1.0));
    for (i, s) in q.iter().enumerate() {
        pt.insert(*s, qv[i]);
    }
    for (i, s) in p.iter().enumerate() {
        pt.insert(*s, pv[i]);
    }
    (pt, qv, pv, pd)
}

//! The system from an MJCF model: one body per MJCF body with joints, its joints one compound
//! joint; bodies without joints merged into the body they hang from (or fixed to the base);
//! passive forces and actuators in Q; `<equality>` closures as loops.
//!
//! MuJoCo moves a body by its joints in order, each in the frame the earlier ones left, by
//! `q − ref`: X = Πᵢ exp(ξᵢ (qᵢ − refᵢ)) with the body twists ξᵢ = (a; c × a) of a hinge about
//! a through c, (0; a) of a slide. The constant factors Cᵢ = exp(−ξᵢ refᵢ) are moved to the
//! right, X = Πᵢ exp(ξᵢ′ qᵢ) · C with ξᵢ′ = Ad(C₁⋯Cᵢ₋₁) ξᵢ and C = C₁⋯C_k, so that poincare's
//! coordinate is MuJoCo's `qpos` itself; the MJCF body frame is then C in poincare's body frame.

use std::collections::{BTreeMap, BTreeSet};

use nalgebra::{Matrix3, Rotation3, Unit, Vector3};
use poincare_cas::{Expr, Matrix};

use super::inertia::{GeomMass, geom_mass, inertial};
use super::read::{JointType, Loc, MjBody, MjJoint, MjModel, reference_poses};
use super::xml::Defaults;
use crate::body::Body;
use crate::error::MultibodyError;
use crate::joint::Joint;
use crate::joint_kind::{JointParams, joint_kind};
use crate::joint_kinematics::joint_kinematics;
use crate::loops::{Loop, LoopEnd, LoopKind};
use crate::system::{Constraint, DependentRows, Force, MultibodySystem};
use crate::urdf::names::Names;
use crate::urdf::spatial::{MassProperties, Pose};
use crate::urdf::{UrdfJointInfo, UrdfJointKind, UrdfLimits, UrdfLinkInfo, UrdfModel};

/// A number of the file: an exact integer where it is one (so that the zeros and ones of axes
/// and placements simplify away), a float otherwise.
fn num(x: f64) -> Expr {
    if x.fract() == 0.0 && x.abs() < 1e9 { Expr::int(x as i64) } else { Expr::float(x) }
}

fn v3(v: &Vector3<f64>) -> [Expr; 3] {
    [num(v.x), num(v.y), num(v.z)]
}

fn m3(m: &Matrix3<f64>) -> [[Expr; 3]; 3] {
    std::array::from_fn(|i| std::array::from_fn(|k| num(m[(i, k)])))
}

/// A frame's axes as columns, `None` for the identity.
fn orientation(p: &Pose) -> Option<[[Expr; 3]; 3]> {
    (p.r != Matrix3::identity()).then(|| m3(&p.r))
}

/// A body twist (ω; v).
#[derive(Clone, Copy, Debug)]
struct Twist {
    w: Vector3<f64>,
    v: Vector3<f64>,
}

impl Twist {
    /// The twist seen through the placement `p`: (R ω; R v + d × R ω).
    fn moved(&self, p: &Pose) -> Twist {
        let w = p.r * self.w;
        Twist { w, v: p.r * self.v + p.d.cross(&w) }
    }

    /// exp(ξ θ) for a rotation about a line (|ω| = 1, ω·v = 0) or a translation (ω = 0).
    fn exp(&self, theta: f64) -> Pose {
        if self.w == Vector3::zeros() {
            return Pose { r: Matrix3::identity(), d: self.v * theta };
        }
        let point = self.w.cross(&self.v);
        let r = Rotation3::from_axis_angle(&Unit::new_unchecked(self.w), theta).into_inner();
        Pose { r, d: point - r * point }
    }

    fn column(&self) -> [Expr; 6] {
        [self.w.x, self.w.y, self.w.z, self.v.x, self.v.y, self.v.z].map(num)
    }
}

/// Where an MJCF body went: the poincare body (0: the base) and the MJCF frame in its frame.
#[derive(Clone, Copy, Debug)]
struct Owner {
    body: u32,
    pose: Pose,
}

/// The coordinate names of one MJCF joint: `q_J`, `p_J` for a hinge or slide, one stem per
/// coordinate and per velocity for a ball or free joint (all kept distinct by `names`).
fn coordinate_names(names: &mut Names, j: &MjJoint) -> (Vec<String>, Vec<String>) {
    let (qs, ps): (&[&str], &[&str]) = match j.kind {
        JointType::Hinge | JointType::Slide => {
            let stem = names.stem(&j.name);
            return (vec![format!("q_{stem}")], vec![format!("p_{stem}")]);
        }
        JointType::Ball => (&["_yaw", "_pitch", "_roll"], &["_wz", "_wy", "_wx"]),
        JointType::Free => {
            (&["_yaw", "_pitch", "_roll", "_x", "_y", "_z"], &["_wz", "_wy", "_wx", "_vx", "_vy", "_vz"])
        }
    };
    let q = qs.iter().map(|s| format!("q_{}", names.stem(&format!("{}{s}", j.name)))).collect();
    let p = ps.iter().map(|s| format!("p_{}", names.stem(&format!("{}{s}", j.name)))).collect();
    (q, p)
}

/// zyx Euler angles (yaw, pitch, roll) of a rotation R = Rz·Ry·Rx.
fn yaw_pitch_roll(r: &Matrix3<f64>) -> [f64; 3] {
    [r[(1, 0)].atan2(r[(0, 0)]), (-r[(2, 0)]).clamp(-1.0, 1.0).asin(), r[(2, 1)].atan2(r[(2, 2)])]
}

/// The mass properties of an MJCF body in its own frame.
fn body_mass(m: &MjModel, defaults: &Defaults, b: &MjBody) -> Result<MassProperties, MultibodyError> {
    use super::frames::InertiaFromGeom as G;
    let from_geoms = match m.compiler.inertia_from_geom {
        G::Always => true,
        G::Never => false,
        G::Auto => b.inertial.is_none(),
    };
    if !from_geoms {
        return b.inertial.as_ref().map_or(Ok(MassProperties::zero()), |el| inertial(el, &m.compiler));
    }
    let mut parts = Vec::new();
    for g in &b.geoms {
        let attr = |n: &str| defaults.get(&g.el, &g.class, n).map(str::to_string);
        if let GeomMass::Solid(mp) = geom_mass(&g.el, &attr, &m.compiler)? {
            parts.push(mp.placed(&g.frame));
        }
    }
    Ok(MassProperties::combine(&parts))
}

/// One poincare body under construction.
#[derive(Default)]
struct BodyData {
    parts: Vec<MassProperties>,
    outboard: Vec<(u32, Pose)>,
    loc: Option<Loc>,
}

/// Builds the system and the import records.
pub(super) fn assemble(m: &MjModel, defaults: &Defaults) -> Result<UrdfModel, MultibodyError> {
    let nb = m.bodies.len();
    let reference = reference_poses(m);
    // Owners, in preorder (the order of `m.bodies`), and the twists of every moving body.
    let mut owner = vec![Owner { body: 0, pose: Pose::identity() }; nb];
    let mut number = vec![None::<u32>; nb];
    let mut parent_of: BTreeMap<u32, u32> = BTreeMap::new();
    let mut bodies: BTreeMap<u32, BodyData> = BTreeMap::new();
    let mut base_outboard: Vec<(u32, Pose)> = Vec::new();
    let mut twists: BTreeMap<u32, Vec<Vec<Twist>>> = BTreeMap::new();
    let mut next = 1u32;
    for (i, b) in m.bodies.iter().enumerate().skip(1) {
        let up = owner[b.parent];
        let placed = up.pose.compose(&b.pose);
        if b.joints.is_empty() {
            owner[i] = Owner { body: up.body, pose: placed };
            continue;
        }
        let n = next;
        next += 1;
        number[i] = Some(n);
        parent_of.insert(n, up.body);
        let free = b.joints[0].kind == JointType::Free;
        // A free body's frame is placed by its coordinates from the world's origin.
        let at = if free { Pose::identity() } else { placed };
        match bodies.get_mut(&up.body) {
            Some(d) => d.outboard.push((n, at)),
            None => base_outboard.push((n, at)),
        }
        let mut offset = Pose::identity();
        let mut blocks = Vec::new();
        for j in &b.joints {
            let along = |a: &Vector3<f64>| Twist { w: *a, v: j.pos.cross(a) };
            let block: Vec<Twist> = match j.kind {
                JointType::Hinge => vec![along(&j.axis)],
                JointType::Slide => vec![Twist { w: Vector3::zeros(), v: j.axis }],
                JointType::Ball => vec![along(&Vector3::z()), along(&Vector3::y()), along(&Vector3::x())],
                JointType::Free => Vec::new(),
            };
            let moved = block.iter().map(|t| t.moved(&offset)).collect();
            if let [t] = block.as_slice() {
                offset = offset.compose(&t.exp(-j.reference));
            }
            blocks.push(moved);
        }
        twists.insert(n, blocks);
        owner[i] = Owner { body: n, pose: offset };
        bodies.insert(n, BodyData { loc: Some(b.loc.clone()), ..BodyData::default() });
    }
    // Mass: every MJCF body into its owner (the base's need none), scaled by `settotalmass`.
    let mut masses: Vec<Option<MassProperties>> = vec![None; nb];
    for (i, b) in m.bodies.iter().enumerate().skip(1) {
        if owner[i].body != 0 || m.compiler.total_mass.is_some() {
            masses[i] = Some(body_mass(m, defaults, b)?);
        }
    }
    if let Some(total) = m.compiler.total_mass {
        let sum: f64 = masses.iter().flatten().map(|p| p.mass).sum();
        if sum <= 0.0 {
            return Err(m.loc.err("`settotalmass`: the bodies have no mass to scale"));
        }
        let s = total / sum;
        for p in masses.iter_mut().flatten() {
            p.mass *= s;
            p.inertia *= s;
        }
    }
    for (i, mp) in masses.iter().enumerate() {
        if let (Some(mp), Some(d)) = (mp, bodies.get_mut(&owner[i].body)) {
            d.parts.push(mp.placed(&owner[i].pose));
        }
    }
    // Terminal nodes at the frames of merged bodies, after the bodies.
    let mut node = vec![None::<u32>; nb];
    for i in 1..nb {
        if number[i].is_none() {
            node[i] = Some(next);
            match bodies.get_mut(&owner[i].body) {
                Some(d) => d.outboard.push((next, owner[i].pose)),
                None => base_outboard.push((next, owner[i].pose)),
            }
            next += 1;
        }
    }
    let mut builder = MultibodySystem::builder().gravity(m.gravity.map(num));
    for (n, pose) in &base_outboard {
        builder = builder.base_joint_location(*n, v3(&pose.d), orientation(pose));
    }
    // Inputs: one per actuator.
    let mut input_names = Names::default();
    let inputs: Vec<Expr> =
        m.actuators.iter().map(|a| Expr::symbol(&format!("u_{}", input_names.stem(&a.name)))).collect();
    // Joints, forces and records.
    let mut names = Names::default();
    let mut infos = Vec::new();
    let mut initial = Vec::new();
    for (i, b) in m.bodies.iter().enumerate().skip(1) {
        let Some(n) = number[i] else { continue };
        let at_body = |e: MultibodyError| b.loc.err(e.to_string());
        let mut q_all = Vec::new();
        let mut p_all = Vec::new();
        let mut armature = Vec::new();
        let mut forces = Vec::new();
        let mut jb = Joint::builder(n).kind("mjcf");
        let mut free_joint = None;
        for (j, block) in b.joints.iter().zip(&twists[&n]) {
            let (qn, pn) = coordinate_names(&mut names, j);
            let q: Vec<Expr> = qn.iter().map(|s| Expr::symbol(s)).collect();
            let p: Vec<Expr> = pn.iter().map(|s| Expr::symbol(s)).collect();
            if j.kind == JointType::Free {
                let refs: Vec<&str> = qn.iter().map(String::as_str).collect();
                let prefs: Vec<&str> = pn.iter().map(String::as_str).collect();
                let params = JointParams::new(n, &refs, &prefs).with_word("sequence", "zyx");
                free_joint = Some(joint_kind("free", n)?.build(&params).map_err(at_body)?);
                let w = reference[i];
                let angles = yaw_pitch_roll(&w.r);
                for (k, v) in angles.into_iter().chain([w.d.x, w.d.y, w.d.z]).enumerate() {
                    if v != 0.0 {
                        initial.push((q[k], v));
                    }
                }
            } else {
                let h = Matrix::from_fn(6, block.len(), |r, c| block[c].column()[r]);
                jb = jb.simple(h);
            }
            if matches!(j.kind, JointType::Hinge | JointType::Slide) && j.reference != 0.0 {
                initial.push((q[0], j.reference));
            }
            armature.extend(std::iter::repeat_n(num(j.armature), p.len()));
            // Passive forces, then actuators.
            for (k, pk) in p.iter().enumerate() {
                let mut f = Vec::new();
                if m.passive && j.damping != 0.0 {
                    f.push(-num(j.damping) * *pk);
                }
                if m.passive && j.stiffness != 0.0 {
                    f.push(-num(j.stiffness) * (q[k] - num(j.springref)));
                }
                for (a, u) in m.actuators.iter().zip(&inputs).filter(|(a, _)| a.joint == j.id) {
                    let (len, vel) = (num(a.gear) * q[0], num(a.gear) * *pk);
                    let force =
                        num(a.gain) * *u + num(a.bias[0]) + num(a.bias[1]) * len + num(a.bias[2]) * vel;
                    f.push(num(a.gear) * force);
                }
                forces.push(Expr::add_all(f));
            }
            let first_input = m.actuators.iter().zip(&inputs).find(|(a, _)| a.joint == j.id).map(|(_, u)| *u);
            infos.push(UrdfJointInfo {
                name: j.name.clone(),
                kind: match j.kind {
                    JointType::Hinge if j.range.is_some() => UrdfJointKind::Revolute,
                    JointType::Hinge => UrdfJointKind::Continuous,
                    JointType::Slide => UrdfJointKind::Prismatic,
                    JointType::Ball => UrdfJointKind::Ball,
                    JointType::Free => UrdfJointKind::Free,
                },
                parent: Some(m.bodies[b.parent].name.clone()),
                child: b.name.clone(),
                number: Some(n),
                q: q.clone(),
                p: p.clone(),
                input: first_input,
                limits: j.range.map(|[lo, hi]| UrdfLimits {
                    lower: Some(lo),
                    upper: Some(hi),
                    ..UrdfLimits::default()
                }),
                damping: (j.damping != 0.0).then_some(j.damping),
                friction: (j.frictionloss != 0.0).then_some(j.frictionloss),
                mimic: None,
                line: j.loc.line,
            });
            q_all.extend(q);
            p_all.extend(p);
        }
        let joint = match free_joint {
            Some(j) => j,
            None => jb.q(q_all).p(p_all).build().map_err(at_body)?,
        };
        let joint = if armature.iter().any(|a| !a.is_zero()) {
            joint.with_armature(armature).map_err(at_body)?
        } else {
            joint
        };
        joint_kinematics(&joint).map_err(at_body)?;
        builder = builder.joint(joint);
        if forces.iter().any(|f| !f.is_zero()) {
            builder = builder.force(Force::Joint { joint: n, values: forces });
        }
    }
    for (&n, d) in &bodies {
        let mp = MassProperties::combine(&d.parts);
        let mut rb = Body::rigid(n).mass(num(mp.mass)).com(v3(&mp.com)).inertia(m3(&mp.inertia));
        for (o, pose) in &d.outboard {
            rb = rb.outboard_oriented(*o, v3(&pose.d), orientation(pose));
        }
        let built = rb.build().map_err(|e| match &d.loc {
            Some(l) => l.err(e.to_string()),
            None => e,
        })?;
        builder = builder.body(built);
    }
    let has_child: BTreeSet<u32> = parent_of.values().copied().collect();
    for &leaf in bodies.keys().filter(|n| !has_child.contains(n)) {
        let mut chain = Vec::new();
        let mut cur = leaf;
        while cur != 0 {
            chain.push((cur, cur));
            cur = parent_of[&cur];
        }
        chain.reverse();
        builder = builder.chain(&chain);
    }
    let mut system = builder.build().map_err(|e| m.loc.err(e.to_string()))?;
    // Loops.
    let mut loop_names = Names::default();
    for e in &m.equalities {
        let end = |body: usize, frame: &Pose| {
            let p = owner[body].pose.compose(frame);
            LoopEnd { body: owner[body].body, location: v3(&p.d), orientation: Some(m3(&p.r)) }
        };
        let (w1, w2) = (reference[e.body1], reference[e.body2]);
        let (kind, a, b) = if e.weld {
            let on2 = Pose { r: Matrix3::identity(), d: e.anchor };
            let on1 = match &e.relpose {
                Some(rel) => rel.compose(&on2),
                None => w1.inverse().compose(&w2).compose(&on2),
            };
            (LoopKind::Weld, end(e.body1, &on1), end(e.body2, &on2))
        } else {
            let on1 = Pose { r: Matrix3::identity(), d: e.anchor };
            let on2 = Pose { r: Matrix3::identity(), d: w2.inverse().compose(&w1).compose(&on1).d };
            (LoopKind::Point, end(e.body1, &on1), end(e.body2, &on2))
        };
        if a.body == b.body {
            return Err(e.loc.err("both bodies move together (no joint between them): nothing to constrain"));
        }
        let closure = Loop::new(&loop_names.stem(&e.name), kind, a, b);
        system =
            system.with_constraints(vec![Constraint::Loop(closure)]).map_err(|x| e.loc.err(x.to_string()))?;
    }
    if !m.equalities.is_empty() {
        system = system.with_dependent_rows(DependentRows::Drop);
    }
    let links = m
        .bodies
        .iter()
        .enumerate()
        .map(|(i, b)| UrdfLinkInfo {
            name: b.name.clone(),
            body: owner[i].body,
            node: node[i],
            position: owner[i].pose.d.into(),
            rotation: std::array::from_fn(|r| std::array::from_fn(|c| owner[i].pose.r[(r, c)])),
            line: b.loc.line,
        })
        .collect();
    Ok(UrdfModel {
        name: m.name.clone(),
        system,
        parameters: Vec::new(),
        joints: infos,
        links,
        inputs,
        initial,
    })
}

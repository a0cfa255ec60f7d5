//! The system from the checked tree: one body per link reached through a revolute,
//! continuous or prismatic joint (or the root link under a floating base), links behind fixed
//! joints merged into the body they hang from, joint placements composed through the merged
//! links, actuator inputs on every moving joint. Everything goes through the crate's builders,
//! so the TOML reader's validation applies unchanged.

use std::collections::BTreeMap;

use nalgebra::{Matrix3, Vector3};
use poincare_cas::Expr;

use super::info::{UrdfJointInfo, UrdfJointKind, UrdfLinkInfo, UrdfModel, UrdfOptions};
use super::names::{FLOATING_BASE_P, FLOATING_BASE_Q, Names};
use super::spatial::{MassProperties, Pose};
use super::tree::Tree;
use super::xml::RobotElem;
use crate::body::Body;
use crate::error::MultibodyError;
use crate::joint::Joint;
use crate::joint_kind::{JointParams, joint_kind};
use crate::joint_kinematics::joint_kinematics;
use crate::system::{Force, MultibodySystem};

/// The name of the floating base's record in [`UrdfModel::joints`].
pub(super) const FLOATING_BASE: &str = "floating_base";

/// A URDF number as a float literal.
fn num(x: f64) -> Expr {
    Expr::float(x)
}

fn v3(v: &Vector3<f64>) -> [Expr; 3] {
    [num(v.x), num(v.y), num(v.z)]
}

fn m3(m: &Matrix3<f64>) -> [[Expr; 3]; 3] {
    std::array::from_fn(|i| std::array::from_fn(|k| num(m[(i, k)])))
}

/// A frame placed on a body: a joint location or a terminal node.
struct Placement {
    number: u32,
    pose: Pose,
}

#[derive(Default)]
struct BodyData {
    parts: Vec<MassProperties>,
    outboard: Vec<Placement>,
    line: usize,
}

pub(super) fn assemble(
    robot: &RobotElem,
    tree: &Tree,
    options: &UrdfOptions,
) -> Result<UrdfModel, MultibodyError> {
    let nl = robot.links.len();
    // Coordinate stems in file order.
    let mut names = Names::default();
    let stems: Vec<Option<String>> =
        robot.joints.iter().map(|j| (j.kind != UrdfJointKind::Fixed).then(|| names.stem(&j.name))).collect();
    // Preorder walk: bodies are numbered as they are reached.
    let mut bodies: BTreeMap<u32, BodyData> = BTreeMap::new();
    let mut base_outboard: Vec<Placement> = Vec::new();
    let mut parent: BTreeMap<u32, u32> = BTreeMap::new();
    let mut joint_number: Vec<Option<u32>> = vec![None; robot.joints.len()];
    let mut link_place: Vec<(u32, Pose, bool)> = vec![(0, Pose::identity(), false); nl];
    let root_owner = u32::from(options.floating_base);
    if options.floating_base {
        bodies.insert(1, BodyData { line: robot.links[tree.root].line, ..BodyData::default() });
        parent.insert(1, 0);
    }
    let mut next = root_owner + 1;
    // (link, body it hangs from, pose in that body, joint it hangs by)
    let mut stack: Vec<(usize, u32, Pose, Option<usize>)> =
        vec![(tree.root, root_owner, Pose::identity(), None)];
    while let Some((l, from, pose, via)) = stack.pop() {
        let (owner, pose, merged) = match via {
            Some(ji) if robot.joints[ji].kind != UrdfJointKind::Fixed => {
                let b = next;
                next += 1;
                joint_number[ji] = Some(b);
                let place = Placement { number: b, pose };
                match bodies.get_mut(&from) {
                    Some(d) => d.outboard.push(place),
                    None => base_outboard.push(place),
                }
                bodies.insert(b, BodyData { line: robot.links[l].line, ..BodyData::default() });
                parent.insert(b, from);
                (b, Pose::identity(), false)
            }
            Some(_) => (from, pose, true),
            None => (from, pose, false),
        };
        link_place[l] = (owner, pose, merged);
        if let Some(d) = bodies.get_mut(&owner) {
            d.parts.push(robot.links[l].mass.placed(&pose));
        }
        for &ji in tree.children[l].iter().rev() {
            stack.push((tree.child[ji], owner, pose.compose(&robot.joints[ji].origin), Some(ji)));
        }
    }
    // Terminal nodes for merged links, numbered after the bodies in link order.
    let mut link_node: Vec<Option<u32>> = vec![None; nl];
    for (l, (owner, pose, merged)) in link_place.iter().enumerate() {
        if *merged {
            link_node[l] = Some(next);
            let place = Placement { number: next, pose: *pose };
            match bodies.get_mut(owner) {
                Some(d) => d.outboard.push(place),
                None => base_outboard.push(place),
            }
            next += 1;
        }
    }
    let locate = |line: usize| move |e: MultibodyError| MultibodyError::At { line, source: Box::new(e) };
    let mut b = MultibodySystem::builder().gravity(options.gravity.map(num));
    for p in &base_outboard {
        b = b.base_joint_location(p.number, v3(&p.pose.d), orientation(&p.pose));
    }
    // Joints and their records.
    let mut infos = Vec::new();
    let mut joint_lines: BTreeMap<u32, usize> = BTreeMap::new();
    if options.floating_base {
        let params = JointParams::new(1, &FLOATING_BASE_Q, &FLOATING_BASE_P).with_word("sequence", "zyx");
        b = b.joint(joint_kind("free", 1)?.build(&params)?);
        infos.push(UrdfJointInfo {
            name: FLOATING_BASE.into(),
            kind: UrdfJointKind::FloatingBase,
            parent: None,
            child: robot.links[tree.root].name.clone(),
            number: Some(1),
            q: params.q,
            p: params.p,
            input: None,
            limits: None,
            damping: None,
            friction: None,
            mimic: None,
            line: 0,
        });
    }
    for (ji, j) in robot.joints.iter().enumerate() {
        let (mut q, mut p, mut input) = (Vec::new(), Vec::new(), None);
        if let (Some(n), Some(stem)) = (joint_number[ji], &stems[ji]) {
            let (qn, pn, tn) = (format!("q_{stem}"), format!("p_{stem}"), format!("tau_{stem}"));
            let axis = j.axis.map(num);
            let joint = match j.kind {
                UrdfJointKind::Prismatic => Joint::prismatic(n, axis, &qn, &pn),
                _ => Joint::revolute(n, axis, &qn, &pn),
            }
            .map_err(locate(j.line))?;
            let t = Expr::symbol(&tn);
            b = b.joint(joint).force(Force::Joint { joint: n, values: vec![t] });
            joint_lines.insert(n, j.line);
            (q, p, input) = (vec![Expr::symbol(&qn)], vec![Expr::symbol(&pn)], Some(t));
        }
        infos.push(UrdfJointInfo {
            name: j.name.clone(),
            kind: j.kind,
            parent: Some(j.parent.clone()),
            child: j.child.clone(),
            number: joint_number[ji],
            q,
            p,
            input,
            limits: j.limits,
            damping: j.damping,
            friction: j.friction,
            mimic: j.mimic.clone(),
            line: j.line,
        });
    }
    // Bodies.
    for (&n, d) in &bodies {
        let mp = MassProperties::combine(&d.parts);
        let mut rb = Body::rigid(n).mass(num(mp.mass)).com(v3(&mp.com)).inertia(m3(&mp.inertia));
        for o in &d.outboard {
            rb = rb.outboard_oriented(o.number, v3(&o.pose.d), orientation(&o.pose));
        }
        b = b.body(rb.build().map_err(locate(d.line))?);
    }
    // One chain per leaf body, in body order (which keeps the preorder as the coordinate order).
    let has_child: std::collections::BTreeSet<u32> = parent.values().copied().collect();
    for &leaf in bodies.keys().filter(|n| !has_child.contains(n)) {
        let mut chain = Vec::new();
        let mut cur = leaf;
        while cur != 0 {
            chain.push((cur, cur));
            cur = parent[&cur];
        }
        chain.reverse();
        b = b.chain(&chain);
    }
    let line_of = |e: &MultibodyError| -> Option<usize> {
        use MultibodyError as E;
        match e {
            E::JointDimensions { joint, .. }
            | E::JointMapRows { joint, .. }
            | E::JointMapRank { joint, .. }
            | E::NotSimple { joint, .. }
            | E::SingularJoint { joint }
            | E::JointParameter { joint, .. } => joint_lines.get(joint).copied(),
            E::BodyData { body, .. } | E::NotSymmetric { body, .. } => bodies.get(body).map(|d| d.line),
            _ => None,
        }
    };
    let locate_any = |e: MultibodyError| match line_of(&e) {
        Some(line) => MultibodyError::At { line, source: Box::new(e) },
        None => MultibodyError::At { line: robot.line, source: Box::new(e) },
    };
    let system = b.build().map_err(locate_any)?;
    for j in system.joints.values() {
        joint_kinematics(j).map_err(locate_any)?;
    }
    let links = robot
        .links
        .iter()
        .enumerate()
        .map(|(l, link)| {
            let (body, pose, _) = link_place[l];
            UrdfLinkInfo {
                name: link.name.clone(),
                body,
                node: link_node[l],
                position: pose.d.into(),
                rotation: std::array::from_fn(|i| std::array::from_fn(|k| pose.r[(i, k)])),
                line: link.line,
            }
        })
        .collect();
    let by_p: rustc_hash::FxHashMap<Expr, Expr> =
        infos.iter().filter_map(|j| Some((*j.p.first()?, j.input?))).collect();
    let inputs = system.p().iter().filter_map(|p| by_p.get(p).copied()).collect();
    Ok(UrdfModel {
        name: robot.name.clone(),
        system,
        parameters: Vec::new(),
        joints: infos,
        links,
        inputs,
        initial: Vec::new(),
    })
}

/// The joint frame's axes as columns, `None` for the identity (axes parallel to the body's).
fn orientation(p: &Pose) -> Option<[[Expr; 3]; 3]> {
    (p.r != Matrix3::identity()).then(|| m3(&p.r))
}

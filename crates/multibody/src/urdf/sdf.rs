//! SDF import (documented in `docs/model-format.md`, "SDF import"): an SDF 1.4–1.6 `<model>`
//! becomes the URDF importer's records, the spanning tree is chosen breadth-first from the root
//! link, and the joints that close loops become [`Loop`]s.
//!
//! SDF 1.6 gives each link's pose in the model frame and each joint's pose in its child link
//! frame; URDF gives each joint's pose in its parent link frame, and its child link frame is the
//! joint frame. So every link reached through a moving joint gets, for the assembler, the frame
//! of that joint (`X_MC · X_CJ`), its mass properties are moved into that frame, and each tree
//! joint's origin is the child's frame in the parent's (`U_P⁻¹ · U_C`). After assembly the link
//! records ([`UrdfLinkInfo`](super::UrdfLinkInfo)) are moved back onto the SDF link frames.

#[path = "sdf_xml.rs"]
mod sdf_xml;

use std::collections::{BTreeMap, VecDeque};
use std::path::Path;

use nalgebra::{Matrix3, Vector3};
use poincare_cas::Expr;
use poincare_cas::fixed::Mat3;

use self::sdf_xml::{SdfJointType, SdfLink, SdfModel, read_model};
use super::errors::{Subject, UrdfErrorKind as K, urdf_error};
use super::info::{UrdfJointKind, UrdfModel, UrdfOptions};
use super::names::Names;
use super::spatial::{MassProperties, Pose};
use super::xml::{JointElem, LinkElem, RobotElem};
use super::{assemble, tree};
use crate::error::MultibodyError;
use crate::loops::{Loop, LoopEnd, LoopKind};
use crate::system::{Constraint, DependentRows};

/// The link name SDF reserves for the world.
const WORLD: &str = "world";

/// Reads an SDF file (see [`parse_sdf_model`]).
///
/// # Errors
/// [`MultibodyError::Io`], or any error of [`parse_sdf_model`].
pub fn load_sdf_model(path: &Path, options: &UrdfOptions) -> Result<UrdfModel, MultibodyError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| MultibodyError::Io { path: path.to_path_buf(), source: e.into() })?;
    parse_sdf_model(&text, options)
}

/// Parses SDF text: one `<model>` of `<sdf version="1.4">` to `"1.6"` (poses relative to the
/// model frame for links and to the child link frame for joints, `<axis><xyz>` in the joint
/// frame), imported as [`parse_urdf_model`](super::parse_urdf_model) imports a URDF robot.
///
/// - The spanning tree is found breadth-first from the root link (the one link that is no
///   joint's child), joints in file order; a joint whose child is already reached closes a loop.
///   A `ball` loop joint becomes a [`LoopKind::Point`] closure, a `revolute` (or `continuous`)
///   one a [`LoopKind::Revolute`] closure whose frames have their z axis along the joint axis.
///   Frame `a` is on the parent link, frame `b` on the child link, both at the joint frame.
///   The loop is named after the joint (characters other than ASCII letters, digits and `_`
///   become `_`).
/// - Tree joints are `revolute`, `continuous`, `prismatic` or `fixed` (a `ball` joint in the
///   tree is refused). [`UrdfModel::joints`] records the tree joints; loop joints are the
///   system's loops.
/// - The base frame is the root link's frame; a joint whose parent is `world` (and no link of
///   that name exists) hangs from a massless link `world` at the model frame, which is then the
///   root.
/// - Constraint rows that depend on the others are dropped ([`DependentRows::Drop`]): a planar
///   loop closed by a ball joint has such a row.
/// - `<inertial>` defaults as in SDF (mass 1, unit inertia); `<limit>`, `<damping>` and
///   `<friction>` are recorded in [`UrdfJointInfo`](super::UrdfJointInfo).
///
/// # Errors
/// [`MultibodyError::UrdfXml`] for text that is not XML, [`MultibodyError::Urdf`] naming the
/// element and its line for structures that are not imported (`<world>`, nested `<model>`,
/// `<include>`, `<frame>`, `relative_to`, `expressed_in`, `use_parent_model_frame` true, other
/// versions, other joint types, a `ball` tree joint, a `prismatic` or `fixed` loop joint), and
/// the URDF importer's and the loops' validation errors, located at the element's line.
///
/// # Example
/// ```
/// use poincare_multibody::{UrdfOptions, parse_sdf_model};
/// let sdf = r#"<sdf version="1.6"><model name="pendulum">
///   <link name="base"/>
///   <link name="rod"><pose>0 0 -1 0 0 0</pose>
///     <inertial><mass>2</mass><inertia><ixx>0.1</ixx><iyy>0.1</iyy><izz>0.01</izz></inertia></inertial>
///   </link>
///   <joint name="hinge" type="revolute"><parent>base</parent><child>rod</child>
///     <pose>0 0 1 0 0 0</pose><axis><xyz>0 1 0</xyz></axis></joint>
/// </model></sdf>"#;
/// let robot = parse_sdf_model(sdf, &UrdfOptions::default()).unwrap();
/// assert_eq!(robot.system.q()[0].to_string(), "q_hinge");
/// assert_eq!(robot.link("rod").unwrap().position, [0.0, 0.0, -1.0]);
/// ```
pub fn parse_sdf_model(text: &str, options: &UrdfOptions) -> Result<UrdfModel, MultibodyError> {
    let mut model = read_model(text)?;
    add_world(&mut model, options)?;
    let (tree_joints, loop_joints) = spanning_tree(&model)?;
    let index: BTreeMap<&str, usize> =
        model.links.iter().enumerate().map(|(i, l)| (l.name.as_str(), i)).collect();
    // The assembler's frame of every link: the joint frame of its tree joint when that moves.
    let mut frame: Vec<Pose> = model.links.iter().map(|l| l.pose).collect();
    for &ji in &tree_joints {
        let j = &model.joints[ji];
        if j.kind != SdfJointType::Fixed {
            let c = index[j.child.as_str()];
            frame[c] = model.links[c].pose.compose(&j.pose);
        }
    }
    let links = model
        .links
        .iter()
        .zip(&frame)
        .map(|(l, u)| LinkElem {
            name: l.name.clone(),
            line: l.line,
            mass: l.mass.placed(&u.inverse().compose(&l.pose)),
        })
        .collect();
    let mut joints = Vec::with_capacity(tree_joints.len());
    for &ji in &tree_joints {
        let j = &model.joints[ji];
        let s = Subject::Joint(&j.name);
        let kind = match j.kind {
            SdfJointType::Revolute => UrdfJointKind::Revolute,
            SdfJointType::Continuous => UrdfJointKind::Continuous,
            SdfJointType::Prismatic => UrdfJointKind::Prismatic,
            SdfJointType::Fixed => UrdfJointKind::Fixed,
            SdfJointType::Ball => {
                return Err(urdf_error(
                    K::UnsupportedJoint,
                    j.line,
                    s,
                    format!(
                        "a `ball` joint in the spanning tree is not imported (link `{}` is reached \
                         through it first); ball joints are imported as loop closures only",
                        j.child
                    ),
                ));
            }
        };
        let (p, c) = (index[j.parent.as_str()], index[j.child.as_str()]);
        joints.push(JointElem {
            name: j.name.clone(),
            line: j.line,
            kind,
            parent: j.parent.clone(),
            child: j.child.clone(),
            origin: frame[p].inverse().compose(&frame[c]),
            axis: joint_axis(&model.links[c], j),
            limits: j.limits,
            damping: j.damping,
            friction: j.friction,
            mimic: None,
        });
    }
    let robot = RobotElem { name: model.name.clone(), line: model.line, links, joints };
    let tree = tree::tree(&robot)?;
    let mut out = assemble::assemble(&robot, &tree, options)?;
    // Link records onto the SDF link frames.
    for (info, (l, u)) in out.links.iter_mut().zip(model.links.iter().zip(&frame)) {
        let in_body =
            Pose { r: Matrix3::from_fn(|i, k| info.rotation[i][k]), d: Vector3::from(info.position) };
        let p = in_body.compose(&u.inverse().compose(&l.pose));
        info.position = p.d.into();
        info.rotation = std::array::from_fn(|i| std::array::from_fn(|k| p.r[(i, k)]));
    }
    // Loops.
    let mut names = Names::default();
    let mut system = out.system;
    for &ji in &loop_joints {
        let j = &model.joints[ji];
        let kind = match j.kind {
            SdfJointType::Ball => LoopKind::Point,
            SdfJointType::Revolute | SdfJointType::Continuous => LoopKind::Revolute,
            other => {
                return Err(urdf_error(
                    K::UnsupportedJoint,
                    j.line,
                    Subject::Joint(&j.name),
                    format!(
                        "a `{}` joint closes a loop (link `{}` is already reached); loop joints are \
                         imported if `ball`, `revolute` or `continuous`",
                        other.name(),
                        j.child
                    ),
                ));
            }
        };
        let (p, c) = (index[j.parent.as_str()], index[j.child.as_str()]);
        let joint_in_model = model.links[c].pose.compose(&j.pose);
        // Loop frames: the joint frame, turned so that z is the axis for a revolute closure.
        let turn = match kind {
            LoopKind::Revolute => {
                Pose { r: z_along(&Vector3::from(joint_axis(&model.links[c], j))), d: Vector3::zeros() }
            }
            _ => Pose::identity(),
        };
        let on_parent = model.links[p].pose.inverse().compose(&joint_in_model).compose(&turn);
        let on_child = j.pose.compose(&turn);
        let end = |link: usize, offset: &Pose| {
            let info = &out.links[link];
            let in_body =
                Pose { r: Matrix3::from_fn(|i, k| info.rotation[i][k]), d: Vector3::from(info.position) };
            let e = in_body.compose(offset);
            LoopEnd {
                body: info.body,
                location: [e.d.x, e.d.y, e.d.z].map(Expr::float),
                orientation: Some(mat3(&e.r)),
            }
        };
        let closure = Loop::new(&names.stem(&j.name), kind, end(p, &on_parent), end(c, &on_child));
        system = system
            .with_constraints(vec![Constraint::Loop(closure)])
            .map_err(|e| MultibodyError::At { line: j.line, source: Box::new(e) })?;
    }
    out.system = system.with_dependent_rows(DependentRows::Drop);
    Ok(out)
}

/// A joint from `world` hangs from a massless link `world` at the model frame (added first).
fn add_world(model: &mut SdfModel, options: &UrdfOptions) -> Result<(), MultibodyError> {
    if model.links.iter().any(|l| l.name == WORLD) {
        return Ok(());
    }
    if let Some(j) = model.joints.iter().find(|j| j.child == WORLD) {
        return Err(urdf_error(
            K::Malformed,
            j.line,
            Subject::Joint(&j.name),
            "the world cannot be a child link",
        ));
    }
    if let Some(j) = model.joints.iter().find(|j| j.parent == WORLD) {
        if options.floating_base {
            return Err(urdf_error(
                K::Malformed,
                j.line,
                Subject::Joint(&j.name),
                "it attaches the model to the world, which UrdfOptions::floating_base would set free",
            ));
        }
        let line = model.line;
        model.links.insert(
            0,
            SdfLink { name: WORLD.into(), line, pose: Pose::identity(), mass: MassProperties::zero() },
        );
    }
    Ok(())
}

/// The tree joints and the loop joints (each in file order): breadth-first from the root link,
/// a joint whose child is already reached closes a loop.
fn spanning_tree(model: &SdfModel) -> Result<(Vec<usize>, Vec<usize>), MultibodyError> {
    let index: BTreeMap<&str, usize> =
        model.links.iter().enumerate().map(|(i, l)| (l.name.as_str(), i)).collect();
    let n = model.links.len();
    let mut out: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut is_child = vec![false; n];
    for (ji, j) in model.joints.iter().enumerate() {
        let find = |name: &str, role: &str| {
            index.get(name).copied().ok_or_else(|| {
                urdf_error(
                    K::MissingLink,
                    j.line,
                    Subject::Joint(&j.name),
                    format!("its {role} link `{name}` is not defined"),
                )
            })
        };
        let (p, c) = (find(&j.parent, "parent")?, find(&j.child, "child")?);
        out[p].push(ji);
        is_child[c] = true;
    }
    let roots: Vec<usize> = (0..n).filter(|&l| !is_child[l]).collect();
    let root = match roots.as_slice() {
        [r] => *r,
        [] if n == 0 => {
            return Err(urdf_error(K::NoRoot, model.line, Subject::Robot, "the model has no links"));
        }
        [] => {
            return Err(urdf_error(
                K::NoRoot,
                model.line,
                Subject::Robot,
                "every link is the child of a joint, so there is no root link",
            ));
        }
        [a, b, ..] => {
            let (la, lb) = (&model.links[*a], &model.links[*b]);
            return Err(urdf_error(
                K::SeveralRoots,
                lb.line,
                Subject::Link(&lb.name),
                format!("it and link `{}` are both no joint's child: a model has one root link", la.name),
            ));
        }
    };
    let mut reached = vec![false; n];
    reached[root] = true;
    let (mut tree, mut loops) = (Vec::new(), Vec::new());
    let mut queue = VecDeque::from([root]);
    while let Some(l) = queue.pop_front() {
        for &ji in &out[l] {
            let c = index[model.joints[ji].child.as_str()];
            if reached[c] {
                loops.push(ji);
            } else {
                reached[c] = true;
                tree.push(ji);
                queue.push_back(c);
            }
        }
    }
    if let Some(l) = (0..n).find(|&l| !reached[l]) {
        let link = &model.links[l];
        return Err(urdf_error(
            K::Cycle,
            link.line,
            Subject::Link(&link.name),
            format!("it is not reached from the root link `{}`", model.links[root].name),
        ));
    }
    tree.sort_unstable();
    loops.sort_unstable();
    Ok((tree, loops))
}

/// The joint's unit axis in the joint frame.
fn joint_axis(child: &SdfLink, j: &sdf_xml::SdfJoint) -> [f64; 3] {
    if j.axis_in_model {
        let r = child.pose.compose(&j.pose).r;
        (r.transpose() * Vector3::from(j.axis)).normalize().into()
    } else {
        j.axis
    }
}

/// `p⁻¹`.
/// A rotation whose z column is the unit vector `z` (the identity for `z = e_z`).
fn z_along(z: &Vector3<f64>) -> Matrix3<f64> {
    if (z - Vector3::z()).norm() == 0.0 {
        return Matrix3::identity();
    }
    let e = if z.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
    let x = (e - z * e.dot(z)).normalize();
    let y = z.cross(&x);
    Matrix3::from_columns(&[x, y, *z])
}

fn mat3(m: &Matrix3<f64>) -> Mat3 {
    std::array::from_fn(|i| std::array::from_fn(|k| Expr::float(m[(i, k)])))
}

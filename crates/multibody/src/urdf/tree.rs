//! The kinematic tree of a URDF robot: every joint's links exist, every link has at most one
//! parent joint, exactly one link (the root) has none, and every link is reached from it.

use std::collections::BTreeMap;

use super::errors::{Subject, UrdfErrorKind as K, urdf_error};
use super::xml::RobotElem;
use crate::error::MultibodyError;

/// The tree, by indices into the robot's links and joints.
pub(super) struct Tree {
    pub root: usize,
    /// Per link, the joints whose parent it is, in file order.
    pub children: Vec<Vec<usize>>,
    /// Per joint, its child link.
    pub child: Vec<usize>,
}

/// Checks the topology and builds the tree.
pub(super) fn tree(robot: &RobotElem) -> Result<Tree, MultibodyError> {
    let index: BTreeMap<&str, usize> =
        robot.links.iter().enumerate().map(|(i, l)| (l.name.as_str(), i)).collect();
    let n = robot.links.len();
    let mut children = vec![Vec::new(); n];
    let mut parent_joint: Vec<Option<usize>> = vec![None; n];
    let mut child = Vec::with_capacity(robot.joints.len());
    for (ji, j) in robot.joints.iter().enumerate() {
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
        if let Some(other) = parent_joint[c] {
            return Err(urdf_error(
                K::SeveralParents,
                j.line,
                Subject::Link(&j.child),
                format!("it is the child of joint `{}` and of joint `{}`", robot.joints[other].name, j.name),
            ));
        }
        parent_joint[c] = Some(ji);
        children[p].push(ji);
        child.push(c);
    }
    let roots: Vec<usize> = (0..n).filter(|&l| parent_joint[l].is_none()).collect();
    let root = match roots.as_slice() {
        [] if n == 0 => return Err(urdf_error(K::NoRoot, robot.line, Subject::Robot, "no links")),
        [] => {
            let j = &robot.joints[parent_joint[0].unwrap_or_default()];
            return Err(urdf_error(
                K::NoRoot,
                j.line,
                Subject::Joint(&j.name),
                "every link is the child of a joint, so there is no root link (the joints form a cycle)",
            ));
        }
        [r] => *r,
        [a, b, ..] => {
            let (la, lb) = (&robot.links[*a], &robot.links[*b]);
            return Err(urdf_error(
                K::SeveralRoots,
                lb.line,
                Subject::Link(&lb.name),
                format!(
                    "it and link `{}` both have no parent joint: a URDF robot has one root link",
                    la.name
                ),
            ));
        }
    };
    let mut reached = vec![false; n];
    let mut stack = vec![root];
    while let Some(l) = stack.pop() {
        reached[l] = true;
        stack.extend(children[l].iter().map(|&j| child[j]));
    }
    if let Some(l) = (0..n).find(|&l| !reached[l]) {
        let j = &robot.joints[parent_joint[l].unwrap_or_default()];
        return Err(urdf_error(
            K::Cycle,
            j.line,
            Subject::Joint(&j.name),
            format!("it closes a loop: link `{}` is not reached from the root link", robot.links[l].name),
        ));
    }
    Ok(Tree { root, children, child })
}

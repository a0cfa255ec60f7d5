//! Reading the URDF XML into plain records: links with their mass properties in the link
//! frame, joints with their type, links, origin, unit axis and metadata. Visuals, collisions,
//! materials, transmissions and `<gazebo>` tags are skipped. Every number is checked to be
//! finite and every mistake names the link or joint and the line.

use std::collections::BTreeSet;

use nalgebra::{Matrix3, Vector3};
use roxmltree::{Document, Node};

use super::errors::{Subject, UrdfErrorKind as K, urdf_error};
use super::info::{UrdfJointKind, UrdfLimits, UrdfMimic, UrdfOptions};
use super::spatial::{MassProperties, Pose, check_inertia, symmetric};
use crate::error::MultibodyError;

/// A `<link>`.
#[derive(Clone, Debug)]
pub(super) struct LinkElem {
    pub name: String,
    pub line: usize,
    /// Mass properties in the link frame (zero without `<inertial>`).
    pub mass: MassProperties,
}

/// A `<joint>`.
#[derive(Clone, Debug)]
pub(super) struct JointElem {
    pub name: String,
    pub line: usize,
    pub kind: UrdfJointKind,
    pub parent: String,
    pub child: String,
    pub origin: Pose,
    /// Unit axis in the joint frame (x when not given).
    pub axis: [f64; 3],
    pub limits: Option<UrdfLimits>,
    pub damping: Option<f64>,
    pub friction: Option<f64>,
    pub mimic: Option<UrdfMimic>,
}

/// The `<robot>`.
#[derive(Clone, Debug)]
pub(super) struct RobotElem {
    pub name: String,
    pub line: usize,
    pub links: Vec<LinkElem>,
    pub joints: Vec<JointElem>,
}

/// Parses the text.
pub(super) fn read_robot(text: &str, options: &UrdfOptions) -> Result<RobotElem, MultibodyError> {
    let doc = Document::parse(text)
        .map_err(|e| MultibodyError::UrdfXml { line: e.pos().row as usize, source: e })?;
    let r = Reader { doc: &doc };
    let root = doc.root_element();
    if root.tag_name().name() != "robot" {
        return Err(urdf_error(
            K::Malformed,
            r.line(root),
            Subject::Robot,
            format!("the root element is <{}>, not <robot>", root.tag_name().name()),
        ));
    }
    let mut robot = RobotElem {
        name: root.attribute("name").unwrap_or_default().to_string(),
        line: r.line(root),
        links: Vec::new(),
        joints: Vec::new(),
    };
    let (mut link_names, mut joint_names) = (BTreeSet::new(), BTreeSet::new());
    for n in root.children().filter(Node::is_element) {
        match n.tag_name().name() {
            "link" => {
                let link = r.link(n)?;
                if !link_names.insert(link.name.clone()) {
                    return Err(r.err(
                        K::Malformed,
                        n,
                        Subject::Link(&link.name),
                        "a second link of this name",
                    ));
                }
                robot.links.push(link);
            }
            "joint" => {
                let joint = r.joint(n, options)?;
                if !joint_names.insert(joint.name.clone()) {
                    return Err(r.err(
                        K::Malformed,
                        n,
                        Subject::Joint(&joint.name),
                        "a second joint of this name",
                    ));
                }
                robot.joints.push(joint);
            }
            _ => {}
        }
    }
    Ok(robot)
}

struct Reader<'d, 'i> {
    doc: &'d Document<'i>,
}

impl Reader<'_, '_> {
    fn line(&self, n: Node<'_, '_>) -> usize {
        self.doc.text_pos_at(n.range().start).row as usize
    }

    fn err(
        &self,
        kind: K,
        n: Node<'_, '_>,
        subject: Subject<'_>,
        detail: impl Into<String>,
    ) -> MultibodyError {
        urdf_error(kind, self.line(n), subject, detail)
    }

    fn name(&self, n: Node<'_, '_>, what: &str) -> Result<String, MultibodyError> {
        match n.attribute("name") {
            Some(s) if !s.trim().is_empty() => Ok(s.to_string()),
            _ => Err(self.err(K::Malformed, n, Subject::Robot, format!("a <{what}> without a name"))),
        }
    }

    /// The numbers of attribute `attr` of `n` (whitespace separated), `count` of them.
    fn numbers(
        &self,
        n: Node<'_, '_>,
        attr: &str,
        count: usize,
        subject: Subject<'_>,
    ) -> Result<Option<Vec<f64>>, MultibodyError> {
        let Some(text) = n.attribute(attr) else { return Ok(None) };
        let what = format!("<{} {attr}=\"{text}\">", n.tag_name().name());
        let vals: Vec<f64> = text
            .split_whitespace()
            .map(|t| t.parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| self.err(K::Number, n, subject, format!("{what}: not a list of numbers")))?;
        if vals.len() != count {
            return Err(self.err(K::Number, n, subject, format!("{what}: expected {count} numbers")));
        }
        if vals.iter().any(|x| !x.is_finite()) {
            return Err(self.err(K::Number, n, subject, format!("{what}: NaN or infinite number")));
        }
        Ok(Some(vals))
    }

    fn vec3(
        &self,
        n: Node<'_, '_>,
        attr: &str,
        subject: Subject<'_>,
    ) -> Result<Option<[f64; 3]>, MultibodyError> {
        Ok(self.numbers(n, attr, 3, subject)?.map(|v| [v[0], v[1], v[2]]))
    }

    fn scalar(
        &self,
        n: Node<'_, '_>,
        attr: &str,
        subject: Subject<'_>,
    ) -> Result<Option<f64>, MultibodyError> {
        Ok(self.numbers(n, attr, 1, subject)?.map(|v| v[0]))
    }

    fn need_scalar(&self, n: Node<'_, '_>, attr: &str, subject: Subject<'_>) -> Result<f64, MultibodyError> {
        self.scalar(n, attr, subject)?.ok_or_else(|| {
            self.err(K::Malformed, n, subject, format!("<{}> needs `{attr}`", n.tag_name().name()))
        })
    }

    /// The pose of an optional `<origin>` child.
    fn origin(&self, parent: Node<'_, '_>, subject: Subject<'_>) -> Result<Pose, MultibodyError> {
        match child(parent, "origin") {
            None => Ok(Pose::identity()),
            Some(o) => {
                let xyz = self.vec3(o, "xyz", subject)?.unwrap_or_default();
                let rpy = self.vec3(o, "rpy", subject)?.unwrap_or_default();
                Ok(Pose::from_xyz_rpy(xyz, rpy))
            }
        }
    }

    fn link(&self, n: Node<'_, '_>) -> Result<LinkElem, MultibodyError> {
        let name = self.name(n, "link")?;
        let s = Subject::Link(&name);
        let mass = match child(n, "inertial") {
            None => MassProperties::zero(),
            Some(inertial) => self.inertial(inertial, s)?,
        };
        Ok(LinkElem { name: name.clone(), line: self.line(n), mass })
    }

    /// `<inertial>`: com at the origin's xyz, inertia `R I Rᵀ` in link axes.
    fn inertial(&self, n: Node<'_, '_>, s: Subject<'_>) -> Result<MassProperties, MultibodyError> {
        let pose = self.origin(n, s)?;
        let m = child(n, "mass").ok_or_else(|| self.err(K::Malformed, n, s, "<inertial> needs <mass>"))?;
        let mass = self.need_scalar(m, "value", s)?;
        if mass < 0.0 {
            return Err(self.err(K::Inertia, m, s, format!("negative mass {mass}")));
        }
        let i =
            child(n, "inertia").ok_or_else(|| self.err(K::Malformed, n, s, "<inertial> needs <inertia>"))?;
        let mut e = [0.0; 6];
        for (k, attr) in ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"].iter().enumerate() {
            e[k] = self.need_scalar(i, attr, s)?;
        }
        let inertia = Matrix3::new(e[0], e[1], e[2], e[1], e[3], e[4], e[2], e[4], e[5]);
        check_inertia(&inertia, mass, &pose.d).map_err(|why| self.err(K::Inertia, i, s, why))?;
        Ok(MassProperties { mass, com: pose.d, inertia: symmetric(&(pose.r * inertia * pose.r.transpose())) })
    }

    fn joint(&self, n: Node<'_, '_>, options: &UrdfOptions) -> Result<JointElem, MultibodyError> {
        let name = self.name(n, "joint")?;
        let s = Subject::Joint(&name);
        let ty =
            n.attribute("type").ok_or_else(|| self.err(K::Malformed, n, s, "a <joint> without a type"))?;
        let kind = match ty {
            "revolute" => UrdfJointKind::Revolute,
            "continuous" => UrdfJointKind::Continuous,
            "prismatic" => UrdfJointKind::Prismatic,
            "fixed" => UrdfJointKind::Fixed,
            "floating" => {
                return Err(self.err(
                    K::UnsupportedJoint,
                    n,
                    s,
                    "type `floating` is not imported; a floating root is UrdfOptions::floating_base",
                ));
            }
            "planar" => {
                return Err(self.err(K::UnsupportedJoint, n, s, "type `planar` is not imported"));
            }
            other => {
                return Err(self.err(
                    K::UnsupportedJoint,
                    n,
                    s,
                    format!("unknown type `{other}` (known: revolute, continuous, prismatic, fixed)"),
                ));
            }
        };
        let link_of = |tag: &str| -> Result<String, MultibodyError> {
            child(n, tag)
                .and_then(|c| c.attribute("link"))
                .map(str::to_string)
                .ok_or_else(|| self.err(K::Malformed, n, s, format!("a <joint> needs <{tag} link=\"…\"/>")))
        };
        let (parent, child_link) = (link_of("parent")?, link_of("child")?);
        let origin = self.origin(n, s)?;
        let mut axis = [1.0, 0.0, 0.0];
        if let Some(a) = child(n, "axis")
            && let Some(v) = self.vec3(a, "xyz", s)?
        {
            axis = v;
        }
        if kind != UrdfJointKind::Fixed {
            let v = Vector3::from(axis);
            let norm = v.norm();
            if norm == 0.0 {
                return Err(self.err(K::ZeroAxis, child(n, "axis").unwrap_or(n), s, "the axis is zero"));
            }
            axis = (v / norm).into();
        }
        let limits = match child(n, "limit") {
            None => None,
            Some(l) => Some(UrdfLimits {
                lower: self.scalar(l, "lower", s)?,
                upper: self.scalar(l, "upper", s)?,
                effort: self.scalar(l, "effort", s)?,
                velocity: self.scalar(l, "velocity", s)?,
            }),
        };
        let (damping, friction) = match child(n, "dynamics") {
            None => (None, None),
            Some(d) => (self.scalar(d, "damping", s)?, self.scalar(d, "friction", s)?),
        };
        let mimic = match child(n, "mimic") {
            None => None,
            Some(m) => {
                let joint = m.attribute("joint").unwrap_or_default().to_string();
                if !options.mimic_as_independent {
                    return Err(self.err(
                        K::Mimic,
                        m,
                        s,
                        format!(
                            "mimics joint `{joint}`; mimic joints are not imported \
                             (UrdfOptions::mimic_as_independent reads them as independent joints)"
                        ),
                    ));
                }
                Some(UrdfMimic {
                    joint,
                    multiplier: self.scalar(m, "multiplier", s)?.unwrap_or(1.0),
                    offset: self.scalar(m, "offset", s)?.unwrap_or(0.0),
                })
            }
        };
        Ok(JointElem {
            name: name.clone(),
            line: self.line(n),
            kind,
            parent,
            child: child_link,
            origin,
            axis,
            limits,
            damping,
            friction,
            mimic,
        })
    }
}

/// The first child element called `tag`.
fn child<'a, 'i>(n: Node<'a, 'i>, tag: &str) -> Option<Node<'a, 'i>> {
    n.children().find(|c| c.is_element() && c.tag_name().name() == tag)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(text: &str) -> Result<RobotElem, MultibodyError> {
        read_robot(text, &UrdfOptions::default())
    }

    #[test]
    fn inertia_is_rotated_into_the_link_frame() {
        let text = r#"<robot name="r"><link name="a"><inertial>
            <origin xyz="0.1 0 0" rpy="0 0 1.5707963267948966"/>
            <mass value="2"/><inertia ixx="1" ixy="0" ixz="0" iyy="2" iyz="0" izz="3"/>
            </inertial></link></robot>"#;
        let r = read(text).unwrap();
        let m = r.links[0].mass;
        assert_eq!(m.mass, 2.0);
        assert!((m.com - Vector3::new(0.1, 0.0, 0.0)).norm() < 1e-15);
        // Yaw by 90°: the x moment becomes the y moment.
        let expect = Matrix3::from_diagonal(&Vector3::new(2.0, 1.0, 3.0));
        assert!((m.inertia - expect).norm() < 1e-12);
    }

    #[test]
    fn default_axis_is_x_and_axes_are_normalized() {
        let text = r#"<robot name="r"><link name="a"/><link name="b"/><link name="c"/>
            <joint name="j" type="revolute"><parent link="a"/><child link="b"/></joint>
            <joint name="k" type="prismatic"><parent link="b"/><child link="c"/><axis xyz="0 3 4"/></joint>
            </robot>"#;
        let r = read(text).unwrap();
        assert_eq!(r.joints[0].axis, [1.0, 0.0, 0.0]);
        assert_eq!(r.joints[1].axis, [0.0, 0.6, 0.8]);
    }
}

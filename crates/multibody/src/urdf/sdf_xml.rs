//! Reading SDF XML (versions 1.4 to 1.6, one `<model>`) into plain records: links with their
//! model-frame pose and mass properties in the link frame, joints with their type, links, pose
//! in the child link frame, unit axis and metadata. Visuals, collisions, sensors, plugins and
//! `self_collide` are skipped; every structure whose meaning this reader does not implement
//! (`<world>`, nested `<model>`, `<include>`, `<frame>`, `relative_to`, `expressed_in`, a
//! `frame` attribute, `use_parent_model_frame` true, a static model) is refused naming the
//! element and its line.

use std::collections::BTreeSet;

use nalgebra::{Matrix3, Vector3};
use roxmltree::{Document, Node};

use crate::error::MultibodyError;
use crate::urdf::errors::{Subject, UrdfErrorKind as K, urdf_error};
use crate::urdf::info::UrdfLimits;
use crate::urdf::spatial::{MassProperties, Pose, check_inertia, symmetric};

/// The SDF versions whose (legacy) pose semantics this reader implements.
const VERSIONS: [&str; 3] = ["1.4", "1.5", "1.6"];

/// A `<link>`.
#[derive(Clone, Debug)]
pub(super) struct SdfLink {
    pub name: String,
    pub line: usize,
    /// The link frame in the model frame.
    pub pose: Pose,
    /// Mass properties in the link frame (SDF's defaults, mass 1 and unit inertia, without
    /// `<inertial>`).
    pub mass: MassProperties,
}

/// The joint types read.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum SdfJointType {
    Revolute,
    Continuous,
    Prismatic,
    Fixed,
    Ball,
}

impl SdfJointType {
    pub fn name(self) -> &'static str {
        match self {
            SdfJointType::Revolute => "revolute",
            SdfJointType::Continuous => "continuous",
            SdfJointType::Prismatic => "prismatic",
            SdfJointType::Fixed => "fixed",
            SdfJointType::Ball => "ball",
        }
    }
}

/// A `<joint>`.
#[derive(Clone, Debug)]
pub(super) struct SdfJoint {
    pub name: String,
    pub line: usize,
    pub kind: SdfJointType,
    pub parent: String,
    pub child: String,
    /// The joint frame in the child link frame.
    pub pose: Pose,
    /// The unit axis (`0 0 1` when not given), in the joint frame, or in the model frame when
    /// `axis_in_model` (SDF 1.4, whose axes are in the model frame).
    pub axis: [f64; 3],
    pub axis_in_model: bool,
    pub limits: Option<UrdfLimits>,
    pub damping: Option<f64>,
    pub friction: Option<f64>,
}

/// The `<model>`.
#[derive(Clone, Debug)]
pub(super) struct SdfModel {
    pub name: String,
    pub line: usize,
    pub links: Vec<SdfLink>,
    pub joints: Vec<SdfJoint>,
}

/// Parses the text.
pub(super) fn read_model(text: &str) -> Result<SdfModel, MultibodyError> {
    let doc = Document::parse(text)
        .map_err(|e| MultibodyError::UrdfXml { line: e.pos().row as usize, source: e })?;
    let r = Reader { doc: &doc };
    let root = doc.root_element();
    if root.tag_name().name() != "sdf" {
        return Err(r.refuse(root, format!("the root element is <{}>, not <sdf>", root.tag_name().name())));
    }
    let version = root.attribute("version").unwrap_or_default().trim();
    if !VERSIONS.contains(&version) {
        return Err(r.refuse(
            root,
            format!(
                "<sdf version=\"{version}\">: only versions 1.4 to 1.6 are read (their poses are \
                 relative to the model and child link frames; later versions' frame semantics are \
                 not implemented)"
            ),
        ));
    }
    let mut model = None;
    for n in root.children().filter(Node::is_element) {
        match n.tag_name().name() {
            "model" if model.is_none() => model = Some(n),
            "model" => return Err(r.refuse(n, "a second <model>: one model per file is read")),
            "world" => {
                return Err(r.refuse(n, "<world> is not imported: give the <model> as the child of <sdf>"));
            }
            other => return Err(r.refuse(n, format!("<{other}> is not imported (only a <model>)"))),
        }
    }
    let Some(m) = model else { return Err(r.refuse(root, "no <model>")) };
    for n in m.descendants().filter(Node::is_element) {
        for attr in ["relative_to", "expressed_in"] {
            if n.attribute(attr).is_some() {
                return Err(r.refuse(
                    n,
                    format!(
                        "<{} {attr}=…> is SDF 1.7 frame semantics, which is not implemented",
                        n.tag_name().name()
                    ),
                ));
            }
        }
    }
    let legacy_axes = version == "1.4";
    let mut out = SdfModel {
        name: m.attribute("name").unwrap_or_default().to_string(),
        line: r.line(m),
        links: Vec::new(),
        joints: Vec::new(),
    };
    let (mut link_names, mut joint_names) = (BTreeSet::new(), BTreeSet::new());
    for n in m.children().filter(Node::is_element) {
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
                out.links.push(link);
            }
            "joint" => {
                let joint = r.joint(n, legacy_axes)?;
                if !joint_names.insert(joint.name.clone()) {
                    return Err(r.err(
                        K::Malformed,
                        n,
                        Subject::Joint(&joint.name),
                        "a second joint of this name",
                    ));
                }
                out.joints.push(joint);
            }
            "model" => return Err(r.refuse(n, "a nested <model> is not imported")),
            "include" => return Err(r.refuse(n, "<include> is not imported: give the model inline")),
            "frame" => return Err(r.refuse(n, "<frame> elements are not implemented")),
            "static" if r.boolean(n)? => {
                return Err(r.refuse(n, "a static model does not move: there is nothing to derive"));
            }
            _ => {}
        }
    }
    Ok(out)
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

    /// A structure that is not imported, about the model as a whole.
    fn refuse(&self, n: Node<'_, '_>, detail: impl Into<String>) -> MultibodyError {
        self.err(K::Malformed, n, Subject::Robot, detail)
    }

    fn name(&self, n: Node<'_, '_>, what: &str) -> Result<String, MultibodyError> {
        match n.attribute("name") {
            Some(s) if !s.trim().is_empty() => Ok(s.to_string()),
            _ => Err(self.refuse(n, format!("a <{what}> without a name"))),
        }
    }

    /// The whitespace-separated numbers of element `n`'s text, `count` of them.
    fn numbers(&self, n: Node<'_, '_>, count: usize, s: Subject<'_>) -> Result<Vec<f64>, MultibodyError> {
        let text = n.text().unwrap_or_default();
        let what = format!("<{}>{}</{}>", n.tag_name().name(), text.trim(), n.tag_name().name());
        let vals: Vec<f64> = text
            .split_whitespace()
            .map(str::parse::<f64>)
            .collect::<Result<_, _>>()
            .map_err(|_| self.err(K::Number, n, s, format!("{what}: not a list of numbers")))?;
        if vals.len() != count {
            return Err(self.err(K::Number, n, s, format!("{what}: expected {count} numbers")));
        }
        if vals.iter().any(|x| !x.is_finite()) {
            return Err(self.err(K::Number, n, s, format!("{what}: NaN or infinite number")));
        }
        Ok(vals)
    }

    /// The number of the child element `tag` of `n`, if there is one.
    fn scalar(&self, n: Node<'_, '_>, tag: &str, s: Subject<'_>) -> Result<Option<f64>, MultibodyError> {
        child(n, tag).map(|c| self.numbers(c, 1, s).map(|v| v[0])).transpose()
    }

    /// The text of `n` as an SDF boolean (`1`, `true`, `0`, `false`).
    fn boolean(&self, n: Node<'_, '_>) -> Result<bool, MultibodyError> {
        match n.text().unwrap_or_default().trim() {
            "1" | "true" => Ok(true),
            "0" | "false" => Ok(false),
            other => Err(self.refuse(n, format!("<{}>{other}</…>: not a boolean", n.tag_name().name()))),
        }
    }

    /// The pose of an optional `<pose>` child (`x y z roll pitch yaw`; empty or absent: the
    /// identity).
    fn pose(&self, parent: Node<'_, '_>, s: Subject<'_>) -> Result<Pose, MultibodyError> {
        let pose = child(parent, "pose");
        if let Some(p) = pose
            && p.attribute("frame").is_some_and(|f| !f.trim().is_empty())
        {
            return Err(self.refuse(p, "<pose frame=\"…\"> (a pose in a named frame) is not implemented"));
        }
        match pose {
            Some(p) if !p.text().unwrap_or_default().trim().is_empty() => {
                let v = self.numbers(p, 6, s)?;
                Ok(Pose::from_xyz_rpy([v[0], v[1], v[2]], [v[3], v[4], v[5]]))
            }
            _ => Ok(Pose::identity()),
        }
    }

    fn link(&self, n: Node<'_, '_>) -> Result<SdfLink, MultibodyError> {
        let name = self.name(n, "link")?;
        let s = Subject::Link(&name);
        let pose = self.pose(n, s)?;
        let mass = self.inertial(child(n, "inertial"), s)?;
        Ok(SdfLink { name: name.clone(), line: self.line(n), pose, mass })
    }

    /// `<inertial>`: com at the pose's position, inertia `R I Rᵀ` in link axes; SDF's defaults
    /// (mass 1, ixx = iyy = izz = 1, products 0) for what is not given.
    fn inertial(&self, n: Option<Node<'_, '_>>, s: Subject<'_>) -> Result<MassProperties, MultibodyError> {
        let Some(n) = n else {
            return Ok(MassProperties { mass: 1.0, com: Vector3::zeros(), inertia: Matrix3::identity() });
        };
        let pose = self.pose(n, s)?;
        let mass = self.scalar(n, "mass", s)?.unwrap_or(1.0);
        if mass < 0.0 {
            return Err(self.err(
                K::Inertia,
                child(n, "mass").unwrap_or(n),
                s,
                format!("negative mass {mass}"),
            ));
        }
        let mut e = [1.0, 0.0, 0.0, 1.0, 0.0, 1.0];
        let i = child(n, "inertia");
        if let Some(i) = i {
            for (k, tag) in ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"].iter().enumerate() {
                if let Some(v) = self.scalar(i, tag, s)? {
                    e[k] = v;
                }
            }
        }
        let inertia = Matrix3::new(e[0], e[1], e[2], e[1], e[3], e[4], e[2], e[4], e[5]);
        check_inertia(&inertia, mass, &pose.d).map_err(|why| self.err(K::Inertia, i.unwrap_or(n), s, why))?;
        Ok(MassProperties { mass, com: pose.d, inertia: symmetric(&(pose.r * inertia * pose.r.transpose())) })
    }

    fn joint(&self, n: Node<'_, '_>, legacy_axes: bool) -> Result<SdfJoint, MultibodyError> {
        let name = self.name(n, "joint")?;
        let s = Subject::Joint(&name);
        let ty =
            n.attribute("type").ok_or_else(|| self.err(K::Malformed, n, s, "a <joint> without a type"))?;
        let kind = match ty {
            "revolute" => SdfJointType::Revolute,
            "continuous" => SdfJointType::Continuous,
            "prismatic" => SdfJointType::Prismatic,
            "fixed" => SdfJointType::Fixed,
            "ball" => SdfJointType::Ball,
            other => {
                return Err(self.err(
                    K::UnsupportedJoint,
                    n,
                    s,
                    format!(
                        "type `{other}` is not imported (known: revolute, continuous, prismatic, fixed, ball)"
                    ),
                ));
            }
        };
        let link_of = |tag: &str| -> Result<String, MultibodyError> {
            child(n, tag)
                .and_then(|c| c.text())
                .map(str::trim)
                .filter(|t| !t.is_empty())
                .map(str::to_string)
                .ok_or_else(|| self.err(K::Malformed, n, s, format!("a <joint> needs <{tag}>link</{tag}>")))
        };
        let (parent, child_link) = (link_of("parent")?, link_of("child")?);
        let pose = self.pose(n, s)?;
        let mut axis = [0.0, 0.0, 1.0];
        let mut axis_in_model = legacy_axes;
        let (mut limits, mut damping, mut friction) = (None, None, None);
        if let Some(a) = child(n, "axis") {
            if let Some(x) = child(a, "xyz") {
                let v = self.numbers(x, 3, s)?;
                axis = [v[0], v[1], v[2]];
            }
            if let Some(u) = child(a, "use_parent_model_frame") {
                if self.boolean(u)? {
                    return Err(self.err(
                        K::Malformed,
                        u,
                        s,
                        "<use_parent_model_frame>true</use_parent_model_frame> is not imported: \
                         give <xyz> in the joint frame",
                    ));
                }
                axis_in_model = false;
            }
            if let Some(l) = child(a, "limit") {
                limits = Some(UrdfLimits {
                    lower: self.scalar(l, "lower", s)?,
                    upper: self.scalar(l, "upper", s)?,
                    effort: self.scalar(l, "effort", s)?,
                    velocity: self.scalar(l, "velocity", s)?,
                });
            }
            if let Some(d) = child(a, "dynamics") {
                damping = self.scalar(d, "damping", s)?;
                friction = self.scalar(d, "friction", s)?;
            }
        }
        if matches!(kind, SdfJointType::Revolute | SdfJointType::Continuous | SdfJointType::Prismatic) {
            let v = Vector3::from(axis);
            let norm = v.norm();
            if norm == 0.0 {
                let at = child(n, "axis").and_then(|a| child(a, "xyz")).unwrap_or(n);
                return Err(self.err(K::ZeroAxis, at, s, "the axis is zero"));
            }
            axis = (v / norm).into();
        }
        Ok(SdfJoint {
            name: name.clone(),
            line: self.line(n),
            kind,
            parent,
            child: child_link,
            pose,
            axis,
            axis_in_model,
            limits,
            damping,
            friction,
        })
    }
}

/// The first child element called `tag`.
fn child<'a, 'i>(n: Node<'a, 'i>, tag: &str) -> Option<Node<'a, 'i>> {
    n.children().find(|c| c.is_element() && c.tag_name().name() == tag)
}

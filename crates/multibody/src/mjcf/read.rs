//! The parts of an MJCF model that carry dynamics, read from its element tree: the body tree
//! with each body's placement, joints and mass sources, gravity, the `<equality>` closures and
//! the actuators. Everything else is either read past (and listed, for `strict`) or refused
//! when it would change the dynamics.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::rc::Rc;

use nalgebra::Vector3;

use super::frames::{Compiler, fixed, numbers};
use super::xml::{Defaults, El, MAIN};
use crate::error::MultibodyError;
use crate::urdf::spatial::Pose;

/// MuJoCo's joint types.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum JointType {
    /// One rotation about `axis` through `pos`.
    Hinge,
    /// One translation along `axis`.
    Slide,
    /// Three rotations about `pos`.
    Ball,
    /// Six degrees of freedom of the body frame in the world.
    Free,
}

/// An element's place, for messages.
#[derive(Clone, Debug)]
pub(super) struct Loc {
    pub file: Rc<PathBuf>,
    pub line: usize,
    pub tag: String,
}

impl Loc {
    fn of(el: &El) -> Loc {
        Loc { file: el.file.clone(), line: el.line, tag: el.tag.clone() }
    }

    /// An error about the element.
    pub fn err(&self, detail: impl Into<String>) -> MultibodyError {
        MultibodyError::Mjcf {
            file: self.file.as_ref().clone(),
            line: self.line,
            element: self.tag.clone(),
            detail: detail.into(),
        }
    }
}

/// One joint, its attributes resolved through the defaults.
#[derive(Clone, Debug)]
pub(super) struct MjJoint {
    /// The name, or `joint<id>` when the file gives none.
    pub name: String,
    /// Its place in MuJoCo's joint list (file order).
    pub id: usize,
    pub kind: JointType,
    /// The joint's point in the body frame.
    pub pos: Vector3<f64>,
    /// The unit axis in the body frame (hinge and slide).
    pub axis: Vector3<f64>,
    /// `ref`: the coordinate of the file's configuration (hinge and slide).
    pub reference: f64,
    pub springref: f64,
    pub stiffness: f64,
    pub damping: f64,
    pub armature: f64,
    /// `range`, when the joint is limited.
    pub range: Option<[f64; 2]>,
    /// `frictionloss` (a constraint in MuJoCo; read past).
    pub frictionloss: f64,
    pub loc: Loc,
}

/// A geom that may give its body mass, with the class it looks attributes up in and the
/// pose of the `<frame>`s around it in the body.
#[derive(Clone, Debug)]
pub(super) struct MjGeom {
    pub el: El,
    pub class: String,
    pub frame: Pose,
}

/// One body.
#[derive(Clone, Debug)]
pub(super) struct MjBody {
    /// The name, or `body<id>`.
    pub name: String,
    /// The parent body's index (0 is the world, which is body 0 here too).
    pub parent: usize,
    /// The body frame in the parent's body frame.
    pub pose: Pose,
    pub joints: Vec<MjJoint>,
    pub inertial: Option<El>,
    pub geoms: Vec<MjGeom>,
    pub loc: Loc,
}

/// `<equality>` `connect` or `weld`.
#[derive(Clone, Debug)]
pub(super) struct MjEquality {
    /// The name, or `equality<i>`.
    pub name: String,
    pub weld: bool,
    pub body1: usize,
    pub body2: usize,
    /// `connect`: the point in body1's frame; `weld`: the point in body2's frame.
    pub anchor: Vector3<f64>,
    /// `weld`: body2's frame in body1's frame when the file gives it (`relpose` with a nonzero
    /// quaternion); otherwise the relative pose of the file's configuration.
    pub relpose: Option<Pose>,
    pub loc: Loc,
}

/// An actuator on a hinge or slide joint: force `gear · (gain · ctrl + b₀ + b₁ · len + b₂ · vel)`
/// with `len = gear · q`, `vel = gear · q'`.
#[derive(Clone, Debug)]
pub(super) struct MjActuator {
    /// The name, or `actuator<i>`.
    pub name: String,
    pub joint: usize,
    pub gear: f64,
    pub gain: f64,
    pub bias: [f64; 3],
}

/// What the dynamics are read from.
#[derive(Debug)]
pub(super) struct MjModel {
    pub name: String,
    pub compiler: Compiler,
    pub gravity: [f64; 3],
    /// Damping and stiffness apply (`<flag passive>` not disabled).
    pub passive: bool,
    /// Body 0 is the world.
    pub bodies: Vec<MjBody>,
    pub equalities: Vec<MjEquality>,
    pub actuators: Vec<MjActuator>,
    /// What was read past: per kind, the count and the first place.
    pub ignored: BTreeMap<&'static str, (usize, String)>,
    pub loc: Loc,
}

impl MjModel {
    fn ignore(&mut self, what: &'static str, el: &El) {
        let file = el
            .file
            .file_name()
            .map_or_else(|| el.file.display().to_string(), |n| n.to_string_lossy().into_owned());
        let e = self.ignored.entry(what).or_insert_with(|| (0, format!("{file}:{}", el.line)));
        e.0 += 1;
    }

    /// The index of the body called `name`.
    fn body(&self, el: &El, attr: &str, name: &str) -> Result<usize, MultibodyError> {
        if name == "world" {
            return Ok(0);
        }
        self.bodies
            .iter()
            .position(|b| b.name == name)
            .ok_or_else(|| el.err(format!("`{attr}`: there is no body `{name}`")))
    }
}

/// Elements of `<mujoco>` that carry no dynamics.
const PASSIVE_SECTIONS: [&str; 7] = ["asset", "visual", "statistic", "size", "keyframe", "sensor", "custom"];

/// Reads the model from the element tree of its file.
pub(super) fn read_model(root: &El) -> Result<MjModel, MultibodyError> {
    let compiler = Compiler::of(root)?;
    let defaults = Defaults::of(root)?;
    let world = MjBody {
        name: "world".into(),
        parent: 0,
        pose: Pose::identity(),
        joints: Vec::new(),
        inertial: None,
        geoms: Vec::new(),
        loc: Loc::of(root),
    };
    let mut m = MjModel {
        name: root.own("model").unwrap_or("").to_string(),
        compiler,
        gravity: [0.0, 0.0, -9.81],
        passive: true,
        bodies: vec![world],
        equalities: Vec::new(),
        actuators: Vec::new(),
        ignored: BTreeMap::new(),
        loc: Loc::of(root),
    };
    for el in &root.children {
        match el.tag.as_str() {
            "compiler" | "default" => {}
            "option" => read_option(&mut m, el)?,
            "worldbody" => {
                let mut reader = BodyReader { defaults: &defaults, joints: 0 };
                reader.children(&mut m, el, 0, &Pose::identity(), MAIN)?;
            }
            "equality" | "actuator" | "tendon" | "contact" | "extension" => {}
            t if PASSIVE_SECTIONS.contains(&t) => {
                m.ignore("sections without dynamics (<asset>, <sensor>, …)", el)
            }
            other => {
                return Err(el.err(format!(
                    "<{other}> is not read (it is not part of MJCF's dynamics that poincare imports)"
                )));
            }
        }
    }
    // After the bodies, which they name.
    for el in &root.children {
        match el.tag.as_str() {
            "equality" => read_equalities(&mut m, el)?,
            "actuator" => read_actuators(&mut m, el, &defaults)?,
            "tendon" => read_tendons(&mut m, el, &defaults)?,
            "contact" => m.ignore("contact pairs and exclusions", el),
            "extension" => return Err(el.err("plugins are not imported")),
            _ => {}
        }
    }
    Ok(m)
}

/// A scalar attribute.
fn scalar(el: &El, name: &str, value: Option<&str>, default: f64) -> Result<f64, MultibodyError> {
    value.map_or(Ok(default), |v| Ok(fixed::<1>(el, name, v)?[0]))
}

fn read_option(m: &mut MjModel, el: &El) -> Result<(), MultibodyError> {
    if let Some(g) = el.own("gravity") {
        m.gravity = fixed::<3>(el, "gravity", g)?;
    }
    for fluid in ["density", "viscosity"] {
        if scalar(el, fluid, el.own(fluid), 0.0)? != 0.0 {
            return Err(el.err(format!(
                "`{fluid}` is not zero: fluid forces are not imported (set it to 0 to import the model without them)"
            )));
        }
    }
    if el.own("wind").is_some_and(|w| numbers(el, "wind", w).is_ok_and(|v| v.iter().any(|x| *x != 0.0))) {
        return Err(el.err("`wind` is not imported"));
    }
    for flag in el.all("flag") {
        for (k, v) in &flag.attrs {
            let off = v == "disable";
            match k.as_str() {
                "gravity" if off => m.gravity = [0.0; 3],
                "passive" if off => m.passive = false,
                "actuation" | "clampctrl" | "equality" if off => {
                    return Err(flag.err(format!("`{k}=\"disable\"` is not imported")));
                }
                _ => {}
            }
        }
    }
    Ok(())
}

/// Walks `<worldbody>` and the bodies in it.
struct BodyReader<'d> {
    defaults: &'d Defaults,
    /// Joints read so far (MuJoCo's joint ids).
    joints: usize,
}

impl BodyReader<'_> {
    /// The class an element looks its attributes up in.
    fn class<'a>(&self, el: &'a El, childclass: &'a str) -> Result<&'a str, MultibodyError> {
        let c = el.own("class").unwrap_or(childclass);
        if !self.defaults.has(c) {
            return Err(el.err(format!("there is no default class `{c}`")));
        }
        Ok(c)
    }

    /// The children of a body (or `<worldbody>`, or a `<frame>` at `frame` in the body).
    fn children(
        &mut self,
        m: &mut MjModel,
        el: &El,
        body: usize,
        frame: &Pose,
        childclass: &str,
    ) -> Result<(), MultibodyError> {
        for c in &el.children {
            match c.tag.as_str() {
                "body" => self.body(m, c, body, frame, childclass)?,
                "frame" => {
                    let class = c.own("childclass").unwrap_or(childclass);
                    let pose = frame.compose(&self.pose(m, c)?);
                    self.children(m, c, body, &pose, class)?;
                }
                "geom" => {
                    let class = self.class(c, childclass)?.to_string();
                    if body != 0 {
                        m.bodies[body].geoms.push(MjGeom { el: c.clone(), class, frame: *frame });
                    }
                    m.ignore("geom contacts", c);
                }
                "joint" | "freejoint" if body == 0 => return Err(c.err("the world body cannot have joints")),
                "joint" | "freejoint" => {
                    if *frame != Pose::identity() {
                        return Err(c.err("a joint inside a <frame> is not imported"));
                    }
                    let j = self.joint(m, c, childclass)?;
                    m.bodies[body].joints.push(j);
                }
                "inertial" if body != 0 => {
                    if *frame != Pose::identity() {
                        return Err(c.err("an <inertial> inside a <frame> is not imported"));
                    }
                    m.bodies[body].inertial = Some(c.clone());
                }
                "site" => m.ignore("sites", c),
                "camera" | "light" => m.ignore("cameras and lights", c),
                "plugin" | "composite" | "flexcomp" | "replicate" | "attach" => {
                    return Err(c.err(format!("<{}> is not imported", c.tag)));
                }
                other => return Err(c.err(format!("<{other}> is not an element of a body"))),
            }
        }
        Ok(())
    }

    /// The pose a body or frame gives (`pos` and one orientation).
    fn pose(&self, m: &MjModel, el: &El) -> Result<Pose, MultibodyError> {
        let d = match el.own("pos") {
            Some(p) => Vector3::from(fixed::<3>(el, "pos", p)?),
            None => Vector3::zeros(),
        };
        let own = |n: &str| el.own(n).map(str::to_string);
        Ok(Pose { r: m.compiler.orientation(el, &own)?, d })
    }

    fn body(
        &mut self,
        m: &mut MjModel,
        el: &El,
        parent: usize,
        frame: &Pose,
        childclass: &str,
    ) -> Result<(), MultibodyError> {
        let childclass = el.own("childclass").unwrap_or(childclass);
        if !self.defaults.has(childclass) {
            return Err(el.err(format!("there is no default class `{childclass}`")));
        }
        if scalar(el, "gravcomp", el.own("gravcomp"), 0.0)? != 0.0 {
            return Err(el.err("`gravcomp` (gravity compensation) is not imported"));
        }
        let index = m.bodies.len();
        let name = el.own("name").map_or_else(|| format!("body{index}"), str::to_string);
        if m.bodies.iter().any(|b| b.name == name) {
            return Err(el.err(format!("body `{name}` is defined twice")));
        }
        let pose = frame.compose(&self.pose(m, el)?);
        m.bodies.push(MjBody {
            name,
            parent,
            pose,
            joints: Vec::new(),
            inertial: None,
            geoms: Vec::new(),
            loc: Loc::of(el),
        });
        self.children(m, el, index, &Pose::identity(), childclass)?;
        let b = &m.bodies[index];
        let free = b.joints.iter().find(|j| j.kind == JointType::Free);
        if let Some(j) = free {
            if b.joints.len() > 1 {
                return Err(j.loc.err("a free joint must be its body's only joint"));
            }
            if parent != 0 {
                return Err(j.loc.err("a free joint is imported only in a body of <worldbody>"));
            }
        }
        Ok(())
    }

    fn joint(&mut self, m: &mut MjModel, el: &El, childclass: &str) -> Result<MjJoint, MultibodyError> {
        let id = self.joints;
        self.joints += 1;
        let name = el.own("name").map_or_else(|| format!("joint{id}"), str::to_string);
        let loc = Loc::of(el);
        if el.tag == "freejoint" {
            return Ok(MjJoint {
                name,
                id,
                kind: JointType::Free,
                pos: Vector3::zeros(),
                axis: Vector3::z(),
                reference: 0.0,
                springref: 0.0,
                stiffness: 0.0,
                damping: 0.0,
                armature: 0.0,
                range: None,
                frictionloss: 0.0,
                loc,
            });
        }
        let class = self.class(el, childclass)?;
        let get = |n: &str| self.defaults.get(el, class, n);
        let kind = match get("type").unwrap_or("hinge") {
            "hinge" => JointType::Hinge,
            "slide" => JointType::Slide,
            "ball" => JointType::Ball,
            "free" => JointType::Free,
            other => {
                return Err(el.err(format!("unknown joint type `{other}` (known: hinge, slide, ball, free)")));
            }
        };
        if get("springdamper")
            .is_some_and(|v| numbers(el, "springdamper", v).is_ok_and(|x| x.iter().any(|x| *x != 0.0)))
        {
            return Err(el.err("`springdamper` is not imported (give `stiffness` and `damping`)"));
        }
        let pos = match get("pos") {
            Some(p) => Vector3::from(fixed::<3>(el, "pos", p)?),
            None => Vector3::zeros(),
        };
        let axis = match get("axis") {
            Some(a) => Vector3::from(fixed::<3>(el, "axis", a)?),
            None => Vector3::z(),
        };
        let axis = axis.try_normalize(0.0).ok_or_else(|| el.err("`axis` is zero"))?;
        let num = |n: &str| scalar(el, n, get(n), 0.0);
        let angular = kind != JointType::Slide;
        let degrees = m.compiler.degrees;
        let angle = |x: f64| if angular && degrees { x.to_radians() } else { x };
        let reference = angle(num("ref")?);
        let springref = angle(num("springref")?);
        let (stiffness, damping, armature) = (num("stiffness")?, num("damping")?, num("armature")?);
        for (n, v) in [("stiffness", stiffness), ("damping", damping), ("armature", armature)] {
            if v < 0.0 {
                return Err(el.err(format!("`{n}` is negative")));
            }
        }
        if matches!(kind, JointType::Ball | JointType::Free) {
            if stiffness != 0.0 {
                return Err(el.err("`stiffness` of a ball or free joint is not imported"));
            }
            if reference != 0.0 {
                return Err(el.err("`ref` does not apply to a ball or free joint"));
            }
        }
        let frictionloss = num("frictionloss")?;
        if frictionloss != 0.0 {
            m.ignore("joint friction loss (a constraint, like limits)", el);
        }
        let range = match get("range") {
            Some(r) => {
                let [lo, hi] = fixed::<2>(el, "range", r)?;
                let limited = match get("limited") {
                    Some("true") => true,
                    Some("false") => false,
                    _ => m.compiler.autolimits,
                };
                limited.then_some([angle(lo), angle(hi)])
            }
            None => None,
        };
        if range.is_some() {
            m.ignore("joint limits", el);
        }
        Ok(MjJoint {
            name,
            id,
            kind,
            pos,
            axis,
            reference,
            springref,
            stiffness,
            damping,
            armature,
            range,
            frictionloss,
            loc,
        })
    }
}

fn read_equalities(m: &mut MjModel, section: &El) -> Result<(), MultibodyError> {
    for el in &section.children {
        let i = m.equalities.len();
        let name = el.own("name").map_or_else(|| format!("equality{i}"), str::to_string);
        let weld = match el.tag.as_str() {
            "connect" => false,
            "weld" => true,
            other => {
                return Err(el.err(format!(
                    "<{other}> equality constraints are not imported (only `connect` and `weld` between bodies)"
                )));
            }
        };
        if el.own("active") == Some("false") {
            m.ignore("inactive equality constraints", el);
            continue;
        }
        if el.own("site1").is_some() || el.own("site2").is_some() {
            return Err(
                el.err("equality constraints between sites are not imported (name `body1` and `body2`)")
            );
        }
        let body1 = match el.own("body1") {
            Some(b) => m.body(el, "body1", b)?,
            None => return Err(el.err("it needs `body1`")),
        };
        let body2 = match el.own("body2") {
            Some(b) => m.body(el, "body2", b)?,
            None => 0,
        };
        if body1 == body2 {
            return Err(el.err("`body1` and `body2` are the same body"));
        }
        let anchor = match el.own("anchor") {
            Some(a) => Vector3::from(fixed::<3>(el, "anchor", a)?),
            None if weld => Vector3::zeros(),
            None => return Err(el.err("a `connect` needs an `anchor`")),
        };
        let relpose = match el.own("relpose").filter(|_| weld) {
            Some(r) => {
                let v = fixed::<7>(el, "relpose", r)?;
                let q = nalgebra::Quaternion::new(v[3], v[4], v[5], v[6]);
                (q.norm() > 0.0).then(|| Pose {
                    r: nalgebra::UnitQuaternion::from_quaternion(q).to_rotation_matrix().into_inner(),
                    d: Vector3::new(v[0], v[1], v[2]),
                })
            }
            None => None,
        };
        if el.own("torquescale").is_some_and(|t| t.trim() != "1") {
            return Err(el.err("`torquescale` other than 1 is not imported"));
        }
        m.ignore("the softness of equality constraints (solref, solimp: imported as exact)", el);
        m.equalities.push(MjEquality { name, weld, body1, body2, anchor, relpose, loc: Loc::of(el) });
    }
    Ok(())
}

fn read_actuators(m: &mut MjModel, section: &El, defaults: &Defaults) -> Result<(), MultibodyError> {
    for el in &section.children {
        let i = m.actuators.len();
        let class = el.own("class").unwrap_or(MAIN);
        if !defaults.has(class) {
            return Err(el.err(format!("there is no default class `{class}`")));
        }
        let get = |n: &str| defaults.get(el, class, n);
        let name = el.own("name").map_or_else(|| format!("actuator{i}"), str::to_string);
        let first = |n: &str, default: f64| -> Result<f64, MultibodyError> {
            match get(n) {
                Some(v) => {
                    numbers(el, n, v)?.first().copied().ok_or_else(|| el.err(format!("`{n}` is empty")))
                }
                None => Ok(default),
            }
        };
        let (gain, bias) = match el.tag.as_str() {
            "motor" => (1.0, [0.0; 3]),
            "position" => {
                let (kp, kv) = (first("kp", 1.0)?, first("kv", 0.0)?);
                (kp, [0.0, -kp, -kv])
            }
            "velocity" => {
                let kv = first("kv", 1.0)?;
                (kv, [0.0, 0.0, -kv])
            }
            "general" => {
                for (attr, allowed) in [("dyntype", "none"), ("gaintype", "fixed")] {
                    if get(attr).is_some_and(|v| v != allowed) {
                        return Err(el.err(format!("`{attr}` other than `{allowed}` is not imported")));
                    }
                }
                let bias = match get("biastype") {
                    None | Some("none") => [0.0; 3],
                    Some("affine") => {
                        let b = numbers(el, "biasprm", get("biasprm").unwrap_or("0 0 0"))?;
                        std::array::from_fn(|k| b.get(k).copied().unwrap_or(0.0))
                    }
                    Some(other) => return Err(el.err(format!("`biastype` `{other}` is not imported"))),
                };
                (first("gainprm", 1.0)?, bias)
            }
            other => {
                return Err(el.err(format!(
                    "<{other}> actuators are not imported (motor, position, velocity and general with no \
                     activation dynamics)"
                )));
            }
        };
        let Some(jname) = el.own("joint") else {
            let t = ["tendon", "site", "body", "jointinparent", "cranksite"]
                .into_iter()
                .find(|t| el.own(t).is_some())
                .unwrap_or("no");
            return Err(el.err(format!("{t} transmission: only actuators on a `joint` are imported")));
        };
        let joint = m
            .bodies
            .iter()
            .flat_map(|b| &b.joints)
            .find(|j| j.name == jname)
            .map(|j| (j.id, j.kind))
            .ok_or_else(|| el.err(format!("`joint`: there is no joint `{jname}`")))?;
        if !matches!(joint.1, JointType::Hinge | JointType::Slide) {
            return Err(el.err(format!(
                "joint `{jname}` is a ball or free joint: only hinge and slide joints are actuated"
            )));
        }
        let gear = first("gear", 1.0)?;
        let ctrlrange = match get("ctrlrange") {
            Some(r) => {
                let limited = match get("ctrllimited") {
                    Some("true") => true,
                    Some("false") => false,
                    _ => m.compiler.autolimits,
                };
                limited.then(|| fixed::<2>(el, "ctrlrange", r)).transpose()?
            }
            None => None,
        };
        if ctrlrange.is_some() {
            m.ignore("control ranges (inputs are not clamped)", el);
        }
        if get("forcerange").is_some() && get("forcelimited") != Some("false") {
            m.ignore("force ranges (actuator forces are not clamped)", el);
        }
        let id = joint.0;
        m.actuators.push(MjActuator { name, joint: id, gear, gain, bias });
    }
    Ok(())
}

/// Tendons change the dynamics through stiffness, damping, actuators and equality constraints;
/// without them (only limits), they are read past.
fn read_tendons(m: &mut MjModel, section: &El, defaults: &Defaults) -> Result<(), MultibodyError> {
    for el in &section.children {
        let class = el.own("class").unwrap_or(MAIN);
        for attr in ["stiffness", "damping"] {
            let v = defaults.get(el, class, attr).map(|v| numbers(el, attr, v)).transpose()?;
            if v.is_some_and(|v| v.iter().any(|x| *x != 0.0)) {
                return Err(el.err(format!(
                    "a tendon with `{attr}` is not imported: tendon forces are not modelled (set `{attr}` to 0 \
                     to import the model without them)"
                )));
            }
        }
        m.ignore("tendons without stiffness or damping (their limits)", el);
    }
    Ok(())
}

/// The world pose of every body's frame in the file's configuration (qpos0).
pub(super) fn reference_poses(m: &MjModel) -> Vec<Pose> {
    let mut world: Vec<Pose> = Vec::with_capacity(m.bodies.len());
    for (i, b) in m.bodies.iter().enumerate() {
        world.push(if i == 0 { Pose::identity() } else { world[b.parent].compose(&b.pose) });
    }
    world
}

//! TOML model files (documented in `docs/model-format.md`): joints, bodies, the tree, gravity,
//! potentials, forces, constraints and parameter symbols; expressions are strings in the CAS
//! syntax. Every error names the joint or body and the line of the file.

mod loops;
mod values;

pub(crate) use loops::{LinkFrame, parse_loops};

use std::collections::BTreeMap;

use poincare_cas::fixed::{Mat3, mat3_transpose, mat3_vec};
use poincare_cas::{Expr, Matrix, subs_all};
use toml::de::DeTable;

use crate::body::Body;
use crate::error::MultibodyError;
use crate::joint::check_names;
use crate::joint_kind::{JointParams, joint_kind};
use crate::joint_kinematics::joint_kinematics;
use crate::simplify::simplify;
use crate::system::{Constraint, Force, MultibodySystem, SystemBuilder};
use crate::system_kinematics::SystemKinematics;
use values::{Source, Value, param_value};

/// A model read from a file: the system and the declared parameter symbols.
pub type LoadedModel = (MultibodySystem, Vec<Expr>);

/// Reads and validates a model file: TOML, or a robot description (URDF, SDF, MJCF by the
/// extension, see [`is_robot_file`](crate::is_robot_file)) read with the default options.
///
/// # Errors
/// [`MultibodyError::Io`], or any error of [`parse_model`] or of the robot's reader.
pub fn load_model(path: &std::path::Path) -> Result<LoadedModel, MultibodyError> {
    if crate::urdf::is_robot_file(path) {
        return crate::urdf::load_robot(path, &crate::urdf::UrdfOptions::default(), None).map(Into::into);
    }
    let text = std::fs::read_to_string(path)
        .map_err(|e| MultibodyError::Io { path: path.to_path_buf(), source: e.into() })?;
    parse_model(&text)
}

/// Parses and validates model text; returns the system and the `parameters` list.
///
/// # Errors
/// Syntax and schema errors, bad expressions, and every validation error of the builders, each
/// located at a line ([`MultibodyError::line`]).
///
/// # Example
/// ```
/// let text = r#"
/// gravity = [0, "-g", 0]
/// [[joints]]
/// number = 1
/// kind = "revolute"
/// q = ["a"]
/// p = ["w"]
/// [[bodies]]
/// number = 1
/// mass = "m"
/// com = ["l", 0, 0]
/// [tree]
/// chains = [[[1, 1]]]
/// "#;
/// let (sys, _) = poincare_multibody::parse_model(text).unwrap();
/// assert_eq!(sys.q().len(), 1);
/// ```
pub fn parse_model(text: &str) -> Result<LoadedModel, MultibodyError> {
    let src = Source::new(text);
    let doc = DeTable::parse(text).map_err(|e| MultibodyError::Toml {
        line: e.span().map_or(1, |s| src.line(s.start)),
        source: Box::new(e),
    })?;
    let top = src.entries(
        doc.get_ref(),
        "the model",
        Some(&[
            "name",
            "description",
            "parameters",
            "gravity",
            "potential",
            "base",
            "joints",
            "bodies",
            "tree",
            "forces",
            "constraints",
            "loops",
            // Settings of `poincare simulate` (initial values, parameter values, solver
            // options): read by the command, not by the model reader.
            "simulate",
        ]),
    )?;
    let mut lines = Lines::default();
    let mut b = MultibodySystem::builder();
    let params = match top.get("parameters") {
        Some(v) => src.symbols(v, "parameters")?,
        None => Vec::new(),
    };
    if let Some(v) = top.get("gravity") {
        b = b.gravity(src.expr3(v, "gravity")?);
    }
    if let Some(v) = top.get("potential") {
        b = match v.get_ref() {
            toml::de::DeValue::Array(_) => {
                src.expr_list(v, "potential", None)?.into_iter().fold(b, SystemBuilder::potential)
            }
            _ => b.potential(src.expr(v, "potential")?),
        };
    }
    if let Some(v) = top.get("base") {
        let t = src.table(v, "[base]", Some(&["outboard"]))?;
        if let Some(o) = t.get("outboard") {
            for e in src.array(o, "base outboard")? {
                let t = src.table(e, "a base outboard entry", Some(&["joint", "location", "orientation"]))?;
                let joint = src.uint(need(&src, &t, e, "joint")?, "joint")?;
                let loc = src.expr3(need(&src, &t, e, "location")?, "location")?;
                let ori = t.get("orientation").map(|o| src.matrix3(o, "orientation")).transpose()?;
                b = b.base_joint_location(joint, loc, ori);
            }
        }
    }
    for v in list(&src, &top, "joints")? {
        b = b.joint(read_joint(&src, v, &mut lines)?);
    }
    for v in list(&src, &top, "bodies")? {
        b = b.body(read_body(&src, v, &mut lines)?);
    }
    let tree = top.get("tree").ok_or(MultibodyError::Syntax { line: 1, message: "missing [tree]".into() })?;
    lines.tree = src.line_of(tree);
    let t = src.table(tree, "[tree]", Some(&["chains"]))?;
    let chains = need(&src, &t, tree, "chains")?;
    for chain in src.array(chains, "tree chains")? {
        let pairs = src
            .array(chain, "a chain")?
            .iter()
            .map(|pair| {
                let pr = src.array(pair, "a chain entry")?;
                if pr.len() != 2 {
                    return Err(src.err(pair, "a chain entry is [inboard joint, body]"));
                }
                Ok((src.uint(&pr[0], "joint")?, src.uint(&pr[1], "body")?))
            })
            .collect::<Result<Vec<_>, _>>()?;
        b = b.chain(&pairs);
    }
    let mut forces = Vec::new();
    for (i, v) in list(&src, &top, "forces")?.iter().enumerate() {
        lines.forces.insert(i + 1, src.line_of(v));
        forces.push((read_force(&src, v)?, src.line_of(v)));
    }
    for v in list(&src, &top, "constraints")? {
        let t = src.table(v, "a constraint", Some(&["holonomic", "pfaffian", "no_slip"]))?;
        let c = match (t.get("holonomic"), t.get("pfaffian"), t.get("no_slip")) {
            (Some(h), None, None) => Constraint::Holonomic(src.expr_list(h, "holonomic", None)?),
            (None, Some(a), None) => Constraint::Pfaffian(src.matrix(a, "pfaffian")?),
            (None, None, Some(n)) => {
                let nt = src.table(n, "no_slip", Some(&["node", "axis"]))?;
                let node = src.uint(need(&src, &nt, n, "node")?, "node")?;
                let axis = src.expr3(need(&src, &nt, n, "axis")?, "axis")?;
                Constraint::NoSlip { node, axis }
            }
            _ => {
                return Err(
                    src.err(v, "a constraint has exactly one of `holonomic`, `pfaffian` or `no_slip`")
                );
            }
        };
        b = b.constraint(c);
    }
    for v in list(&src, &top, "loops")? {
        let l = loops::read_loop(&src, v, &loops::Ends::Bodies)?;
        lines.loops.insert(l.name.clone(), src.line_of(v));
        b = b.constraint(Constraint::Loop(l));
    }
    // Wrenches that use the node's position or the base frame need the kinematics of the
    // system without its forces (forces do not change it).
    let kin = if forces.iter().any(|(f, _)| matches!(f, ReadForce::Located(_))) {
        let plain = b.clone().build().map_err(|e| lines.locate(e))?;
        let kin = SystemKinematics::new(&plain).map_err(|e| lines.locate(e))?;
        Some((plain, kin))
    } else {
        None
    };
    for (f, line) in forces {
        b = b.force(match (f, &kin) {
            (ReadForce::Ready(f), _) => f,
            (ReadForce::Located(w), Some((plain, kin))) => {
                w.resolve(plain, kin).map_err(|e| MultibodyError::At { line, source: Box::new(e) })?
            }
            (ReadForce::Located(_), None) => unreachable!("the kinematics exist when a force needs them"),
        });
    }
    let sys = b.build().map_err(|e| lines.locate(e))?;
    // Joint kinematics errors (not a simple joint, singular W) belong to the joint's line too.
    for j in sys.joints.values() {
        joint_kinematics(j).map_err(|e| lines.locate(e))?;
        // A name listed as a parameter would be held constant by every consumer of the model.
        if let Some(s) = j.q().iter().chain(j.p()).find(|s| params.contains(s)) {
            return Err(MultibodyError::Syntax {
                line: lines.joints.get(&j.number).copied().unwrap_or(1),
                message: format!(
                    "joint {}: `{s}` is a coordinate or quasi-velocity and also a parameter",
                    j.number
                ),
            });
        }
    }
    Ok((sys, params))
}

/// Lines of the numbered items, to locate validation errors.
#[derive(Default)]
struct Lines {
    joints: BTreeMap<u32, usize>,
    bodies: BTreeMap<u32, usize>,
    forces: BTreeMap<usize, usize>,
    loops: BTreeMap<String, usize>,
    tree: usize,
}

impl Lines {
    fn locate(&self, e: MultibodyError) -> MultibodyError {
        use MultibodyError as E;
        let line = match &e {
            E::JointDimensions { joint, .. }
            | E::JointMapRows { joint, .. }
            | E::JointMapRank { joint, .. }
            | E::NotSimple { joint, .. }
            | E::SingularJoint { joint }
            | E::UnknownJointKind { joint, .. }
            | E::JointParameter { joint, .. } => self.joints.get(joint).copied(),
            E::BodyData { body, .. } | E::NotSymmetric { body, .. } | E::Disconnected { body } => {
                self.bodies.get(body).copied()
            }
            E::Force { index, .. } => self.forces.get(index).copied(),
            E::Loop { name, .. } => self.loops.get(name).copied(),
            E::UnknownBody { .. }
            | E::UnknownJoint { .. }
            | E::TreeConflict { .. }
            | E::Cycle { .. }
            | E::JointNotOnBody { .. } => Some(self.tree),
            E::BadName { owner, .. } => owner
                .strip_prefix("joint ")
                .and_then(|n| n.parse().ok())
                .and_then(|n| self.joints.get(&n).copied())
                .or_else(|| {
                    owner
                        .strip_prefix("body ")
                        .and_then(|n| n.parse().ok())
                        .and_then(|n| self.bodies.get(&n).copied())
                })
                .or(Some(self.tree)),
            _ => None,
        };
        match line {
            Some(line) if e.line().is_none() => E::At { line, source: Box::new(e) },
            _ => e,
        }
    }
}

fn need<'v, 'i>(
    src: &Source<'_>,
    t: &BTreeMap<String, &'v Value<'i>>,
    at: &Value<'_>,
    key: &str,
) -> Result<&'v Value<'i>, MultibodyError> {
    t.get(key).copied().ok_or_else(|| src.err(at, format!("missing `{key}`")))
}

fn list<'v, 'i>(
    src: &Source<'_>,
    top: &BTreeMap<String, &'v Value<'i>>,
    key: &str,
) -> Result<&'v [Value<'i>], MultibodyError> {
    match top.get(key) {
        Some(v) => src.array(v, key),
        None => Ok(&[]),
    }
}

fn read_joint(src: &Source<'_>, v: &Value<'_>, lines: &mut Lines) -> Result<crate::Joint, MultibodyError> {
    let t = src.table(v, "a joint", None)?;
    let number = src.uint(need(src, &t, v, "number")?, "number")?;
    if lines.joints.insert(number, src.line_of(v)).is_some() {
        return Err(src.err(v, format!("joint {number} is defined twice")));
    }
    let kind = t.get("kind").map(|k| src.string(k, "kind")).transpose()?.unwrap_or_else(|| "custom".into());
    let q = src.symbols(need(src, &t, v, "q")?, "q")?;
    let p = src.symbols(need(src, &t, v, "p")?, "p")?;
    let mut values = BTreeMap::new();
    for (k, val) in &t {
        if !matches!(k.as_str(), "number" | "kind" | "q" | "p") {
            values.insert(k.clone(), param_value(src, val, k)?);
        }
    }
    let params = JointParams { number, q, p, values };
    let at = |e: MultibodyError| MultibodyError::At { line: src.line_of(v), source: Box::new(e) };
    joint_kind(&kind, number).map_err(at)?.build(&params).map_err(at)
}

fn read_body(src: &Source<'_>, v: &Value<'_>, lines: &mut Lines) -> Result<Body, MultibodyError> {
    let t = src.table(v, "a body", None)?;
    let number = src.uint(need(src, &t, v, "number")?, "number")?;
    if lines.bodies.insert(number, src.line_of(v)).is_some() {
        return Err(src.err(v, format!("body {number} is defined twice")));
    }
    let kind = t.get("type").map(|k| src.string(k, "type")).transpose()?.unwrap_or_else(|| "rigid".into());
    let at = |e: MultibodyError| MultibodyError::At { line: src.line_of(v), source: Box::new(e) };
    let mass = t.get("mass").map(|m| src.expr(m, "mass")).transpose()?.unwrap_or_else(Expr::zero);
    let outboard = match t.get("outboard") {
        Some(o) => src.array(o, "outboard")?,
        None => &[],
    };
    let matrix = |key: &str| -> Result<Option<Matrix>, MultibodyError> {
        t.get(key).map(|m| src.matrix(m, key)).transpose()
    };
    match kind.as_str() {
        "rigid" => {
            src.entries_check(&t, v, &["number", "type", "mass", "com", "inertia", "outboard"])?;
            let mut b = Body::rigid(number).mass(mass);
            if let Some(c) = t.get("com") {
                b = b.com(src.expr3(c, "com")?);
            }
            if let Some(i) = t.get("inertia") {
                b = match i.get_ref() {
                    toml::de::DeValue::Array(a)
                        if a.iter().all(|x| !matches!(x.get_ref(), toml::de::DeValue::Array(_))) =>
                    {
                        b.inertia_diag(src.expr3(i, "inertia (diagonal)")?)
                    }
                    _ => b.inertia(src.matrix3(i, "inertia")?),
                };
            }
            for o in outboard {
                let ot = src.table(o, "an outboard entry", Some(&["joint", "location", "orientation"]))?;
                let j = src.uint(need(src, &ot, o, "joint")?, "joint")?;
                let loc = match ot.get("location") {
                    Some(l) => src.expr3(l, "location")?,
                    None => [Expr::zero(); 3],
                };
                let ori = ot.get("orientation").map(|x| src.matrix3(x, "orientation")).transpose()?;
                b = b.outboard_oriented(j, loc, ori);
            }
            b.build().map_err(at)
        }
        "flexible" => {
            src.entries_check(
                &t,
                v,
                &["number", "type", "mass", "x", "v", "Ccom", "M", "B", "K", "outboard"],
            )?;
            let x = src.symbols(need(src, &t, v, "x")?, "x")?;
            let vv = src.symbols(need(src, &t, v, "v")?, "v")?;
            let (xs, vs): (Vec<String>, Vec<String>) =
                (x.iter().map(|e| e.to_string()).collect(), vv.iter().map(|e| e.to_string()).collect());
            let xr: Vec<&str> = xs.iter().map(String::as_str).collect();
            let vr: Vec<&str> = vs.iter().map(String::as_str).collect();
            let mut b = Body::flexible(number, &xr, &vr).mass(mass);
            if let Some(m) = matrix("Ccom")? {
                b = b.c_com(m);
            }
            if let Some(m) = matrix("M")? {
                b = b.mass_matrix(m);
            }
            if let Some(m) = matrix("B")? {
                b = b.damping(m);
            }
            if let Some(m) = matrix("K")? {
                b = b.stiffness(m);
            }
            for o in outboard {
                let ot = src.table(o, "an outboard entry", Some(&["joint", "C", "orientation"]))?;
                let j = src.uint(need(src, &ot, o, "joint")?, "joint")?;
                let cv = need(src, &ot, o, "C")?;
                let c = src.matrix(cv, "C")?;
                let ori = ot.get("orientation").map(|x| src.matrix3(x, "orientation")).transpose()?;
                b = b.outboard_oriented(j, c, ori);
            }
            b.build().map_err(at)
        }
        other => {
            Err(src.err(v, format!("body {number}: unknown body type `{other}` (known: flexible, rigid)")))
        }
    }
}

/// A force as read: ready for the builder, or a wrench that needs the node's frame first.
enum ReadForce {
    Ready(Force),
    Located(LocatedWrench),
}

/// A wrench whose expressions use the node's base-frame position (`position_names`) or are
/// given along the base frame's axes (`frame = "base"`).
struct LocatedWrench {
    node: u32,
    wrench: [Expr; 6],
    velocity_names: Option<[Expr; 6]>,
    position_names: Option<[Expr; 3]>,
    base_frame: bool,
}

impl LocatedWrench {
    /// The wrench in the node frame with every name replaced by its expression in q and p:
    /// positions by the node origin in the base frame, velocities by the node's twist (turned
    /// into base axes, `R ω` and `R v`, for `frame = "base"`); a base-frame wrench is turned
    /// into the node frame, `(Rᵀ τ; Rᵀ f)`.
    fn resolve(self, sys: &MultibodySystem, kin: &SystemKinematics) -> Result<Force, MultibodyError> {
        let names = self.velocity_names.iter().flatten().chain(self.position_names.iter().flatten());
        if let Some(n) = names.into_iter().find(|n| kin.q().contains(n) || kin.p().contains(n)) {
            return Err(MultibodyError::BadName {
                owner: format!("the force at node {}", self.node),
                name: n.to_string(),
                why: "is a coordinate or quasi-velocity of the model".into(),
            });
        }
        let (g, jac) = kin.node_frame(sys, self.node)?;
        let twist: Vec<Expr> = jac.mul_vec(kin.p())?.into_iter().map(simplify).collect();
        let turn = |r: &Mat3, v: &[Expr]| mat3_vec(r, &[v[0], v[1], v[2]]);
        let rt = mat3_transpose(&g.r);
        let mut pairs = Vec::new();
        if let Some(names) = self.velocity_names {
            let values: Vec<Expr> = if self.base_frame {
                turn(&g.r, &twist[..3]).into_iter().chain(turn(&g.r, &twist[3..])).collect()
            } else {
                twist
            };
            pairs.extend(names.into_iter().zip(values));
        }
        if let Some(names) = self.position_names {
            pairs.extend(names.into_iter().zip(g.d));
        }
        let w = subs_all(&self.wrench, &pairs);
        let w: Vec<Expr> = if self.base_frame {
            turn(&rt, &w[..3]).into_iter().chain(turn(&rt, &w[3..])).collect()
        } else {
            w
        };
        Ok(Force::Wrench {
            node: self.node,
            wrench: [w[0], w[1], w[2], w[3], w[4], w[5]],
            velocity_names: None,
        })
    }
}

fn read_force(src: &Source<'_>, v: &Value<'_>) -> Result<ReadForce, MultibodyError> {
    let t = src.table(
        v,
        "a force",
        Some(&["node", "wrench", "velocity_names", "position_names", "frame", "joint", "values"]),
    )?;
    match (t.get("node"), t.get("joint")) {
        (Some(n), None) => {
            let node = src.uint(n, "node")?;
            let w = src.expr_list(need(src, &t, v, "wrench")?, "wrench", Some(6))?;
            let wrench = [w[0], w[1], w[2], w[3], w[4], w[5]];
            let names = |key: &str, n: usize| {
                t.get(key)
                    .map(|x| {
                        let s = src.symbols(x, key)?;
                        if s.len() == n {
                            Ok(s)
                        } else {
                            Err(src.err(x, format!("{key} must have {n} names")))
                        }
                    })
                    .transpose()
            };
            let velocity_names = names("velocity_names", 6)?.map(|s| [s[0], s[1], s[2], s[3], s[4], s[5]]);
            let position_names = names("position_names", 3)?.map(|s| [s[0], s[1], s[2]]);
            let base_frame = match t.get("frame") {
                None => false,
                Some(f) => match src.string(f, "frame")?.as_str() {
                    "node" => false,
                    "base" => true,
                    other => return Err(src.err(f, format!("unknown frame `{other}` (known: base, node)"))),
                },
            };
            let listed: Vec<Expr> =
                velocity_names.iter().flatten().chain(position_names.iter().flatten()).copied().collect();
            check_names(&format!("the force at node {node}"), &[&listed]).map_err(|e| src.located(v, e))?;
            if position_names.is_none() && !base_frame {
                return Ok(ReadForce::Ready(Force::Wrench { node, wrench, velocity_names }));
            }
            Ok(ReadForce::Located(LocatedWrench { node, wrench, velocity_names, position_names, base_frame }))
        }
        (None, Some(j)) => {
            for key in ["velocity_names", "position_names", "frame"] {
                if let Some(x) = t.get(key) {
                    return Err(
                        src.err(x, format!("`{key}` belongs to a wrench at a node, not to joint forces"))
                    );
                }
            }
            Ok(ReadForce::Ready(Force::Joint {
                joint: src.uint(j, "joint")?,
                values: src.expr_list(need(src, &t, v, "values")?, "values", None)?,
            }))
        }
        _ => Err(src.err(v, "a force has exactly one of `node` (a wrench) or `joint` (actuator values)")),
    }
}

impl Source<'_> {
    /// `e` located at the line of `v`.
    fn located(&self, v: &Value<'_>, e: MultibodyError) -> MultibodyError {
        MultibodyError::At { line: self.line_of(v), source: Box::new(e) }
    }

    /// Refuses keys outside `allowed` in an already split table.
    fn entries_check(
        &self,
        t: &BTreeMap<String, &Value<'_>>,
        at: &Value<'_>,
        allowed: &[&str],
    ) -> Result<(), MultibodyError> {
        match t.keys().find(|k| !allowed.contains(&k.as_str())) {
            Some(k) => Err(self.err(
                t.get(k).copied().unwrap_or(at),
                format!("unknown key `{k}` (allowed: {})", allowed.join(", ")),
            )),
            None => Ok(()),
        }
    }
}

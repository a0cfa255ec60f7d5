//! A multibody system: joints, bodies, the tree as a list of chains of (inboard joint, body)
//! pairs (arbitrary numbering, body 0 the base), gravity, potential terms, generalized forces
//! and constraints. [`SystemBuilder::build`] validates the topology.

use std::collections::{BTreeMap, BTreeSet};

use poincare_cas::fixed::Mat3;
use poincare_cas::{Expr, Matrix};

use crate::body::{Body, Outboard};
use crate::error::MultibodyError;
use crate::joint::Joint;
use crate::joint::check_names;
use crate::loops::{Loop, check_loop};

/// A generalized force.
#[derive(Clone, Debug, PartialEq)]
pub enum Force {
    /// The paper's `GeneralizedForce`: a wrench `(torque; force)` at terminal node `node`,
    /// expressed in the node's frame. The wrench may use `velocity_names`, which stand for the
    /// node frame's twist components `(ωx, ωy, ωz, vx, vy, vz)` in that frame (the paper's
    /// `{w4x, …, v4z}`), so that laws such as `−kappa*atan(v4y/v4x)` can be written.
    Wrench {
        /// Terminal node (or outboard joint) number.
        node: u32,
        /// `(τx, τy, τz, fx, fy, fz)` in the node frame.
        wrench: [Expr; 6],
        /// Names of the node's local velocity components, if the wrench uses them.
        velocity_names: Option<[Expr; 6]>,
    },
    /// Actuator forces on the quasi-velocities of a joint (one per degree of freedom).
    Joint {
        /// Joint number.
        joint: u32,
        /// One generalized force per quasi-velocity of the joint.
        values: Vec<Expr>,
    },
}

/// A kinematic constraint.
#[derive(Clone, Debug, PartialEq)]
pub enum Constraint {
    /// Holonomic `φ(q) = 0` (closed loops); differentiated to `(∂φ/∂q) V(q) p = 0`.
    Holonomic(Vec<Expr>),
    /// Nonholonomic Pfaffian `A(q) p = 0`: one row per constraint, one column per
    /// quasi-velocity of the system (checked when the system is built).
    Pfaffian(Matrix),
    /// A loop closure between two frames of the tree (see [`Loop`]).
    Loop(Loop),
    /// Rolling without side slip at a terminal node (a knife edge, a tire, a skate): the
    /// velocity of the node's origin along `axis` (in the node frame) is zero, one
    /// nonholonomic row.
    NoSlip {
        /// The node.
        node: u32,
        /// The direction in which the node does not move, in the node frame.
        axis: [Expr; 3],
    },
}

/// The validated system.
#[derive(Clone, Debug, PartialEq)]
pub struct MultibodySystem {
    pub(crate) joints: BTreeMap<u32, Joint>,
    pub(crate) bodies: BTreeMap<u32, Body>,
    pub(crate) chains: Vec<Vec<(u32, u32)>>,
    pub(crate) base_outboard: Vec<Outboard>,
    pub(crate) gravity: [Expr; 3],
    pub(crate) potential: Expr,
    pub(crate) forces: Vec<Force>,
    pub(crate) constraints: Vec<Constraint>,
    pub(crate) dependent_rows: DependentRows,
    /// Bodies in order of first appearance in the chains (parents before children).
    pub(crate) order: Vec<u32>,
    /// body → (inboard joint, parent body).
    pub(crate) parent: BTreeMap<u32, (u32, u32)>,
}

impl MultibodySystem {
    /// A builder.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::Expr;
    /// # use poincare_multibody::{Body, Joint, MultibodySystem};
    /// let j = Joint::revolute(1, [0, 0, 1].map(Expr::int), "a", "w").unwrap();
    /// let b = Body::rigid(1).mass(Expr::symbol("m")).com([Expr::symbol("l"), 0.into(), 0.into()]).build().unwrap();
    /// let sys = MultibodySystem::builder().joint(j).body(b).chain(&[(1, 1)]).build().unwrap();
    /// assert_eq!(sys.q(), vec![Expr::symbol("a")]);
    /// ```
    pub fn builder() -> SystemBuilder {
        SystemBuilder::default()
    }

    /// The joint with this number.
    pub fn joint(&self, number: u32) -> Option<&Joint> {
        self.joints.get(&number)
    }

    /// The body with this number.
    pub fn body(&self, number: u32) -> Option<&Body> {
        self.bodies.get(&number)
    }

    /// Bodies in tree order (parents first).
    pub fn body_order(&self) -> &[u32] {
        &self.order
    }

    /// Inboard joint and parent body of `body`.
    pub fn parent(&self, body: u32) -> Option<(u32, u32)> {
        self.parent.get(&body).copied()
    }

    /// Placements of joints on the base (empty: all at the base origin).
    pub fn base_outboard(&self) -> &[Outboard] {
        &self.base_outboard
    }

    /// The chains as given.
    pub fn chains(&self) -> &[Vec<(u32, u32)>] {
        &self.chains
    }

    /// Gravity vector in the base frame.
    pub fn gravity(&self) -> [Expr; 3] {
        self.gravity
    }

    /// The generalized forces.
    pub fn forces(&self) -> &[Force] {
        &self.forces
    }

    /// The constraints.
    pub fn constraints(&self) -> &[Constraint] {
        &self.constraints
    }

    /// The system with more constraints (loop closures of a URDF robot's side file, for
    /// instance), checked as [`SystemBuilder::build`] checks them.
    ///
    /// # Errors
    /// [`MultibodyError::Loop`] for a loop whose ends do not fit the system or whose name is
    /// taken.
    pub fn with_constraints(
        mut self,
        constraints: Vec<Constraint>,
    ) -> Result<MultibodySystem, MultibodyError> {
        self.constraints.extend(constraints);
        check_loops(&self)?;
        Ok(self)
    }

    /// The system with dependent constraint rows treated as `d` says.
    #[must_use]
    pub fn with_dependent_rows(mut self, d: DependentRows) -> MultibodySystem {
        self.dependent_rows = d;
        self
    }

    /// What becomes of constraint rows that depend on the others.
    pub fn dependent_rows(&self) -> DependentRows {
        self.dependent_rows
    }

    /// The loop closures among the constraints.
    pub fn loops(&self) -> impl Iterator<Item = &Loop> {
        self.constraints.iter().filter_map(|c| match c {
            Constraint::Loop(l) => Some(l),
            _ => None,
        })
    }

    /// The user potential energy term.
    pub fn potential(&self) -> Expr {
        self.potential
    }

    /// Configuration coordinates: per body in tree order, its inboard joint's q, then its
    /// deformation coordinates x.
    pub fn q(&self) -> Vec<Expr> {
        self.coordinates(|j| j.q(), |b| b.deformation().0)
    }

    /// Quasi-velocities, in the order of [`MultibodySystem::q`].
    pub fn p(&self) -> Vec<Expr> {
        self.coordinates(|j| j.p(), |b| b.deformation().1)
    }

    fn coordinates<'a>(
        &'a self,
        fj: impl Fn(&'a Joint) -> &'a [Expr],
        fb: impl Fn(&'a Body) -> &'a [Expr],
    ) -> Vec<Expr> {
        let mut out = Vec::new();
        for b in &self.order {
            let (j, _) = self.parent[b];
            out.extend_from_slice(fj(&self.joints[&j]));
            out.extend_from_slice(fb(&self.bodies[b]));
        }
        out
    }

    /// The body carrying outboard entry `number` (a joint location or terminal node), with the
    /// entry; `None` for the base.
    pub(crate) fn find_node(&self, number: u32) -> Result<(Option<u32>, &Outboard), MultibodyError> {
        for b in &self.order {
            if let Some(o) = self.bodies[b].find_outboard(number) {
                return Ok((Some(*b), o));
            }
        }
        self.base_outboard
            .iter()
            .find(|o| o.number == number)
            .map(|o| (None, o))
            .ok_or(MultibodyError::UnknownNode { node: number })
    }

    /// Terminal nodes: outboard entries no body hangs from.
    pub fn terminal_nodes(&self) -> Vec<u32> {
        let inboard: BTreeSet<u32> = self.parent.values().map(|(j, _)| *j).collect();
        self.order
            .iter()
            .flat_map(|b| self.bodies[b].outboard.iter().map(|o| o.number))
            .filter(|n| !inboard.contains(n))
            .collect()
    }
}

/// Builds a [`MultibodySystem`].
#[derive(Clone, Debug, Default)]
#[must_use]
pub struct SystemBuilder {
    joints: Vec<Joint>,
    bodies: Vec<Body>,
    chains: Vec<Vec<(u32, u32)>>,
    base_outboard: Vec<Outboard>,
    gravity: Option<[Expr; 3]>,
    potential: Vec<Expr>,
    forces: Vec<Force>,
    constraints: Vec<Constraint>,
    dependent_rows: DependentRows,
}

/// What becomes of constraint rows that depend on the others (generically, at random
/// points): a planar loop closed by a ball joint has a row that vanishes identically.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum DependentRows {
    /// They are refused, naming them: a model file says what it means.
    #[default]
    Refuse,
    /// They are left out (their multipliers are zero), and the equations name them
    /// ([`MultiplierEquations::dropped`](crate::MultiplierEquations::dropped)): for imported
    /// robots whose loop joints are written as ball joints, as SDF writes Cassie's.
    Drop,
}

impl SystemBuilder {
    /// Adds a joint.
    pub fn joint(mut self, j: Joint) -> Self {
        self.joints.push(j);
        self
    }

    /// Adds a body.
    pub fn body(mut self, b: Body) -> Self {
        self.bodies.push(b);
        self
    }

    /// Adds a chain of (inboard joint, body) pairs, starting at the base.
    pub fn chain(mut self, pairs: &[(u32, u32)]) -> Self {
        self.chains.push(pairs.to_vec());
        self
    }

    /// Places a joint on the base at `location` (default: at the base origin, base axes).
    pub fn base_joint_location(mut self, joint: u32, location: [Expr; 3], orientation: Option<Mat3>) -> Self {
        self.base_outboard.push(Outboard {
            number: joint,
            loc: Matrix::column(&location),
            rot: Matrix::zeros(3, 1),
            orientation,
        });
        self
    }

    /// Gravity vector in the base frame (default zero).
    pub fn gravity(mut self, g: [Expr; 3]) -> Self {
        self.gravity = Some(g);
        self
    }

    /// Adds a term to the potential energy (a function of q and parameters).
    pub fn potential(mut self, u: Expr) -> Self {
        self.potential.push(u);
        self
    }

    /// Adds a generalized force.
    pub fn force(mut self, f: Force) -> Self {
        self.forces.push(f);
        self
    }

    /// What becomes of constraint rows that depend on the others (default: refused).
    pub fn dependent_rows(mut self, d: DependentRows) -> Self {
        self.dependent_rows = d;
        self
    }

    /// Adds a constraint.
    pub fn constraint(mut self, c: Constraint) -> Self {
        self.constraints.push(c);
        self
    }

    /// Validates the topology and names, and builds.
    ///
    /// # Errors
    /// Unknown bodies or joints, repeated numbers, conflicting chains, cycles, disconnected
    /// bodies, joints not on their inboard body, repeated coordinate names, malformed forces.
    pub fn build(self) -> Result<MultibodySystem, MultibodyError> {
        let mut joints = BTreeMap::new();
        for j in self.joints {
            let n = j.number;
            if joints.insert(n, j).is_some() {
                return Err(MultibodyError::JointDimensions {
                    joint: n,
                    detail: "joint number defined twice".into(),
                });
            }
        }
        let mut bodies = BTreeMap::new();
        for b in self.bodies {
            let n = b.number;
            if n == 0 {
                return Err(MultibodyError::BodyData {
                    body: 0,
                    detail: "body 0 is the base and cannot be defined".into(),
                });
            }
            if bodies.insert(n, b).is_some() {
                return Err(MultibodyError::BodyData { body: n, detail: "body number defined twice".into() });
            }
        }
        let (order, parent) = topology(&self.chains, &joints, &bodies, &self.base_outboard)?;
        let sys = MultibodySystem {
            joints,
            bodies,
            chains: self.chains,
            base_outboard: self.base_outboard,
            gravity: self.gravity.unwrap_or([Expr::zero(); 3]),
            potential: Expr::add_all(self.potential),
            forces: self.forces,
            constraints: self.constraints,
            dependent_rows: self.dependent_rows,
            order,
            parent,
        };
        let (q, p) = (sys.q(), sys.p());
        check_names("system", &[&q, &p])?;
        check_forces(&sys)?;
        check_loops(&sys)?;
        crate::data_checks::check_data(&sys)?;
        Ok(sys)
    }
}

type Topology = (Vec<u32>, BTreeMap<u32, (u32, u32)>);

fn topology(
    chains: &[Vec<(u32, u32)>],
    joints: &BTreeMap<u32, Joint>,
    bodies: &BTreeMap<u32, Body>,
    base: &[Outboard],
) -> Result<Topology, MultibodyError> {
    let mut order = Vec::new();
    let mut parent: BTreeMap<u32, (u32, u32)> = BTreeMap::new();
    let mut joint_user: BTreeMap<u32, u32> = BTreeMap::new();
    for chain in chains {
        let mut prev = 0;
        let mut in_chain = BTreeSet::new();
        for &(j, b) in chain {
            if b == 0 || !bodies.contains_key(&b) {
                return Err(MultibodyError::UnknownBody { body: b });
            }
            if !joints.contains_key(&j) {
                return Err(MultibodyError::UnknownJoint { joint: j });
            }
            if !in_chain.insert(b) {
                return Err(MultibodyError::Cycle { body: b });
            }
            match parent.get(&b) {
                Some(&(j0, p0)) if (j0, p0) != (j, prev) => {
                    return Err(MultibodyError::TreeConflict {
                        body: b,
                        detail: format!(
                            "one chain attaches it by joint {j0} to body {p0}, another by joint {j} to body {prev}"
                        ),
                    });
                }
                Some(_) => {}
                None => {
                    if let Some(&other) = joint_user.get(&j) {
                        return Err(MultibodyError::TreeConflict {
                            body: b,
                            detail: format!("joint {j} is already the inboard joint of body {other}"),
                        });
                    }
                    let on_parent = if prev == 0 {
                        base.is_empty() || base.iter().any(|o| o.number == j)
                    } else {
                        bodies[&prev].find_outboard(j).is_some()
                    };
                    if !on_parent {
                        return Err(MultibodyError::JointNotOnBody { joint: j, body: prev });
                    }
                    joint_user.insert(j, b);
                    parent.insert(b, (j, prev));
                    order.push(b);
                }
            }
            prev = b;
        }
    }
    // With consistent attachments every body's ancestry ends at the base; walk it to be sure.
    for &b in &order {
        let (mut cur, mut steps) = (b, 0);
        while cur != 0 {
            cur = parent[&cur].1;
            steps += 1;
            if steps > order.len() {
                return Err(MultibodyError::Cycle { body: b });
            }
        }
    }
    if let Some(b) = bodies.keys().find(|b| !parent.contains_key(b)) {
        return Err(MultibodyError::Disconnected { body: *b });
    }
    Ok((order, parent))
}

/// Every loop's ends exist and are rigid, and loop names are distinct.
fn check_loops(sys: &MultibodySystem) -> Result<(), MultibodyError> {
    let mut names = BTreeSet::new();
    for c in &sys.constraints {
        if let Constraint::Loop(l) = c {
            check_loop(sys, l)?;
            if !names.insert(l.name.as_str()) {
                return Err(MultibodyError::Loop {
                    name: l.name.clone(),
                    detail: "two loops have this name".into(),
                });
            }
        }
    }
    Ok(())
}

fn check_forces(sys: &MultibodySystem) -> Result<(), MultibodyError> {
    for (i, f) in sys.forces.iter().enumerate() {
        let index = i + 1;
        match f {
            Force::Wrench { node, velocity_names, .. } => {
                let (body, _) = sys.find_node(*node)?;
                if body.is_none() {
                    return Err(MultibodyError::Force {
                        index,
                        detail: format!("node {node} is on the base, which does not move"),
                    });
                }
                if let Some(names) = velocity_names {
                    check_names(&format!("force {index}"), &[names])?;
                }
            }
            Force::Joint { joint, values } => {
                let j = sys.joints.get(joint).ok_or(MultibodyError::UnknownJoint { joint: *joint })?;
                if !sys.parent.values().any(|(jj, _)| jj == joint) {
                    return Err(MultibodyError::Force {
                        index,
                        detail: format!("joint {joint} is not in the tree"),
                    });
                }
                if values.len() != j.dof() {
                    return Err(MultibodyError::Force {
                        index,
                        detail: format!(
                            "joint {joint} has {} quasi-velocities but {} forces are given",
                            j.dof(),
                            values.len()
                        ),
                    });
                }
            }
        }
    }
    Ok(())
}

//! Joint kinds as plugins: a [`JointKind`] turns the parameters a model file gives into a
//! [`Joint`]. Kinds are registered with [`register_joint_kind!`](crate::register_joint_kind)
//! (the name is the kind's [`JointKind::name`], written once) and looked up by name in the
//! workspace's one plugin registry ([`poincare_cas::Registry`]).
//!
//! ```
//! use poincare_cas::{Expr, Matrix};
//! use poincare_multibody::{Joint, JointBuilder, JointKind, JointParams, MultibodyError, register_joint_kind};
//!
//! /// A revolute joint about z with a fixed name, as a third-party crate would write it.
//! struct TurnTable;
//! impl JointKind for TurnTable {
//!     fn name(&self) -> &'static str { "turntable" }
//!     fn build(&self, p: &JointParams) -> Result<Joint, MultibodyError> {
//!         let h = Matrix::column(&[0, 0, 1, 0, 0, 0].map(Expr::int));
//!         JointBuilder::new(p.number).kind(self.name()).simple(h).q(p.q.clone()).p(p.p.clone()).build()
//!     }
//! }
//! register_joint_kind!(TurnTable);
//!
//! let kind = poincare_multibody::joint_kind("turntable", 1).unwrap();
//! assert_eq!(kind.name(), "turntable");
//! ```
//!
//! Two kinds registered under one name make that name an error
//! ([`MultibodyError::DuplicateJointKind`], naming both registrants); the other kinds stay
//! usable. A plugin crate must be referenced from the final binary (`use my_joints as _;`), or
//! the linker may drop its registrations.

use std::collections::BTreeMap;
use std::sync::LazyLock;

use poincare_cas::{Entry, Expr, Matrix, Registry, RegistryError, Site};

use crate::error::MultibodyError;
use crate::joint::Joint;

/// A parameter value from a model file: an expression, a list, or a matrix (a list of rows).
#[derive(Clone, Debug, PartialEq)]
pub enum ParamValue {
    /// A single expression (numbers included).
    Scalar(Expr),
    /// A list of expressions.
    Vector(Vec<Expr>),
    /// A matrix, written in a model file as a list of rows of one length.
    Matrix(Matrix),
    /// A word (for example an Euler sequence `"zyx"`).
    Word(String),
}

/// What a joint kind is built from: the joint number, its coordinate and quasi-velocity
/// names, and the kind's own named parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct JointParams {
    /// Joint number (for error messages).
    pub number: u32,
    /// Coordinate names.
    pub q: Vec<Expr>,
    /// Quasi-velocity names.
    pub p: Vec<Expr>,
    /// Named parameters (`axis`, `pitch`, `H`, `r`, …).
    pub values: BTreeMap<String, ParamValue>,
}

impl JointParams {
    /// Parameters with names `q`, `p` and no other values.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::Expr;
    /// # use poincare_multibody::JointParams;
    /// let p = JointParams::new(1, &["a"], &["wa"]).with_vector("axis", &[0, 0, 1].map(Expr::int));
    /// assert_eq!(p.vector("revolute", "axis", 3).unwrap()[2], Expr::one());
    /// ```
    pub fn new(number: u32, q: &[&str], p: &[&str]) -> JointParams {
        JointParams {
            number,
            q: q.iter().map(|n| Expr::symbol(n)).collect(),
            p: p.iter().map(|n| Expr::symbol(n)).collect(),
            values: BTreeMap::new(),
        }
    }

    /// Adds a vector parameter.
    #[must_use]
    pub fn with_vector(mut self, name: &str, v: &[Expr]) -> JointParams {
        self.values.insert(name.into(), ParamValue::Vector(v.to_vec()));
        self
    }

    /// Adds a scalar parameter.
    #[must_use]
    pub fn with_scalar(mut self, name: &str, v: Expr) -> JointParams {
        self.values.insert(name.into(), ParamValue::Scalar(v));
        self
    }

    /// Adds a word parameter.
    #[must_use]
    pub fn with_word(mut self, name: &str, w: &str) -> JointParams {
        self.values.insert(name.into(), ParamValue::Word(w.into()));
        self
    }

    /// Adds a matrix parameter.
    ///
    /// # Example
    /// ```
    /// # use poincare_cas::{Expr, Matrix};
    /// # use poincare_multibody::JointParams;
    /// let h = Matrix::column(&[0, 0, 1, 0, 0, 0].map(Expr::int));
    /// let p = JointParams::new(1, &["a"], &["wa"]).with_matrix("H", h.clone());
    /// assert_eq!(p.matrix("custom", "H").unwrap(), h);
    /// ```
    #[must_use]
    pub fn with_matrix(mut self, name: &str, m: Matrix) -> JointParams {
        self.values.insert(name.into(), ParamValue::Matrix(m));
        self
    }

    /// The error for parameter `param` of kind `kind`.
    pub fn error(&self, kind: &str, param: &str, why: impl Into<String>) -> MultibodyError {
        MultibodyError::JointParameter {
            joint: self.number,
            kind: kind.into(),
            param: param.into(),
            why: why.into(),
        }
    }

    /// A vector parameter of length `len`.
    ///
    /// # Errors
    /// [`MultibodyError::JointParameter`] when missing or of another shape.
    pub fn vector(&self, kind: &str, name: &str, len: usize) -> Result<Vec<Expr>, MultibodyError> {
        match self.values.get(name) {
            Some(ParamValue::Vector(v)) if v.len() == len => Ok(v.clone()),
            Some(_) => Err(self.error(kind, name, format!("expected a list of {len} expressions"))),
            None => Err(self.error(kind, name, "missing")),
        }
    }

    /// An optional vector parameter of length `len`, or `default`.
    ///
    /// # Errors
    /// As [`JointParams::vector`] when present but malformed.
    pub fn vector_or(&self, kind: &str, name: &str, default: &[Expr]) -> Result<Vec<Expr>, MultibodyError> {
        if self.values.contains_key(name) {
            self.vector(kind, name, default.len())
        } else {
            Ok(default.to_vec())
        }
    }

    /// A scalar parameter.
    ///
    /// # Errors
    /// [`MultibodyError::JointParameter`] when missing or not a single expression.
    pub fn scalar(&self, kind: &str, name: &str) -> Result<Expr, MultibodyError> {
        match self.values.get(name) {
            Some(ParamValue::Scalar(e)) => Ok(*e),
            Some(_) => Err(self.error(kind, name, "expected a single expression")),
            None => Err(self.error(kind, name, "missing")),
        }
    }

    /// A matrix parameter; an empty list is the `0x0` matrix.
    ///
    /// # Errors
    /// [`MultibodyError::JointParameter`] when missing or not a matrix.
    pub fn matrix(&self, kind: &str, name: &str) -> Result<Matrix, MultibodyError> {
        match self.values.get(name) {
            Some(ParamValue::Matrix(m)) => Ok(m.clone()),
            Some(ParamValue::Vector(v)) if v.is_empty() => Ok(Matrix::zeros(0, 0)),
            Some(_) => Err(self.error(kind, name, "expected a list of rows")),
            None => Err(self.error(kind, name, "missing")),
        }
    }

    /// An optional word parameter, or `default`.
    ///
    /// # Errors
    /// [`MultibodyError::JointParameter`] when present but not a word.
    pub fn word_or(&self, kind: &str, name: &str, default: &str) -> Result<String, MultibodyError> {
        match self.values.get(name) {
            Some(ParamValue::Word(w)) => Ok(w.clone()),
            Some(ParamValue::Scalar(e)) if e.as_symbol().is_some() => Ok(e.to_string()),
            Some(_) => Err(self.error(kind, name, "expected a word")),
            None => Ok(default.into()),
        }
    }

    /// Refuses parameters outside `allowed` (catches typos in model files).
    ///
    /// # Errors
    /// [`MultibodyError::JointParameter`] naming the first unexpected parameter.
    pub fn only(&self, kind: &str, allowed: &[&str]) -> Result<(), MultibodyError> {
        match self.values.keys().find(|k| !allowed.contains(&k.as_str())) {
            Some(k) => Err(self.error(
                kind,
                k,
                format!("not a parameter of this kind (allowed: {})", allowed.join(", ")),
            )),
            None => Ok(()),
        }
    }
}

/// A kind of joint, looked up by the name a model file uses.
pub trait JointKind: Sync {
    /// The name in model files (`revolute`, `helical`, …).
    fn name(&self) -> &'static str;
    /// Builds the joint from its parameters.
    ///
    /// # Errors
    /// Malformed or missing parameters, or an invalid resulting joint.
    fn build(&self, params: &JointParams) -> Result<Joint, MultibodyError>;
}

/// The registration record of a joint kind, as [`register_joint_kind!`](crate::register_joint_kind)
/// writes it.
pub struct JointKindRegistration {
    /// The kind.
    pub kind: &'static dyn JointKind,
    /// Where it was registered.
    pub site: Site,
}

inventory::collect!(JointKindRegistration);

/// Registers a joint kind (a constant value of a type implementing [`JointKind`]) under its
/// [`JointKind::name`], recording the calling module, file and line for the error on a
/// duplicate name.
#[macro_export]
macro_rules! register_joint_kind {
    ($kind:expr $(,)?) => {
        $crate::inventory::submit! {
            $crate::JointKindRegistration { kind: &$kind, site: $crate::__registration_site!() }
        }
    };
}

static REGISTRY: LazyLock<Registry<&'static dyn JointKind>> = LazyLock::new(|| {
    Registry::new(inventory::iter::<JointKindRegistration>.into_iter().map(|r| Entry {
        name: r.kind.name(),
        item: r.kind,
        site: r.site,
    }))
});

/// The registered kind called `name`; `joint` is only used in the error.
///
/// # Errors
/// [`MultibodyError::UnknownJointKind`] with the sorted list of known kinds, or
/// [`MultibodyError::DuplicateJointKind`] naming both registrants when two plugins claim one
/// name.
pub fn joint_kind(name: &str, joint: u32) -> Result<&'static dyn JointKind, MultibodyError> {
    REGISTRY.get(name).copied().map_err(|e| match e {
        RegistryError::Unknown { name, known } => {
            MultibodyError::UnknownJointKind { joint, kind: name, known }
        }
        RegistryError::Duplicate { name, first, second } => {
            MultibodyError::DuplicateJointKind { name, registrants: Box::new([first, second]) }
        }
    })
}

/// The names of all registered joint kinds, sorted.
pub fn known_joint_kinds() -> Vec<&'static str> {
    REGISTRY.names()
}

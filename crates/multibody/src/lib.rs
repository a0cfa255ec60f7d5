//! # poincare-multibody
//!
//! Explicit symbolic equations of motion for multibody systems of rigid and flexible bodies
//! joined by simple and compound joints, in Poincaré's form
//! `q' = V(q) p`, `M(q) p' + C(q,p) p + F(q,p) = Q`, re-creating the paper's *Dynamics* package:
//! joints `{r, H, q, p}` ([`Joint`], kinds as [`JointKind`] plugins), bodies ([`Body`]), trees
//! of chains ([`MultibodySystem`]), the joint kinematics X, H, V ([`joints`]), system
//! kinematics ([`SystemKinematics`]), the equations ([`create_model_sim`], [`create_model`]),
//! generalized forces ([`Force`]), constraints ([`reduce_constraints`]), TOML model files
//! ([`load_model`]) and URDF robots ([`load_urdf`]).
//!
//! ```
//! use poincare_cas::Expr;
//! use poincare_multibody::{Body, Joint, MultibodySystem, create_model_sim};
//!
//! // A pendulum swinging in the x-y plane under gravity -g·y.
//! let (m, l, g) = (Expr::symbol("m"), Expr::symbol("l"), Expr::symbol("g"));
//! let joint = Joint::revolute(1, [0, 0, 1].map(Expr::int), "a", "w").unwrap();
//! let body = Body::rigid(1).mass(m).com([l, 0.into(), 0.into()]).build().unwrap();
//! let sys = MultibodySystem::builder()
//!     .joint(joint)
//!     .body(body)
//!     .chain(&[(1, 1)])
//!     .gravity([0.into(), -g, 0.into()])
//!     .build()
//!     .unwrap();
//! let eq = create_model_sim(&sys).unwrap();
//! assert_eq!(eq.m[(0, 0)], m * l.powi(2));
//! ```
//!
//! Joint kinds from other crates register themselves with [`register_joint_kind!`] (see
//! [`JointKind`]); such a crate must be referenced from the final binary (`use my_joints as _;`)
//! or the linker may drop it.

#![allow(non_snake_case)]

mod articulated;
mod body;
mod body_motion;
mod builtin_joints;
mod composite_inertia;
mod constraints;
mod data_checks;
mod derivatives;
mod derivatives_eval;
mod equations;
mod error;
mod evaluate;
mod first_order;
mod inverse_dynamics;
mod joint;
mod joint_kind;
mod joint_kinematics;
mod loops;
mod mjcf;
mod model_file;
pub mod models;
mod multibody_ode;
mod printed_size;
mod report;
mod rewrite;
mod se3;
mod simplify;
mod system;
mod system_kinematics;
mod urdf;

pub use articulated::{ForwardDynamics, forward_dynamics};
pub use body::{Body, FlexibleBodyBuilder, Outboard, RigidBodyBuilder};
pub use constraints::{
    MultiplierEquations, REDUCE_LIMIT, ReducedEquations, multiplier_form, reduce_constraints,
};
pub use derivatives::{
    DerivativeFactors, DynamicsDerivatives, InverseDynamicsDerivatives, derivative_factors,
    forward_dynamics_derivatives, inverse_dynamics_derivatives,
};
pub use derivatives_eval::{
    CompiledDerivatives, CompiledInverseDerivatives, CompiledInverseDynamics, DerivativeValues,
    InverseDerivativeValues,
};
pub use equations::{
    Equations, EquationsOptions, Model, create_model, create_model_sim, create_model_sim_with,
    generalized_force,
};
pub use error::MultibodyError;
pub use evaluate::{AT_POINT_RESIDUAL, PointValues};
pub use first_order::{FirstOrder, replace_function_all};
pub use inverse_dynamics::{InverseDynamics, inverse_dynamics};
pub use joint::{Joint, JointBuilder};
pub use joint_kind::{
    JointKind, JointKindRegistration, JointParams, ParamValue, joint_kind, known_joint_kinds,
};
pub use joint_kinematics::{JointKinematics, joint_kinematics, joints};
pub use loops::{Loop, LoopEnd, LoopKind};
pub use mjcf::{is_mjcf_file, load_mjcf, parse_mjcf};
pub use model_file::{LoadedModel, load_model, parse_model};
pub use multibody_ode::{MultibodyOde, OdeError, OdeSpec, equations_ode, multibody_ode};
pub use poincare_model::IoError;
pub use printed_size::printed_len_all;
pub use report::{Emit, EquationsReport, Part};
pub use simplify::simplify;
pub use system::{Constraint, DependentRows, Force, MultibodySystem, SystemBuilder};
pub use system_kinematics::SystemKinematics;
pub use urdf::{
    FLOATING_BASE_P, FLOATING_BASE_Q, UrdfErrorKind, UrdfJointInfo, UrdfJointKind, UrdfLimits, UrdfLinkInfo,
    UrdfMimic, UrdfModel, UrdfOptions, is_robot_file, load_robot, load_sdf_model, load_urdf, load_urdf_model,
    parse_sdf_model, parse_urdf, parse_urdf_model,
};

#[doc(hidden)]
pub use inventory;

#[doc(hidden)]
pub use poincare_cas::__registration_site;
/// The names most programs need.
pub mod prelude {
    pub use crate::{
        Body, Force, Joint, MultibodyError, MultibodySystem, SystemKinematics, create_model,
        create_model_sim, load_model, parse_model,
    };
}

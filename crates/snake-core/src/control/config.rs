//! The controller's configuration document (`controller` in a scenario): the law, the gait,
//! the joint-tracking and head-control gains, the switching function, the guidance and the
//! nominal friction (or fluid) the model-based laws cancel; validated here once.

use super::adaptation::Adaptation;
use super::gait::Gait;
use super::guidance::Guidance;
use super::law::ControlLaw;
use super::switching::Switching;
use crate::error::SnakeError;
use crate::fluid::Fluid;
use crate::ground::Friction;
use crate::params::RobotParams;
use crate::validate::{check_each, check_non_negative, check_positive};
use nalgebra::allocator::Allocator;
use nalgebra::{Const, DefaultAllocator, Dim, OVector, U1};
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// Gains of the joint-tracking law `ϑ = q̈_ref + K Φ̇ + γ σ(s)`, `s = Φ̇ + K Φ` (eq. (40)–(46)),
/// for `J = N − 1` joints (a compile-time [`Const`] or a run-time [`Dyn`](nalgebra::Dyn)
/// length).
///
/// A document writes `k` and `gamma` as plain lists whatever the storage.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Deserialize),
    serde(
        default = "JointControl::<J>::default",
        deny_unknown_fields,
        bound = ""
    )
)]
#[cfg_attr(
    feature = "schemars",
    derive(schemars::JsonSchema),
    schemars(rename = "JointControl", bound = "OVector<f64, J>: serde::Serialize")
)]
pub struct JointControl<J: Dim>
where
    DefaultAllocator: Allocator<J>,
{
    /// `K = diag(k_i)`, 1/s, `N − 1` values each `> 0`: the slope of the sliding surface; on it
    /// the joint errors decay like `e^{−k_i t}`. Default 2 for every joint.
    #[cfg_attr(
        feature = "serde",
        serde(deserialize_with = "crate::spelling::joint_values")
    )]
    #[cfg_attr(feature = "schemars", schemars(with = "crate::schema::Values"))]
    pub k: OVector<f64, J>,
    /// `γ = diag(γ_i)`, rad/s², `N − 1` values each `>= 0`: the robust gain, which must exceed
    /// the bound on the model error `‖G_i‖` (eq. (48)). Default 15 for every joint.
    #[cfg_attr(
        feature = "serde",
        serde(deserialize_with = "crate::spelling::joint_values")
    )]
    #[cfg_attr(feature = "schemars", schemars(with = "crate::schema::Values"))]
    pub gamma: OVector<f64, J>,
    /// Optional symmetric actuator limit: every torque is clamped to `±torque_limit`, N m,
    /// `> 0`. With a limit the linearisation is no longer exact while it is active; runs count
    /// the clipped evaluations. Default: none.
    pub torque_limit: Option<f64>,
}

impl<const J: usize> Copy for JointControl<Const<J>> {}

#[cfg(feature = "serde")]
impl<J: Dim> Serialize for JointControl<J>
where
    DefaultAllocator: Allocator<J>,
{
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use crate::spelling::PlainList;
        use serde::ser::SerializeStruct;
        let mut table = serializer.serialize_struct("JointControl", 3)?;
        table.serialize_field("k", &PlainList(&self.k))?;
        table.serialize_field("gamma", &PlainList(&self.gamma))?;
        table.serialize_field("torque_limit", &self.torque_limit)?;
        table.end()
    }
}

impl<J: Dim> Default for JointControl<J>
where
    DefaultAllocator: Allocator<J>,
{
    /// The paper's gains: `K = 2I`, `γ = 15I`, no torque limit. A run-time length starts with
    /// empty lists, which [`JointControl::for_joints`] fills once the robot is known.
    fn default() -> Self {
        Self {
            k: per_joint(2.0),
            gamma: per_joint(15.0),
            torque_limit: None,
        }
    }
}

/// `value` for every joint of a compile-time length; an empty list for a run-time one.
fn per_joint<J: Dim>(value: f64) -> OVector<f64, J>
where
    DefaultAllocator: Allocator<J>,
{
    OVector::from_element_generic(J::from_usize(J::try_to_usize().unwrap_or(0)), U1, value)
}

impl<J: Dim> JointControl<J>
where
    DefaultAllocator: Allocator<J>,
{
    /// The gains for a robot of `joints` joints: a list left empty (not given in a run-time
    /// sized document) becomes the paper's value for every joint. A compile-time length is
    /// never empty, so its gains come back as they are.
    pub fn for_joints(self, joints: usize) -> Self {
        let filled = |values: OVector<f64, J>, value| {
            if values.is_empty() && joints > 0 {
                OVector::from_element_generic(J::from_usize(joints), U1, value)
            } else {
                values
            }
        };
        Self {
            k: filled(self.k, 2.0),
            gamma: filled(self.gamma, 15.0),
            torque_limit: self.torque_limit,
        }
    }

    /// The same gains in vectors sized at run time (for a [`DynController`](crate::DynController)).
    #[cfg(feature = "alloc")]
    pub fn to_run_time(&self) -> JointControl<nalgebra::Dyn> {
        JointControl::<nalgebra::Dyn> {
            k: nalgebra::DVector::from_column_slice(self.k.as_slice()),
            gamma: nalgebra::DVector::from_column_slice(self.gamma.as_slice()),
            torque_limit: self.torque_limit,
        }
    }
}

/// Gains of the head-angle law `s_θ = θ̃̇ + Λθ̃` (eq. (52)) and its compensator (eq. (57)).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(default, deny_unknown_fields)
)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
pub struct HeadControl {
    /// `Λ`, 1/s, `> 0`: on `s_θ = 0` the head error decays like `e^{−Λt}`. Default 4.
    pub lambda: f64,
    /// `γ_θ`, rad/s², `>= 0`: the robust gain of the head-angle law. Default 10.
    pub gamma_theta: f64,
    /// The compensator divides by `Σβ_i`; below this magnitude (`> 0`) the step fails with
    /// [`SnakeError::SingularCompensator`] rather than produce a huge or infinite `φ̈_o`.
    /// Default 1e-6.
    pub min_beta_sum: f64,
}

impl Default for HeadControl {
    /// The paper's gains: `Λ = 4`, `γ_θ = 10`; `|Σβ| >= 1e-6`.
    fn default() -> Self {
        Self {
            lambda: 4.0,
            gamma_theta: 10.0,
            min_beta_sum: 1e-6,
        }
    }
}

/// Everything the controller needs besides the robot's geometry and inertia, for `J = N − 1`
/// joints.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(
        default = "ControllerConfig::<J>::default",
        deny_unknown_fields,
        bound = ""
    )
)]
#[cfg_attr(
    feature = "schemars",
    derive(schemars::JsonSchema),
    schemars(
        rename = "ControllerConfig",
        bound = "OVector<f64, J>: serde::Serialize"
    )
)]
pub struct ControllerConfig<J: Dim>
where
    DefaultAllocator: Allocator<J>,
{
    /// The control law: `sliding_mode` (the paper's, the default), or the baselines `linear`
    /// (the same structure with linear feedback) and `pd` (model-free PD joint control with a
    /// proportional heading offset).
    #[cfg_attr(
        feature = "serde",
        serde(deserialize_with = "crate::spelling::bare_or_tagged")
    )]
    #[cfg_attr(
        feature = "schemars",
        schemars(schema_with = "crate::schema::bare_or_tagged::<ControlLaw>")
    )]
    pub law: ControlLaw,
    /// The friction the controller believes in (the identified `ĉ_t, ĉ_n`). Default: the
    /// paper's `ĉ_t = 1`, `ĉ_n = 10` (half the true friction of its scenario).
    pub nominal_friction: Friction,
    /// The water the controller believes in, for a robot that swims (docs/model.md §11): the
    /// table of `robot.fluid` without the current, which the controller does not know (a
    /// current other than zero is an error). With it the partial feedback linearisation and
    /// the head-angle compensator use this fluid's drag, added mass and torque where they use
    /// `nominal_friction` otherwise (which is then unused). Default: none (the controller's
    /// model is the viscous ground `nominal_friction`, even for a swimming robot).
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    pub nominal_fluid: Option<Fluid>,
    /// The gait the joints track. Default: the paper's.
    pub gait: Gait,
    /// Joint-tracking gains. Default: the paper's.
    pub joint_control: JointControl<J>,
    /// Head-angle gains. Default: the paper's.
    pub head_control: HeadControl,
    /// The switching function `σ` of both sliding-mode laws: `sign` (default), `saturation`
    /// or `tanh`.
    #[cfg_attr(
        feature = "serde",
        serde(deserialize_with = "crate::spelling::bare_or_tagged")
    )]
    #[cfg_attr(
        feature = "schemars",
        schemars(schema_with = "crate::schema::bare_or_tagged::<Switching>")
    )]
    pub switching: Switching,
    /// Line-of-sight guidance and the path. Default: `Δ = 3 m` along the x-axis.
    pub guidance: Guidance,
    /// What the controller adapts online: `none` (the default: the paper's law, which uses
    /// `nominal_friction` throughout) or `friction` (the ground's viscous `ĉ_t, ĉ_n`, estimated
    /// from the robot's momentum and used wherever the law uses `nominal_friction`, which is
    /// the initial estimate; docs/model.md §13). Only for the model-based laws on a ground
    /// (not `pd`, not with `nominal_fluid`).
    #[cfg_attr(
        feature = "serde",
        serde(
            default,
            deserialize_with = "crate::spelling::bare_or_tagged",
            skip_serializing_if = "Adaptation::is_none"
        )
    )]
    #[cfg_attr(
        feature = "schemars",
        schemars(schema_with = "crate::schema::bare_or_tagged::<Adaptation>")
    )]
    pub adaptation: Adaptation,
}

impl<const J: usize> Copy for ControllerConfig<Const<J>> {}

impl<J: Dim> Default for ControllerConfig<J>
where
    DefaultAllocator: Allocator<J>,
{
    /// The paper's controller, [`ControllerConfig::paper`].
    fn default() -> Self {
        Self::paper()
    }
}

impl<J: Dim> ControllerConfig<J>
where
    DefaultAllocator: Allocator<J>,
{
    /// The paper's controller (§VI): nominal `c_t = 1`, `c_n = 10` (no fluid); `K = 2I`, `γ = 15I`,
    /// `Λ = 4`, `γ_θ = 10`, `Δ = 3 m`, `sgn`, no torque limit, `|Σβ| >= 1e-6`.
    pub fn paper() -> Self {
        Self {
            law: ControlLaw::SlidingMode,
            nominal_friction: Friction::paper_nominal(),
            nominal_fluid: None,
            gait: Gait::paper(),
            joint_control: JointControl::default(),
            head_control: HeadControl::default(),
            switching: Switching::Sign,
            guidance: Guidance::paper(),
            adaptation: Adaptation::None,
        }
    }

    /// The robot as this controller models it: `robot`'s body (its geometry and inertia) in
    /// the nominal fluid if there is one, else on the nominal viscous ground.
    pub const fn nominal_robot(&self, robot: RobotParams) -> RobotParams {
        match self.nominal_fluid {
            Some(fluid) => robot.in_fluid(fluid),
            None => robot.with_friction(self.nominal_friction),
        }
    }

    /// The configuration for a robot of `joints` joints: the joint gains left empty in a
    /// run-time-sized document take the paper's values ([`JointControl::for_joints`]).
    pub fn for_joints(self, joints: usize) -> Self {
        Self {
            joint_control: self.joint_control.for_joints(joints),
            ..self
        }
    }

    /// The same configuration with its joint lists in vectors sized at run time.
    #[cfg(feature = "alloc")]
    pub fn to_run_time(&self) -> ControllerConfig<nalgebra::Dyn> {
        ControllerConfig::<nalgebra::Dyn> {
            law: self.law,
            nominal_friction: self.nominal_friction,
            nominal_fluid: self.nominal_fluid,
            gait: self.gait,
            joint_control: self.joint_control.to_run_time(),
            head_control: self.head_control,
            switching: self.switching,
            guidance: self.guidance,
            adaptation: self.adaptation,
        }
    }

    /// Checks that the joint lists have one value for each of `joints` joints, or none (a
    /// run-time-sized list not given, which [`ControllerConfig::for_joints`] fills); a
    /// compile-time length fixes them as the document is read.
    pub fn check_lengths(&self, joints: usize) -> Result<(), SnakeError> {
        for (field, values) in [
            ("controller.joint_control.k", &self.joint_control.k),
            ("controller.joint_control.gamma", &self.joint_control.gamma),
        ] {
            if !values.is_empty() && values.len() != joints {
                return Err(SnakeError::ListLength {
                    field,
                    found: values.len(),
                    expected: joints,
                    entries: "one per joint, robot.n_links − 1",
                });
            }
        }
        Ok(())
    }

    /// Checks every field; the error names the first invalid one.
    pub fn validate(&self) -> Result<(), SnakeError> {
        self.law.validate()?;
        self.nominal_friction.validate(
            "controller.nominal_friction.ct",
            "controller.nominal_friction.cn",
        )?;
        if let Some(fluid) = &self.nominal_fluid {
            fluid.validate_nominal()?;
        }
        self.gait.validate()?;
        check_each(
            "controller.joint_control.k",
            self.joint_control.k.as_slice(),
            check_positive,
        )?;
        check_each(
            "controller.joint_control.gamma",
            self.joint_control.gamma.as_slice(),
            check_non_negative,
        )?;
        if let Some(limit) = self.joint_control.torque_limit {
            check_positive("controller.joint_control.torque_limit", limit)?;
        }
        check_positive("controller.head_control.lambda", self.head_control.lambda)?;
        check_non_negative(
            "controller.head_control.gamma_theta",
            self.head_control.gamma_theta,
        )?;
        check_positive(
            "controller.head_control.min_beta_sum",
            self.head_control.min_beta_sum,
        )?;
        self.switching.validate()?;
        self.guidance.validate()?;
        self.adaptation.validate()?;
        if self.adaptation.friction().is_some() {
            if !self.law.is_model_based() {
                return Err(SnakeError::invalid_choice(
                    "controller.adaptation",
                    "friction adaptation needs a model-based law (sliding_mode or linear): pd has no friction model to adapt",
                ));
            }
            if self.nominal_fluid.is_some() {
                return Err(SnakeError::invalid_choice(
                    "controller.adaptation",
                    "friction adaptation estimates a ground's viscous friction: leave out controller.nominal_fluid",
                ));
            }
        }
        Ok(())
    }
}

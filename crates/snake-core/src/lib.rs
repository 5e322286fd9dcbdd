//! # snake-core
//!
//! The dynamics and the sliding-mode path-following controllers of a wheel-less planar snake
//! robot, after *"Sliding mode path following control of snake robots"* (the paper; the
//! repository's `docs/model.md` states every equation). `no_std`, no heap allocation,
//! fixed-size [`nalgebra`] types throughout.
//!
//! ## Coordinates
//! `N` links (link 1 the tail, link `N` the head), `J = N − 1` joints, and `D = N + 2`
//! generalised coordinates `q = [φ_1, …, φ_{N−1}, θ_N, p_x, p_y]` (paper eq. (2)): joint angles
//! `φ_i = θ_i − θ_{i+1}`, the head's absolute angle, and the centre of mass of the robot.
//! Generalised forces are `τ = [ψ; 0, 0, 0]` for joint torques `ψ`. SI units throughout.
//!
//! ## Dimensions: fixed at compile time, or chosen at run time
//! The model is [`Model<N, J, D>`](Model), generic over its three lengths (`N` links,
//! `J = N − 1` joints, `D = N + 2` coordinates) and written once over them (the [`links`]
//! module): nalgebra's `Const` lengths give [`Snake<N, J, D>`](Snake), whose vectors and matrices
//! are plain `SVector`/`SMatrix` (`Copy`, stack-allocated, no heap: the `no_std` path), and
//! [`snake!`] spells its type from `N` alone (stable Rust cannot write `N − 1` in a type); `Dyn`
//! lengths give [`DynSnake`] (feature `alloc`, on with `std`), any `N` from 2 to
//! [`RobotParams::MAX_LINKS`], its vectors `DVector`s, the same numbers as the fixed model to the
//! bit. A fixed model built from parameters of another `N` (or a hand-written triple with
//! `J != N − 1`) is a [`SnakeError::LinkCountMismatch`]. Everything built on the model is
//! written over the same lengths: the controllers ([`ControllerOf`]: [`Controller`],
//! [`DynController`]), the scenarios ([`ScenarioOf`]), the closed-loop runs and the learning
//! environments ([`EnvironmentOf`]: [`Environment`], [`DynEnvironment`]).
//!
//! ## Fast formulation
//! All model terms use the absolute-angle closed form (Liljebäck et al. 2013) and the block
//! structure of the mass matrix; see [`model`]. The full Christoffel tensors are available
//! ([`Snake::christoffel_first_kind`]) but never needed by the dynamics.
//!
//! ## Assumption A.II (`β_i < 0`)
//! The paper assumes the head's response `β` to every joint acceleration is negative in every
//! configuration. That is false in general; see [`Snake::beta`] and the tests in
//! `tests/beta.rs` for the region where it holds.
//!
//! # Example
//! ```
//! use snake_core::{snake, RobotParams};
//! use nalgebra::SVector;
//!
//! let robot = <snake!(4)>::new(RobotParams::paper()).unwrap();
//! let q = SVector::<f64, 6>::from_column_slice(&[0.3, -0.2, 0.1, 0.5, 0.0, -5.0]);
//! let qd = SVector::<f64, 6>::zeros();
//! let torques = SVector::<f64, 3>::new(0.1, 0.0, -0.1);
//! let qdd = robot.forward_dynamics(&q, &qd, &torques).unwrap();
//! assert!(qdd.iter().all(|a| a.is_finite()));
//! ```
#![no_std]
#![deny(missing_docs)]
#![forbid(unsafe_code)]
// The docs name the run-time-sized types (`DynSnake`, `DynController`, …) wherever they say what
// the lengths can be; without `alloc` those types do not exist, and the names stay plain text.
#![cfg_attr(not(feature = "alloc"), allow(rustdoc::broken_intra_doc_links))]

#[cfg(feature = "alloc")]
extern crate alloc;
#[cfg(feature = "std")]
extern crate std;

mod chain;
mod closed_loop;
pub mod contact;
pub mod control;
#[cfg(feature = "autodiff")]
pub mod derivatives;
pub mod environment;
pub mod error;
pub mod fluid;
pub mod ground;
pub mod integrate;
pub mod links;
pub mod loads;
pub mod model;
pub mod params;
pub mod pfl;
pub mod real;
pub mod scenario;
#[cfg(feature = "schemars")]
mod schema;
pub mod series;
pub mod simulate;
#[cfg(feature = "serde")]
mod spelling;
pub mod summary;
mod validate;

pub use contact::{Contact, ContactParams, ContactReport, Contacts, Obstacle};
#[cfg(feature = "alloc")]
pub use control::DynController;
pub use control::{
    Adaptation, Compensator, ControlLaw, ControlOutput, Controller, ControllerConfig, ControllerOf,
    ControllerState, Envelope, FrictionAdaptation, FrictionEstimate, Gait, Guidance, HeadControl,
    HeadingReference, JointControl, MAX_WAYPOINTS, Path, PathFrame, PathProgress, Switching,
    Waypoints,
};
#[cfg(feature = "autodiff")]
pub use derivatives::{ControlJacobians, Dual64, DynamicsJacobians};
#[cfg(feature = "alloc")]
pub use environment::DynEnvironment;
pub use environment::{
    ActionMode, AutoReset, AutoResetting, AutoResettingOf, AutoStep, Environment,
    EnvironmentConfig, EnvironmentOf, EnvironmentState, Observation, RewardTerms, RewardWeights,
    Termination, Transition,
};
pub use error::{FieldPath, SnakeError};
pub use fluid::{Drag, DragCoefficients, EllipticLinks, Fluid, FluidTorque};
pub use ground::{Coulomb, Directional, Friction, Ground, GroundChange, GroundChanges, GroundLaw};
#[cfg(feature = "alloc")]
pub use integrate::DynPlantState;
pub use integrate::{
    AdaptiveStepper, MechanicalState, OdeState, PlantState, Tolerances, dormand_prince_step,
    rk4_step,
};
pub use links::{Links, PerLink};
pub use loads::{AddedInertia, GivenLoads, LinkForceModel, LinkKinematics, LinkWrenches, NoLoads};
#[cfg(feature = "alloc")]
pub use model::DynSnake;
pub use model::{Model, ModelStorage, Snake};
pub use params::{RobotParams, STANDARD_GRAVITY};
pub use pfl::{MassMatrixBlocks, PartialLinearization};
pub use real::Real;
#[cfg(feature = "alloc")]
pub use scenario::DynScenario;
pub use scenario::{
    ControlMode, InitialState, Integrator, Limits, PRESETS, Scenario, ScenarioOf, SimulationConfig,
    ValidScenario, ValidScenarioOf, preset_link_count,
};
pub use series::{Series, SeriesShape};
#[cfg(feature = "alloc")]
pub use simulate::DynSample;
pub use simulate::{
    Evaluations, LoopState, Observer, PROGRESS_STEPS, RunStats, Sample, SampleOf, closed_loop_rate,
    closed_loop_rk4_step, closed_loop_rk4_step_in, rollout, rollout_in, simulate, simulate_in,
    simulate_observed,
};
pub use summary::{Summary, SummaryBuilder};

/// The model type for `N` links: `snake!(4)` is `Snake<4, 3, 6>`.
#[macro_export]
macro_rules! snake {
    ($n:literal) => {
        $crate::Snake<$n, { $n - 1 }, { $n + 2 }>
    };
}

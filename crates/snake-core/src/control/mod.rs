//! The path-following controllers (paper §IV–§V): gait, sliding-mode joint tracking,
//! sliding-mode head-angle compensator and line-of-sight guidance on a path, composed in
//! [`Controller`].

pub mod adaptation;
mod config;
pub mod controller;
pub mod gait;
pub mod guidance;
pub mod law;
pub mod path;
mod state;
pub mod switching;

pub use adaptation::{Adaptation, FrictionAdaptation, FrictionEstimate};
pub(crate) use controller::ControlAction;
#[cfg(feature = "alloc")]
pub use controller::DynController;
pub use controller::{
    Compensator, ControlOutput, Controller, ControllerConfig, ControllerOf, ControllerState,
    HeadControl, JointControl,
};
pub use gait::{Envelope, Gait, GaitReference};
pub use guidance::{Guidance, HeadingReference};
pub use law::ControlLaw;
pub use path::{MAX_WAYPOINTS, Path, PathFrame, PathProgress, Waypoints};
pub use switching::Switching;

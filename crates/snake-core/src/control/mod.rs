//! The path-following controllers (paper §IV–§V): gait, sliding-mode joint tracking,
//! sliding-mode head-angle compensator and line-of-sight guidance, composed in [`Controller`].

pub mod controller;
pub mod gait;
pub mod guidance;
pub mod switching;

pub use controller::{
    Compensator, ControlOutput, Controller, ControllerConfig, HeadControl, JointControl,
};
pub use gait::{Gait, GaitReference};
pub use guidance::{Guidance, HeadingReference, Path, PathFrame};
pub use switching::Switching;

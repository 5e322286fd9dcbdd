//! `snakepf`: the snake robot model and its sliding-mode path-following controllers.
//!
//! This crate is a thin facade over [`snake_core`] with the `std` and `serde` features on.
//! Embedded users depend on `snake-core` directly (it is `no_std`).
pub use snake_core::*;

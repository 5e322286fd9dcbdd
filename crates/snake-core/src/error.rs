//! The one error type of the core.

/// Everything that can go wrong in `snake-core`, with enough structure for a binding to turn it
/// into a precise message (the offending field, the value, the time of a divergence).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SnakeError {
    /// A configuration value is out of its valid range. `field` is the path of the value in the
    /// configuration (e.g. `"robot.link_mass"`), `reason` says what is required.
    #[error("invalid `{field}` = {value}: {reason}")]
    InvalidParameter {
        /// Path of the offending field in the configuration.
        field: &'static str,
        /// The rejected value (as `f64`; counts are converted).
        value: f64,
        /// What the field must satisfy.
        reason: &'static str,
    },
    /// The configuration asks for `found` links but the model type was built for `expected`.
    #[error("`n_links` = {found} does not match this model, which has {expected} links")]
    LinkCountMismatch {
        /// `n_links` in the parameters.
        found: usize,
        /// The `N` of the model type.
        expected: usize,
    },
    /// A state argument holds a NaN or an infinity.
    #[error("non-finite value in `{argument}`")]
    NonFiniteInput {
        /// Name of the argument (`"q"`, `"qd"`, `"torques"` …).
        argument: &'static str,
    },
    /// The inertia matrix failed its Cholesky factorisation. With valid parameters and finite
    /// states this cannot happen (the metric is positive definite); it signals corrupted input.
    #[error("the inertia matrix is not positive definite")]
    NotPositiveDefinite,
    /// `Σβ_i` (the head's response to the joint accelerations, eq. (57)) is too close to zero for
    /// the head-angle compensator to divide by it.
    #[error(
        "head-angle compensator is singular at t = {time} s: sum of beta = {sum:e}, |sum| must be at least {threshold:e}"
    )]
    SingularCompensator {
        /// Time of the control step, s.
        time: f64,
        /// The value of `Σβ_i`.
        sum: f64,
        /// The configured lower bound on `|Σβ_i|`.
        threshold: f64,
    },
    /// A simulation left the region where its numbers mean anything.
    #[error("simulation diverged at t = {time} s: {quantity} = {value}")]
    Diverged {
        /// Simulation time of the failed check, s.
        time: f64,
        /// Which quantity failed (e.g. `"q"`, `"qd"`, `"|p_y|"`, `"step size"`).
        quantity: &'static str,
        /// Its value (NaN or infinity, or the bound it crossed).
        value: f64,
    },
}

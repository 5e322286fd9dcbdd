//! The one error type of the core.

/// Everything that can go wrong in `snake-core`, with enough structure for a binding to turn it
/// into a precise message (the offending field, the value, the time of a divergence).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SnakeError {
    /// A configuration value is out of its valid range. `field` is the dotted path of the value
    /// from the scenario's root (e.g. `"robot.link_mass"`, `"controller.joint_control.gamma"`),
    /// `index` its position when the field is a list; `reason` says what is required.
    #[error("invalid `{}` = {value}: {reason}", FieldPath { path: field, index: *index })]
    InvalidParameter {
        /// Dotted path of the offending field from the scenario's root.
        field: &'static str,
        /// The offending entry when the field is a list (`gamma[2]` is `Some(2)`).
        index: Option<usize>,
        /// The rejected value (as `f64`; counts are converted).
        value: f64,
        /// What the field must satisfy.
        reason: &'static str,
    },
    /// A configuration that is not a number out of range but a choice that cannot be made: two
    /// fields that exclude each other, a mode an operation does not support, a value that is not
    /// one number (a matrix). `field` is its dotted path, `reason` says what is required.
    #[error("invalid `{field}`: {reason}")]
    InvalidChoice {
        /// Dotted path of the offending field from the scenario's root (or the argument).
        field: &'static str,
        /// What is required instead.
        reason: &'static str,
    },
    /// The corners of a waypoint route cannot be rounded with this radius: the arcs at both
    /// ends of leg `leg` (from `points[leg]` to the next point) would overlap.
    #[error(
        "invalid `controller.guidance.path.waypoints.corner_radius` = {radius}: the arcs at both ends of the leg from points[{leg}] to the next point overlap; the largest corner radius that fits every leg is {largest}"
    )]
    CornerRadiusTooLarge {
        /// The configured corner radius, m.
        radius: f64,
        /// The largest radius that fits every leg, m.
        largest: f64,
        /// The leg that limits it.
        leg: usize,
    },
    /// The configuration asks for `found` links but the model type was built for `expected`.
    #[error("`n_links` = {found} does not match this model, which has {expected} links")]
    LinkCountMismatch {
        /// `n_links` in the parameters.
        found: usize,
        /// The `N` of the model type.
        expected: usize,
    },
    /// A list in a configuration of a robot whose number of links is chosen at run time has
    /// the wrong length for `robot.n_links` (a fixed-size document checks it as it is read).
    #[error("`{field}` has {found} values, the robot needs {expected} ({entries})")]
    ListLength {
        /// Dotted path of the list from the scenario's root.
        field: &'static str,
        /// Its length.
        found: usize,
        /// `N − 1` for joint values, `N + 2` for coordinates.
        expected: usize,
        /// What the entries are (`"one per joint"`).
        entries: &'static str,
    },
    /// A vector argument of a run-time-sized model has the wrong length.
    #[error("`{argument}` has {found} entries, the model needs {expected}")]
    LengthMismatch {
        /// Name of the argument (`"q"`, `"qd"`, `"torques"`).
        argument: &'static str,
        /// Its length.
        found: usize,
        /// The model's: `N + 2` for states, `N − 1` for joint torques.
        expected: usize,
    },
    /// A state argument holds a NaN or an infinity.
    #[error("non-finite value in `{argument}`")]
    NonFiniteInput {
        /// Name of the argument (`"q"`, `"qd"`, `"torques"` …).
        argument: &'static str,
    },
    /// The inertia matrix failed its Cholesky factorisation. With valid parameters and finite
    /// states this cannot happen (the mass matrix is positive definite); it signals corrupted input.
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
    /// A computation with finite inputs produced a non-finite result (the inputs are so extreme
    /// that an intermediate quantity overflowed). `quantity` names what overflowed.
    #[error("`{quantity}` overflowed: the inputs are finite but too large for the computation")]
    Overflow {
        /// The quantity that came out non-finite (e.g. `"joint torques"`).
        quantity: &'static str,
    },
    /// A run was stopped from outside (its observer asked it to stop, e.g. on Ctrl-C).
    #[error("simulation interrupted at t = {time} s")]
    Interrupted {
        /// Simulation time when the run stopped, s.
        time: f64,
    },
    /// A simulation left the region where its numbers mean anything.
    #[error("simulation diverged at t = {time} s: {quantity} = {value}")]
    Diverged {
        /// Simulation time of the failed check, s.
        time: f64,
        /// Which quantity failed (e.g. `"q"`, `"distance of the CM from the origin |p|"`).
        quantity: &'static str,
        /// Its value (NaN or infinity, or the bound it crossed).
        value: f64,
    },
}

/// Where an invalid value sits in a configuration: its dotted path from the scenario's root and,
/// for a list, the entry. `Display`s as `controller.joint_control.gamma[2]`; a path with an
/// empty `[]` takes the index there (`robot.ground_changes[].at` with entry 1 is
/// `robot.ground_changes[1].at`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FieldPath {
    /// Dotted path from the scenario's root.
    pub path: &'static str,
    /// The entry of a list.
    pub index: Option<usize>,
}

impl core::fmt::Display for FieldPath {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match (self.index, self.path.split_once("[]")) {
            (Some(i), Some((list, rest))) => write!(f, "{list}[{i}]{rest}"),
            (index, _) => write!(f, "{}{}", self.path, IndexSuffix(index)),
        }
    }
}

impl SnakeError {
    /// The configuration field an [`SnakeError::InvalidParameter`],
    /// [`SnakeError::InvalidChoice`], [`SnakeError::ListLength`],
    /// [`SnakeError::CornerRadiusTooLarge`] or [`SnakeError::LinkCountMismatch`] names; `None` for the other errors.
    pub const fn field_path(&self) -> Option<FieldPath> {
        match *self {
            Self::InvalidParameter { field, index, .. } => Some(FieldPath { path: field, index }),
            Self::InvalidChoice { field, .. } => Some(FieldPath {
                path: field,
                index: None,
            }),
            Self::LinkCountMismatch { .. } => Some(FieldPath {
                path: "robot.n_links",
                index: None,
            }),
            Self::ListLength { field, .. } => Some(FieldPath {
                path: field,
                index: None,
            }),
            Self::CornerRadiusTooLarge { .. } => Some(FieldPath {
                path: "controller.guidance.path.waypoints.corner_radius",
                index: None,
            }),
            _ => None,
        }
    }

    /// An out-of-range configuration value at the dotted path `field`.
    pub const fn invalid(field: &'static str, value: f64, reason: &'static str) -> Self {
        Self::InvalidParameter {
            field,
            index: None,
            value,
            reason,
        }
    }

    /// A choice at the dotted path `field` that cannot be made ([`SnakeError::InvalidChoice`]).
    pub const fn invalid_choice(field: &'static str, reason: &'static str) -> Self {
        Self::InvalidChoice { field, reason }
    }

    /// An out-of-range entry `index` of the list at the dotted path `field`.
    pub const fn invalid_entry(
        field: &'static str,
        index: usize,
        value: f64,
        reason: &'static str,
    ) -> Self {
        Self::InvalidParameter {
            field,
            index: Some(index),
            value,
            reason,
        }
    }
}

/// Formats `Some(i)` as `[i]` and `None` as nothing.
struct IndexSuffix(Option<usize>);

impl core::fmt::Display for IndexSuffix {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self.0 {
            Some(i) => write!(f, "[{i}]"),
            None => Ok(()),
        }
    }
}

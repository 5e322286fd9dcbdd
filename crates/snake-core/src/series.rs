//! The per-sample series of a run: one table ([`Series::ALL`]) with each series' name, shape,
//! column names and meaning, and the one function that reads its values from a [`SampleOf`]
//! ([`Series::write`]). The Python result (`SimulationResult`), its `.npz` and CSV writers and
//! the bindings that build its arrays all read this table; a new series is one variant here.

use crate::links::Links;
use crate::model::{Model, ModelStorage};
use crate::simulate::SampleOf;
use nalgebra::{DefaultAllocator, Dim};

/// How many numbers a series holds per sample, for a robot of `N` links.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SeriesShape {
    /// One number.
    Scalar,
    /// One per generalised coordinate, `N + 2`, laid out like `q`.
    Coordinates,
    /// One per joint, `N − 1`.
    Joints,
    /// A point per link, `(N, 2)`, tail first.
    LinkPoints,
    /// Viscous friction coefficients `(c_t, c_n)`, 2 numbers.
    Friction,
}

impl SeriesShape {
    /// Its name in the Python table (`snakepf_rs._snakepf_rs.SERIES`).
    pub const fn name(self) -> &'static str {
        match self {
            Self::Scalar => "scalar",
            Self::Coordinates => "coordinates",
            Self::Joints => "joints",
            Self::LinkPoints => "link_points",
            Self::Friction => "friction",
        }
    }

    /// The numbers per sample for `n_links` links.
    pub const fn len(self, n_links: usize) -> usize {
        match self {
            Self::Scalar => 1,
            Self::Coordinates => n_links + 2,
            Self::Joints => n_links - 1,
            Self::LinkPoints => 2 * n_links,
            Self::Friction => 2,
        }
    }
}

/// One per-sample series of a run (see [`Series::ALL`] for the table).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Series {
    /// Time, s.
    Time,
    /// Generalised coordinates `q = [φ_1 … φ_{N−1}, θ_N, p_x, p_y]`, rad and m.
    Coordinates,
    /// Generalised velocities `q̇`, rad/s and m/s.
    Velocities,
    /// The compensator's joint offset `φ_o`, rad.
    Offset,
    /// `φ̇_o`, rad/s.
    OffsetRate,
    /// `φ̈_o`, rad/s².
    OffsetAcceleration,
    /// Joint torques `ψ`, N m.
    Torques,
    /// Joint references `φ_ref`, rad.
    JointReferences,
    /// Joint tracking errors `φ − φ_ref`, rad.
    JointErrors,
    /// The joints' sliding variables.
    JointSurfaces,
    /// Head-angle error `θ_N − θ_ref`, rad.
    HeadError,
    /// The head's sliding variable.
    HeadSurface,
    /// The guidance's heading reference `θ_ref`, rad.
    HeadingReference,
    /// Cross-track error, m (positive to the left of the path).
    CrossTrack,
    /// Along-track position of the projection, m.
    AlongTrack,
    /// The route leg the projection is on (a corner counts with the leg it ends); 0 for a line
    /// or a circle.
    Leg,
    /// The integral LOS state `e_int`, s; 0 without `controller.guidance.integral_gain`.
    LosIntegral,
    /// `Σβ_i` (eq. (27)), the head's response to a common joint acceleration.
    BetaSum,
    /// 1 where `torque_limit` clipped a control evaluation since the previous sample, else 0.
    TorqueLimited,
    /// Link centres of mass, m, tail first.
    LinkPositions,
    /// The viscous friction `(ĉ_t, ĉ_n)` the controller used, N s/m: its estimate with
    /// `controller.adaptation = "friction"`, else `nominal_friction` (zeros for a model that
    /// swims).
    FrictionEstimate,
}

impl Series {
    /// Every series, in the order of the Python result's fields and of the CSV columns.
    pub const ALL: [Self; 21] = [
        Self::Time,
        Self::Coordinates,
        Self::Velocities,
        Self::Offset,
        Self::OffsetRate,
        Self::OffsetAcceleration,
        Self::Torques,
        Self::JointReferences,
        Self::JointErrors,
        Self::JointSurfaces,
        Self::HeadError,
        Self::HeadSurface,
        Self::HeadingReference,
        Self::CrossTrack,
        Self::AlongTrack,
        Self::Leg,
        Self::LosIntegral,
        Self::BetaSum,
        Self::TorqueLimited,
        Self::LinkPositions,
        Self::FrictionEstimate,
    ];

    /// The series' name: the field of the Python result and the key in its `.npz`.
    pub const fn name(self) -> &'static str {
        match self {
            Self::Time => "t",
            Self::Coordinates => "q",
            Self::Velocities => "qd",
            Self::Offset => "phi_o",
            Self::OffsetRate => "phi_o_dot",
            Self::OffsetAcceleration => "phi_o_ddot",
            Self::Torques => "torques",
            Self::JointReferences => "joint_references",
            Self::JointErrors => "joint_errors",
            Self::JointSurfaces => "joint_surfaces",
            Self::HeadError => "head_error",
            Self::HeadSurface => "head_surface",
            Self::HeadingReference => "theta_ref",
            Self::CrossTrack => "cross_track",
            Self::AlongTrack => "along_track",
            Self::Leg => "leg",
            Self::LosIntegral => "los_integral",
            Self::BetaSum => "beta_sum",
            Self::TorqueLimited => "torque_limited",
            Self::LinkPositions => "link_positions",
            Self::FrictionEstimate => "friction_estimate",
        }
    }

    /// The key of the same quantity in a control step's diagnostics
    /// (`snakepf_rs.Controller.step_diagnostics`), where it has one: per-joint quantities are
    /// singular there (`joint_reference`: one step's vector), plural here (a series of them).
    pub const fn step_key(self) -> Option<&'static str> {
        match self {
            Self::Time | Self::Coordinates | Self::Velocities | Self::LinkPositions => None,
            Self::Torques => Some("torques"),
            Self::JointReferences => Some("joint_reference"),
            Self::JointErrors => Some("joint_error"),
            Self::JointSurfaces => Some("joint_surface"),
            Self::Offset
            | Self::OffsetRate
            | Self::OffsetAcceleration
            | Self::HeadError
            | Self::HeadSurface
            | Self::HeadingReference
            | Self::CrossTrack
            | Self::AlongTrack
            | Self::Leg
            | Self::LosIntegral
            | Self::BetaSum
            | Self::TorqueLimited
            | Self::FrictionEstimate => Some(self.name()),
        }
    }

    /// Its shape per sample.
    pub const fn shape(self) -> SeriesShape {
        match self {
            Self::Coordinates | Self::Velocities => SeriesShape::Coordinates,
            Self::Torques | Self::JointReferences | Self::JointErrors | Self::JointSurfaces => {
                SeriesShape::Joints
            }
            Self::LinkPositions => SeriesShape::LinkPoints,
            Self::FrictionEstimate => SeriesShape::Friction,
            Self::Time
            | Self::Offset
            | Self::OffsetRate
            | Self::OffsetAcceleration
            | Self::HeadError
            | Self::HeadSurface
            | Self::HeadingReference
            | Self::CrossTrack
            | Self::AlongTrack
            | Self::Leg
            | Self::LosIntegral
            | Self::BetaSum
            | Self::TorqueLimited => SeriesShape::Scalar,
        }
    }

    /// The stem of its CSV columns: a scalar's column is its name; a per-joint series' columns
    /// are `{stem}_1 … {stem}_{N−1}`; a friction pair's `{stem}_ct, {stem}_cn`; the coordinates' are `phi_1 … phi_{N−1}, theta_N, p_x,
    /// p_y` with the stem as suffix (`""` for `q`, `"_dot"` for `q̇`). `None`: not in the CSV
    /// (link positions, left to the `.npz`).
    pub const fn column_stem(self) -> Option<&'static str> {
        match self {
            Self::Coordinates => Some(""),
            Self::Velocities => Some("_dot"),
            Self::Torques => Some("torque"),
            Self::JointReferences => Some("phi_ref"),
            Self::JointErrors => Some("joint_error"),
            Self::JointSurfaces => Some("joint_surface"),
            Self::LinkPositions => None,
            Self::FrictionEstimate => Some("friction_estimate"),
            Self::Time
            | Self::Offset
            | Self::OffsetRate
            | Self::OffsetAcceleration
            | Self::HeadError
            | Self::HeadSurface
            | Self::HeadingReference
            | Self::CrossTrack
            | Self::AlongTrack
            | Self::Leg
            | Self::LosIntegral
            | Self::BetaSum
            | Self::TorqueLimited => Some(self.name()),
        }
    }

    /// Writes the series' values at `sample` into `out` (`self.shape().len(N)` numbers; link
    /// points as `x_1, y_1, x_2, …`), `plant` giving the kinematics the sample does not store.
    ///
    /// # Panics
    /// If `out` is shorter than the shape's length.
    pub fn write<N: Links, J: Links, D: Dim>(
        self,
        plant: &Model<N, J, D>,
        sample: &SampleOf<J, D>,
        out: &mut [f64],
    ) where
        DefaultAllocator: ModelStorage<N, J, D>,
    {
        let (n, j, d) = (
            plant.n_links(),
            plant.joints().value(),
            plant.coordinates().value(),
        );
        let output = &sample.output;
        let frame = &output.heading.frame;
        let scalar = match self {
            Self::Time => sample.t,
            Self::Offset => output.compensator.phi_o,
            Self::OffsetRate => output.compensator.phi_o_dot,
            Self::OffsetAcceleration => output.phi_o_ddot,
            Self::HeadError => output.head_error,
            Self::HeadSurface => output.head_surface,
            Self::HeadingReference => output.heading.theta,
            Self::CrossTrack => frame.cross_track,
            Self::AlongTrack => frame.along_track,
            Self::Leg => frame.progress.leg() as f64,
            Self::LosIntegral => sample.state.los_integral.unwrap_or(0.0),
            Self::BetaSum => output.beta_sum,
            Self::TorqueLimited => f64::from(u8::from(sample.evaluations.clipped > 0)),
            Self::Coordinates => return out[..d].copy_from_slice(sample.state.plant.q.as_slice()),
            Self::Velocities => {
                return out[..d].copy_from_slice(sample.state.plant.qd.as_slice());
            }
            Self::Torques => return out[..j].copy_from_slice(output.torques.as_slice()),
            Self::JointReferences => {
                return out[..j].copy_from_slice(output.joint_reference.as_slice());
            }
            Self::JointErrors => return out[..j].copy_from_slice(output.joint_error.as_slice()),
            Self::JointSurfaces => {
                return out[..j].copy_from_slice(output.joint_surface.as_slice());
            }
            Self::FrictionEstimate => {
                return out[..2].copy_from_slice(output.friction_estimate.as_slice());
            }
            Self::LinkPositions => {
                let positions = plant.link_positions(&sample.state.plant.q);
                for k in 0..n {
                    out[2 * k] = positions[(k, 0)];
                    out[2 * k + 1] = positions[(k, 1)];
                }
                return;
            }
        };
        out[0] = scalar;
    }
}

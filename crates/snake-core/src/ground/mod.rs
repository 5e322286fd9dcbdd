//! Grounds: the friction law between the links and the surface (docs/model.md §7).
//!
//! Every law acts on each link's centre of mass, in the link frame (`t` along the link towards
//! the head, `n` normal to it), as a function of that point's velocity `(v_t, v_n)`:
//! - viscous (the paper's eq. (13)): `f = −(c_t v_t, c_n v_n)`;
//! - Coulomb, smoothed: `f = −m g (μ_t tanh(v_t/ε), μ_n tanh(v_n/ε))`;
//! - directional Coulomb: as Coulomb with `μ_t = μ_f` when `v_t >= 0` (sliding forwards) and
//!   `μ_b` when `v_t < 0` (continuous, since `tanh(0) = 0`).
//!
//! Every law dissipates: `f · v <= 0` for each link. The controller's model stays viscous (the
//! paper's); a ground of another kind is a model error of another kind, which is what the
//! robustness claim is about.
//!
//! Each law has its file (`viscous`, `coulomb`): its document type and its force in the link
//! frame. This module holds what they share: the [`Ground`] document, its validation, the
//! changes of ground during a run, and the sweep that turns a law into the forces on the links'
//! centres of mass. The model evaluates its ground itself, in the form its `O(N)` sweeps read
//! (the paper's arithmetic, at the paper's cost); every other source of force comes in as a
//! [`LinkForceModel`](crate::LinkForceModel) beside it.

mod coulomb;
mod viscous;

pub(crate) use coulomb::CoulombLaw;
pub use coulomb::{Coulomb, Directional};
pub use viscous::Friction;
pub(crate) use viscous::ViscousLaw;

use crate::error::SnakeError;
use crate::model::LinkState;
use crate::real::Real;
use crate::validate::{check_non_negative, check_positive};
use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, OVector, U1};
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// Gravity `g` when a ground does not give it, m/s².
pub const STANDARD_GRAVITY: f64 = 9.81;

/// The default smoothing speed `ε` of the Coulomb laws, m/s.
pub const DEFAULT_SMOOTHING: f64 = 0.01;

/// Most ground changes a run may have (`robot.ground_changes`), stored inline.
pub const MAX_GROUND_CHANGES: usize = 16;

#[cfg(feature = "serde")]
const fn default_gravity() -> f64 {
    STANDARD_GRAVITY
}

/// The friction law of a ground.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GroundLaw {
    /// Anisotropic viscous friction, the paper's law: `f = −(c_t v_t, c_n v_n)`.
    Viscous(Friction),
    /// Smoothed Coulomb friction.
    Coulomb(Coulomb),
    /// Smoothed Coulomb friction with different forward and backward coefficients.
    Directional(Directional),
}

/// A ground: its friction law and the gravity that presses the links on it (which only the
/// Coulomb laws use). A document writes it as one law beside an optional gravity:
/// `{"coulomb": {"mu_t": 0.1, "mu_n": 0.5}, "gravity": 9.81}`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(try_from = "GroundDocument", into = "GroundDocument")
)]
pub struct Ground {
    /// The friction law.
    pub law: GroundLaw,
    /// Gravity `g`, m/s², `> 0`. Default [`STANDARD_GRAVITY`].
    pub gravity: f64,
}

impl Ground {
    /// The viscous ground with coefficients `friction` (standard gravity, which it ignores).
    pub const fn viscous(friction: Friction) -> Self {
        Self {
            law: GroundLaw::Viscous(friction),
            gravity: STANDARD_GRAVITY,
        }
    }

    /// Checks every coefficient; errors name the field under `fields`.
    pub(crate) fn validate(&self, fields: &GroundFields) -> Result<(), SnakeError> {
        check_positive(fields.gravity, self.gravity)?;
        match &self.law {
            GroundLaw::Viscous(f) => f.validate(fields.viscous_ct, fields.viscous_cn),
            GroundLaw::Coulomb(c) => {
                check_non_negative(fields.coulomb_mu_t, c.mu_t)?;
                check_non_negative(fields.coulomb_mu_n, c.mu_n)?;
                check_positive(fields.coulomb_smoothing, c.smoothing)
            }
            GroundLaw::Directional(d) => {
                check_non_negative(fields.directional_mu_forward, d.mu_forward)?;
                check_non_negative(fields.directional_mu_backward, d.mu_backward)?;
                check_non_negative(fields.directional_mu_normal, d.mu_normal)?;
                check_positive(fields.directional_smoothing, d.smoothing)
            }
        }
    }

    /// The per-link law for links of mass `link_mass` (kg): the coefficients as the force
    /// evaluation uses them, in the model's scalar.
    pub(crate) fn link_law<T: Real>(&self, link_mass: T) -> LinkLaw<T> {
        let weight = link_mass * T::of(self.gravity);
        let coulomb = |forward: f64, backward: f64, normal: f64, smoothing: f64| {
            LinkLaw::Coulomb(CoulombLaw {
                forward: weight * T::of(forward),
                backward: weight * T::of(backward),
                normal: weight * T::of(normal),
                inverse_smoothing: T::one() / T::of(smoothing),
            })
        };
        match self.law {
            GroundLaw::Viscous(f) => LinkLaw::Viscous(ViscousLaw::of(f)),
            GroundLaw::Coulomb(c) => coulomb(c.mu_t, c.mu_t, c.mu_n, c.smoothing),
            GroundLaw::Directional(d) => {
                coulomb(d.mu_forward, d.mu_backward, d.mu_normal, d.smoothing)
            }
        }
    }
}

/// A ground law with its coefficients in force units, as the dynamics evaluates it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum LinkLaw<T> {
    /// `f = −(c_t v_t, c_n v_n)`, N s/m.
    Viscous(ViscousLaw<T>),
    /// Both Coulomb laws.
    Coulomb(CoulombLaw<T>),
}

impl<T: Real> LinkLaw<T> {
    /// `(∂f_t/∂v_t, ∂f_n/∂v_n)` at rest, negated (N s/m): `(c_t, c_n)` for the viscous law,
    /// `(F/ε)` for the Coulomb ones (the mean of the forward and backward slopes).
    pub(crate) fn slope_at_rest(&self) -> (T, T) {
        match *self {
            Self::Viscous(v) => (v.ct, v.cn),
            Self::Coulomb(c) => (
                T::of(0.5) * (c.forward + c.backward) * c.inverse_smoothing,
                c.normal * c.inverse_smoothing,
            ),
        }
    }
}

impl<T: Real> LinkLaw<T> {
    /// The ground's friction force on every link's centre of mass (global frame, N): its law in
    /// each link's frame, `f = R(θ_i) f_link(R(θ_i)ᵀ v_i)`, as the columns `(f_x, f_y)`. The law
    /// is chosen once per call, not per link (the viscous loop is the paper's arithmetic,
    /// unbranched).
    pub(crate) fn link_forces<N: Dim>(
        &self,
        links: &LinkState<N, T>,
        vx: &OVector<T, N>,
        vy: &OVector<T, N>,
    ) -> (OVector<T, N>, OVector<T, N>)
    where
        DefaultAllocator: Allocator<N>,
    {
        match self {
            Self::Viscous(law) => in_link_frames(links, vx, vy, |v_t, v_n| law.force(v_t, v_n)),
            Self::Coulomb(law) => coulomb_in_link_frames(links, vx, vy, law),
        }
    }
}

/// [`in_link_frames`] for a Coulomb law, out of line: its `tanh` calls would otherwise grow the
/// viscous hot path's callers past the inliner's budget.
#[inline(never)]
fn coulomb_in_link_frames<T: Real, N: Dim>(
    links: &LinkState<N, T>,
    vx: &OVector<T, N>,
    vy: &OVector<T, N>,
    law: &CoulombLaw<T>,
) -> (OVector<T, N>, OVector<T, N>)
where
    DefaultAllocator: Allocator<N>,
{
    in_link_frames(links, vx, vy, |v_t, v_n| law.force(v_t, v_n))
}

/// The global forces `R(θ_i) law(R(θ_i)ᵀ v_i)` of a link-frame force law on every link.
#[inline(always)]
fn in_link_frames<T: Real, N: Dim>(
    links: &LinkState<N, T>,
    vx: &OVector<T, N>,
    vy: &OVector<T, N>,
    law: impl Fn(T, T) -> (T, T),
) -> (OVector<T, N>, OVector<T, N>)
where
    DefaultAllocator: Allocator<N>,
{
    let mut fx = OVector::<T, N>::zeros_generic(vx.shape_generic().0, U1);
    let mut fy = fx.clone();
    for i in 0..fx.nrows() {
        let (s, c) = (links.sin[i], links.cos[i]);
        let v_t = c * vx[i] + s * vy[i];
        let v_n = -s * vx[i] + c * vy[i];
        let (f_t, f_n) = law(v_t, v_n);
        fx[i] = f_t * c - f_n * s;
        fy[i] = f_t * s + f_n * c;
    }
    (fx, fy)
}

/// One entry of `robot.ground_changes`: from time `at` on, the ground is `ground`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(deny_unknown_fields)
)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
pub struct GroundChange {
    /// The time of the change, s, `> 0`, later than the change before it. Required.
    pub at: f64,
    /// The ground from then on. Required.
    #[cfg_attr(feature = "schemars", schemars(with = "GroundDocument"))]
    pub ground: Ground,
}

/// What fills the unused entries of [`GroundChanges`].
const UNUSED_CHANGE: GroundChange = GroundChange {
    at: 0.0,
    ground: Ground::viscous(Friction::paper_nominal()),
};

/// The ground changes of a run, in time order, stored inline (at most [`MAX_GROUND_CHANGES`]).
#[derive(Clone, Copy, PartialEq)]
pub struct GroundChanges {
    entries: [GroundChange; MAX_GROUND_CHANGES],
    len: usize,
}

impl GroundChanges {
    /// No changes.
    pub const fn new_empty() -> Self {
        Self {
            entries: [UNUSED_CHANGE; MAX_GROUND_CHANGES],
            len: 0,
        }
    }

    /// The changes `changes`, or `None` if there are more than [`MAX_GROUND_CHANGES`].
    pub fn new(changes: &[GroundChange]) -> Option<Self> {
        let mut out = Self::new_empty();
        out.entries
            .get_mut(..changes.len())?
            .copy_from_slice(changes);
        out.len = changes.len();
        Some(out)
    }

    /// The changes, in the order given.
    pub fn iter(&self) -> impl Iterator<Item = &GroundChange> {
        self.entries[..self.len].iter()
    }

    /// Change `i`, if there are more than `i`.
    pub fn get(&self, i: usize) -> Option<&GroundChange> {
        self.entries[..self.len].get(i)
    }

    /// `true` when the ground never changes.
    pub const fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Checks the times (finite, `> 0`, strictly increasing) and every ground; errors name
    /// `robot.ground_changes[i].…`.
    pub(crate) fn validate(&self) -> Result<(), SnakeError> {
        let mut previous = 0.0;
        for (i, change) in self.iter().enumerate() {
            let at_error = |reason| SnakeError::invalid_entry(CHANGE_AT, i, change.at, reason);
            if !change.at.is_finite() || change.at <= 0.0 {
                return Err(at_error("must be finite and > 0"));
            }
            if change.at <= previous {
                return Err(at_error(
                    "must be later than the change before it (sort the changes by time)",
                ));
            }
            previous = change.at;
            change
                .ground
                .validate(&CHANGE_FIELDS)
                .map_err(|error| match error {
                    SnakeError::InvalidParameter {
                        field,
                        value,
                        reason,
                        ..
                    } => SnakeError::invalid_entry(field, i, value, reason),
                    other => other,
                })?;
        }
        Ok(())
    }
}

impl Default for GroundChanges {
    /// No changes.
    fn default() -> Self {
        Self::new_empty()
    }
}

impl core::fmt::Debug for GroundChanges {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_list().entries(self.iter()).finish()
    }
}

#[cfg(feature = "serde")]
impl Serialize for GroundChanges {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_seq(self.iter())
    }
}

#[cfg(feature = "serde")]
impl<'de> Deserialize<'de> for GroundChanges {
    fn deserialize<De: serde::Deserializer<'de>>(deserializer: De) -> Result<Self, De::Error> {
        struct Visitor;
        impl<'de> serde::de::Visitor<'de> for Visitor {
            type Value = GroundChanges;
            fn expecting(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
                write!(
                    f,
                    "a list of at most {MAX_GROUND_CHANGES} changes {{\"at\": t, \"ground\": {{…}}}}"
                )
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                seq: A,
            ) -> Result<GroundChanges, A::Error> {
                let mut out = GroundChanges::new_empty();
                out.len = crate::spelling::fill_from_seq(seq, &mut out.entries, &self)?;
                Ok(out)
            }
        }
        deserializer.deserialize_seq(Visitor)
    }
}

/// The dotted paths of a ground's fields, for error messages.
pub(crate) struct GroundFields {
    gravity: &'static str,
    viscous_ct: &'static str,
    viscous_cn: &'static str,
    coulomb_mu_t: &'static str,
    coulomb_mu_n: &'static str,
    coulomb_smoothing: &'static str,
    directional_mu_forward: &'static str,
    directional_mu_backward: &'static str,
    directional_mu_normal: &'static str,
    directional_smoothing: &'static str,
}

macro_rules! ground_fields {
    ($prefix:literal) => {
        GroundFields {
            gravity: concat!($prefix, ".gravity"),
            viscous_ct: concat!($prefix, ".viscous.ct"),
            viscous_cn: concat!($prefix, ".viscous.cn"),
            coulomb_mu_t: concat!($prefix, ".coulomb.mu_t"),
            coulomb_mu_n: concat!($prefix, ".coulomb.mu_n"),
            coulomb_smoothing: concat!($prefix, ".coulomb.smoothing"),
            directional_mu_forward: concat!($prefix, ".directional.mu_forward"),
            directional_mu_backward: concat!($prefix, ".directional.mu_backward"),
            directional_mu_normal: concat!($prefix, ".directional.mu_normal"),
            directional_smoothing: concat!($prefix, ".directional.smoothing"),
        }
    };
}

/// The fields of `robot.ground`.
pub(crate) const ROBOT_FIELDS: GroundFields = ground_fields!("robot.ground");
/// The fields of a change's ground (`[]` is where the change's index goes).
const CHANGE_FIELDS: GroundFields = ground_fields!("robot.ground_changes[].ground");
/// The time of a change.
const CHANGE_AT: &str = "robot.ground_changes[].at";

/// How a document writes a [`Ground`]: exactly one law, and optionally the gravity.
#[cfg(feature = "serde")]
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[cfg_attr(
    feature = "schemars",
    derive(schemars::JsonSchema),
    schemars(rename = "Ground")
)]
pub(crate) struct GroundDocument {
    /// Anisotropic viscous friction `f = −(c_t v_t, c_n v_n)` (the paper's law). Exactly one
    /// of `viscous`, `coulomb`, `directional` is required.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    viscous: Option<Friction>,
    /// Smoothed Coulomb friction `f = −m g (μ_t tanh(v_t/ε), μ_n tanh(v_n/ε))`. Exactly one
    /// law is required.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    coulomb: Option<Coulomb>,
    /// Coulomb friction with `μ_t = μ_f` sliding forwards and `μ_b` backwards. Exactly one
    /// law is required.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    directional: Option<Directional>,
    /// Gravity `g`, m/s², `> 0` (the Coulomb laws' normal load is `m g` per link). Default 9.81.
    #[serde(default = "default_gravity")]
    gravity: f64,
}

#[cfg(feature = "serde")]
impl TryFrom<GroundDocument> for Ground {
    type Error = &'static str;
    fn try_from(doc: GroundDocument) -> Result<Self, Self::Error> {
        let law = match (doc.viscous, doc.coulomb, doc.directional) {
            (Some(f), None, None) => GroundLaw::Viscous(f),
            (None, Some(c), None) => GroundLaw::Coulomb(c),
            (None, None, Some(d)) => GroundLaw::Directional(d),
            _ => {
                return Err(
                    "a ground is exactly one law, `viscous`, `coulomb` or `directional`, \
                     with an optional `gravity` beside it",
                );
            }
        };
        Ok(Self {
            law,
            gravity: doc.gravity,
        })
    }
}

#[cfg(feature = "serde")]
impl From<Ground> for GroundDocument {
    fn from(ground: Ground) -> Self {
        let mut doc = Self {
            viscous: None,
            coulomb: None,
            directional: None,
            gravity: ground.gravity,
        };
        match ground.law {
            GroundLaw::Viscous(f) => doc.viscous = Some(f),
            GroundLaw::Coulomb(c) => doc.coulomb = Some(c),
            GroundLaw::Directional(d) => doc.directional = Some(d),
        }
        doc
    }
}

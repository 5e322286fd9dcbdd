//! Online estimation of the ground's viscous friction (`controller.adaptation`): recursive
//! least squares with forgetting on the equations of motion that carry no joint torque, the
//! estimate projected onto bounds (docs/model.md §13).
//!
//! The robot's whole-body momentum `m = (H, P_x, P_y)` (the angular momentum about the centre
//! of mass and the linear momentum `N m ṗ`) is the part `(G q̇)_u` of the generalised momentum
//! on the unactuated coordinates `θ_N, p`: the joint torques are internal and do not change it,
//! and `G` does not depend on `θ_N` or `p`, so on a viscous ground `ṁ = Y(q, q̇) c` exactly,
//! `c = (c_t, c_n)`, `Y` the ground's torque about the centre of mass and force per unit
//! coefficient. Filtering both sides by `λ/(s + λ)` removes the derivative: `z = λ(m − m_f)`
//! equals `Y_f c`, with `m_f` and `Y_f` the filtered momentum and regressor (no torque and no
//! acceleration is needed). In the estimate's ratio to the nominal friction, `r = c ./ c_0`
//! (regressor `Ȳ = Y diag(c_0)`, N), recursive least squares with forgetting
//! `r̂̇ = P Ȳ_fᵀ W (z − Ȳ_f r̂)`, `Ṗ = β P − P Ȳ_fᵀ W Ȳ_f P` makes `V = r̃ᵀ P⁻¹ r̃` decrease,
//! `V̇ = −|Ȳ_f r̃|²_W − β V ≤ 0` (`W = diag(1/(N l)², 1, 1)` gives the three rows one unit;
//! the forgetting stops while `tr P` is at its cap, which keeps `P` bounded when the motion does
//! not excite the ground).

use crate::error::SnakeError;
use crate::ground::Friction;
use crate::links::Links;
use crate::model::{LinkMotion, Model, ModelStorage};
use crate::real::Real;
use crate::validate::{check_each, check_non_negative, check_positive};
use nalgebra::{DefaultAllocator, Dim, Matrix2, SMatrix, Vector2, Vector3};
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// What the controller adapts online (`controller.adaptation`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(rename_all = "snake_case", deny_unknown_fields)
)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
pub enum Adaptation {
    /// Nothing: the model-based laws use `nominal_friction` throughout (the paper's law; the
    /// default).
    #[default]
    None,
    /// The ground's viscous coefficients `(ĉ_t, ĉ_n)`, estimated online from the robot's
    /// momentum and used wherever the law uses `nominal_friction` (which is the initial
    /// estimate). `"friction"` alone takes every default.
    Friction(FrictionAdaptation),
}

/// The friction estimator's filter, least-squares settings and bounds (docs/model.md §13).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(default, deny_unknown_fields)
)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
pub struct FrictionAdaptation {
    /// `λ`, 1/s, `> 0`: the bandwidth of the filter that turns the momentum's rate into a
    /// regression (it must pass the gait's frequency). Default 5.
    pub filter: f64,
    /// `P(0) = p_0 I`, 1/(N² s), `>= 0`: how little the initial estimate (`nominal_friction`)
    /// is trusted; 0 freezes the estimate there. Default 1000.
    pub initial_covariance: f64,
    /// `β`, 1/s, `>= 0`: how fast old data is forgotten (about `1/β` seconds are
    /// remembered), so that the estimate follows a ground that changes. Default 0.05.
    pub forgetting: f64,
    /// The forgetting pauses while `tr P` exceeds this, 1/(N² s), `> 0` (no windup when the
    /// robot stands still). Default 1e4.
    pub max_covariance: f64,
    /// The estimate stays within `[lower, upper]` times `nominal_friction` (projection), each
    /// `> 0`, `lower <= 1 <= upper`. Default `[0.02, 50]`.
    pub bounds: [f64; 2],
}

impl Default for FrictionAdaptation {
    fn default() -> Self {
        Self {
            filter: 5.0,
            initial_covariance: 1000.0,
            forgetting: 0.05,
            max_covariance: 1e4,
            bounds: [0.02, 50.0],
        }
    }
}

impl Adaptation {
    /// Checks the gains and bounds; errors name `controller.adaptation.friction.…`.
    pub fn validate(&self) -> Result<(), SnakeError> {
        let Self::Friction(f) = self else {
            return Ok(());
        };
        check_positive("controller.adaptation.friction.filter", f.filter)?;
        check_non_negative(
            "controller.adaptation.friction.initial_covariance",
            f.initial_covariance,
        )?;
        check_non_negative("controller.adaptation.friction.forgetting", f.forgetting)?;
        check_positive(
            "controller.adaptation.friction.max_covariance",
            f.max_covariance,
        )?;
        check_each(
            "controller.adaptation.friction.bounds",
            &f.bounds,
            check_positive,
        )?;
        let [lower, upper] = f.bounds;
        if lower > 1.0 {
            return Err(SnakeError::invalid_entry(
                "controller.adaptation.friction.bounds",
                0,
                lower,
                "must be <= 1: the bounds must hold the initial estimate (nominal_friction)",
            ));
        }
        if upper < 1.0 {
            return Err(SnakeError::invalid_entry(
                "controller.adaptation.friction.bounds",
                1,
                upper,
                "must be >= 1: the bounds must hold the initial estimate (nominal_friction)",
            ));
        }
        Ok(())
    }

    /// `true` for [`Adaptation::None`] (a scenario document leaves it out).
    pub const fn is_none(&self) -> bool {
        matches!(self, Self::None)
    }

    /// The estimator's settings, `None` without adaptation.
    pub const fn friction(&self) -> Option<&FrictionAdaptation> {
        match self {
            Self::None => None,
            Self::Friction(f) => Some(f),
        }
    }
}

/// The friction estimator's state: the estimate and what the least squares carry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrictionEstimate<T = f64> {
    /// `ĉ = (ĉ_t, ĉ_n)`, N s/m.
    pub coefficients: Vector2<T>,
    /// The filtered momentum `m_f = (H_f, P_{x,f}, P_{y,f})`: kg m²/s and kg m/s.
    pub momentum: Vector3<T>,
    /// The filtered regressor `Ȳ_f` (of the ratio to `nominal_friction`), N m and N.
    pub regressor: SMatrix<T, 3, 2>,
    /// The least squares' covariance `P` (of the ratio), 1/(N² s).
    pub covariance: Matrix2<T>,
}

impl<T: Real> FrictionEstimate<T> {
    /// The same state in the scalar `U` (through `f64`).
    pub fn cast<U: Real>(&self) -> FrictionEstimate<U> {
        let to = |x: &T| U::of(x.to_f64());
        FrictionEstimate {
            coefficients: self.coefficients.map(|x| to(&x)),
            momentum: self.momentum.map(|x| to(&x)),
            regressor: self.regressor.map(|x| to(&x)),
            covariance: self.covariance.map(|x| to(&x)),
        }
    }

    /// Every number of the state: `ĉ`, `m_f`, `Ȳ_f` (column-major), `P` (column-major).
    pub fn values(&self) -> impl Iterator<Item = &T> {
        self.coefficients
            .iter()
            .chain(self.momentum.iter())
            .chain(self.regressor.iter())
            .chain(self.covariance.iter())
    }

    /// `f` applied to every number of this state and `other`'s, pairwise.
    pub fn zip_map(&self, other: &Self, mut f: impl FnMut(T, T) -> T) -> Self {
        Self {
            coefficients: self.coefficients.zip_map(&other.coefficients, &mut f),
            momentum: self.momentum.zip_map(&other.momentum, &mut f),
            regressor: self.regressor.zip_map(&other.regressor, &mut f),
            covariance: self.covariance.zip_map(&other.covariance, &mut f),
        }
    }

    /// `Ok` if every number is finite; the error names `friction_estimate`.
    pub fn check_finite(&self) -> Result<(), SnakeError> {
        if self.values().all(|x| x.is_finite()) {
            Ok(())
        } else {
            Err(SnakeError::NonFiniteInput {
                argument: "friction_estimate",
            })
        }
    }
}

/// The estimator of one controller: its settings in the scalar, the nominal friction and the
/// bounds, N s/m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct FrictionObserver<T> {
    filter: T,
    forgetting: T,
    max_covariance: T,
    nominal: Vector2<T>,
    lower: Vector2<T>,
    upper: Vector2<T>,
    initial_covariance: T,
}

impl<T: Real> FrictionObserver<T> {
    /// The estimator of `settings` around the nominal friction `nominal`.
    pub(crate) fn new(settings: &FrictionAdaptation, nominal: Friction) -> Self {
        let [lower, upper] = settings.bounds;
        Self {
            filter: T::of(settings.filter),
            forgetting: T::of(settings.forgetting),
            max_covariance: T::of(settings.max_covariance),
            nominal: Vector2::new(T::of(nominal.ct), T::of(nominal.cn)),
            lower: Vector2::new(T::of(lower * nominal.ct), T::of(lower * nominal.cn)),
            upper: Vector2::new(T::of(upper * nominal.ct), T::of(upper * nominal.cn)),
            initial_covariance: T::of(settings.initial_covariance),
        }
    }

    /// A fresh estimate: the nominal friction, the filter started at `momentum` (no
    /// regressor yet), covariance `initial_covariance` times the identity.
    pub(crate) fn fresh(&self, momentum: Vector3<T>) -> FrictionEstimate<T> {
        FrictionEstimate {
            coefficients: self.nominal,
            momentum,
            regressor: SMatrix::zeros(),
            covariance: Matrix2::identity() * self.initial_covariance,
        }
    }

    /// The estimate the law uses: `ĉ` clamped to the bounds (an integrator stage may step a
    /// little past them before the projection stops it).
    pub(crate) fn bounded(&self, estimate: &FrictionEstimate<T>) -> Vector2<T> {
        Vector2::new(
            estimate.coefficients[0].clamp(self.lower[0], self.upper[0]),
            estimate.coefficients[1].clamp(self.lower[1], self.upper[1]),
        )
    }

    /// The estimate after `dt` seconds of the rates `rate` held (a digital controller's
    /// step; forward Euler), the coefficients projected onto the bounds and the covariance
    /// kept symmetric.
    pub(crate) fn advanced(
        &self,
        estimate: &FrictionEstimate<T>,
        rate: &FrictionEstimate<T>,
        dt: T,
    ) -> FrictionEstimate<T> {
        let mut moved = estimate.zip_map(rate, |x, r| x + r * dt);
        moved.coefficients = self.bounded(&moved);
        let off = T::of(0.5) * (moved.covariance[(0, 1)] + moved.covariance[(1, 0)]);
        moved.covariance[(0, 1)] = off;
        moved.covariance[(1, 0)] = off;
        moved
    }

    /// The estimator's rates at the robot's motion `motion` (module documentation), the
    /// coefficients' rate projected: zero where an estimate at a bound would leave it.
    pub(crate) fn rate<N: Links, J: Links, D: Dim>(
        &self,
        model: &Model<N, J, D, T>,
        motion: &LinkMotion<N, T>,
        estimate: &FrictionEstimate<T>,
    ) -> FrictionEstimate<T>
    where
        DefaultAllocator: ModelStorage<N, J, D>,
    {
        let (momentum, regressor) = momentum_and_regressor(model, motion);
        // The regressor of the ratio r = c ./ c_0.
        let scaled = SMatrix::<T, 3, 2>::from_fn(|i, k| regressor[(i, k)] * self.nominal[k]);
        let lambda = self.filter;
        let z = (momentum - estimate.momentum) * lambda;
        let ratio = self.bounded(estimate).component_div(&self.nominal);
        let error = z - estimate.regressor * ratio;
        let scale = T::of(model.n_links() as f64) * model.half_length();
        let weights = Vector3::new(T::one() / (scale * scale), T::one(), T::one());
        let weighted = |v: &Vector3<T>| v.component_mul(&weights);
        let p = &estimate.covariance;
        let yt_w_e = estimate.regressor.transpose() * weighted(&error);
        let ratio_rate = p * yt_w_e;
        let information = estimate.regressor.transpose()
            * SMatrix::<T, 3, 2>::from_fn(|i, k| estimate.regressor[(i, k)] * weights[i]);
        let forgetting = if p.trace() < self.max_covariance {
            self.forgetting
        } else {
            T::zero()
        };
        let covariance_rate = p * forgetting - p * information * p;
        let mut coefficient_rate = ratio_rate.component_mul(&self.nominal);
        for k in 0..2 {
            let c = estimate.coefficients[k];
            if (c <= self.lower[k] && coefficient_rate[k] < T::zero())
                || (c >= self.upper[k] && coefficient_rate[k] > T::zero())
            {
                coefficient_rate[k] = T::zero();
            }
        }
        FrictionEstimate {
            coefficients: coefficient_rate,
            momentum: z,
            regressor: (scaled - estimate.regressor) * lambda,
            covariance: covariance_rate,
        }
    }
}

/// The whole-body momentum `m = (H, P_x, P_y)` (kg m²/s, kg m/s) and the friction's regressor
/// `Y` (`ṁ = Y c` on a viscous ground of coefficients `c = (c_t, c_n)`): column `k` is the
/// torque about the centre of mass and the force of the ground on the robot per unit `c_k`.
pub(crate) fn momentum_and_regressor<T: Real, N: Links, J: Links, D: Dim>(
    model: &Model<N, J, D, T>,
    motion: &LinkMotion<N, T>,
) -> (Vector3<T>, SMatrix<T, 3, 2>)
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    let links = &motion.links;
    let (mass, inertia) = (model.link_mass(), model.link_inertia());
    let offsets = model.link_offsets(links);
    let mut momentum = Vector3::zeros();
    let mut regressor = SMatrix::<T, 3, 2>::zeros();
    for (i, r) in offsets.as_ref().iter().enumerate() {
        let v = Vector2::new(motion.vx[i], motion.vy[i]);
        let (cos, sin) = (links.cos[i], links.sin[i]);
        momentum[0] += inertia * links.theta_dot[i] + mass * (r[0] * v[1] - r[1] * v[0]);
        momentum[1] += mass * v[0];
        momentum[2] += mass * v[1];
        // The force per unit coefficient along the link (−v_t t) and across it (−v_n n).
        let v_t = cos * v[0] + sin * v[1];
        let v_n = cos * v[1] - sin * v[0];
        let forces = [
            Vector2::new(-v_t * cos, -v_t * sin),
            Vector2::new(v_n * sin, -v_n * cos),
        ];
        for (k, f) in forces.iter().enumerate() {
            regressor[(0, k)] += r[0] * f[1] - r[1] * f[0];
            regressor[(1, k)] += f[0];
            regressor[(2, k)] += f[1];
        }
    }
    (momentum, regressor)
}

//! The friction estimator's part of the controller (`controller.adaptation = "friction"`,
//! docs/model.md §13): its fresh state, its rates, and the model and friction the law uses on
//! the estimate.

use super::ControllerOf;
use crate::control::adaptation::{FrictionEstimate, momentum_and_regressor};
use crate::control::state::ControllerState;
use crate::links::Links;
use crate::model::{LinkMotion, Model, ModelStorage};
use crate::real::Real;
use nalgebra::{DefaultAllocator, Dim, OVector, Vector2};

impl<T: Real, N: Links, J: Links, D: Dim> ControllerOf<N, J, D, T>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    /// The estimator's state of a controller that starts adapting at the robot state
    /// `(q, q̇)`: `nominal_friction`, the filter started at the measured momentum; `None` for
    /// a controller that does not adapt.
    pub fn fresh_friction_estimate(
        &self,
        q: &OVector<T, D>,
        qd: &OVector<T, D>,
    ) -> Option<FrictionEstimate<T>> {
        self.observer.map(|observer| {
            let motion = self.nominal.link_motion(q, qd);
            observer.fresh(momentum_and_regressor(&self.nominal, &motion).0)
        })
    }

    /// The rates of an adaptive controller's friction estimator (`ĉ̇`, `ṁ_f`, `Ẏ_f`, `Ṗ`,
    /// docs/model.md §13) at the robot state `(q, q̇)` and the controller state `state`: what a
    /// loop of one's own integrates beside [`ControllerOf::evaluate`] (`None` for a controller
    /// that does not adapt, or a state without an estimate).
    pub fn friction_rate(
        &self,
        q: &OVector<T, D>,
        qd: &OVector<T, D>,
        state: &ControllerState<T>,
    ) -> Option<FrictionEstimate<T>> {
        self.friction_rate_with(&self.nominal.link_motion(q, qd), state)
    }

    /// [`ControllerOf::friction_rate`] from the state's [`LinkMotion`].
    pub(crate) fn friction_rate_with(
        &self,
        motion: &LinkMotion<N, T>,
        state: &ControllerState<T>,
    ) -> Option<FrictionEstimate<T>> {
        match (&self.observer, &state.friction) {
            (Some(observer), Some(estimate)) => {
                Some(observer.rate(&self.nominal, motion, estimate))
            }
            _ => None,
        }
    }

    /// The model the law linearises at `state`: the nominal one, on the estimated ground when
    /// the controller adapts (handed to `f`, so that a controller that does not adapt uses its
    /// nominal model in place).
    #[inline(always)]
    pub(super) fn with_estimate<R>(
        &self,
        state: &ControllerState<T>,
        f: impl FnOnce(&Model<N, J, D, T>) -> R,
    ) -> R {
        // One call of `f` (the whole control law, inlined), on whichever model applies.
        let adapted;
        let model = match (&self.observer, &state.friction) {
            (Some(observer), Some(estimate)) => {
                adapted = self.nominal.on_viscous_ground(observer.bounded(estimate));
                &adapted
            }
            _ => &self.nominal,
        };
        f(model)
    }

    /// The friction the law uses at `state`: the bounded estimate, or `nominal_friction`
    /// (zero for a model that swims).
    #[inline(always)]
    pub(super) fn friction_used(&self, state: &ControllerState<T>) -> Vector2<T> {
        match (&self.observer, &state.friction) {
            (Some(observer), Some(estimate)) => observer.bounded(estimate),
            _ if self.nominal.params().fluid.is_some() => Vector2::zeros(),
            _ => {
                let nominal = self.config.nominal_friction;
                Vector2::new(T::of(nominal.ct), T::of(nominal.cn))
            }
        }
    }
}

//! Exact first derivatives of the dynamics and the control law by forward-mode automatic
//! differentiation (feature `autodiff`): the model and the controller computed in the dual
//! number [`Dual64`] (`x + ẋ ε`, `ε² = 0`, from the `num-dual` crate), seeded with one unit
//! direction per evaluation, give one column of a Jacobian each, exact to rounding, with no step
//! size to choose. Each column costs one evaluation in dual arithmetic (about two to three
//! `f64` evaluations; `benches/step.rs`, group `jacobians`, against central differences).
//!
//! Where a function is not differentiable the derivative is the one of the branch taken: the
//! `sign` switching function contributes zero away from `s = 0` (it is constant there), and
//! a torque limit that clips contributes zero for that torque.

use crate::control::{ControlOutput, Controller, ControllerState};
use crate::error::SnakeError;
use crate::ground::{GroundLaw, LinkLaw, ViscousLaw};
use crate::loads::{LinkForceModel, NoLoads};
use crate::model::Snake;
use crate::real::Real;
use nalgebra::{Const, SMatrix, SVector};
/// The dual number the derivatives are computed in (re-exported from `num-dual`): build a
/// model or a controller in it with `cast::<Dual64>()` to differentiate anything else.
pub use num_dual::Dual64;

/// Forward dynamics `q̈ = f(q, q̇, ψ)` at one point and its three Jacobians.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DynamicsJacobians<const J: usize, const D: usize> {
    /// `q̈`, length `N + 2` ([`Snake::forward_dynamics`]'s result, in `f64`).
    pub qdd: SVector<f64, D>,
    /// `∂q̈/∂q`, `(N + 2) × (N + 2)`: entry `(i, k)` is `∂q̈_i/∂q_k`.
    pub wrt_q: SMatrix<f64, D, D>,
    /// `∂q̈/∂q̇`, `(N + 2) × (N + 2)`.
    pub wrt_qd: SMatrix<f64, D, D>,
    /// `∂q̈/∂ψ`, `(N + 2) × (N − 1)` (constant in `ψ`: the dynamics are affine in the torques).
    pub wrt_torques: SMatrix<f64, D, J>,
}

/// The control law's torques `ψ(t, q, q̇)` at one point and their Jacobians, the controller's
/// state (compensator, integral, projection) held.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlJacobians<const J: usize, const D: usize> {
    /// `ψ`, length `N − 1` ([`Controller::evaluate`]'s torques, in `f64`).
    pub torques: SVector<f64, J>,
    /// `∂ψ/∂q`, `(N − 1) × (N + 2)`.
    pub wrt_q: SMatrix<f64, J, D>,
    /// `∂ψ/∂q̇`, `(N − 1) × (N + 2)`.
    pub wrt_qd: SMatrix<f64, J, D>,
}

/// `v` as dual numbers, with unit derivative in entry `seed` (none for `None`).
fn seeded<const K: usize>(v: &SVector<f64, K>, seed: Option<usize>) -> SVector<Dual64, K> {
    SVector::from_fn(|i, _| Dual64::new(v[i], if seed == Some(i) { 1.0 } else { 0.0 }))
}

/// The derivative parts of `v`.
fn derivative<const K: usize>(v: &SVector<Dual64, K>) -> SVector<f64, K> {
    v.map(|x| x.eps)
}

impl<const N: usize, const J: usize, const D: usize> Snake<N, J, D> {
    /// [`Snake::forward_dynamics`] and its exact Jacobians with respect to `q`, `q̇` and the
    /// joint torques `ψ`: one `f64` evaluation and `3N + 1` in dual numbers (one per column but
    /// the position's, which the dynamics do not read). Fails as
    /// [`Snake::forward_dynamics`] does.
    pub fn forward_dynamics_jacobians(
        &self,
        q: &SVector<f64, D>,
        qd: &SVector<f64, D>,
        torques: &SVector<f64, J>,
    ) -> Result<DynamicsJacobians<J, D>, SnakeError> {
        self.forward_dynamics_jacobians_in(&NoLoads, q, qd, torques)
    }

    /// [`Snake::forward_dynamics_in`] and its exact Jacobians, `world` differentiated with the
    /// rest: a model generic over its scalar ([`LinkForceModel`] for `f64` and for [`Dual64`])
    /// contributes the derivatives of its wrenches and added inertia, constant loads
    /// ([`GivenLoads`](crate::GivenLoads)) none. A world may depend on where the robot is (an
    /// obstacle), so the position's columns are evaluated too when it acts: `3N + 3` dual
    /// evaluations then, `3N + 1` without. Each evaluation is `O(N)`, the whole Jacobian
    /// `O(N²)`. Fails as [`Snake::forward_dynamics_in`] does.
    pub fn forward_dynamics_jacobians_in<W>(
        &self,
        world: &W,
        q: &SVector<f64, D>,
        qd: &SVector<f64, D>,
        torques: &SVector<f64, J>,
    ) -> Result<DynamicsJacobians<J, D>, SnakeError>
    where
        W: LinkForceModel<Const<N>> + LinkForceModel<Const<N>, Dual64>,
    {
        let dual = self.cast::<Dual64>();
        let direction = |dq: Option<usize>, dqd: Option<usize>, dtau: Option<usize>| {
            dual.forward_dynamics_in(
                world,
                &seeded(q, dq),
                &seeded(qd, dqd),
                &seeded(torques, dtau),
            )
            .map(|qdd| derivative(&qdd))
        };
        let mut out = DynamicsJacobians {
            qdd: self.forward_dynamics_in(world, q, qd, torques)?,
            wrt_q: SMatrix::zeros(),
            wrt_qd: SMatrix::zeros(),
            wrt_torques: SMatrix::zeros(),
        };
        // On its ground alone the robot is translation invariant: the position's two columns of
        // ∂q̈/∂q are zero, and not evaluated.
        let position_matters = LinkForceModel::<Const<N>>::acts(world);
        for k in 0..if position_matters { D } else { N } {
            out.wrt_q.set_column(k, &direction(Some(k), None, None)?);
        }
        for k in 0..D {
            out.wrt_qd.set_column(k, &direction(None, Some(k), None)?);
        }
        for k in 0..J {
            out.wrt_torques
                .set_column(k, &direction(None, None, Some(k))?);
        }
        Ok(out)
    }

    /// The exact derivatives of [`Snake::forward_dynamics`] with respect to the robot's
    /// parameters: column `k` is `∂q̈/∂p_k` for `p = (link_mass, link_inertia, ct, cn)`
    /// (kg, kg m², N s/m, N s/m), `(N + 2) × 4`. The friction columns are those
    /// of the viscous ground: on any other ground this fails with
    /// [`SnakeError::InvalidParameter`] naming `robot.ground`.
    pub fn forward_dynamics_parameter_jacobian(
        &self,
        q: &SVector<f64, D>,
        qd: &SVector<f64, D>,
        torques: &SVector<f64, J>,
    ) -> Result<SMatrix<f64, D, 4>, SnakeError> {
        let params = *self.params();
        let GroundLaw::Viscous(friction) = params.initial_ground().law else {
            return Err(SnakeError::invalid_choice(
                "robot.ground",
                "the parameter Jacobian's friction columns (ct, cn) are the viscous ground's; \
                 this robot's ground is not viscous",
            ));
        };
        let (q, qd, torques) = (seeded(q, None), seeded(qd, None), seeded(torques, None));
        let mut out = SMatrix::<f64, D, 4>::zeros();
        for k in 0..4 {
            let unit = |column: usize| Dual64::new(0.0, if column == k { 1.0 } else { 0.0 });
            let model = Snake::<N, J, D, Dual64>::with_scalars(
                params,
                Dual64::of(params.link_mass) + unit(0),
                Dual64::of(params.link_inertia) + unit(1),
                LinkLaw::Viscous(ViscousLaw {
                    ct: Dual64::of(friction.ct) + unit(2),
                    cn: Dual64::of(friction.cn) + unit(3),
                }),
            );
            let qdd = model.forward_dynamics(&q, &qd, &torques)?;
            out.set_column(k, &derivative(&qdd));
        }
        Ok(out)
    }
}

impl<const N: usize, const J: usize, const D: usize> Controller<N, J, D> {
    /// The torques of [`Controller::evaluate`] at `(t, q, q̇)` with the controller state
    /// `state`, and their exact Jacobians with respect to `q` and `q̇`: one `f64` evaluation and
    /// `2(N + 2)` of the law in dual numbers. Fails as [`Controller::evaluate`] does.
    pub fn control_jacobians(
        &self,
        t: f64,
        q: &SVector<f64, D>,
        qd: &SVector<f64, D>,
        state: &ControllerState,
    ) -> Result<ControlJacobians<J, D>, SnakeError> {
        let torques = self.evaluate(t, q, qd, state)?.torques;
        let dual = self.cast::<Dual64>();
        let dual_state = state.cast::<Dual64>();
        let t = Dual64::of(t);
        let direction = |dq: Option<usize>, dqd: Option<usize>| {
            dual.evaluate(t, &seeded(q, dq), &seeded(qd, dqd), &dual_state)
                .map(|output: ControlOutput<J, Dual64>| derivative(&output.torques))
        };
        let mut out = ControlJacobians {
            torques,
            wrt_q: SMatrix::zeros(),
            wrt_qd: SMatrix::zeros(),
        };
        for k in 0..D {
            out.wrt_q.set_column(k, &direction(Some(k), None)?);
            out.wrt_qd.set_column(k, &direction(None, Some(k))?);
        }
        Ok(out)
    }
}

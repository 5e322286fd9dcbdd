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

use crate::control::{ControlOutput, ControllerOf, ControllerState};
use crate::error::SnakeError;
use crate::ground::{GroundLaw, LinkLaw, ViscousLaw};
use crate::links::Links;
use crate::loads::{LinkForceModel, NoLoads};
use crate::model::{Model, ModelStorage};
use crate::real::Real;
use nalgebra::allocator::Allocator;
use nalgebra::{Const, DefaultAllocator, Dim, OMatrix, OVector, U4};
/// The dual number the derivatives are computed in (re-exported from `num-dual`): build a
/// model or a controller in it with `cast::<Dual64>()` to differentiate anything else.
pub use num_dual::Dual64;

/// Forward dynamics `q̈ = f(q, q̇, ψ)` at one point and its three Jacobians (`J = N − 1`,
/// `D = N + 2`, fixed like the model's or sized at run time).
#[derive(Debug, Clone, PartialEq)]
pub struct DynamicsJacobians<J: Dim, D: Dim>
where
    DefaultAllocator: Allocator<D> + Allocator<D, D> + Allocator<D, J>,
{
    /// `q̈`, length `N + 2` ([`Model::forward_dynamics`]'s result, in `f64`).
    pub qdd: OVector<f64, D>,
    /// `∂q̈/∂q`, `(N + 2) × (N + 2)`: entry `(i, k)` is `∂q̈_i/∂q_k`.
    pub wrt_q: OMatrix<f64, D, D>,
    /// `∂q̈/∂q̇`, `(N + 2) × (N + 2)`.
    pub wrt_qd: OMatrix<f64, D, D>,
    /// `∂q̈/∂ψ`, `(N + 2) × (N − 1)` (constant in `ψ`: the dynamics are affine in the torques).
    pub wrt_torques: OMatrix<f64, D, J>,
}

impl<const J: usize, const D: usize> Copy for DynamicsJacobians<Const<J>, Const<D>> {}

/// The control law's torques `ψ(t, q, q̇)` at one point and their Jacobians, the controller's
/// state (compensator, integral, projection) held.
#[derive(Debug, Clone, PartialEq)]
pub struct ControlJacobians<J: Dim, D: Dim>
where
    DefaultAllocator: Allocator<J> + Allocator<J, D>,
{
    /// `ψ`, length `N − 1` ([`ControllerOf::evaluate`]'s torques, in `f64`).
    pub torques: OVector<f64, J>,
    /// `∂ψ/∂q`, `(N − 1) × (N + 2)`.
    pub wrt_q: OMatrix<f64, J, D>,
    /// `∂ψ/∂q̇`, `(N − 1) × (N + 2)`.
    pub wrt_qd: OMatrix<f64, J, D>,
}

impl<const J: usize, const D: usize> Copy for ControlJacobians<Const<J>, Const<D>> {}

/// `v` as dual numbers, with unit derivative in entry `seed` (none for `None`).
fn seeded<K: Dim>(v: &OVector<f64, K>, seed: Option<usize>) -> OVector<Dual64, K>
where
    DefaultAllocator: Allocator<K>,
{
    let mut i = 0;
    v.map(|x| {
        let dual = Dual64::new(x, if seed == Some(i) { 1.0 } else { 0.0 });
        i += 1;
        dual
    })
}

/// The derivative parts of `v`.
fn derivative<K: Dim>(v: &OVector<Dual64, K>) -> OVector<f64, K>
where
    DefaultAllocator: Allocator<K>,
{
    v.map(|x| x.eps)
}

impl<N: Links, J: Links, D: Dim> Model<N, J, D>
where
    DefaultAllocator: ModelStorage<N, J, D> + Allocator<D, J>,
{
    /// [`Model::forward_dynamics`] and its exact Jacobians with respect to `q`, `q̇` and the
    /// joint torques `ψ`: one `f64` evaluation and `3N + 1` in dual numbers (one per column but
    /// the position's, which the dynamics do not read). Fails as
    /// [`Model::forward_dynamics`] does.
    pub fn forward_dynamics_jacobians(
        &self,
        q: &OVector<f64, D>,
        qd: &OVector<f64, D>,
        torques: &OVector<f64, J>,
    ) -> Result<DynamicsJacobians<J, D>, SnakeError> {
        self.forward_dynamics_jacobians_in(&NoLoads, q, qd, torques)
    }

    /// [`Model::forward_dynamics_in`] and its exact Jacobians, `world` differentiated with the
    /// rest: a model generic over its scalar ([`LinkForceModel`] for `f64` and for [`Dual64`])
    /// contributes the derivatives of its wrenches and added inertia, constant loads
    /// ([`GivenLoads`](crate::GivenLoads)) none. A world may depend on where the robot is (an
    /// obstacle), so the position's columns are evaluated too when it acts: `3N + 3` dual
    /// evaluations then, `3N + 1` without. Each evaluation is `O(N)`, the whole Jacobian
    /// `O(N²)`. Fails as [`Model::forward_dynamics_in`] does.
    pub fn forward_dynamics_jacobians_in<W>(
        &self,
        world: &W,
        q: &OVector<f64, D>,
        qd: &OVector<f64, D>,
        torques: &OVector<f64, J>,
    ) -> Result<DynamicsJacobians<J, D>, SnakeError>
    where
        W: LinkForceModel<N> + LinkForceModel<N, Dual64>,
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
        let (joints, d) = (self.joints(), self.coordinates());
        let mut out = DynamicsJacobians {
            qdd: self.forward_dynamics_in(world, q, qd, torques)?,
            wrt_q: OMatrix::zeros_generic(d, d),
            wrt_qd: OMatrix::zeros_generic(d, d),
            wrt_torques: OMatrix::zeros_generic(d, joints),
        };
        // On its ground alone the robot is translation invariant: the position's two columns of
        // ∂q̈/∂q are zero, and not evaluated.
        let position_matters = LinkForceModel::<N>::acts(world);
        let position_columns = if position_matters {
            d.value()
        } else {
            self.n_links()
        };
        for k in 0..position_columns {
            out.wrt_q.set_column(k, &direction(Some(k), None, None)?);
        }
        for k in 0..d.value() {
            out.wrt_qd.set_column(k, &direction(None, Some(k), None)?);
        }
        for k in 0..joints.value() {
            out.wrt_torques
                .set_column(k, &direction(None, None, Some(k))?);
        }
        Ok(out)
    }

    /// The exact derivatives of [`Model::forward_dynamics`] with respect to the robot's
    /// parameters: column `k` is `∂q̈/∂p_k` for `p = (link_mass, link_inertia, ct, cn)`
    /// (kg, kg m², N s/m, N s/m), `(N + 2) × 4`. The friction columns are those
    /// of the viscous ground: on any other ground this fails with
    /// [`SnakeError::InvalidParameter`] naming `robot.ground`.
    pub fn forward_dynamics_parameter_jacobian(
        &self,
        q: &OVector<f64, D>,
        qd: &OVector<f64, D>,
        torques: &OVector<f64, J>,
    ) -> Result<OMatrix<f64, D, U4>, SnakeError>
    where
        DefaultAllocator: Allocator<D, U4>,
    {
        let params = *self.params();
        let GroundLaw::Viscous(friction) = params.initial_ground().law else {
            return Err(SnakeError::invalid_choice(
                "robot.ground",
                "the parameter Jacobian's friction columns (ct, cn) are the viscous ground's; \
                 this robot's ground is not viscous",
            ));
        };
        let (q, qd, torques) = (seeded(q, None), seeded(qd, None), seeded(torques, None));
        let mut out = OMatrix::<f64, D, U4>::zeros_generic(self.coordinates(), U4);
        for k in 0..4 {
            let unit = |column: usize| Dual64::new(0.0, if column == k { 1.0 } else { 0.0 });
            let model = Model::<N, J, D, Dual64>::with_scalars(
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

impl<N: Links, J: Links, D: Dim> ControllerOf<N, J, D>
where
    DefaultAllocator: ModelStorage<N, J, D> + Allocator<J, D>,
{
    /// The torques of [`ControllerOf::evaluate`] at `(t, q, q̇)` with the controller state
    /// `state`, and their exact Jacobians with respect to `q` and `q̇`: one `f64` evaluation and
    /// `2(N + 2)` of the law in dual numbers (each `O(N)`, so `O(N²)` in all). Fails as
    /// [`ControllerOf::evaluate`] does.
    pub fn control_jacobians(
        &self,
        t: f64,
        q: &OVector<f64, D>,
        qd: &OVector<f64, D>,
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
        let model = self.nominal_model();
        let shape = (model.joints(), model.coordinates());
        let mut out = ControlJacobians {
            torques,
            wrt_q: OMatrix::zeros_generic(shape.0, shape.1),
            wrt_qd: OMatrix::zeros_generic(shape.0, shape.1),
        };
        for k in 0..shape.1.value() {
            out.wrt_q.set_column(k, &direction(Some(k), None)?);
            out.wrt_qd.set_column(k, &direction(None, Some(k))?);
        }
        Ok(out)
    }
}

//! Partial feedback linearisation (docs/model.md §3, paper §II.D, eq. (19)–(31)).
//!
//! With `q = [q_a; q_u]`, `q_a = φ` (actuated, `N − 1`) and `q_u = [θ_N, p_x, p_y]`, the torque
//! `ψ = M̄ ϑ − G_au G_uu⁻¹ ĥ_u + ĥ_a` (eq. (26)) makes `q̈_a = ϑ` and `q̈_u = f + g ϑ` on the model
//! it was computed from.
//!
//! The control loop never forms `M̄`. Because `p` decouples (`G_uu = diag(G_θθ, N m, N m)`) and
//! only the `θ_N` row of `G_ua` is non-zero, eq. (26) is a hybrid-dynamics problem in link
//! space: with `ϑ` given, every link's angular acceleration is `θ̈_i = θ̈_N + σ_i`,
//! `σ_i = Σ_{k>=i} ϑ_k`; joint torques cannot turn the whole robot, so the sum of the link-space
//! equations `1ᵀ(M_θ θ̈ + c_θ + F_θ) = 0` fixes `θ̈_N`, and `ψ` is the prefix sum of
//! `M_θ θ̈ + c_θ + F_θ`. With `u = M_θ 1`: `β_k = −Σ_{i<=k} u_i / Σ_i u_i` (= `−G_{θN,k}/G_{θN,θN}`)
//! and `f_θN = −1ᵀ(c_θ + F_θ)/Σ_i u_i`. Every step is `O(N)`.
//!
//! In a fluid with added mass (`robot.fluid`, docs/model.md §11) `p` no longer decouples: the
//! link-space mass operator `M` of the rigid chain and its added inertia maps `[θ̈; p̈]` to the
//! link torques and the net force `[r_θ; r_p]`. With `θ̈ = θ̈_N 1 + σ` the three unactuated
//! equations `U r = [1ᵀ r_θ; r_p] = 0` are a 3 × 3 system in `[θ̈_N; p̈]`, whose matrix `G_uu` is
//! `U` of `M` applied to the unit accelerations of `θ_N`, `p_x` and `p_y`; `ψ` is again the
//! prefix sum of `r_θ`. Each application of `M` is `O(N)` (the link accelerations by `Kᵀ`, the
//! forces back by `K`), so the linearisation stays `O(N)`.

use crate::chain::{LinkPairs, apply_kt, apply_link_inertia};
use crate::fluid::Fluid;
use crate::loads::{LinkForceModel, LinkKinematics, LinkWrenches};
use crate::model::{LinkMotion, LinkState, Snake};
use crate::real::Real;
use nalgebra::{Const, Matrix2, Matrix3, SMatrix, SVector, Vector2, Vector3};

/// The blocks of the mass matrix in the actuated/unactuated split (eq. (22)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassMatrixBlocks<const J: usize, T = f64> {
    /// `G_aa`, `(N − 1) × (N − 1)`.
    pub g_aa: SMatrix<T, J, J>,
    /// `G_au`, `(N − 1) × 3`.
    pub g_au: SMatrix<T, J, 3>,
    /// `G_ua = G_auᵀ`, `3 × (N − 1)`.
    pub g_ua: SMatrix<T, 3, J>,
    /// `G_uu`, `3 × 3`.
    pub g_uu: Matrix3<T>,
}

/// The partially linearised model at one state (eq. (26)–(31)), for the friction (or fluid) of
/// the model it was computed from (the controller's nominal model: the hats of the paper).
#[derive(Debug, Clone, Copy)]
pub struct PartialLinearization<'a, const N: usize, const J: usize, const D: usize, T: Real = f64> {
    q: SVector<T, D>,
    medium: Medium<'a, N, J, D, T>,
    /// The drift `f = −G_uu⁻¹ ĥ_u = [f_θN, f_x, f_y]` (eq. (28)), rad/s², m/s², m/s².
    pub f: Vector3<T>,
    /// `β`, the `θ_N` row of `g = −G_uu⁻¹ G_ua` (eq. (28); on a ground the other rows are zero),
    /// length `N − 1`: the head's angular acceleration per unit joint acceleration.
    pub beta: SVector<T, J>,
}

/// The linearisation of a model on its ground or in its fluid.
#[derive(Debug, Clone, Copy)]
enum Medium<'a, const N: usize, const J: usize, const D: usize, T: Real> {
    Ground(OnGround<'a, N, J, D, T>),
    Fluid(InFluid<'a, N, J, D, T>),
}

/// What the control law needs of a linearisation: the drift, `β` and the torques of eq. (26).
/// The controller is written once over it, for the ground's and the fluid's.
pub(crate) trait Linearized<const J: usize, T> {
    /// `f = [f_θN, f_x, f_y]`.
    fn drift(&self) -> &Vector3<T>;
    /// `β`.
    fn head_response(&self) -> &SVector<T, J>;
    /// `ψ` of the commanded joint accelerations.
    fn joint_torques(&self, joint_acceleration_command: &SVector<T, J>) -> SVector<T, J>;
}

/// The linearisation on a ground: `p` decouples, and the solve needs `u = M_θ 1` only.
#[derive(Debug, Clone, Copy)]
pub(crate) struct OnGround<'a, const N: usize, const J: usize, const D: usize, T: Real> {
    model: &'a Snake<N, J, D, T>,
    links: LinkState<Const<N>, T>,
    /// `u = M_θ 1`.
    rotation_inertia: SVector<T, N>,
    /// `c_θ + F_θ`: the link-space bias force.
    link_bias: SVector<T, N>,
    f: Vector3<T>,
    beta: SVector<T, J>,
}

/// The linearisation in a fluid with added mass, where `p̈` and `θ̈` couple (module
/// documentation).
#[derive(Debug, Clone, Copy)]
pub(crate) struct InFluid<'a, const N: usize, const J: usize, const D: usize, T: Real> {
    model: &'a Snake<N, J, D, T>,
    links: LinkState<Const<N>, T>,
    /// Each link's mass matrix `m I + R A Rᵀ` (global frame, `A = diag(0, μ_n)` in the link
    /// frame) and rotational inertia `J + λ1`.
    inertia: [(Matrix2<T>, T); N],
    /// `r_θ` of every link turning at 1 rad/s², of `p̈ = e_x` and of `p̈ = e_y`.
    columns: [SVector<T, N>; 3],
    /// `G_uu⁻¹`, `G_uu` the unactuated projection `U` of the three unit accelerations.
    inverse: Matrix3<T>,
    /// `r_θ` at `θ̈ = 0`, `p̈ = 0`: the link-space bias force.
    link_bias: SVector<T, N>,
    f: Vector3<T>,
    beta: SVector<T, J>,
}

/// `ψ`: the prefix sums of the link-space torques `r_θ` (the joints' torques carry the links').
#[inline(always)]
fn prefix_torques<T: Real, const N: usize, const J: usize>(
    link_torques: &SVector<T, N>,
) -> SVector<T, J> {
    let mut torques = SVector::<T, J>::zeros();
    let mut running = T::zero();
    for i in 0..J {
        running += link_torques[i];
        torques[i] = running;
    }
    torques
}

/// `σ_i = Σ_{k>=i} ϑ_k`: the joints' part of the link accelerations, `θ̈ = θ̈_N 1 + σ`.
#[inline(always)]
fn joint_part<T: Real, const N: usize, const J: usize>(
    joint_acceleration_command: &SVector<T, J>,
) -> SVector<T, N> {
    let mut sigma = SVector::<T, N>::zeros();
    for i in (0..J).rev() {
        sigma[i] = sigma[i + 1] + joint_acceleration_command[i];
    }
    sigma
}

impl<T: Real, const N: usize, const J: usize, const D: usize> Linearized<J, T>
    for OnGround<'_, N, J, D, T>
{
    #[inline(always)]
    fn drift(&self) -> &Vector3<T> {
        &self.f
    }

    #[inline(always)]
    fn head_response(&self) -> &SVector<T, J> {
        &self.beta
    }

    #[inline(always)]
    fn joint_torques(&self, joint_acceleration_command: &SVector<T, J>) -> SVector<T, J> {
        let theta_ddot_head = self.f[0] + self.beta.dot(joint_acceleration_command);
        let sigma = joint_part::<T, N, J>(joint_acceleration_command);
        let link_torques = self.rotation_inertia * theta_ddot_head
            + apply_link_inertia(
                Const::<J>,
                self.model.link_inertia(),
                self.model.ml2(),
                &self.links.sin,
                &self.links.cos,
                &sigma,
            )
            + self.link_bias;
        prefix_torques::<T, N, J>(&link_torques)
    }
}

impl<T: Real, const N: usize, const J: usize, const D: usize> InFluid<'_, N, J, D, T> {
    /// For the joints' part `σ` of the link accelerations: `r_θ` of `M [σ; 0]`, and the
    /// unactuated accelerations `f − G_uu⁻¹ U M [σ; 0]` it leads to.
    fn response(&self, sigma: &SVector<T, N>) -> (SVector<T, N>, Vector3<T>) {
        let model = self.model;
        let accelerations = model.link_accelerations(&self.links, sigma, &SVector::zeros());
        let (torque, force) =
            model.link_space_inertial(&self.links, &self.inertia, sigma, &accelerations);
        let projected = Vector3::new(torque.sum(), force.x, force.y);
        (torque, self.f - self.inverse * projected)
    }
}

impl<T: Real, const N: usize, const J: usize, const D: usize> Linearized<J, T>
    for InFluid<'_, N, J, D, T>
{
    fn drift(&self) -> &Vector3<T> {
        &self.f
    }

    fn head_response(&self) -> &SVector<T, J> {
        &self.beta
    }

    fn joint_torques(&self, joint_acceleration_command: &SVector<T, J>) -> SVector<T, J> {
        let (relative, unactuated) = self.response(&joint_part(joint_acceleration_command));
        let [turn, along_x, along_y] = &self.columns;
        let link_torques = turn * unactuated[0]
            + along_x * unactuated[1]
            + along_y * unactuated[2]
            + relative
            + self.link_bias;
        prefix_torques::<T, N, J>(&link_torques)
    }
}

impl<T: Real, const N: usize, const J: usize, const D: usize> PartialLinearization<'_, N, J, D, T> {
    /// Joint torques `ψ = M̄ ϑ + ĥ_a − G_au G_uu⁻¹ ĥ_u` (eq. (26)), N m, for the commanded joint
    /// accelerations `ϑ` (rad/s², length `N − 1`); `O(N)`.
    pub fn joint_torques(&self, joint_acceleration_command: &SVector<T, J>) -> SVector<T, J> {
        match &self.medium {
            Medium::Ground(ground) => ground.joint_torques(joint_acceleration_command),
            Medium::Fluid(fluid) => fluid.joint_torques(joint_acceleration_command),
        }
    }

    /// The unactuated accelerations `q̈_u = f + g ϑ` (eq. (27)) that these torques produce on the
    /// model, `[θ̈_N, p̈_x, p̈_y]`.
    pub fn unactuated_acceleration(
        &self,
        joint_acceleration_command: &SVector<T, J>,
    ) -> Vector3<T> {
        match &self.medium {
            Medium::Ground(_) => {
                self.f
                    + Vector3::new(
                        self.beta.dot(joint_acceleration_command),
                        T::zero(),
                        T::zero(),
                    )
            }
            Medium::Fluid(fluid) => fluid.response(&joint_part(joint_acceleration_command)).1,
        }
    }

    /// `ĥ_a − G_au G_uu⁻¹ ĥ_u`, N m: the torques at `ϑ = 0`.
    pub fn torque_offset(&self) -> SVector<T, J> {
        self.joint_torques(&SVector::zeros())
    }

    /// `M̄ = G_aa − G_au G_uu⁻¹ G_ua` (Schur complement, positive definite), `(N − 1) × (N − 1)`.
    /// Built from the mass matrix, `O(N²)` (in a fluid, column by column from the torques of
    /// unit joint accelerations, which include the added mass): for analysis; the torque law
    /// does not need it.
    pub fn m_bar(&self) -> SMatrix<T, J, J> {
        match &self.medium {
            Medium::Ground(ground) => {
                let g = ground.model.mass_matrix(&self.q);
                let coupling = g.fixed_view::<J, 1>(0, J).into_owned();
                g.fixed_view::<J, J>(0, 0) - coupling * coupling.transpose() / g[(J, J)]
            }
            Medium::Fluid(_) => {
                let offset = self.torque_offset();
                SMatrix::<T, J, J>::from_fn(|i, k| {
                    let mut unit = SVector::<T, J>::zeros();
                    unit[k] = T::one();
                    self.joint_torques(&unit)[i] - offset[i]
                })
            }
        }
    }
}

impl<T: Real, const N: usize, const J: usize, const D: usize> Snake<N, J, D, T> {
    /// The mass matrix split into the blocks of eq. (22).
    pub fn mass_matrix_blocks(&self, q: &SVector<T, D>) -> MassMatrixBlocks<J, T> {
        let g = self.mass_matrix(q);
        MassMatrixBlocks {
            g_aa: g.fixed_view::<J, J>(0, 0).into_owned(),
            g_au: g.fixed_view::<J, 3>(0, J).into_owned(),
            g_ua: g.fixed_view::<3, J>(J, 0).into_owned(),
            g_uu: g.fixed_view::<3, 3>(J, J).into_owned(),
        }
    }

    /// `β = −G_{θN,a} / G_{θN,θN}` (the non-zero row of `g`, eq. (27)), length `N − 1`, in `O(N)`
    /// (in a fluid, the `θ_N` row of `g = −G_uu⁻¹ G_ua` with the added mass).
    /// The paper assumes `β_i < 0` everywhere (A.II); see the crate docs for where that holds.
    pub fn beta(&self, q: &SVector<T, D>) -> SVector<T, J> {
        if self.params().fluid.is_some() {
            return self.partial_linearization(q, &SVector::zeros()).beta;
        }
        let links = self.link_state(q, &SVector::zeros());
        beta_from(&self.rotation_inertia(&links))
    }

    /// The partial feedback linearisation at `(q, q̇)` with this model's friction (eq. (26)–(31)),
    /// `O(N)`.
    pub fn partial_linearization(
        &self,
        q: &SVector<T, D>,
        qd: &SVector<T, D>,
    ) -> PartialLinearization<'_, N, J, D, T> {
        self.partial_linearization_with(&self.link_motion(q, qd), q)
    }

    /// [`Snake::partial_linearization`] from the state's [`LinkMotion`] (computed by this model
    /// or one of the same body).
    fn partial_linearization_with(
        &self,
        motion: &LinkMotion<Const<N>, T>,
        q: &SVector<T, D>,
    ) -> PartialLinearization<'_, N, J, D, T> {
        let (medium, f, beta) = match &self.params().fluid {
            None => {
                let ground = self.linearization_on_ground(motion);
                (Medium::Ground(ground), ground.f, ground.beta)
            }
            Some(fluid) => {
                let water = self.linearization_in_fluid(fluid, motion);
                (Medium::Fluid(water), water.f, water.beta)
            }
        };
        PartialLinearization {
            q: *q,
            medium,
            f,
            beta,
        }
    }

    /// The linearisation on the model's ground (of a model that does not swim), from the
    /// state's [`LinkMotion`].
    #[inline(always)]
    pub(crate) fn linearization_on_ground(
        &self,
        motion: &LinkMotion<Const<N>, T>,
    ) -> OnGround<'_, N, J, D, T> {
        let rotation_inertia = self.rotation_inertia(&motion.links);
        let (dissipation, planar) = self.link_dissipation(motion);
        let link_bias = motion.coriolis + dissipation;
        OnGround {
            model: self,
            links: motion.links,
            rotation_inertia,
            link_bias,
            f: Vector3::new(
                -link_bias.sum() / rotation_inertia.sum(),
                -planar[0] / self.total_mass(),
                -planar[1] / self.total_mass(),
            ),
            beta: beta_from(&rotation_inertia),
        }
    }

    /// The linearisation in the model's fluid `fluid` (module documentation), from the state's
    /// [`LinkMotion`].
    pub(crate) fn linearization_in_fluid(
        &self,
        fluid: &Fluid,
        motion: &LinkMotion<Const<N>, T>,
    ) -> InFluid<'_, N, J, D, T> {
        let links = &motion.links;
        let kinematics = LinkKinematics::new(motion, self.half_length());
        let (mass, inertia) = (self.link_mass(), self.link_inertia());
        let added = LinkForceModel::<Const<N>, T>::added_inertia(fluid, &kinematics);
        let inertia: [(Matrix2<T>, T); N] = core::array::from_fn(|i| match &added {
            None => (Matrix2::identity() * mass, inertia),
            Some(added) => {
                let (s, c) = (links.sin[i], links.cos[i]);
                let rotation = Matrix2::new(c, -s, s, c);
                (
                    Matrix2::identity() * mass
                        + rotation * added[i].translational * rotation.transpose(),
                    inertia + added[i].rotational,
                )
            }
        });
        // The bias: M's centripetal part minus the fluid's (and the ground's) wrenches.
        let mut wrenches = LinkWrenches::from_forces(self.ground_forces(motion));
        fluid.add_wrenches(&kinematics, &mut wrenches);
        let squares = links.theta_dot.component_mul(&links.theta_dot);
        let centripetal = self.link_accelerations(links, &SVector::zeros(), &squares);
        let bias_forces =
            core::array::from_fn(|i| inertia[i].0 * centripetal[i] - wrenches.force[i]);
        let (bias_torques, bias_force) = self.link_space(
            links,
            &-SVector::<T, N>::from(wrenches.torque),
            &bias_forces,
        );
        // M applied to the unit accelerations of θ_N (every link turning), p_x and p_y.
        let ones = SVector::<T, N>::repeat(T::one());
        let turning = self.link_accelerations(links, &ones, &SVector::zeros());
        let (turn, turn_force) = self.link_space_inertial(links, &inertia, &ones, &turning);
        let along = |axis: Vector2<T>| {
            let forces: LinkPairs<Const<N>, T> = core::array::from_fn(|i| inertia[i].0 * axis);
            self.link_space(links, &SVector::zeros(), &forces)
        };
        let (along_x, force_x) = along(Vector2::x());
        let (along_y, force_y) = along(Vector2::y());
        let g_uu = Matrix3::new(
            turn.sum(),
            along_x.sum(),
            along_y.sum(),
            turn_force.x,
            force_x.x,
            force_y.x,
            turn_force.y,
            force_x.y,
            force_y.y,
        );
        // Singular only for non-finite input: NaN then reaches the torques, whose check names it.
        let inverse = g_uu
            .try_inverse()
            .unwrap_or_else(|| Matrix3::repeat(T::of(f64::NAN)));
        let f = -(inverse * Vector3::new(bias_torques.sum(), bias_force.x, bias_force.y));
        // β_k = −(G_uu⁻¹ G_ua)_{0k}, G_ua's column k the sum over links i <= k of the columns'
        // r_θ (M is symmetric).
        let head_row = inverse.row(0);
        let mut beta = SVector::<T, J>::zeros();
        let mut running = Vector3::zeros();
        for k in 0..J {
            running += Vector3::new(turn[k], along_x[k], along_y[k]);
            beta[k] = -head_row.dot(&running.transpose());
        }
        InFluid {
            model: self,
            links: *links,
            inertia,
            columns: [turn, along_x, along_y],
            inverse,
            link_bias: bias_torques,
            f,
            beta,
        }
    }

    /// The links' centre-of-mass accelerations relative to `p̈` for the link angular
    /// accelerations `theta_ddot` and the squared rates `squares`:
    /// `l Kᵀ (sin ∘ θ̈ + cos ∘ θ̇², −cos ∘ θ̈ + sin ∘ θ̇²)` (the time derivative of the link
    /// velocities' closed form).
    fn link_accelerations(
        &self,
        links: &LinkState<Const<N>, T>,
        theta_ddot: &SVector<T, N>,
        squares: &SVector<T, N>,
    ) -> LinkPairs<Const<N>, T> {
        let (sin, cos) = (&links.sin, &links.cos);
        let l = self.half_length();
        apply_kt(
            Const::<N>,
            Const::<J>,
            &core::array::from_fn(|i| {
                Vector2::new(
                    sin[i] * theta_ddot[i] + cos[i] * squares[i],
                    sin[i] * squares[i] - cos[i] * theta_ddot[i],
                )
            }),
        )
        .map(|a| a * l)
    }

    /// The link-space generalised force `[r_θ; r_p]` of the forces `force` (global frame, at the
    /// centres of mass) and torques `torque` that the links exert: `r_θ = τ + l (sin ∘ K F_x −
    /// cos ∘ K F_y)`, `r_p = Σ F`.
    fn link_space(
        &self,
        links: &LinkState<Const<N>, T>,
        torque: &SVector<T, N>,
        force: &LinkPairs<Const<N>, T>,
    ) -> (SVector<T, N>, Vector2<T>) {
        let total = force.iter().fold(Vector2::zeros(), |sum, f| sum + f);
        (torque - self.force_dissipation(links, force), total)
    }

    /// [`Snake::link_space`] of the inertial forces `M_i a_i` and torques `(J + λ) θ̈_i` of the
    /// links with inertia `inertia` at the accelerations `accelerations`, `theta_ddot`.
    fn link_space_inertial(
        &self,
        links: &LinkState<Const<N>, T>,
        inertia: &[(Matrix2<T>, T); N],
        theta_ddot: &SVector<T, N>,
        accelerations: &LinkPairs<Const<N>, T>,
    ) -> (SVector<T, N>, Vector2<T>) {
        let forces = core::array::from_fn(|i| inertia[i].0 * accelerations[i]);
        let torques = SVector::<T, N>::from_fn(|i, _| inertia[i].1 * theta_ddot[i]);
        self.link_space(links, &torques, &forces)
    }

    /// `u = M_θ 1`.
    fn rotation_inertia(&self, links: &LinkState<Const<N>, T>) -> SVector<T, N> {
        apply_link_inertia(
            Const::<J>,
            self.link_inertia(),
            self.ml2(),
            &links.sin,
            &links.cos,
            &SVector::repeat(T::one()),
        )
    }
}

/// `β_k = −Σ_{i<=k} u_i / Σ_i u_i`.
fn beta_from<T: Real, const N: usize, const J: usize>(
    rotation_inertia: &SVector<T, N>,
) -> SVector<T, J> {
    let total = rotation_inertia.sum();
    let mut beta = SVector::<T, J>::zeros();
    let mut running = T::zero();
    for k in 0..J {
        running += rotation_inertia[k];
        beta[k] = -running / total;
    }
    beta
}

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
use crate::links::{Links, PerLink, sum};
use crate::loads::{LinkForceModel, LinkKinematics, LinkWrenches};
use crate::model::{LinkMotion, LinkState, Model, ModelStorage, Snake};
use crate::real::Real;
use nalgebra::{
    Const, DefaultAllocator, Dim, Matrix2, Matrix3, OMatrix, OVector, SMatrix, SVector, U1,
    Vector2, Vector3,
};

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
#[derive(Debug, Clone)]
pub struct PartialLinearization<'a, N: Links, J: Links, D: Dim, T: Real = f64>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    q: OVector<T, D>,
    medium: Medium<'a, N, J, D, T>,
    /// The drift `f = −G_uu⁻¹ ĥ_u = [f_θN, f_x, f_y]` (eq. (28)), rad/s², m/s², m/s².
    pub f: Vector3<T>,
    /// `β`, the `θ_N` row of `g = −G_uu⁻¹ G_ua` (eq. (28); on a ground the other rows are zero),
    /// length `N − 1`: the head's angular acceleration per unit joint acceleration.
    pub beta: OVector<T, J>,
}

// A fixed-size linearisation is `Copy`, as its numbers are (a run-time-sized one holds heap
// vectors, and clones them).
impl<T: Real, const N: usize, const J: usize, const D: usize> Copy
    for PartialLinearization<'_, Const<N>, Const<J>, Const<D>, T>
{
}
impl<T: Real, const N: usize, const J: usize, const D: usize> Copy
    for Medium<'_, Const<N>, Const<J>, Const<D>, T>
{
}
impl<T: Real, const N: usize, const J: usize, const D: usize> Copy
    for OnGround<'_, Const<N>, Const<J>, Const<D>, T>
{
}
impl<T: Real, const N: usize, const J: usize, const D: usize> Copy
    for InFluid<'_, Const<N>, Const<J>, Const<D>, T>
{
}

/// The link state a linearisation reads: borrowed from the control loop, which computed it for
/// the plant and the controller of one stage, or owned by a [`PartialLinearization`] given to
/// its caller (which outlives the state it was computed from). Borrowing saves the run-time
/// control step three of its heap vectors (`tests/allocations.rs`); the fixed one counted the
/// same either way (`benches/callgrind.sh`).
#[derive(Debug, Clone)]
enum Held<'a, X> {
    Borrowed(&'a X),
    Owned(X),
}

impl<X: Copy> Copy for Held<'_, X> {}

impl<X> core::ops::Deref for Held<'_, X> {
    type Target = X;

    #[inline(always)]
    fn deref(&self) -> &X {
        match self {
            Self::Borrowed(x) => x,
            Self::Owned(x) => x,
        }
    }
}

/// The linearisation of a model on its ground or in its fluid.
#[derive(Debug, Clone)]
enum Medium<'a, N: Links, J: Links, D: Dim, T: Real>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    Ground(OnGround<'a, N, J, D, T>),
    Fluid(InFluid<'a, N, J, D, T>),
}

/// What the control law needs of a linearisation: the drift, `β` and the torques of eq. (26).
/// The controller is written once over it, for the ground's and the fluid's.
pub(crate) trait Linearized<J: Dim, T: Real>
where
    DefaultAllocator: nalgebra::allocator::Allocator<J>,
{
    /// `f = [f_θN, f_x, f_y]`.
    fn drift(&self) -> &Vector3<T>;
    /// `β`.
    fn head_response(&self) -> &OVector<T, J>;
    /// `ψ` of the commanded joint accelerations.
    fn joint_torques(&self, joint_acceleration_command: &OVector<T, J>) -> OVector<T, J>;
}

/// The linearisation on a ground: `p` decouples, and the solve needs `u = M_θ 1` only.
#[derive(Debug, Clone)]
pub(crate) struct OnGround<'a, N: Links, J: Links, D: Dim, T: Real>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    model: &'a Model<N, J, D, T>,
    links: Held<'a, LinkState<N, T>>,
    /// `u = M_θ 1`.
    rotation_inertia: OVector<T, N>,
    /// `c_θ + F_θ`: the link-space bias force.
    link_bias: OVector<T, N>,
    f: Vector3<T>,
    beta: OVector<T, J>,
}

/// The linearisation in a fluid with added mass, where `p̈` and `θ̈` couple (module
/// documentation).
#[derive(Debug, Clone)]
pub(crate) struct InFluid<'a, N: Links, J: Links, D: Dim, T: Real>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    model: &'a Model<N, J, D, T>,
    links: Held<'a, LinkState<N, T>>,
    /// Each link's mass matrix `m I + R A Rᵀ` (global frame, `A = diag(0, μ_n)` in the link
    /// frame) and rotational inertia `J + λ1`.
    inertia: LinkInertia<N, T>,
    /// `r_θ` of every link turning at 1 rad/s², of `p̈ = e_x` and of `p̈ = e_y`.
    columns: [OVector<T, N>; 3],
    /// `G_uu⁻¹`, `G_uu` the unactuated projection `U` of the three unit accelerations.
    inverse: Matrix3<T>,
    /// `r_θ` at `θ̈ = 0`, `p̈ = 0`: the link-space bias force.
    link_bias: OVector<T, N>,
    f: Vector3<T>,
    beta: OVector<T, J>,
}

/// Each link's translational mass matrix (global frame) and rotational inertia.
type LinkInertia<N, T> = PerLink<N, (Matrix2<T>, T)>;

/// `ψ`: the prefix sums of the link-space torques `r_θ` (the joints' torques carry the links').
#[inline(always)]
fn prefix_torques<T: Real, N: Dim, J: Dim>(joints: J, link_torques: &OVector<T, N>) -> OVector<T, J>
where
    DefaultAllocator: nalgebra::allocator::Allocator<N> + nalgebra::allocator::Allocator<J>,
{
    let mut torques = OVector::<T, J>::zeros_generic(joints, U1);
    let mut running = T::zero();
    for i in 0..joints.value() {
        running += link_torques[i];
        torques[i] = running;
    }
    torques
}

/// `σ_i = Σ_{k>=i} ϑ_k`: the joints' part of the link accelerations, `θ̈ = θ̈_N 1 + σ`.
#[inline(always)]
fn joint_part<T: Real, N: Dim, J: Dim>(
    links: N,
    joint_acceleration_command: &OVector<T, J>,
) -> OVector<T, N>
where
    DefaultAllocator: nalgebra::allocator::Allocator<N> + nalgebra::allocator::Allocator<J>,
{
    let mut sigma = OVector::<T, N>::zeros_generic(links, U1);
    for i in (0..joint_acceleration_command.len()).rev() {
        sigma[i] = sigma[i + 1] + joint_acceleration_command[i];
    }
    sigma
}

impl<T: Real, N: Links, J: Links, D: Dim> Linearized<J, T> for OnGround<'_, N, J, D, T>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    #[inline(always)]
    fn drift(&self) -> &Vector3<T> {
        &self.f
    }

    #[inline(always)]
    fn head_response(&self) -> &OVector<T, J> {
        &self.beta
    }

    #[inline(always)]
    fn joint_torques(&self, joint_acceleration_command: &OVector<T, J>) -> OVector<T, J> {
        let model = self.model;
        let theta_ddot_head = self.f[0] + self.beta.dot(joint_acceleration_command);
        let sigma = joint_part(model.links(), joint_acceleration_command);
        let mut link_torques = apply_link_inertia(
            model.joints(),
            model.link_inertia(),
            model.ml2(),
            &self.links.sin,
            &self.links.cos,
            sigma,
        );
        // u θ̈_N + M_θ σ + c_θ + F_θ, added in that order, in place.
        let (u, bias) = (
            N::entries(&self.rotation_inertia),
            N::entries(&self.link_bias),
        );
        for (i, torque) in link_torques.as_mut_slice().iter_mut().enumerate() {
            *torque = (u[i] * theta_ddot_head + *torque) + bias[i];
        }
        prefix_torques(model.joints(), &link_torques)
    }
}

impl<T: Real, N: Links, J: Links, D: Dim> InFluid<'_, N, J, D, T>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    /// For the joints' part `σ` of the link accelerations: `r_θ` of `M [σ; 0]`, and the
    /// unactuated accelerations `f − G_uu⁻¹ U M [σ; 0]` it leads to.
    fn response(&self, sigma: &OVector<T, N>) -> (OVector<T, N>, Vector3<T>) {
        let model = self.model;
        let accelerations = model.link_accelerations(&self.links, sigma, &model.link_zeros());
        let (torque, force) =
            model.link_space_inertial(&self.links, &self.inertia, sigma, &accelerations);
        let projected = Vector3::new(sum(&torque), force.x, force.y);
        (torque, self.f - self.inverse * projected)
    }
}

impl<T: Real, N: Links, J: Links, D: Dim> Linearized<J, T> for InFluid<'_, N, J, D, T>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    fn drift(&self) -> &Vector3<T> {
        &self.f
    }

    fn head_response(&self) -> &OVector<T, J> {
        &self.beta
    }

    fn joint_torques(&self, joint_acceleration_command: &OVector<T, J>) -> OVector<T, J> {
        let model = self.model;
        let (relative, unactuated) =
            self.response(&joint_part(model.links(), joint_acceleration_command));
        let [turn, along_x, along_y] = &self.columns;
        let link_torques = turn * unactuated[0]
            + along_x * unactuated[1]
            + along_y * unactuated[2]
            + relative
            + &self.link_bias;
        prefix_torques(model.joints(), &link_torques)
    }
}

impl<T: Real, N: Links, J: Links, D: Dim> PartialLinearization<'_, N, J, D, T>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    /// Joint torques `ψ = M̄ ϑ + ĥ_a − G_au G_uu⁻¹ ĥ_u` (eq. (26)), N m, for the commanded joint
    /// accelerations `ϑ` (rad/s², length `N − 1`); `O(N)`.
    pub fn joint_torques(&self, joint_acceleration_command: &OVector<T, J>) -> OVector<T, J> {
        match &self.medium {
            Medium::Ground(ground) => ground.joint_torques(joint_acceleration_command),
            Medium::Fluid(fluid) => fluid.joint_torques(joint_acceleration_command),
        }
    }

    /// The unactuated accelerations `q̈_u = f + g ϑ` (eq. (27)) that these torques produce on the
    /// model, `[θ̈_N, p̈_x, p̈_y]`.
    pub fn unactuated_acceleration(
        &self,
        joint_acceleration_command: &OVector<T, J>,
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
            Medium::Fluid(fluid) => {
                let links = fluid.model.links();
                fluid
                    .response(&joint_part(links, joint_acceleration_command))
                    .1
            }
        }
    }

    /// `ĥ_a − G_au G_uu⁻¹ ĥ_u`, N m: the torques at `ϑ = 0`.
    pub fn torque_offset(&self) -> OVector<T, J> {
        self.joint_torques(&self.model().joint_zeros())
    }

    /// `M̄ = G_aa − G_au G_uu⁻¹ G_ua` (Schur complement, positive definite), `(N − 1) × (N − 1)`.
    /// Built from the mass matrix, `O(N²)` (in a fluid, column by column from the torques of
    /// unit joint accelerations, which include the added mass): for analysis; the torque law
    /// does not need it.
    pub fn m_bar(&self) -> OMatrix<T, J, J> {
        let model = self.model();
        let joints = model.joints();
        let j = joints.value();
        match &self.medium {
            Medium::Ground(_) => {
                let g = model.mass_matrix(&self.q);
                let coupling = g.generic_view((0, j), (joints, U1)).into_owned();
                g.generic_view((0, 0), (joints, joints)).into_owned()
                    - &coupling * coupling.transpose() / g[(j, j)]
            }
            Medium::Fluid(_) => {
                let offset = self.torque_offset();
                let mut out = OMatrix::<T, J, J>::zeros_generic(joints, joints);
                for k in 0..j {
                    let mut unit = model.joint_zeros();
                    unit[k] = T::one();
                    out.set_column(k, &(self.joint_torques(&unit) - &offset));
                }
                out
            }
        }
    }

    /// The model the linearisation was computed from.
    fn model(&self) -> &Model<N, J, D, T> {
        match &self.medium {
            Medium::Ground(ground) => ground.model,
            Medium::Fluid(fluid) => fluid.model,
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
}

impl<T: Real, N: Links, J: Links, D: Dim> Model<N, J, D, T>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    /// `β = −G_{θN,a} / G_{θN,θN}` (the non-zero row of `g`, eq. (27)), length `N − 1`, in `O(N)`
    /// (in a fluid, the `θ_N` row of `g = −G_uu⁻¹ G_ua` with the added mass).
    /// The paper assumes `β_i < 0` everywhere (A.II); see the crate docs for where that holds.
    pub fn beta(&self, q: &OVector<T, D>) -> OVector<T, J> {
        let zeros = self.coordinate_zeros();
        if self.params().fluid.is_some() {
            return self.partial_linearization(q, &zeros).beta;
        }
        let links = self.link_state(q, &zeros);
        beta_from(self.joints(), &self.rotation_inertia(&links))
    }

    /// The partial feedback linearisation at `(q, q̇)` with this model's friction (eq. (26)–(31)),
    /// `O(N)`.
    pub fn partial_linearization(
        &self,
        q: &OVector<T, D>,
        qd: &OVector<T, D>,
    ) -> PartialLinearization<'_, N, J, D, T> {
        self.partial_linearization_with(&self.link_motion(q, qd), q)
    }

    /// [`Model::partial_linearization`] from the state's [`LinkMotion`] (computed by this model
    /// or one of the same body).
    fn partial_linearization_with(
        &self,
        motion: &LinkMotion<N, T>,
        q: &OVector<T, D>,
    ) -> PartialLinearization<'_, N, J, D, T> {
        let (medium, f, beta) = match &self.params().fluid {
            None => {
                let ground =
                    self.linearization_on_ground_holding(motion, Held::Owned(motion.links.clone()));
                let (f, beta) = (ground.f, ground.beta.clone());
                (Medium::Ground(ground), f, beta)
            }
            Some(fluid) => {
                let water = self.linearization_in_fluid_holding(
                    fluid,
                    motion,
                    Held::Owned(motion.links.clone()),
                );
                let (f, beta) = (water.f, water.beta.clone());
                (Medium::Fluid(water), f, beta)
            }
        };
        PartialLinearization {
            q: q.clone(),
            medium,
            f,
            beta,
        }
    }

    /// The linearisation on the model's ground (of a model that does not swim), from the
    /// state's [`LinkMotion`], which it borrows.
    #[inline(always)]
    pub(crate) fn linearization_on_ground<'a>(
        &'a self,
        motion: &'a LinkMotion<N, T>,
    ) -> OnGround<'a, N, J, D, T> {
        self.linearization_on_ground_holding(motion, Held::Borrowed(&motion.links))
    }

    /// [`Model::linearization_on_ground`], holding `held` (the link state of `motion`, borrowed
    /// or owned).
    #[inline(always)]
    fn linearization_on_ground_holding<'a>(
        &'a self,
        motion: &LinkMotion<N, T>,
        held: Held<'a, LinkState<N, T>>,
    ) -> OnGround<'a, N, J, D, T> {
        let rotation_inertia = self.rotation_inertia(&motion.links);
        let (dissipation, planar) = self.link_dissipation(motion);
        // (The sum in this order reuses the dissipation's vector; addition commutes exactly.)
        let link_bias = dissipation + &motion.coriolis;
        OnGround {
            model: self,
            links: held,
            f: Vector3::new(
                -sum(&link_bias) / sum(&rotation_inertia),
                -planar[0] / self.total_mass(),
                -planar[1] / self.total_mass(),
            ),
            beta: beta_from(self.joints(), &rotation_inertia),
            rotation_inertia,
            link_bias,
        }
    }

    /// The linearisation in the model's fluid `fluid` (module documentation), from the state's
    /// [`LinkMotion`], which it borrows.
    pub(crate) fn linearization_in_fluid<'a>(
        &'a self,
        fluid: &Fluid,
        motion: &'a LinkMotion<N, T>,
    ) -> InFluid<'a, N, J, D, T> {
        self.linearization_in_fluid_holding(fluid, motion, Held::Borrowed(&motion.links))
    }

    /// [`Model::linearization_in_fluid`], holding `held` (the link state of `motion`, borrowed
    /// or owned).
    fn linearization_in_fluid_holding<'a>(
        &'a self,
        fluid: &Fluid,
        motion: &LinkMotion<N, T>,
        held: Held<'a, LinkState<N, T>>,
    ) -> InFluid<'a, N, J, D, T> {
        let links = &motion.links;
        let kinematics = LinkKinematics::new(motion, self.half_length());
        let (mass, inertia) = (self.link_mass(), self.link_inertia());
        let added = LinkForceModel::<N, T>::added_inertia(fluid, &kinematics);
        let inertia: LinkInertia<N, T> = self.links().array(|i| match &added {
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
        let centripetal = self.link_accelerations(links, &self.link_zeros(), &squares);
        let bias_forces = self
            .links()
            .array(|i| inertia[i].0 * centripetal[i] - wrenches.force[i]);
        let (bias_torques, bias_force) = self.link_space(
            links,
            &-self.links().vector(|i| wrenches.torque[i]),
            &bias_forces,
        );
        // M applied to the unit accelerations of θ_N (every link turning), p_x and p_y.
        let ones = self.links().vector(|_| T::one());
        let turning = self.link_accelerations(links, &ones, &self.link_zeros());
        let (turn, turn_force) = self.link_space_inertial(links, &inertia, &ones, &turning);
        let along = |axis: Vector2<T>| {
            let forces: LinkPairs<N, T> = self.links().array(|i| inertia[i].0 * axis);
            self.link_space(links, &self.link_zeros(), &forces)
        };
        let (along_x, force_x) = along(Vector2::x());
        let (along_y, force_y) = along(Vector2::y());
        let g_uu = Matrix3::new(
            sum(&turn),
            sum(&along_x),
            sum(&along_y),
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
        let f = -(inverse * Vector3::new(sum(&bias_torques), bias_force.x, bias_force.y));
        // β_k = −(G_uu⁻¹ G_ua)_{0k}, G_ua's column k the sum over links i <= k of the columns'
        // r_θ (M is symmetric).
        let head_row = inverse.row(0);
        let mut beta = self.joint_zeros();
        let mut running = Vector3::zeros();
        for k in 0..self.joints().value() {
            running += Vector3::new(turn[k], along_x[k], along_y[k]);
            beta[k] = -head_row.dot(&running.transpose());
        }
        InFluid {
            model: self,
            links: held,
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
        links: &LinkState<N, T>,
        theta_ddot: &OVector<T, N>,
        squares: &OVector<T, N>,
    ) -> LinkPairs<N, T> {
        let (sin, cos) = (&links.sin, &links.cos);
        let l = self.half_length();
        let mut accelerations = apply_kt(
            self.links(),
            self.joints(),
            &self.links().array(|i| {
                Vector2::new(
                    sin[i] * theta_ddot[i] + cos[i] * squares[i],
                    sin[i] * squares[i] - cos[i] * theta_ddot[i],
                )
            }),
        );
        for i in 0..self.n_links() {
            accelerations[i] *= l;
        }
        accelerations
    }

    /// The link-space generalised force `[r_θ; r_p]` of the forces `force` (global frame, at the
    /// centres of mass) and torques `torque` that the links exert: `r_θ = τ + l (sin ∘ K F_x −
    /// cos ∘ K F_y)`, `r_p = Σ F`.
    fn link_space(
        &self,
        links: &LinkState<N, T>,
        torque: &OVector<T, N>,
        force: &LinkPairs<N, T>,
    ) -> (OVector<T, N>, Vector2<T>) {
        let total = force
            .as_ref()
            .iter()
            .fold(Vector2::zeros(), |sum, f| sum + f);
        (torque - self.force_dissipation(links, force), total)
    }

    /// [`Model::link_space`] of the inertial forces `M_i a_i` and torques `(J + λ) θ̈_i` of the
    /// links with inertia `inertia` at the accelerations `accelerations`, `theta_ddot`.
    fn link_space_inertial(
        &self,
        links: &LinkState<N, T>,
        inertia: &LinkInertia<N, T>,
        theta_ddot: &OVector<T, N>,
        accelerations: &LinkPairs<N, T>,
    ) -> (OVector<T, N>, Vector2<T>) {
        let forces = self.links().array(|i| inertia[i].0 * accelerations[i]);
        let torques = self.links().vector(|i| inertia[i].1 * theta_ddot[i]);
        self.link_space(links, &torques, &forces)
    }

    /// `u = M_θ 1`.
    fn rotation_inertia(&self, links: &LinkState<N, T>) -> OVector<T, N> {
        apply_link_inertia(
            self.joints(),
            self.link_inertia(),
            self.ml2(),
            &links.sin,
            &links.cos,
            self.links().vector(|_| T::one()),
        )
    }
}

/// `β_k = −Σ_{i<=k} u_i / Σ_i u_i`.
fn beta_from<T: Real, N: Dim, J: Dim>(joints: J, rotation_inertia: &OVector<T, N>) -> OVector<T, J>
where
    DefaultAllocator: nalgebra::allocator::Allocator<N> + nalgebra::allocator::Allocator<J>,
{
    let total = sum(rotation_inertia);
    let mut beta = OVector::<T, J>::zeros_generic(joints, U1);
    let mut running = T::zero();
    for k in 0..joints.value() {
        running += rotation_inertia[k];
        beta[k] = -running / total;
    }
    beta
}

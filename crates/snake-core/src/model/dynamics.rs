//! Dynamics (paper §II.B–C, eq. (10)–(18)): the `O(N)` hot path. Bias forces, ground friction,
//! forward and inverse dynamics, and the invariants (energy, momenta).

use super::{LinkMotion, LinkState, Model, ModelStorage, cumsum};
use crate::chain::{
    LinkPairs, apply_k, apply_link_inertia, apply_v, solve_chain, solve_link_inertia,
};
use crate::error::SnakeError;
use crate::fluid::Fluid;
use crate::integrate::MechanicalState;
use crate::links::{Links, PerLink, sum};
use crate::loads::{AddedInertia, LinkForceModel, LinkKinematics, LinkWrenches, NoLoads};
use crate::real::Real;
use crate::validate::ensure_finite;
use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, Matrix2, OMatrix, OVector, U2, Vector2};

impl<T: Real, N: Links, J: Links, D: Dim> Model<N, J, D, T>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    /// Coriolis and centrifugal generalised force `c_k = Σ_ij Γ_{ij,k} q̇^i q̇^j` (paper eq. (18)),
    /// length `N + 2`, computed in `O(N)` without the tensor or any `N × N` matrix:
    /// `[Tᵀ m l² (V ∘ sin(θ_i − θ_j)) θ̇²; 0, 0]` with `V` applied by the chain sweeps.
    pub fn coriolis(&self, q: &OVector<T, D>, qd: &OVector<T, D>) -> OVector<T, D> {
        let ls = self.link_state(q, qd);
        self.generalized(&cumsum(&self.link_coriolis(&ls)), &Vector2::zeros())
    }

    /// Ground friction force on every link centre of mass in the global frame, N: row `i` is
    /// `(f_x, f_y)` of link `i + 1`, `f = −R(θ_i) diag(c_t, c_n) R(θ_i)ᵀ (ẋ_i, ẏ_i)` (eq. (13)–(14)).
    pub fn link_friction_forces(&self, q: &OVector<T, D>, qd: &OVector<T, D>) -> OMatrix<T, N, U2> {
        let force = self.ground_forces(&self.link_motion(q, qd));
        self.links().pair(|i, c| force[i][c])
    }

    /// The generalised dissipative force `F_diss = −Σ_i J_iᵀ f_i` (eq. (15)), length `N + 2`.
    /// Linear in `q̇`, with `F_dissᵀ q̇ >= 0`; it enters as `G q̈ + c + F_diss = τ`.
    pub fn dissipative_force(&self, q: &OVector<T, D>, qd: &OVector<T, D>) -> OVector<T, D> {
        let (theta_part, p_part) = self.link_dissipation(&self.link_motion(q, qd));
        self.generalized(&cumsum(&theta_part), &p_part)
    }

    /// The bias force `h = c + F_diss` (length `N + 2`): everything in the equations of motion
    /// besides the inertia and the input, `G q̈ + h = τ`.
    pub fn bias_force(&self, q: &OVector<T, D>, qd: &OVector<T, D>) -> OVector<T, D> {
        let motion = self.link_motion(q, qd);
        let (diss_theta, diss_p) = self.link_dissipation(&motion);
        self.generalized(&cumsum(&(&motion.coriolis + diss_theta)), &diss_p)
    }

    /// Forward dynamics: `q̈ = G⁻¹(τ − c − F_diss)` with `τ = [ψ; 0, 0, 0]` (length `N + 2`) for
    /// joint torques `ψ` (N m, length `N − 1`), on the model's ground and nothing else
    /// ([`Model::forward_dynamics_in`] with [`NoLoads`]).
    ///
    /// Solved in link space in `O(N)`: the joint torques act on the links as `τ_θ = T⁻ᵀτ` (joint
    /// `i` pushes `+ψ_i` on link `i` and `−ψ_i` on link `i + 1`), `M_θ θ̈ = τ_θ − c_θ − F_θ` by the
    /// Woodbury/block-tridiagonal solve of the `chain` module, then `q̈ = T⁻¹θ̈` (differences).
    /// Fails with [`SnakeError::NonFiniteInput`] naming the argument for non-finite input, and
    /// with [`SnakeError::Overflow`] when finite but extreme input overflows (velocities near
    /// `1e150` and beyond square to infinity in the Coriolis terms).
    pub fn forward_dynamics(
        &self,
        q: &OVector<T, D>,
        qd: &OVector<T, D>,
        torques: &OVector<T, J>,
    ) -> Result<OVector<T, D>, SnakeError> {
        self.forward_dynamics_in(&NoLoads, q, qd, torques)
    }

    /// The plant's right-hand side `(q̇, q̈)` at state `x` under joint torques `ψ` (length
    /// `N − 1`), for the integrators.
    pub fn plant_rate(
        &self,
        x: &MechanicalState<D, T>,
        torques: &OVector<T, J>,
    ) -> Result<MechanicalState<D, T>, SnakeError> {
        Ok(MechanicalState {
            q: x.qd.clone(),
            qd: self.forward_dynamics(&x.q, &x.qd, torques)?,
        })
    }

    /// Forward dynamics with the wrenches and the added inertia of `world` (a fluid, contacts,
    /// a disturbance: any [`LinkForceModel`]) besides the model's ground: the generalised
    /// equations `(G + G_a) q̈ = τ − c − F_diss + Σ_i J_iᵀ f_i + J_θᵀ τ_e − Σ_i J_iᵀ M_{a,i} J̇_i q̇`
    /// (docs/model.md §10), `O(N)`. Without added inertia the isotropic solve of
    /// [`Model::forward_dynamics`] runs (the same arithmetic, to the bit, when `world` adds
    /// nothing); with it, the general chain solve. Fails as [`Model::forward_dynamics`] does,
    /// and with [`SnakeError::InvalidParameter`] naming `added_inertia` for an added inertia that
    /// is not symmetric positive semi-definite, or [`SnakeError::NonFiniteInput`] naming
    /// `link wrenches` for non-finite wrenches.
    pub fn forward_dynamics_in(
        &self,
        world: &impl LinkForceModel<N, T>,
        q: &OVector<T, D>,
        qd: &OVector<T, D>,
        torques: &OVector<T, J>,
    ) -> Result<OVector<T, D>, SnakeError> {
        self.check_lengths(q, qd, torques)?;
        self.forward_dynamics_with(world, &self.link_motion(q, qd), q, qd, torques)
    }

    /// Fails with [`SnakeError::LengthMismatch`] unless `q` and `q̇` have `N + 2` entries and
    /// the torques `N − 1` (always true, and free, for lengths fixed at compile time).
    #[inline(always)]
    pub(crate) fn check_lengths(
        &self,
        q: &OVector<T, D>,
        qd: &OVector<T, D>,
        torques: &OVector<T, J>,
    ) -> Result<(), SnakeError> {
        let (d, j) = (self.coordinates().value(), self.joints().value());
        for (argument, found, expected) in [
            ("q", q.nrows(), d),
            ("qd", qd.nrows(), d),
            ("torques", torques.nrows(), j),
        ] {
            if found != expected {
                return Err(SnakeError::LengthMismatch {
                    argument,
                    found,
                    expected,
                });
            }
        }
        Ok(())
    }

    /// The wrench `world` alone puts on each link at the state `(q, q̇)` (the model's ground and
    /// fluid excluded): what forward dynamics would add for it. Its added inertia, if any, is
    /// not a wrench and is left out.
    ///
    /// # Example
    /// ```
    /// use nalgebra::{SVector, Vector2};
    /// use snake_core::{GivenLoads, LinkWrenches, RobotParams, snake};
    ///
    /// let robot = <snake!(4)>::new(RobotParams::paper())?;
    /// let push = GivenLoads {
    ///     wrenches: LinkWrenches::from_forces([Vector2::new(1.0, 0.0); 4]),
    ///     added_inertia: None,
    /// };
    /// let (q, qd) = (SVector::<f64, 6>::zeros(), SVector::<f64, 6>::zeros());
    /// assert_eq!(robot.link_wrenches(&push, &q, &qd).total_force(), Vector2::new(4.0, 0.0));
    /// # Ok::<(), snake_core::SnakeError>(())
    /// ```
    pub fn link_wrenches(
        &self,
        world: &impl LinkForceModel<N, T>,
        q: &OVector<T, D>,
        qd: &OVector<T, D>,
    ) -> LinkWrenches<N, T> {
        self.with_link_kinematics(q, qd, |links| {
            let mut wrenches = LinkWrenches::zeros_of(self.links());
            world.add_wrenches(links, &mut wrenches);
            wrenches
        })
    }

    /// `look(links)` with the [`LinkKinematics`] of the state `(q, q̇)`, as a
    /// [`LinkForceModel`] sees it: for reports on a model's forces outside forward dynamics.
    pub fn with_link_kinematics<R>(
        &self,
        q: &OVector<T, D>,
        qd: &OVector<T, D>,
        look: impl FnOnce(&LinkKinematics<'_, N, T>) -> R,
    ) -> R {
        let motion = self.link_motion(q, qd);
        look(&LinkKinematics::new(&motion, self.half_length))
    }

    /// [`Model::forward_dynamics_in`] given the state's [`LinkMotion`] as `source` computed it
    /// (a closed loop's controller model): used as it is when `source` is the same body (the
    /// same link mass and half-length; the ground and the link inertia may differ), computed
    /// afresh otherwise.
    pub(crate) fn forward_dynamics_given(
        &self,
        world: &impl LinkForceModel<N, T>,
        source: &Self,
        motion: &LinkMotion<N, T>,
        q: &OVector<T, D>,
        qd: &OVector<T, D>,
        torques: &OVector<T, J>,
    ) -> Result<OVector<T, D>, SnakeError> {
        if self.shares_link_motion(source) {
            self.forward_dynamics_with(world, motion, q, qd, torques)
        } else {
            self.forward_dynamics_in(world, q, qd, torques)
        }
    }

    /// [`Model::forward_dynamics_in`] from this model's [`LinkMotion`] of the state: in the
    /// robot's fluid (`robot.fluid`, docs/model.md §11) and `world` if it swims, in `world`
    /// alone if it crawls.
    #[inline(always)]
    fn forward_dynamics_with(
        &self,
        world: &impl LinkForceModel<N, T>,
        motion: &LinkMotion<N, T>,
        q: &OVector<T, D>,
        qd: &OVector<T, D>,
        torques: &OVector<T, J>,
    ) -> Result<OVector<T, D>, SnakeError> {
        match &self.params().fluid {
            None => self.dynamics_in_world(world, motion, q, qd, torques),
            Some(fluid) => self.dynamics_in_water(fluid, world, motion, q, qd, torques),
        }
    }

    /// Forward dynamics in the robot's fluid and `world`. Out of line: the crawling robot's
    /// code stays what it was.
    #[inline(never)]
    fn dynamics_in_water(
        &self,
        fluid: &Fluid,
        world: &impl LinkForceModel<N, T>,
        motion: &LinkMotion<N, T>,
        q: &OVector<T, D>,
        qd: &OVector<T, D>,
        torques: &OVector<T, J>,
    ) -> Result<OVector<T, D>, SnakeError> {
        self.dynamics_in_world(&(fluid, world), motion, q, qd, torques)
    }

    /// Forward dynamics on the model's ground with `world`'s loads.
    fn dynamics_in_world(
        &self,
        world: &impl LinkForceModel<N, T>,
        motion: &LinkMotion<N, T>,
        q: &OVector<T, D>,
        qd: &OVector<T, D>,
        torques: &OVector<T, J>,
    ) -> Result<OVector<T, D>, SnakeError> {
        let ls = &motion.links;
        let j = self.joints().value();
        let mut link_torques = {
            let torques = J::entries(torques);
            self.links().vector(|i| {
                let ahead = if i < j { torques[i] } else { T::zero() };
                let behind = if i > 0 { torques[i - 1] } else { T::zero() };
                ahead - behind
            })
        };
        let mut loads_finite = true;
        let (diss_theta, diss_p) = if world.acts() {
            let links = LinkKinematics::new(motion, self.half_length);
            let mut wrenches = LinkWrenches::from_forces(self.ground_forces(motion));
            world.add_wrenches(&links, &mut wrenches);
            for (total, torque) in link_torques.iter_mut().zip(wrenches.torque.as_ref()) {
                *total += *torque;
            }
            loads_finite = wrenches.is_finite();
            if let Some(added) = world.added_inertia(&links) {
                return self.accelerations_with_added_inertia(
                    motion,
                    &added,
                    &wrenches.force,
                    &link_torques,
                    (q, qd, torques, loads_finite),
                );
            }
            (
                self.force_dissipation(ls, &wrenches.force),
                -wrenches.total_force(),
            )
        } else {
            self.link_dissipation(motion)
        };
        let rhs = link_torques - &motion.coriolis - diss_theta;
        let theta_ddot = solve_link_inertia(
            self.joints(),
            self.link_inertia,
            self.ml2(),
            &ls.sin,
            &ls.cos,
            &rhs,
        )
        .ok_or(SnakeError::NotPositiveDefinite)?;
        let planar = Vector2::new(-diss_p[0], -diss_p[1]) / self.total_mass();
        self.checked_accelerations(&theta_ddot, planar, (q, qd, torques, loads_finite))
    }

    /// `q̈` with each link's added inertia, by the general chain solve (`inputs` are the
    /// arguments of forward dynamics and whether the loads are finite, for the error). Out of
    /// line, so that the isotropic path's code stays as small as it was before the hooks.
    #[inline(never)]
    fn accelerations_with_added_inertia(
        &self,
        motion: &LinkMotion<N, T>,
        added: &PerLink<N, AddedInertia<T>>,
        force: &LinkPairs<N, T>,
        torque: &OVector<T, N>,
        inputs: Inputs<'_, T, J, D>,
    ) -> Result<OVector<T, D>, SnakeError> {
        let ls = &motion.links;
        let mut mobility = self.links().array(|_| (Matrix2::<T>::zeros(), T::zero()));
        for (i, link) in added.as_ref().iter().enumerate() {
            if !link.is_valid() {
                return Err(SnakeError::invalid_choice(
                    "added_inertia",
                    "each link's translational block must be symmetric positive semi-definite \
                     and its rotational term >= 0, every entry finite",
                ));
            }
            // (m I + R A Rᵀ)⁻¹ = R (m I + A)⁻¹ Rᵀ, with R the link's rotation.
            let in_link_frame = (Matrix2::identity() * self.link_mass + link.translational)
                .try_inverse()
                .ok_or(SnakeError::NotPositiveDefinite)?;
            let (s, c) = (ls.sin[i], ls.cos[i]);
            let rotation = Matrix2::new(c, -s, s, c);
            mobility[i] = (
                rotation * in_link_frame * rotation.transpose(),
                T::one() / (self.link_inertia + link.rotational),
            );
        }
        let (theta_ddot, accelerations) = solve_chain(
            self.joints(),
            self.half_length,
            ls,
            &mobility,
            force,
            torque,
        )
        .ok_or(SnakeError::NotPositiveDefinite)?;
        // p is the mean of the link centres, so p̈ is the mean of their accelerations.
        let mean = accelerations
            .as_ref()
            .iter()
            .fold(Vector2::zeros(), |sum, a| sum + a)
            / T::of(self.n_links() as f64);
        self.checked_accelerations(&theta_ddot, mean, inputs)
    }

    /// Inverse dynamics: the generalised force `τ = G q̈ + c + F_diss` (length `N + 2`) that
    /// produces acceleration `q̈`. Its last three entries are zero exactly when `q̈` is reachable
    /// with joint torques alone. `O(N)`, in link space as forward dynamics: `G = blockdiag(Tᵀ
    /// M_θ T, N m I)`, so `τ = [Tᵀ(M_θ θ̈ + c_θ + F_θ); N m p̈ + F_p]` with `θ̈ = T q̈` and `M_θ`
    /// applied by the chain sweeps.
    pub fn inverse_dynamics(
        &self,
        q: &OVector<T, D>,
        qd: &OVector<T, D>,
        qdd: &OVector<T, D>,
    ) -> OVector<T, D> {
        let motion = self.link_motion(q, qd);
        let ls = &motion.links;
        let (diss_theta, diss_p) = self.link_dissipation(&motion);
        let inertial = apply_link_inertia(
            self.joints(),
            self.link_inertia,
            self.ml2(),
            &ls.sin,
            &ls.cos,
            self.link_angles(qdd),
        );
        let n = self.n_links();
        let planar = Vector2::new(qdd[n], qdd[n + 1]) * self.total_mass() + diss_p;
        self.generalized(
            &cumsum(&(inertial + &motion.coriolis + diss_theta)),
            &planar,
        )
    }

    /// Kinetic energy `K = Σ_i ½ m (ẋ_i² + ẏ_i²) + ½ J θ̇_i²` (eq. (4)–(5)), J.
    pub fn kinetic_energy(&self, q: &OVector<T, D>, qd: &OVector<T, D>) -> T {
        let ls = self.link_state(q, qd);
        let (vx, vy) = self.link_velocity_components(&ls, qd);
        T::of(0.5) * self.link_mass * (vx.norm_squared() + vy.norm_squared())
            + T::of(0.5) * self.link_inertia * ls.theta_dot.norm_squared()
    }

    /// Linear momentum `Σ_i m (ẋ_i, ẏ_i) = N m ṗ`, kg m/s.
    pub fn linear_momentum(&self, qd: &OVector<T, D>) -> Vector2<T> {
        self.expect_coordinates(qd);
        let n = self.n_links();
        Vector2::new(qd[n], qd[n + 1]) * self.total_mass()
    }

    /// Angular momentum about the robot's centre of mass `p`,
    /// `Σ_i m (r_i − p) × v_i + J θ̇_i`, kg m²/s.
    pub fn angular_momentum(&self, q: &OVector<T, D>, qd: &OVector<T, D>) -> T {
        let positions = self.link_positions(q);
        let velocities = self.link_velocities(q, qd);
        let theta_dot = self.link_angles(qd);
        let n = self.n_links();
        (0..n)
            .map(|i| {
                let (rx, ry) = (positions[(i, 0)] - q[n], positions[(i, 1)] - q[n + 1]);
                self.link_mass * (rx * velocities[(i, 1)] - ry * velocities[(i, 0)])
                    + self.link_inertia * theta_dot[i]
            })
            .sum()
    }

    /// Coriolis force in link space, `W θ̇² = m l² (sin ∘ V(cos ∘ θ̇²) − cos ∘ V(sin ∘ θ̇²))`, `O(N)`.
    pub(crate) fn link_coriolis(&self, ls: &LinkState<N, T>) -> OVector<T, N> {
        let (sin, cos) = (N::entries(&ls.sin), N::entries(&ls.cos));
        let theta_dot = N::entries(&ls.theta_dot);
        let trig = [cos, sin];
        let v = apply_v(
            self.joints(),
            &self
                .links()
                .pair(|i, c| trig[c][i] * (theta_dot[i] * theta_dot[i])),
        );
        let ml2 = self.ml2();
        self.links()
            .vector(|i| (sin[i] * v[(i, 0)] - cos[i] * v[(i, 1)]) * ml2)
    }

    /// The ground's force on every link's centre of mass at `motion` (global frame, N).
    #[inline(always)]
    pub(crate) fn ground_forces(&self, motion: &LinkMotion<N, T>) -> LinkPairs<N, T> {
        let (fx, fy) = self.law.link_forces(&motion.links, &motion.vx, &motion.vy);
        let (fx, fy) = (N::entries(&fx), N::entries(&fy));
        self.links().array(|i| Vector2::new(fx[i], fy[i]))
    }

    /// The generalised force of the ground alone, `F_diss`, split into its link-angle part
    /// `−l (sin θ ∘ K f_x − cos θ ∘ K f_y)` and its position part `−(Σ f_x, Σ f_y)`.
    #[inline(always)]
    pub(crate) fn link_dissipation(
        &self,
        motion: &LinkMotion<N, T>,
    ) -> (OVector<T, N>, Vector2<T>) {
        let forces = self.ground_forces(motion);
        // `Σ f` component by component, from zero in link order (as `links::sum` of a column).
        let total = forces
            .as_ref()
            .iter()
            .fold(Vector2::zeros(), |total, f| total + f);
        (self.force_dissipation(&motion.links, &forces), -total)
    }

    /// The link-angle part `−l (sin θ ∘ K f_x − cos θ ∘ K f_y)` of the negated generalised
    /// force of the link forces `f_i` (the friction's `F_diss = −Σ J_iᵀ f_i`, eq. (15)); its
    /// position part is `−Σ f_i`.
    #[inline(always)]
    pub(crate) fn force_dissipation(
        &self,
        ls: &LinkState<N, T>,
        forces: &LinkPairs<N, T>,
    ) -> OVector<T, N> {
        let l = self.half_length;
        let kf = apply_k(self.links(), self.joints(), forces);
        let (sin, cos) = (N::entries(&ls.sin), N::entries(&ls.cos));
        self.links()
            .vector(|i| (cos[i] * kf[i].y - sin[i] * kf[i].x) * l)
    }
}

/// The arguments of forward dynamics (`q`, `q̇`, `ψ`) and whether the external loads were
/// finite: what [`forward_dynamics_failure`] needs to name the cause of a non-finite result.
type Inputs<'a, T, J, D> = (
    &'a OVector<T, D>,
    &'a OVector<T, D>,
    &'a OVector<T, J>,
    bool,
);

impl<T: Real, N: Links, J: Links, D: Dim> Model<N, J, D, T>
where
    DefaultAllocator: ModelStorage<N, J, D>,
{
    /// `q̈` from the link angles' accelerations `θ̈` (`q̈` of the joints is `T⁻¹θ̈`,
    /// differences) and `p̈`, checked finite. Every input but the position `p` reaches `q̈`, so
    /// one check of the result (and of `p`, added as `0 · p`, NaN exactly for a non-finite p)
    /// catches a non-finite input; a finite but extreme one (|q̇| ~ 1e200) overflows in the
    /// quadratic velocity terms.
    #[inline(always)]
    fn checked_accelerations(
        &self,
        theta_ddot: &OVector<T, N>,
        planar: Vector2<T>,
        inputs: Inputs<'_, T, J, D>,
    ) -> Result<OVector<T, D>, SnakeError> {
        let (j, n) = (self.joints().value(), self.n_links());
        let mut qdd = self.coordinate_zeros();
        let theta_ddot = N::entries(theta_ddot);
        for i in 0..j {
            qdd[i] = theta_ddot[i] - theta_ddot[i + 1];
        }
        qdd[j] = theta_ddot[j];
        qdd[n] = planar.x;
        qdd[n + 1] = planar.y;
        let (q, qd, torques, loads_finite) = inputs;
        if !(sum(&qdd) + T::zero() * q[n] + T::zero() * q[n + 1]).is_finite() {
            return Err(forward_dynamics_failure(q, qd, torques, loads_finite));
        }
        Ok(qdd)
    }
}

/// Why forward dynamics gave a non-finite result: the first non-finite input named (the
/// external wrenches when `loads_finite` is false), else an overflow. Called on error paths
/// only.
#[cold]
#[inline(never)]
fn forward_dynamics_failure<T: Real, J: Dim, D: Dim>(
    q: &OVector<T, D>,
    qd: &OVector<T, D>,
    torques: &OVector<T, J>,
    loads_finite: bool,
) -> SnakeError
where
    DefaultAllocator: Allocator<J> + Allocator<D>,
{
    let named = ensure_finite("q", q.as_slice())
        .and_then(|()| ensure_finite("qd", qd.as_slice()))
        .and_then(|()| ensure_finite("torques", torques.as_slice()));
    match named {
        Err(error) => error,
        Ok(()) if !loads_finite => SnakeError::NonFiniteInput {
            argument: "link wrenches",
        },
        Ok(()) => SnakeError::Overflow {
            quantity: "forward dynamics (accelerations qdd)",
        },
    }
}

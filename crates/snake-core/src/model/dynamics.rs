//! Dynamics (paper §II.B–C, eq. (10)–(18)): the `O(N)` hot path. Bias forces, ground friction,
//! forward and inverse dynamics, and the invariants (energy, momenta).

use super::{LinkMotion, LinkState, Snake, cumsum, ensure_finite, generalized};
use crate::chain::{Pair, apply_k, apply_v, solve_link_inertia};
use crate::error::SnakeError;
use crate::ground::{CoulombLaw, LinkLaw};
use crate::real::Real;
use nalgebra::{SMatrix, SVector, Vector2};

impl<T: Real, const N: usize, const J: usize, const D: usize> Snake<N, J, D, T> {
    /// Coriolis and centrifugal generalised force `c_k = Σ_ij Γ_{ij,k} q̇^i q̇^j` (paper eq. (18)),
    /// length `N + 2`, computed in `O(N)` without the tensor or any `N × N` matrix:
    /// `[Tᵀ m l² (V ∘ sin(θ_i − θ_j)) θ̇²; 0, 0]` with `V` applied by the chain sweeps.
    pub fn coriolis(&self, q: &SVector<T, D>, qd: &SVector<T, D>) -> SVector<T, D> {
        let ls = self.link_state(q, qd);
        generalized(&cumsum(&self.link_coriolis(&ls)), &Vector2::zeros())
    }

    /// Ground friction force on every link centre of mass in the global frame, N: row `i` is
    /// `(f_x, f_y)` of link `i + 1`, `f = −R(θ_i) diag(c_t, c_n) R(θ_i)ᵀ (ẋ_i, ẏ_i)` (eq. (13)–(14)).
    pub fn link_friction_forces(&self, q: &SVector<T, D>, qd: &SVector<T, D>) -> SMatrix<T, N, 2> {
        let ls = self.link_state(q, qd);
        let (vx, vy) = self.link_velocity_components(&ls, qd);
        let (fx, fy) = self.link_friction(&ls, &vx, &vy);
        SMatrix::<T, N, 2>::from_columns(&[fx, fy])
    }

    /// The generalised dissipative force `F_diss = −Σ_i J_iᵀ f_i` (eq. (15)), length `N + 2`.
    /// Linear in `q̇`, with `F_dissᵀ q̇ >= 0`; it enters as `G q̈ + c + F_diss = τ`.
    pub fn dissipative_force(&self, q: &SVector<T, D>, qd: &SVector<T, D>) -> SVector<T, D> {
        let (theta_part, p_part) = self.link_dissipation(&self.link_motion(q, qd));
        generalized(&cumsum(&theta_part), &p_part)
    }

    /// The bias force `h = c + F_diss` (length `N + 2`): everything in the equations of motion
    /// besides the inertia and the input, `G q̈ + h = τ`.
    pub fn bias_force(&self, q: &SVector<T, D>, qd: &SVector<T, D>) -> SVector<T, D> {
        let motion = self.link_motion(q, qd);
        let (diss_theta, diss_p) = self.link_dissipation(&motion);
        generalized(&cumsum(&(motion.coriolis + diss_theta)), &diss_p)
    }

    /// Forward dynamics: `q̈ = G⁻¹(τ − c − F_diss)` with `τ = [ψ; 0, 0, 0]` (length `N + 2`) for
    /// joint torques `ψ` (N m, length `N − 1`).
    ///
    /// Solved in link space in `O(N)`: the joint torques act on the links as `τ_θ = T⁻ᵀτ` (joint
    /// `i` pushes `+ψ_i` on link `i` and `−ψ_i` on link `i + 1`), `M_θ θ̈ = τ_θ − c_θ − F_θ` by the
    /// Woodbury/block-tridiagonal solve of the `chain` module, then `q̈ = T⁻¹θ̈` (differences).
    /// Fails with [`SnakeError::NonFiniteInput`] naming the argument for non-finite input, and
    /// with [`SnakeError::Overflow`] when finite but extreme input overflows (velocities near
    /// `1e150` and beyond square to infinity in the Coriolis terms).
    pub fn forward_dynamics(
        &self,
        q: &SVector<T, D>,
        qd: &SVector<T, D>,
        torques: &SVector<T, J>,
    ) -> Result<SVector<T, D>, SnakeError> {
        self.forward_dynamics_with(&self.link_motion(q, qd), q, qd, torques)
    }

    /// [`Snake::forward_dynamics`] given the state's [`LinkMotion`] as `source` computed it (a
    /// closed loop's controller model): used as it is when `source` is the same body (the same
    /// link mass and half-length; the ground and the link inertia may differ), computed afresh
    /// otherwise.
    pub(crate) fn forward_dynamics_given(
        &self,
        source: &Self,
        motion: &LinkMotion<N, T>,
        q: &SVector<T, D>,
        qd: &SVector<T, D>,
        torques: &SVector<T, J>,
    ) -> Result<SVector<T, D>, SnakeError> {
        if self.shares_link_motion(source) {
            self.forward_dynamics_with(motion, q, qd, torques)
        } else {
            self.forward_dynamics(q, qd, torques)
        }
    }

    /// [`Snake::forward_dynamics`] from this model's [`LinkMotion`] of the state.
    fn forward_dynamics_with(
        &self,
        motion: &LinkMotion<N, T>,
        q: &SVector<T, D>,
        qd: &SVector<T, D>,
        torques: &SVector<T, J>,
    ) -> Result<SVector<T, D>, SnakeError> {
        let ls = &motion.links;
        let (diss_theta, diss_p) = self.link_dissipation(motion);
        let link_torques = SVector::<T, N>::from_fn(|i, _| {
            let ahead = if i < J { torques[i] } else { T::zero() };
            let behind = if i > 0 { torques[i - 1] } else { T::zero() };
            ahead - behind
        });
        let rhs = link_torques - motion.coriolis - diss_theta;
        let theta_ddot =
            solve_link_inertia::<T, N, J>(self.link_inertia, self.ml2(), &ls.sin, &ls.cos, &rhs)
                .ok_or(SnakeError::NotPositiveDefinite)?;
        let mut qdd = SVector::<T, D>::zeros();
        for i in 0..J {
            qdd[i] = theta_ddot[i] - theta_ddot[i + 1];
        }
        qdd[J] = theta_ddot[J];
        qdd[N] = -diss_p[0] / self.total_mass();
        qdd[N + 1] = -diss_p[1] / self.total_mass();
        // Every input but the position `p` reaches q̈, so one check of the result (and of `p`,
        // added as `0 · p`, NaN exactly for a non-finite p) catches a non-finite input; a
        // finite but extreme one (|q̇| ~ 1e200) overflows in the quadratic velocity terms.
        if !(qdd.sum() + T::zero() * q[N] + T::zero() * q[N + 1]).is_finite() {
            ensure_finite("q", q.as_slice())?;
            ensure_finite("qd", qd.as_slice())?;
            ensure_finite("torques", torques.as_slice())?;
            return Err(SnakeError::Overflow {
                quantity: "forward dynamics (accelerations qdd)",
            });
        }
        Ok(qdd)
    }

    /// Inverse dynamics: the generalised force `τ = G q̈ + c + F_diss` (length `N + 2`) that
    /// produces acceleration `q̈`. Its last three entries are zero exactly when `q̈` is reachable
    /// with joint torques alone.
    pub fn inverse_dynamics(
        &self,
        q: &SVector<T, D>,
        qd: &SVector<T, D>,
        qdd: &SVector<T, D>,
    ) -> SVector<T, D> {
        self.mass_matrix(q) * qdd + self.bias_force(q, qd)
    }

    /// Kinetic energy `K = Σ_i ½ m (ẋ_i² + ẏ_i²) + ½ J θ̇_i²` (eq. (4)–(5)), J.
    pub fn kinetic_energy(&self, q: &SVector<T, D>, qd: &SVector<T, D>) -> T {
        let ls = self.link_state(q, qd);
        let (vx, vy) = self.link_velocity_components(&ls, qd);
        T::of(0.5) * self.link_mass * (vx.norm_squared() + vy.norm_squared())
            + T::of(0.5) * self.link_inertia * ls.theta_dot.norm_squared()
    }

    /// Linear momentum `Σ_i m (ẋ_i, ẏ_i) = N m ṗ`, kg m/s.
    pub fn linear_momentum(&self, qd: &SVector<T, D>) -> Vector2<T> {
        Vector2::new(qd[N], qd[N + 1]) * self.total_mass()
    }

    /// Angular momentum about the robot's centre of mass `p`,
    /// `Σ_i m (r_i − p) × v_i + J θ̇_i`, kg m²/s.
    pub fn angular_momentum(&self, q: &SVector<T, D>, qd: &SVector<T, D>) -> T {
        let positions = self.link_positions(q);
        let velocities = self.link_velocities(q, qd);
        let theta_dot = self.link_angles(qd);
        (0..N)
            .map(|i| {
                let (rx, ry) = (positions[(i, 0)] - q[N], positions[(i, 1)] - q[N + 1]);
                self.link_mass * (rx * velocities[(i, 1)] - ry * velocities[(i, 0)])
                    + self.link_inertia * theta_dot[i]
            })
            .sum()
    }

    /// Coriolis force in link space, `W θ̇² = m l² (sin ∘ V(cos ∘ θ̇²) − cos ∘ V(sin ∘ θ̇²))`, `O(N)`.
    pub(crate) fn link_coriolis(&self, ls: &LinkState<N, T>) -> SVector<T, N> {
        let w2 = ls.theta_dot.component_mul(&ls.theta_dot);
        let v = apply_v::<T, N, J>(&Pair::<N, T>::from_columns(&[
            ls.cos.component_mul(&w2),
            ls.sin.component_mul(&w2),
        ]));
        (ls.sin.component_mul(&v.column(0)) - ls.cos.component_mul(&v.column(1))) * self.ml2()
    }

    /// Global friction forces on the links, `(f_x, f_y)`, for link velocities `(vx, vy)`: the
    /// ground's law in each link's frame, `f = R(θ_i) f_link(R(θ_i)ᵀ v_i)`. The law is chosen
    /// once per call, not per link (the viscous loop is the paper's arithmetic, unbranched).
    fn link_friction(
        &self,
        ls: &LinkState<N, T>,
        vx: &SVector<T, N>,
        vy: &SVector<T, N>,
    ) -> (SVector<T, N>, SVector<T, N>) {
        match self.law {
            LinkLaw::Viscous { ct, cn } => {
                in_link_frames(ls, vx, vy, |v_t, v_n| (-ct * v_t, -cn * v_n))
            }
            LinkLaw::Coulomb(law) => coulomb_in_link_frames(ls, vx, vy, law),
        }
    }

    /// `F_diss` split into its link-angle part `−l (sin θ ∘ K f_x − cos θ ∘ K f_y)` and its
    /// position part `−(Σ f_x, Σ f_y)`.
    #[inline(always)]
    pub(crate) fn link_dissipation(
        &self,
        motion: &LinkMotion<N, T>,
    ) -> (SVector<T, N>, Vector2<T>) {
        let ls = &motion.links;
        let (fx, fy) = self.link_friction(ls, &motion.vx, &motion.vy);
        let l = self.half_length;
        let kf = apply_k::<T, N, J>(&core::array::from_fn(|i| Vector2::new(fx[i], fy[i])));
        let theta_part =
            SVector::<T, N>::from_fn(|i, _| (ls.cos[i] * kf[i].y - ls.sin[i] * kf[i].x) * l);
        (theta_part, Vector2::new(-fx.sum(), -fy.sum()))
    }
}

/// [`in_link_frames`] for a Coulomb law, out of line: its `tanh` calls would otherwise grow the
/// viscous hot path's callers past the inliner's budget.
#[inline(never)]
fn coulomb_in_link_frames<T: Real, const N: usize>(
    ls: &LinkState<N, T>,
    vx: &SVector<T, N>,
    vy: &SVector<T, N>,
    law: CoulombLaw<T>,
) -> (SVector<T, N>, SVector<T, N>) {
    in_link_frames(ls, vx, vy, |v_t, v_n| law.force(v_t, v_n))
}

/// The global forces `R(θ_i) law(R(θ_i)ᵀ v_i)` of a link-frame force law, for every link.
#[inline(always)]
fn in_link_frames<T: Real, const N: usize>(
    ls: &LinkState<N, T>,
    vx: &SVector<T, N>,
    vy: &SVector<T, N>,
    law: impl Fn(T, T) -> (T, T),
) -> (SVector<T, N>, SVector<T, N>) {
    let mut fx = SVector::<T, N>::zeros();
    let mut fy = SVector::<T, N>::zeros();
    for i in 0..N {
        let (s, c) = (ls.sin[i], ls.cos[i]);
        let v_t = c * vx[i] + s * vy[i];
        let v_n = -s * vx[i] + c * vy[i];
        let (f_t, f_n) = law(v_t, v_n);
        fx[i] = f_t * c - f_n * s;
        fy[i] = f_t * s + f_n * c;
    }
    (fx, fy)
}

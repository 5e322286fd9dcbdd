//! The robot model: kinematics, metric, Christoffel symbols, friction and dynamics
//! (SPEC §1–§2, paper §II.A–§II.C).
//!
//! All hot-path quantities are computed in *absolute link angles* `θ` with the closed form of
//! Liljebäck et al. (*Snake Robots*, 2013, ch. 2) and mapped to the paper's coordinates
//! `q = [φ; θ_N; p]` through the constant triangular matrix `T` (`θ = T [φ; θ_N]`). `T` is never
//! multiplied out: `Tᵀ M T` is two passes of prefix sums, `T⁻¹` is a difference. The constant
//! matrices `V` and `K` are applied in `O(N)` (see `chain` module), so the Coriolis vector, the
//! friction force and forward dynamics are all `O(N)`; only the matrices themselves (the metric,
//! its derivatives, the Christoffel symbols, the damping matrix) cost `O(N²)` and more.

use crate::chain::{Pair, apply_k, apply_kt, apply_v, solve_link_inertia};
use crate::error::SnakeError;
use crate::params::RobotParams;
use nalgebra::{Cholesky, SMatrix, SVector, Vector2};

/// A planar snake robot with `N` links, `J = N − 1` joints and `D = N + 2` generalised
/// coordinates. Write the type with [`snake!`](crate::snake): `snake!(4)` is `Snake<4, 3, 6>`.
///
/// The struct is immutable after [`Snake::new`] and holds the parameters and the two constant
/// matrices of the closed form, `V = Aᵀ(DDᵀ)⁻¹A` and `K = Aᵀ(DDᵀ)⁻¹D` (SPEC §2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Snake<const N: usize, const J: usize, const D: usize> {
    params: RobotParams,
    v: SMatrix<f64, N, N>,
    k: SMatrix<f64, N, N>,
}

/// The link-space view of a state: sines, cosines and rates of the absolute link angles, the
/// common intermediate of every model term, so trigonometry runs once per state.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LinkState<const N: usize> {
    pub(crate) sin: SVector<f64, N>,
    pub(crate) cos: SVector<f64, N>,
    pub(crate) theta_dot: SVector<f64, N>,
}

impl<const N: usize, const J: usize, const D: usize> Snake<N, J, D> {
    const SHAPE_OK: () = assert!(
        N >= 2 && J + 1 == N && D == N + 2,
        "Snake<N, J, D> needs N >= 2, J == N - 1 and D == N + 2: write the type as snake!(N)"
    );

    /// Builds the model after validating `params` (and that `params.n_links == N`).
    pub fn new(params: RobotParams) -> Result<Self, SnakeError> {
        let () = Self::SHAPE_OK;
        params.validate()?;
        if params.n_links != N {
            return Err(SnakeError::LinkCountMismatch {
                found: params.n_links,
                expected: N,
            });
        }
        // (DDᵀ)⁻¹ for the (N−1)×(N−1) tridiagonal DDᵀ = tridiag(−1, 2, −1) in closed form:
        // entry (i, j) (1-based) is min(i, j) (N − max(i, j)) / N.
        let ddt_inv = SMatrix::<f64, J, J>::from_fn(|i, j| {
            let (lo, hi) = (i.min(j) + 1, i.max(j) + 1);
            (lo * (N - hi)) as f64 / N as f64
        });
        let a = SMatrix::<f64, J, N>::from_fn(|i, j| if j == i || j == i + 1 { 1.0 } else { 0.0 });
        let d = SMatrix::<f64, J, N>::from_fn(|i, j| match j {
            _ if j == i => 1.0,
            _ if j == i + 1 => -1.0,
            _ => 0.0,
        });
        let at_ddt_inv = a.transpose() * ddt_inv;
        Ok(Self {
            params,
            v: at_ddt_inv * a,
            k: at_ddt_inv * d,
        })
    }

    /// The parameters the model was built with.
    pub const fn params(&self) -> &RobotParams {
        &self.params
    }

    /// The same robot on another ground: a copy with friction `(ct, cn)` replaced.
    pub fn with_friction(&self, friction: crate::params::Friction) -> Result<Self, SnakeError> {
        friction.validate("robot.ct", "robot.cn")?;
        Ok(Self {
            params: self.params.with_friction(friction),
            ..*self
        })
    }

    /// Total mass `N m`, kg.
    pub fn total_mass(&self) -> f64 {
        N as f64 * self.params.link_mass
    }

    // ---------------------------------------------------------------- kinematics (§II.A)

    /// Absolute link angles `θ_i = Σ_{n=i}^{N−1} φ_n + θ_N` (rad, length `N`, tail first) from
    /// `q` (length `N + 2`). Applied to `q̇` it gives the link angular rates.
    pub fn link_angles(&self, q: &SVector<f64, D>) -> SVector<f64, N> {
        let mut theta = SVector::<f64, N>::zeros();
        theta[N - 1] = q[J];
        for i in (0..J).rev() {
            theta[i] = theta[i + 1] + q[i];
        }
        theta
    }

    /// Link centres of mass, m: row `i` is `(x_i, y_i)` of link `i + 1` (tail first). Uses the
    /// closed form `X = −l Kᵀ cos θ + p_x`, `Y = −l Kᵀ sin θ + p_y`.
    pub fn link_positions(&self, q: &SVector<f64, D>) -> SMatrix<f64, N, 2> {
        let ls = self.link_state(q, &SVector::zeros());
        let l = self.params.half_length;
        let offsets = apply_kt::<N, J>(&Pair::<N>::from_columns(&[ls.cos, ls.sin])) * -l;
        SMatrix::<f64, N, 2>::from_fn(|i, c| offsets[(i, c)] + q[N + c])
    }

    /// Link centre-of-mass velocities, m/s: row `i` is `(ẋ_i, ẏ_i)` of link `i + 1`.
    pub fn link_velocities(&self, q: &SVector<f64, D>, qd: &SVector<f64, D>) -> SMatrix<f64, N, 2> {
        let ls = self.link_state(q, qd);
        let (vx, vy) = self.link_velocity_components(&ls, qd);
        SMatrix::<f64, N, 2>::from_columns(&[vx, vy])
    }

    /// Position of the tip of the head (the front end of link `N`), m.
    pub fn head_position(&self, q: &SVector<f64, D>) -> Vector2<f64> {
        let cm = self.link_positions(q).row(N - 1).transpose();
        let theta_head = q[J];
        let l = self.params.half_length;
        cm + Vector2::new(libm::cos(theta_head), libm::sin(theta_head)) * l
    }

    /// Jacobians of the link centres of mass with respect to `q`, `(∂x/∂q, ∂y/∂q)`, each
    /// `N × (N + 2)`: row `i` maps `q̇` to link `i + 1`'s CM velocity (paper eq. (16)).
    pub fn link_jacobians(&self, q: &SVector<f64, D>) -> (SMatrix<f64, N, D>, SMatrix<f64, N, D>) {
        let ls = self.link_state(q, &SVector::zeros());
        let l = self.params.half_length;
        let kt = self.k.transpose();
        // In link space ∂X/∂θ = l Kᵀ diag(sin θ), ∂Y/∂θ = −l Kᵀ diag(cos θ); then ·T.
        let jx_theta = cumsum_columns(&SMatrix::<f64, N, N>::from_fn(|i, k| {
            l * kt[(i, k)] * ls.sin[k]
        }));
        let jy_theta = cumsum_columns(&SMatrix::<f64, N, N>::from_fn(|i, k| {
            -l * kt[(i, k)] * ls.cos[k]
        }));
        let mut jx = SMatrix::<f64, N, D>::zeros();
        let mut jy = SMatrix::<f64, N, D>::zeros();
        jx.fixed_columns_mut::<N>(0).copy_from(&jx_theta);
        jy.fixed_columns_mut::<N>(0).copy_from(&jy_theta);
        jx.column_mut(N).fill(1.0);
        jy.column_mut(N + 1).fill(1.0);
        (jx, jy)
    }

    // ---------------------------------------------------------------- metric (§II.B)

    /// The Riemannian metric `G(q)` (paper eq. (6)), `(N + 2) × (N + 2)`, kg m² / kg m / kg:
    /// `blockdiag(Tᵀ M_θ T, N m I₂)` with `M_θ = J I + m l² V ∘ cos(θ_i − θ_j)`.
    /// Symmetric positive definite; depends on the joint angles `φ` only.
    pub fn metric(&self, q: &SVector<f64, D>) -> SMatrix<f64, D, D> {
        let ls = self.link_state(q, &SVector::zeros());
        let g_theta = congruence_t(&self.link_inertia_matrix(&ls));
        let mut g = SMatrix::<f64, D, D>::zeros();
        g.fixed_view_mut::<N, N>(0, 0).copy_from(&g_theta);
        g[(N, N)] = self.total_mass();
        g[(N + 1, N + 1)] = self.total_mass();
        g
    }

    /// Partial derivatives of the metric, `out[k] = ∂G/∂q^k` (each `(N + 2) × (N + 2)`).
    ///
    /// Only the joint angles enter `G`, so `out[k]` is zero for `k >= N − 1` (`θ_N`, `p`).
    /// In link space `∂M_ij/∂θ_m = −m l² V_ij sin(θ_i − θ_j)(δ_im − δ_jm)`; with `θ = T q_θ`,
    /// `∂M/∂φ_k` keeps the pairs with exactly one of `i, j` at or behind joint `k`.
    /// Cost `O(N³)`: for the Christoffel symbols, not for the control loop.
    pub fn metric_derivatives(&self, q: &SVector<f64, D>) -> [SMatrix<f64, D, D>; D] {
        let ls = self.link_state(q, &SVector::zeros());
        let w = self.sine_coupling(&ls);
        let mut out = [SMatrix::<f64, D, D>::zeros(); D];
        for (k, dg) in out.iter_mut().enumerate().take(J) {
            // T_ik = 1 when link i lies at or behind joint k (i <= k, 0-based).
            let dm = SMatrix::<f64, N, N>::from_fn(|i, j| {
                let t_ik = f64::from(u8::from(i <= k));
                let t_jk = f64::from(u8::from(j <= k));
                -w[(i, j)] * (t_ik - t_jk)
            });
            dg.fixed_view_mut::<N, N>(0, 0)
                .copy_from(&congruence_t(&dm));
        }
        out
    }

    /// Christoffel symbols of the first kind (paper eq. (17)),
    /// `out[k][(i, j)] = Γ_{ij,k} = ½(∂G_kj/∂q^i + ∂G_ki/∂q^j − ∂G_ij/∂q^k)`.
    /// Symmetric in `(i, j)`. Cost `O(N³)` plus `O(N³)` to fill; not needed by the dynamics, which
    /// use [`Snake::coriolis`].
    pub fn christoffel_first_kind(&self, q: &SVector<f64, D>) -> [SMatrix<f64, D, D>; D] {
        let dg = self.metric_derivatives(q);
        core::array::from_fn(|k| {
            SMatrix::<f64, D, D>::from_fn(|i, j| {
                0.5 * (dg[i][(k, j)] + dg[j][(k, i)] - dg[k][(i, j)])
            })
        })
    }

    /// Christoffel symbols of the second kind (paper eq. (7)),
    /// `out[k][(i, j)] = Γ^k_ij = G^{kl} Γ_{ij,l}`.
    pub fn christoffel_second_kind(
        &self,
        q: &SVector<f64, D>,
    ) -> Result<[SMatrix<f64, D, D>; D], SnakeError> {
        let chol = Cholesky::new(self.metric(q)).ok_or(SnakeError::NotPositiveDefinite)?;
        let first = self.christoffel_first_kind(q);
        let mut out = [SMatrix::<f64, D, D>::zeros(); D];
        for i in 0..D {
            for j in 0..D {
                let lowered = SVector::<f64, D>::from_fn(|l, _| first[l][(i, j)]);
                let raised = chol.solve(&lowered);
                for k in 0..D {
                    out[k][(i, j)] = raised[k];
                }
            }
        }
        Ok(out)
    }

    /// Coriolis and centrifugal generalised force `c_k = Σ_ij Γ_{ij,k} q̇^i q̇^j` (paper eq. (18)),
    /// length `N + 2`, computed in `O(N²)` without the tensor: `[Tᵀ m l² (V ∘ sin(θ_i − θ_j)) θ̇²; 0, 0]`.
    pub fn coriolis(&self, q: &SVector<f64, D>, qd: &SVector<f64, D>) -> SVector<f64, D> {
        let ls = self.link_state(q, qd);
        generalized(&cumsum(&self.link_coriolis(&ls)), &Vector2::zeros())
    }

    // ---------------------------------------------------------------- friction (§II.C)

    /// Ground friction force on every link centre of mass in the global frame, N: row `i` is
    /// `(f_x, f_y)` of link `i + 1`, `f = −R(θ_i) diag(c_t, c_n) R(θ_i)ᵀ (ẋ_i, ẏ_i)` (eq. (13)–(14)).
    pub fn link_friction_forces(
        &self,
        q: &SVector<f64, D>,
        qd: &SVector<f64, D>,
    ) -> SMatrix<f64, N, 2> {
        let ls = self.link_state(q, qd);
        let (fx, fy) = self.link_friction(&ls, qd);
        SMatrix::<f64, N, 2>::from_columns(&[fx, fy])
    }

    /// The generalised dissipative force `F_diss = −Σ_i J_iᵀ f_i` (eq. (15)), length `N + 2`.
    /// Linear in `q̇`, with `F_dissᵀ q̇ >= 0`; it enters as `G q̈ + c + F_diss = τ`.
    pub fn dissipative_force(&self, q: &SVector<f64, D>, qd: &SVector<f64, D>) -> SVector<f64, D> {
        let ls = self.link_state(q, qd);
        let (theta_part, p_part) = self.link_dissipation(&ls, qd);
        generalized(&cumsum(&theta_part), &p_part)
    }

    /// The damping matrix `D(q)` with `F_diss = D(q) q̇`, `(N + 2) × (N + 2)`, symmetric positive
    /// semi-definite: `Σ_i J_iᵀ R_i diag(c_t, c_n) R_iᵀ J_i`. Cost `O(N³)`; for analysis.
    pub fn damping_matrix(&self, q: &SVector<f64, D>) -> SMatrix<f64, D, D> {
        let (jx, jy) = self.link_jacobians(q);
        let theta = self.link_angles(q);
        let (ct, cn) = (self.params.ct, self.params.cn);
        let mut damping = SMatrix::<f64, D, D>::zeros();
        for i in 0..N {
            let (s, c) = libm::sincos(theta[i]);
            // R diag(ct, cn) Rᵀ = [[a, b], [b, d]].
            let (a, b, d) = (
                ct * c * c + cn * s * s,
                (ct - cn) * s * c,
                ct * s * s + cn * c * c,
            );
            let (rx, ry) = (jx.row(i), jy.row(i));
            damping += rx.transpose() * (rx * a + ry * b) + ry.transpose() * (rx * b + ry * d);
        }
        damping
    }

    // ---------------------------------------------------------------- dynamics (§II.B, eq. (18))

    /// The bias force `h = c + F_diss` (length `N + 2`): everything in the equations of motion
    /// besides the inertia and the input, `G q̈ + h = τ`.
    pub fn bias_force(&self, q: &SVector<f64, D>, qd: &SVector<f64, D>) -> SVector<f64, D> {
        let ls = self.link_state(q, qd);
        let (diss_theta, diss_p) = self.link_dissipation(&ls, qd);
        generalized(&cumsum(&(self.link_coriolis(&ls) + diss_theta)), &diss_p)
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
        q: &SVector<f64, D>,
        qd: &SVector<f64, D>,
        torques: &SVector<f64, J>,
    ) -> Result<SVector<f64, D>, SnakeError> {
        let ls = self.link_state(q, qd);
        let (diss_theta, diss_p) = self.link_dissipation(&ls, qd);
        let link_torques = SVector::<f64, N>::from_fn(|i, _| {
            let ahead = if i < J { torques[i] } else { 0.0 };
            let behind = if i > 0 { torques[i - 1] } else { 0.0 };
            ahead - behind
        });
        let rhs = link_torques - self.link_coriolis(&ls) - diss_theta;
        let theta_ddot = solve_link_inertia::<N, J>(
            self.params.link_inertia,
            self.ml2(),
            &ls.sin,
            &ls.cos,
            &rhs,
        )
        .ok_or(SnakeError::NotPositiveDefinite)?;
        let mut qdd = SVector::<f64, D>::zeros();
        for i in 0..J {
            qdd[i] = theta_ddot[i] - theta_ddot[i + 1];
        }
        qdd[J] = theta_ddot[J];
        qdd[N] = -diss_p[0] / self.total_mass();
        qdd[N + 1] = -diss_p[1] / self.total_mass();
        // Every input but the position `p` reaches q̈, so one check of the result (and of `p`,
        // added as `0 · p`, NaN exactly for a non-finite p) catches a non-finite input; a
        // finite but extreme one (|q̇| ~ 1e200) overflows in the quadratic velocity terms.
        if !(qdd.sum() + 0.0 * q[N] + 0.0 * q[N + 1]).is_finite() {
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
        q: &SVector<f64, D>,
        qd: &SVector<f64, D>,
        qdd: &SVector<f64, D>,
    ) -> SVector<f64, D> {
        self.metric(q) * qdd + self.bias_force(q, qd)
    }

    // ---------------------------------------------------------------- invariants

    /// Kinetic energy `K = Σ_i ½ m (ẋ_i² + ẏ_i²) + ½ J θ̇_i²` (eq. (4)–(5)), J.
    pub fn kinetic_energy(&self, q: &SVector<f64, D>, qd: &SVector<f64, D>) -> f64 {
        let ls = self.link_state(q, qd);
        let (vx, vy) = self.link_velocity_components(&ls, qd);
        0.5 * self.params.link_mass * (vx.norm_squared() + vy.norm_squared())
            + 0.5 * self.params.link_inertia * ls.theta_dot.norm_squared()
    }

    /// Linear momentum `Σ_i m (ẋ_i, ẏ_i) = N m ṗ`, kg m/s.
    pub fn linear_momentum(&self, qd: &SVector<f64, D>) -> Vector2<f64> {
        Vector2::new(qd[N], qd[N + 1]) * self.total_mass()
    }

    /// Angular momentum about the robot's centre of mass `p`,
    /// `Σ_i m (r_i − p) × v_i + J θ̇_i`, kg m²/s.
    pub fn angular_momentum(&self, q: &SVector<f64, D>, qd: &SVector<f64, D>) -> f64 {
        let positions = self.link_positions(q);
        let velocities = self.link_velocities(q, qd);
        let theta_dot = self.link_angles(qd);
        (0..N)
            .map(|i| {
                let (rx, ry) = (positions[(i, 0)] - q[N], positions[(i, 1)] - q[N + 1]);
                self.params.link_mass * (rx * velocities[(i, 1)] - ry * velocities[(i, 0)])
                    + self.params.link_inertia * theta_dot[i]
            })
            .sum()
    }

    // ---------------------------------------------------------------- link-space internals

    pub(crate) fn link_state(&self, q: &SVector<f64, D>, qd: &SVector<f64, D>) -> LinkState<N> {
        let theta = self.link_angles(q);
        let mut sin = SVector::<f64, N>::zeros();
        let mut cos = SVector::<f64, N>::zeros();
        for i in 0..N {
            (sin[i], cos[i]) = libm::sincos(theta[i]);
        }
        LinkState {
            sin,
            cos,
            theta_dot: self.link_angles(qd),
        }
    }

    /// `M_θ = J I + m l² V ∘ cos(θ_i − θ_j)`, the inertia in absolute angles.
    fn link_inertia_matrix(&self, ls: &LinkState<N>) -> SMatrix<f64, N, N> {
        let ml2 = self.ml2();
        SMatrix::<f64, N, N>::from_fn(|i, j| {
            let cos_ij = ls.cos[i] * ls.cos[j] + ls.sin[i] * ls.sin[j];
            let diagonal = if i == j {
                self.params.link_inertia
            } else {
                0.0
            };
            diagonal + ml2 * self.v[(i, j)] * cos_ij
        })
    }

    /// `W = m l² V ∘ sin(θ_i − θ_j)`.
    fn sine_coupling(&self, ls: &LinkState<N>) -> SMatrix<f64, N, N> {
        let ml2 = self.ml2();
        SMatrix::<f64, N, N>::from_fn(|i, j| {
            ml2 * self.v[(i, j)] * (ls.sin[i] * ls.cos[j] - ls.cos[i] * ls.sin[j])
        })
    }

    /// Coriolis force in link space, `W θ̇² = m l² (sin ∘ V(cos ∘ θ̇²) − cos ∘ V(sin ∘ θ̇²))`, `O(N)`.
    pub(crate) fn link_coriolis(&self, ls: &LinkState<N>) -> SVector<f64, N> {
        let w2 = ls.theta_dot.component_mul(&ls.theta_dot);
        let v = apply_v::<N, J>(&Pair::<N>::from_columns(&[
            ls.cos.component_mul(&w2),
            ls.sin.component_mul(&w2),
        ]));
        (ls.sin.component_mul(&v.column(0)) - ls.cos.component_mul(&v.column(1))) * self.ml2()
    }

    /// `m l²`, kg m².
    pub(crate) fn ml2(&self) -> f64 {
        self.params.link_mass * self.params.half_length * self.params.half_length
    }

    /// Link CM velocities `Ẋ = l Kᵀ (sin θ ∘ θ̇) + ṗ_x`, `Ẏ = −l Kᵀ (cos θ ∘ θ̇) + ṗ_y`.
    fn link_velocity_components(
        &self,
        ls: &LinkState<N>,
        qd: &SVector<f64, D>,
    ) -> (SVector<f64, N>, SVector<f64, N>) {
        let l = self.params.half_length;
        let rates = Pair::<N>::from_columns(&[
            ls.sin.component_mul(&ls.theta_dot),
            -ls.cos.component_mul(&ls.theta_dot),
        ]);
        let v = apply_kt::<N, J>(&rates) * l;
        (
            v.column(0).add_scalar(qd[N]),
            v.column(1).add_scalar(qd[N + 1]),
        )
    }

    /// Global friction forces on the links, `(f_x, f_y)`.
    fn link_friction(
        &self,
        ls: &LinkState<N>,
        qd: &SVector<f64, D>,
    ) -> (SVector<f64, N>, SVector<f64, N>) {
        let (vx, vy) = self.link_velocity_components(ls, qd);
        let (ct, cn) = (self.params.ct, self.params.cn);
        let mut fx = SVector::<f64, N>::zeros();
        let mut fy = SVector::<f64, N>::zeros();
        for i in 0..N {
            let (s, c) = (ls.sin[i], ls.cos[i]);
            let v_t = c * vx[i] + s * vy[i];
            let v_n = -s * vx[i] + c * vy[i];
            fx[i] = -(ct * v_t * c - cn * v_n * s);
            fy[i] = -(ct * v_t * s + cn * v_n * c);
        }
        (fx, fy)
    }

    /// `F_diss` split into its link-angle part `−l (sin θ ∘ K f_x − cos θ ∘ K f_y)` and its
    /// position part `−(Σ f_x, Σ f_y)`.
    pub(crate) fn link_dissipation(
        &self,
        ls: &LinkState<N>,
        qd: &SVector<f64, D>,
    ) -> (SVector<f64, N>, Vector2<f64>) {
        let (fx, fy) = self.link_friction(ls, qd);
        let l = self.params.half_length;
        let kf = apply_k::<N, J>(&Pair::<N>::from_columns(&[fx, fy]));
        let theta_part =
            (ls.cos.component_mul(&kf.column(1)) - ls.sin.component_mul(&kf.column(0))) * l;
        (theta_part, Vector2::new(-fx.sum(), -fy.sum()))
    }
}

/// Assembles a generalised vector `[φ-and-θ_N part; p part]` (length `N + 2`).
fn generalized<const N: usize, const D: usize>(
    angular: &SVector<f64, N>,
    planar: &Vector2<f64>,
) -> SVector<f64, D> {
    let mut out = SVector::<f64, D>::zeros();
    out.fixed_rows_mut::<N>(0).copy_from(angular);
    out.fixed_rows_mut::<2>(N).copy_from(planar);
    out
}

/// `Err(NonFiniteInput)` naming `argument` if any value is NaN or infinite.
pub(crate) fn ensure_finite(argument: &'static str, values: &[f64]) -> Result<(), SnakeError> {
    if values.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(SnakeError::NonFiniteInput { argument })
    }
}

/// `Tᵀ v`: prefix sums, `(Tᵀv)_i = Σ_{k<=i} v_k`; maps link-space forces to `[φ; θ_N]` forces.
fn cumsum<const N: usize>(v: &SVector<f64, N>) -> SVector<f64, N> {
    let mut out = *v;
    for i in 1..N {
        out[i] += out[i - 1];
    }
    out
}

/// `M T`: prefix sums along each row (column `j` is the sum of columns `0..=j`).
fn cumsum_columns<const R: usize, const N: usize>(m: &SMatrix<f64, R, N>) -> SMatrix<f64, R, N> {
    let mut out = *m;
    for j in 1..N {
        for i in 0..R {
            out[(i, j)] += out[(i, j - 1)];
        }
    }
    out
}

/// `Tᵀ M T` for a symmetric `M`: the congruence that carries a link-space matrix to `[φ; θ_N]`
/// coordinates. The result is made exactly symmetric (rounding in the prefix sums is not).
fn congruence_t<const N: usize>(m: &SMatrix<f64, N, N>) -> SMatrix<f64, N, N> {
    let mut out = cumsum_columns(&cumsum_columns(m).transpose());
    out.fill_upper_triangle_with_lower_triangle();
    out
}

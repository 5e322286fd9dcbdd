//! The paper's geometric formulation, written independently of the library: link positions by
//! walking the chain from the tail, explicit Jacobians and their derivatives, the metric as
//! `Σ m JᵀJ + J J_θᵀ J_θ` (eq. (4)–(6)), Christoffel symbols from `∂G/∂q` (eq. (17)), friction
//! through the Jacobians (eq. (11)–(16)) and `q̈ = G⁻¹(τ − c − F_diss)` by LU. Dynamic-size
//! matrices and no shared code with `snake-core`: agreement is a real check. External link
//! wrenches and added inertia enter as generalised forces through the same Jacobians
//! ([`Reference::forward_dynamics_loaded`]), not through the library's chain solve.

use nalgebra::{DMatrix, DVector};
use snakepf::{Ground, GroundLaw, RobotParams};

pub struct Reference {
    pub p: RobotParams,
    n: usize,
    /// `b[(i, k)]`: coefficient of `l cos θ_k` in `x_i − p_x` (and of `l sin θ_k` in `y_i − p_y`).
    b: DMatrix<f64>,
}

impl Reference {
    pub fn new(p: RobotParams) -> Self {
        let n = p.n_links;
        // Walking from the tail: x'_i = Σ_{j<i} l (cos θ_j + cos θ_{j+1}).
        let a = DMatrix::from_fn(n, n, |i, k| {
            f64::from(u8::from(k < i)) + f64::from(u8::from(k >= 1 && k <= i))
        });
        // Shift so the mean of the CMs is p.
        let mean = DVector::from_fn(n, |k, _| (0..n).map(|i| a[(i, k)]).sum::<f64>() / n as f64);
        let b = DMatrix::from_fn(n, n, |i, k| a[(i, k)] - mean[k]);
        Self { p, n, b }
    }

    pub fn dim(&self) -> usize {
        self.n + 2
    }

    /// `∂θ_k/∂q_j`.
    fn t(&self, k: usize, j: usize) -> f64 {
        f64::from(u8::from(j < self.n && j >= k))
    }

    pub fn angles(&self, q: &DVector<f64>) -> DVector<f64> {
        DVector::from_fn(self.n, |k, _| {
            (0..self.n).map(|j| self.t(k, j) * q[j]).sum()
        })
    }

    pub fn positions(&self, q: &DVector<f64>) -> (DVector<f64>, DVector<f64>) {
        let th = self.angles(q);
        let l = self.p.half_length;
        let x = DVector::from_fn(self.n, |i, _| {
            q[self.n]
                + l * (0..self.n)
                    .map(|k| self.b[(i, k)] * th[k].cos())
                    .sum::<f64>()
        });
        let y = DVector::from_fn(self.n, |i, _| {
            q[self.n + 1]
                + l * (0..self.n)
                    .map(|k| self.b[(i, k)] * th[k].sin())
                    .sum::<f64>()
        });
        (x, y)
    }

    /// `(∂x/∂q, ∂y/∂q)`, each `N × (N + 2)`.
    pub fn jacobians(&self, q: &DVector<f64>) -> (DMatrix<f64>, DMatrix<f64>) {
        let th = self.angles(q);
        let (n, d, l) = (self.n, self.dim(), self.p.half_length);
        let jx = DMatrix::from_fn(n, d, |i, j| {
            if j == n {
                1.0
            } else {
                (0..n)
                    .map(|k| -l * self.b[(i, k)] * th[k].sin() * self.t(k, j))
                    .sum()
            }
        });
        let jy = DMatrix::from_fn(n, d, |i, j| {
            if j == n + 1 {
                1.0
            } else {
                (0..n)
                    .map(|k| l * self.b[(i, k)] * th[k].cos() * self.t(k, j))
                    .sum()
            }
        });
        (jx, jy)
    }

    /// `(∂²x_i/∂q_j∂q_r, ∂²y_i/∂q_j∂q_r)` for link `i`, each `(N + 2) × (N + 2)`.
    fn hessians(&self, q: &DVector<f64>, i: usize) -> (DMatrix<f64>, DMatrix<f64>) {
        let th = self.angles(q);
        let (n, d, l) = (self.n, self.dim(), self.p.half_length);
        let hx = DMatrix::from_fn(d, d, |j, r| {
            (0..n)
                .map(|k| -l * self.b[(i, k)] * th[k].cos() * self.t(k, j) * self.t(k, r))
                .sum()
        });
        let hy = DMatrix::from_fn(d, d, |j, r| {
            (0..n)
                .map(|k| -l * self.b[(i, k)] * th[k].sin() * self.t(k, j) * self.t(k, r))
                .sum()
        });
        (hx, hy)
    }

    /// `J_θ`: `∂θ/∂q`, `N × (N + 2)`.
    fn angle_jacobian(&self) -> DMatrix<f64> {
        DMatrix::from_fn(self.n, self.dim(), |k, j| self.t(k, j))
    }

    pub fn mass_matrix(&self, q: &DVector<f64>) -> DMatrix<f64> {
        let (jx, jy) = self.jacobians(q);
        let jt = self.angle_jacobian();
        (jx.transpose() * &jx + jy.transpose() * &jy) * self.p.link_mass
            + jt.transpose() * &jt * self.p.link_inertia
    }

    /// `out[r] = ∂G/∂q^r`.
    pub fn mass_matrix_derivatives(&self, q: &DVector<f64>) -> Vec<DMatrix<f64>> {
        let (jx, jy) = self.jacobians(q);
        let d = self.dim();
        let mut out = vec![DMatrix::zeros(d, d); d];
        for i in 0..self.n {
            let (hx, hy) = self.hessians(q, i);
            let (rx, ry) = (jx.row(i), jy.row(i));
            for (r, dg) in out.iter_mut().enumerate() {
                // ∂(J_iᵀ J_i)/∂q^r with (∂J_i/∂q^r)_j = H_i[(j, r)].
                let dx = hx.column(r).transpose();
                let dy = hy.column(r).transpose();
                *dg += (dx.transpose() * rx
                    + rx.transpose() * &dx
                    + dy.transpose() * ry
                    + ry.transpose() * &dy)
                    * self.p.link_mass;
            }
        }
        out
    }

    /// `out[k][(i, j)] = Γ_{ij,k}`.
    pub fn christoffel_first_kind(&self, q: &DVector<f64>) -> Vec<DMatrix<f64>> {
        let dg = self.mass_matrix_derivatives(q);
        let d = self.dim();
        (0..d)
            .map(|k| {
                DMatrix::from_fn(d, d, |i, j| {
                    0.5 * (dg[i][(k, j)] + dg[j][(k, i)] - dg[k][(i, j)])
                })
            })
            .collect()
    }

    pub fn coriolis(&self, q: &DVector<f64>, qd: &DVector<f64>) -> DVector<f64> {
        let gamma = self.christoffel_first_kind(q);
        DVector::from_fn(self.dim(), |k, _| (qd.transpose() * &gamma[k] * qd)[0])
    }

    pub fn dissipative_force(&self, q: &DVector<f64>, qd: &DVector<f64>) -> DVector<f64> {
        let (jx, jy) = self.jacobians(q);
        let th = self.angles(q);
        let (vx, vy) = (&jx * qd, &jy * qd);
        let mut force = DVector::zeros(self.dim());
        for i in 0..self.n {
            // Rotate into the link frame, apply (−c_t v_t, −c_n v_n), rotate back (eq. (11)–(14)).
            let (s, c) = th[i].sin_cos();
            let (vt, vn) = (c * vx[i] + s * vy[i], -s * vx[i] + c * vy[i]);
            let (ft, fnrm) = self.link_force(vt, vn);
            let (fx, fy) = (c * ft - s * fnrm, s * ft + c * fnrm);
            force -= jx.row(i).transpose() * fx + jy.row(i).transpose() * fy;
        }
        force
    }

    /// The ground's law in the link frame, written out from its definition (docs/model.md §7).
    pub fn link_force(&self, vt: f64, vn: f64) -> (f64, f64) {
        let ground = self.p.ground.unwrap_or(Ground::viscous(self.p.friction()));
        let weight = self.p.link_mass * ground.gravity;
        match ground.law {
            GroundLaw::Viscous(f) => (-f.ct * vt, -f.cn * vn),
            GroundLaw::Coulomb(c) => (
                -weight * c.mu_t * (vt / c.smoothing).tanh(),
                -weight * c.mu_n * (vn / c.smoothing).tanh(),
            ),
            GroundLaw::Directional(d) => {
                let mu = if vt >= 0.0 {
                    d.mu_forward
                } else {
                    d.mu_backward
                };
                (
                    -weight * mu * (vt / d.smoothing).tanh(),
                    -weight * d.mu_normal * (vn / d.smoothing).tanh(),
                )
            }
        }
    }

    pub fn forward_dynamics(
        &self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        torques: &DVector<f64>,
    ) -> DVector<f64> {
        self.accelerations(q, qd, torques, &self.coriolis(q, qd))
    }

    /// The Coriolis and centrifugal force from the links' own accelerations (d'Alembert):
    /// `c = m Σ_i (J_xiᵀ a_xi + J_yiᵀ a_yi)` with the velocity-product acceleration of link
    /// `i`, `a_i = J̇_i q̇ = −l Σ_k b_ik θ̇_k² (cos θ_k, sin θ_k)` (the rotation has none: `θ` is
    /// linear in `q`). The force of [`Reference::coriolis`] (tested equal) in `O(N³)` rather than
    /// `O(N⁴)`, for long chains.
    pub fn coriolis_by_links(&self, q: &DVector<f64>, qd: &DVector<f64>) -> DVector<f64> {
        let (jx, jy) = self.jacobians(q);
        let (th, w) = (self.angles(q), self.angles(qd));
        let l = self.p.half_length;
        let along = |i: usize, part: fn(f64) -> f64| -> f64 {
            (0..self.n)
                .map(|k| -l * self.b[(i, k)] * part(th[k]) * w[k] * w[k])
                .sum()
        };
        let ax = DVector::from_fn(self.n, |i, _| along(i, f64::cos));
        let ay = DVector::from_fn(self.n, |i, _| along(i, f64::sin));
        (jx.transpose() * ax + jy.transpose() * ay) * self.p.link_mass
    }

    /// [`Reference::forward_dynamics`] with [`Reference::coriolis_by_links`].
    pub fn forward_dynamics_by_links(
        &self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        torques: &DVector<f64>,
    ) -> DVector<f64> {
        self.accelerations(q, qd, torques, &self.coriolis_by_links(q, qd))
    }

    /// `G⁻¹(τ − c − F_diss)` for the given Coriolis force `c`.
    fn accelerations(
        &self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        torques: &DVector<f64>,
        coriolis: &DVector<f64>,
    ) -> DVector<f64> {
        let mut tau = DVector::zeros(self.dim());
        tau.rows_mut(0, self.n - 1).copy_from(torques);
        let rhs = tau - coriolis - self.dissipative_force(q, qd);
        self.mass_matrix(q)
            .lu()
            .solve(&rhs)
            .expect("reference metric is invertible")
    }

    /// Forward dynamics with link forces `fx`, `fy` (global frame, at the centres of mass),
    /// link torques `tz` and added inertia (`added[i]` is link `i`'s translational block in its
    /// link frame, `rotational[i]` its rotational term): the generalised equations
    /// `(G + Σ J_iᵀ M_a,i J_i + J_θᵀ Λ J_θ) q̈ = τ − c − F_diss + Σ J_iᵀ f_i + J_θᵀ τ_z
    /// − Σ J_iᵀ M_a,i (J̇_i q̇)`, with `M_a,i = R(θ_i) A_i R(θ_i)ᵀ` and `J̇_i q̇ = q̇ᵀ H_i q̇`.
    #[allow(clippy::too_many_arguments)]
    pub fn forward_dynamics_loaded(
        &self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        torques: &DVector<f64>,
        fx: &DVector<f64>,
        fy: &DVector<f64>,
        tz: &DVector<f64>,
        added: &[nalgebra::Matrix2<f64>],
        rotational: &[f64],
    ) -> DVector<f64> {
        let (jx, jy) = self.jacobians(q);
        let jt = self.angle_jacobian();
        let th = self.angles(q);
        let mut tau = DVector::zeros(self.dim());
        tau.rows_mut(0, self.n - 1).copy_from(torques);
        let mut rhs = tau - self.coriolis(q, qd) - self.dissipative_force(q, qd)
            + jx.transpose() * fx
            + jy.transpose() * fy
            + jt.transpose() * tz;
        let mut g = self.mass_matrix(q);
        for i in 0..self.n {
            let (s, c) = th[i].sin_cos();
            let r = nalgebra::Matrix2::new(c, -s, s, c);
            let m = r * added[i] * r.transpose();
            let ji = nalgebra::DMatrix::from_fn(2, self.dim(), |row, col| {
                if row == 0 { jx[(i, col)] } else { jy[(i, col)] }
            });
            let (hx, hy) = self.hessians(q, i);
            let bias = nalgebra::DVector::from_column_slice(&[
                (qd.transpose() * &hx * qd)[0],
                (qd.transpose() * &hy * qd)[0],
            ]);
            let m = nalgebra::DMatrix::from_column_slice(2, 2, m.as_slice());
            g += ji.transpose() * &m * &ji;
            rhs -= ji.transpose() * (&m * bias);
            let jti = jt.row(i);
            g += jti.transpose() * jti * rotational[i];
        }
        g.lu().solve(&rhs).expect("reference metric is invertible")
    }
}

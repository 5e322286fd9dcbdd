//! Partial feedback linearisation (eq. (19)–(31)) against the general block formulas and the
//! forward dynamics.

mod common;

use common::{Rng, random_params};
use snakepf::Snake;

fn linearises<const N: usize, const J: usize, const D: usize>(seed: u64) {
    let mut rng = Rng::new(seed);
    for _ in 0..20 {
        let robot = Snake::<N, J, D>::new(random_params(&mut rng, N)).unwrap();
        let (q, qd) = (rng.vector::<D>(-2.5, 2.5), rng.vector::<D>(-2.0, 2.0));
        let joint_acceleration_command = rng.vector::<J>(-5.0, 5.0);
        let pfl = robot.partial_linearization(&q, &qd);

        // The structured formulas equal the general ones with G_uu⁻¹ (eq. (25)–(28)).
        let blocks = robot.mass_matrix_blocks(&q);
        let g_uu_inv = blocks.g_uu.try_inverse().unwrap();
        let h = robot.bias_force(&q, &qd);
        let (h_a, h_u) = (h.fixed_rows::<J>(0), h.fixed_rows::<3>(J));
        let m_bar = blocks.g_aa - blocks.g_au * g_uu_inv * blocks.g_ua;
        assert!(
            (pfl.m_bar() - m_bar).amax() < 1e-12 * m_bar.amax(),
            "N={N}: M̄"
        );
        assert!(
            pfl.m_bar().cholesky().is_some(),
            "N={N}: M̄ positive definite"
        );
        let f = -g_uu_inv * h_u;
        assert!((pfl.f - f).amax() < 1e-12 * f.amax().max(1.0), "N={N}: f");
        let g = -g_uu_inv * blocks.g_ua;
        assert!((pfl.beta.transpose() - g.row(0)).amax() < 1e-12, "N={N}: β");
        assert!(
            g.fixed_rows::<2>(1).amax() < 1e-15,
            "N={N}: g has only a θ_N row"
        );
        let torque_ref = m_bar * joint_acceleration_command - blocks.g_au * g_uu_inv * h_u + h_a;
        let torques = pfl.joint_torques(&joint_acceleration_command);
        assert!(
            (torques - torque_ref).amax() < 1e-10 * torque_ref.amax().max(1.0),
            "N={N}: ψ (eq. 26)"
        );

        // Applied to the exact model, ψ(ϑ) gives q̈_a = ϑ and q̈_u = f + g ϑ.
        let qdd = robot.forward_dynamics(&q, &qd, &torques).unwrap();
        let joint_err = (qdd.fixed_rows::<J>(0) - joint_acceleration_command).amax();
        assert!(
            joint_err < 1e-9 * joint_acceleration_command.amax(),
            "N={N}: q̈_a − ϑ = {joint_err:e}"
        );
        let unactuated_err = (qdd.fixed_rows::<3>(J)
            - pfl.unactuated_acceleration(&joint_acceleration_command))
        .amax();
        assert!(
            unactuated_err < 1e-9 * qdd.amax(),
            "N={N}: q̈_u − (f + gϑ) = {unactuated_err:e}"
        );
    }
}

#[test]
fn torque_law_linearises_the_joints_exactly() {
    linearises::<2, 1, 4>(1);
    linearises::<3, 2, 5>(2);
    linearises::<4, 3, 6>(3);
    linearises::<10, 9, 12>(4);
    linearises::<20, 19, 22>(5);
}

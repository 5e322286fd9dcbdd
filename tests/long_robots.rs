//! Closed-loop runs of long robots (N = 30 and N = 100): the paper's controller with its gains
//! stated per joint on the paper's robot links, its gait scaled to the length (docs/guide.md,
//! "Robots of another length"). What a long robot needs of the gait, and where the paper's
//! heading control stops working.
//!
//! The scenario: `Scenario::scaled_preset("paper")` for `N` links (the paper's links: 0.5 kg,
//! 0.2 m, viscous `c_t = 2`, `c_n = 20` N s/m; the path the x-axis, the robot 5 m beside it;
//! `saturation` switching, boundary layer 0.05), every joint with `k = 2` 1/s and `γ = 15`
//! rad/s², and the lateral-undulation gait changed in two numbers: the phase shift
//! `δ = 2π w/(N − 1)` puts `w` waves on the body (the paper's `δ = 2π/3` puts one wave on every
//! three links: 33 waves on 100 links) and the amplitude `α` per joint.

use nalgebra::SVector;
use snakepf::{Run, Scenario, run};

/// The scaled paper scenario for `N` links with `waves` waves of joint amplitude `amplitude`
/// (rad) on the body, run for `duration` s.
fn long_robot<const N: usize, const J: usize, const D: usize>(
    waves: f64,
    amplitude: f64,
    duration: f64,
) -> Run<nalgebra::Const<J>, nalgebra::Const<D>> {
    let mut scenario = Scenario::<N, J, D>::scaled_preset("paper").unwrap();
    scenario.controller.joint_control.k = SVector::repeat(2.0);
    scenario.controller.joint_control.gamma = SVector::repeat(15.0);
    scenario.controller.gait.phase_shift = 2.0 * core::f64::consts::PI * waves / (N as f64 - 1.0);
    scenario.controller.gait.amplitude = amplitude;
    scenario.simulation.duration = duration;
    run(&scenario)
}

#[test]
fn a_thirty_link_robot_with_its_gait_scaled_reaches_the_path_fast() {
    // One and a half waves on the body, 0.2 rad per joint.
    let result = long_robot::<30, 29, 32>(1.5, 0.2, 120.0);
    result.outcome.as_ref().unwrap();
    let summary = result.summary();
    // On the path (within 5 cm) within 30 s, and there at the end; the paper's 4-link robot
    // needs 546 s at 1.9 cm/s, this one moves at a third of a metre per second.
    assert!(summary.path_entry_time.unwrap() < 30.0, "{summary}");
    assert!(summary.final_cross_track.abs() < 0.05, "{summary}");
    assert!(summary.mean_along_track_speed > 0.3, "{summary}");
    // The heading offset stays a fraction of a radian per joint, the torque a few times what
    // holds half the robot out against gravity.
    let (lo, hi) = summary.phi_o_range;
    assert!(lo > -0.5 && hi < 0.5, "{summary}");
    assert!(
        summary.peak_torque < 4.0 * summary.holding_torque.unwrap(),
        "{summary}"
    );
}

#[test]
fn the_papers_gait_does_not_move_a_thirty_link_robot_to_the_path() {
    // The scaled preset as it is: δ = 2π/3 puts a wave on every three links, ten on the body,
    // and the robot creeps at about a centimetre per second (`examples/long_chains.rs`).
    let mut scenario = Scenario::<30, 29, 32>::scaled_preset("paper").unwrap();
    scenario.simulation.duration = 120.0;
    let result = run(&scenario);
    result.outcome.as_ref().unwrap();
    let summary = result.summary();
    assert!(summary.path_entry_time.is_none(), "{summary}");
    assert!(summary.mean_along_track_speed < 0.03, "{summary}");
}

#[test]
fn on_a_hundred_links_the_papers_heading_control_coils_the_body() {
    // Whatever the gait (1.5 waves of 0.1 rad here; 1 to 3 waves of 0.06 to 0.2 rad, γ from 1
    // to 15 and the gait at a quarter of its frequency all did the same), the compensator's
    // offset φ_o, which every joint shares, grows to tenths of a radian to turn the head: on
    // 99 joints that bends the body through several full turns. The robot makes no headway,
    // and the torques are many times the holding torque. The run itself stays finite.
    let result = long_robot::<100, 99, 102>(1.5, 0.1, 150.0);
    result.outcome.as_ref().unwrap();
    let summary = result.summary();
    let (lo, hi) = summary.phi_o_range;
    let coil = 99.0 * lo.abs().max(hi);
    assert!(coil > 2.0 * core::f64::consts::TAU, "{summary}");
    assert!(summary.path_entry_time.is_none(), "{summary}");
    assert!(summary.mean_along_track_speed.abs() < 0.02, "{summary}");
    assert!(summary.implausible_torque, "{summary}");
    let last = result.samples.last().unwrap();
    assert!(last.state.plant.q.iter().all(|x| x.is_finite()));
}

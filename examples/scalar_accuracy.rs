//! How accurate the single-precision (`f32`) build of the model and the controller is, against
//! the `f64` reference, on the paper's robot:
//! 1. forward dynamics in `f32` against `f64` at 200 states, by link-inertia ratio `J/(m l²)`
//!    and number of links (the thin-link refinement's threshold, `Real::REFINE_BELOW`, comes
//!    from this table);
//! 2. the control law in `f32` against `f64` at every output sample of the paper's run (300 s);
//! 3. the closed loop with the controller in `f32` (sampled at 1 kHz, torques held) on the `f64`
//!    plant, against the same loop with the controller in `f64`.
//!
//! Run: `cargo run --release --example scalar_accuracy`

use nalgebra::SVector;
use snakepf::{
    Compensator, Controller, ControllerState, PlantState, RobotParams, Scenario, Snake, rk4_step,
    run,
};

/// `v` rounded to single precision.
fn single<const K: usize>(v: &SVector<f64, K>) -> SVector<f32, K> {
    v.map(|x| x as f32)
}

/// `v` widened to double precision.
fn double<const K: usize>(v: &SVector<f32, K>) -> SVector<f64, K> {
    v.map(f64::from)
}

/// The largest `‖q̈_f32 − q̈_f64‖ / ‖q̈_f64‖` over 200 states and torques, for links of inertia
/// `ratio · m l²`.
fn forward_dynamics_error<const N: usize, const J: usize, const D: usize>(ratio: f64) -> f64 {
    let base = RobotParams::paper();
    let params = RobotParams {
        n_links: N,
        link_inertia: ratio * base.link_mass * base.half_length * base.half_length,
        ..base
    };
    let reference = Snake::<N, J, D, f64>::new(params).expect("valid robot");
    let single_model = Snake::<N, J, D, f32>::new(params).expect("valid robot");
    (0..200)
        .map(|k| {
            let q = SVector::<f64, D>::from_fn(|i, _| 0.6 * ((i * 7 + k * 13) as f64 * 0.37).sin());
            let qd = SVector::<f64, D>::from_fn(|i, _| 0.5 * ((i * 5 + k * 3) as f64 * 0.71).cos());
            let tau = SVector::<f64, J>::from_fn(|i, _| 0.2 * ((i + k) as f64 * 1.3).sin());
            let exact = reference.forward_dynamics(&q, &qd, &tau).expect("finite");
            let rounded = single_model
                .forward_dynamics(&single(&q), &single(&qd), &single(&tau))
                .expect("finite");
            (double(&rounded) - exact).norm() / exact.norm()
        })
        .fold(0.0, f64::max)
}

/// The `p`-quantile of `values` (sorted in place).
fn quantile(values: &mut [f64], p: f64) -> f64 {
    values.sort_by(f64::total_cmp);
    values[((values.len() - 1) as f64 * p).round() as usize]
}

/// The paper's loop with the controller sampled every `period` and its torques held, the plant
/// in `f64` integrated by RK4 at the same step; the controller computes in `T`. Returns the
/// times and lateral positions `p_y` of the run.
fn sampled_loop<T: snakepf::Real>(scenario: &Scenario<4, 3, 6>, period: f64) -> Vec<(f64, f64)> {
    let to_t = |x: f64| T::of(x);
    let plant = Snake::<4, 3, 6, f64>::new(scenario.robot).expect("valid robot");
    let mut controller = Controller::<4, 3, 6, T>::new(
        scenario.robot,
        scenario.controller,
        scenario.initial.compensator.cast(),
    )
    .expect("valid controller");
    let mut x = PlantState {
        q: scenario.initial.q,
        qd: scenario.initial.qd,
    };
    let steps = (scenario.simulation.duration / period).round() as usize;
    let mut trace = Vec::with_capacity(steps + 1);
    for k in 0..steps {
        let t = k as f64 * period;
        trace.push((t, x.q[5]));
        let output = controller
            .step(to_t(t), &x.q.map(to_t), &x.qd.map(to_t), to_t(period))
            .expect("the control step succeeds");
        let torques = output.torques.map(|v| v.to_f64());
        x = rk4_step(t, &x, period, |_, s| plant.plant_rate(s, &torques))
            .expect("the plant step succeeds");
    }
    trace.push((steps as f64 * period, x.q[5]));
    trace
}

fn main() {
    println!("1. forward dynamics, f32 against f64: largest relative error over 200 states");
    println!(
        "{:>14} {:>10} {:>10} {:>10}",
        "J/(m l^2)", "N = 4", "N = 10", "N = 20"
    );
    for ratio in [1.0 / 3.0, 0.32, 0.2, 0.1, 0.01, 0.001] {
        println!(
            "{ratio:>14.4} {:>10.2e} {:>10.2e} {:>10.2e}",
            forward_dynamics_error::<4, 3, 6>(ratio),
            forward_dynamics_error::<10, 9, 12>(ratio),
            forward_dynamics_error::<20, 19, 22>(ratio),
        );
    }

    let scenario = Scenario::<4, 3, 6>::paper();
    let reference_run = run(&scenario);
    reference_run
        .outcome
        .as_ref()
        .expect("the paper's run succeeds");
    let single_controller = Controller::<4, 3, 6, f32>::new(
        scenario.robot,
        scenario.controller,
        Compensator::<f32>::default(),
    )
    .expect("valid controller");
    let mut relative = Vec::new();
    let mut largest_absolute: f64 = 0.0;
    let mut sign_flips = 0;
    for sample in &reference_run.samples {
        let exact = &sample.output;
        let state = ControllerState::from(sample.state.compensator).cast::<f32>();
        let q = single(&sample.state.plant.q);
        let qd = single(&sample.state.plant.qd);
        let rounded = single_controller
            .evaluate(sample.t as f32, &q, &qd, &state)
            .expect("the f32 control step succeeds");
        let difference = (double(&rounded.torques) - exact.torques).amax();
        largest_absolute = largest_absolute.max(difference);
        relative.push(difference / exact.torques.amax());
        let flipped = exact
            .joint_surface
            .iter()
            .zip(rounded.joint_surface.iter())
            .any(|(a, b)| a.signum() != f64::from(*b).signum());
        let head_flipped = exact.head_surface.signum() != f64::from(rounded.head_surface).signum();
        sign_flips += usize::from(flipped || head_flipped);
    }
    let count = relative.len();
    println!(
        "\n2. control law, f32 against f64, at the {count} samples of the paper's {} s run",
        scenario.simulation.duration
    );
    println!(
        "   max|dpsi| / max|psi| per sample: median {:.2e}, 99th percentile {:.2e}, max {:.2e}",
        quantile(&mut relative, 0.5),
        quantile(&mut relative, 0.99),
        quantile(&mut relative, 1.0)
    );
    println!(
        "   largest torque difference {largest_absolute:.2e} N m; samples where a sliding \
         variable changed sign (sgn switches): {sign_flips}"
    );

    let period = 1e-3;
    let exact = sampled_loop::<f64>(&scenario, period);
    let rounded = sampled_loop::<f32>(&scenario, period);
    let gap = exact
        .iter()
        .zip(&rounded)
        .map(|(a, b)| (a.1 - b.1).abs())
        .fold(0.0, f64::max);
    let settled = |trace: &[(f64, f64)]| {
        trace
            .iter()
            .rev()
            .take_while(|(_, p_y)| p_y.abs() < 0.05)
            .last()
            .map_or(f64::NAN, |(t, _)| *t)
    };
    let last = |trace: &[(f64, f64)]| trace.last().map_or(f64::NAN, |(_, p_y)| *p_y);
    println!(
        "\n3. closed loop, controller sampled at {} Hz on the f64 plant (RK4, {period} s)",
        1.0 / period
    );
    println!(
        "{:>16} {:>22} {:>16}",
        "controller", "within 5 cm from t =", "final p_y, m"
    );
    for (name, trace) in [("f64", &exact), ("f32", &rounded)] {
        println!(
            "{name:>16} {:>20.1} s {:>16.2e}",
            settled(trace),
            last(trace)
        );
    }
    println!("   largest |p_y(f32) - p_y(f64)| over the run: {gap:.2e} m");
}

//! Fixed-step ODE integration over any state made of `f64` components, without allocation.

use crate::error::SnakeError;
use nalgebra::SVector;

/// A state an integrator can advance: a fixed collection of `f64` components that can be
/// combined componentwise. Rates (time derivatives) use the same type.
pub trait OdeState: Copy {
    /// Componentwise `f(self_i, other_i)`.
    fn zip_map(&self, other: &Self, f: impl FnMut(f64, f64) -> f64) -> Self;
    /// Folds `f` over the components, in a fixed order.
    fn fold(&self, init: f64, f: impl FnMut(f64, f64) -> f64) -> f64;

    /// `self + h · rate`.
    fn add_scaled(&self, rate: &Self, h: f64) -> Self {
        self.zip_map(rate, |x, r| x + h * r)
    }
    /// `true` when no component is NaN or infinite.
    fn is_finite(&self) -> bool {
        self.fold(1.0, |acc, x| if x.is_finite() { acc } else { 0.0 }) == 1.0
    }
}

/// The mechanical state `(q, q̇)` of the robot, each of length `N + 2`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantState<const D: usize> {
    /// Generalised coordinates `q = [φ; θ_N; p]`, rad and m.
    pub q: SVector<f64, D>,
    /// Generalised velocities `q̇`, rad/s and m/s.
    pub qd: SVector<f64, D>,
}

impl<const D: usize> OdeState for PlantState<D> {
    fn zip_map(&self, other: &Self, mut f: impl FnMut(f64, f64) -> f64) -> Self {
        Self {
            q: self.q.zip_map(&other.q, &mut f),
            qd: self.qd.zip_map(&other.qd, &mut f),
        }
    }
    fn fold(&self, init: f64, mut f: impl FnMut(f64, f64) -> f64) -> f64 {
        let acc = self.q.iter().fold(init, |a, &x| f(a, x));
        self.qd.iter().fold(acc, |a, &x| f(a, x))
    }
}

/// One classical Runge–Kutta (RK4) step of size `h` from `(t, x)` for `ẋ = rhs(t, x)`.
/// Errors from `rhs` (e.g. a failed factorisation) are passed through.
pub fn rk4_step<S: OdeState>(
    t: f64,
    x: &S,
    h: f64,
    mut rhs: impl FnMut(f64, &S) -> Result<S, SnakeError>,
) -> Result<S, SnakeError> {
    let k1 = rhs(t, x)?;
    let k2 = rhs(t + 0.5 * h, &x.add_scaled(&k1, 0.5 * h))?;
    let k3 = rhs(t + 0.5 * h, &x.add_scaled(&k2, 0.5 * h))?;
    let k4 = rhs(t + h, &x.add_scaled(&k3, h))?;
    Ok(x.add_scaled(&k1, h / 6.0)
        .add_scaled(&k2, h / 3.0)
        .add_scaled(&k3, h / 3.0)
        .add_scaled(&k4, h / 6.0))
}

impl<const N: usize, const J: usize, const D: usize> crate::model::Snake<N, J, D> {
    /// The plant's right-hand side `(q̇, q̈)` at state `x` under joint torques `ψ` (length
    /// `N − 1`), for the integrators.
    pub fn plant_rate(
        &self,
        x: &PlantState<D>,
        torques: &SVector<f64, J>,
    ) -> Result<PlantState<D>, SnakeError> {
        Ok(PlantState {
            q: x.qd,
            qd: self.forward_dynamics(&x.q, &x.qd, torques)?,
        })
    }
}

/// Error-control settings of the adaptive Dormand–Prince 5(4) integrator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances {
    /// Relative tolerance, `> 0`.
    pub rtol: f64,
    /// Absolute tolerance, `> 0`.
    pub atol: f64,
}

/// One Dormand–Prince 5(4) step of size `h` (Dormand & Prince 1980; the tableau of Hairer,
/// Nørsett & Wanner, *Solving ODEs I*, Table 5.2). Returns the fifth-order solution and the
/// scaled RMS error estimate (`<= 1` means the step meets `tol`).
pub fn dormand_prince_step<S: OdeState>(
    t: f64,
    x: &S,
    h: f64,
    tol: Tolerances,
    mut rhs: impl FnMut(f64, &S) -> Result<S, SnakeError>,
) -> Result<(S, f64), SnakeError> {
    const C: [f64; 6] = [1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
    const A2: [f64; 1] = [1.0 / 5.0];
    const A3: [f64; 2] = [3.0 / 40.0, 9.0 / 40.0];
    const A4: [f64; 3] = [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0];
    const A5: [f64; 4] = [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
    ];
    const A6: [f64; 5] = [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
    ];
    const B: [f64; 6] = [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ];
    // Fifth- minus fourth-order weights.
    const E: [f64; 7] = [
        71.0 / 57600.0,
        0.0,
        -71.0 / 16695.0,
        71.0 / 1920.0,
        -17253.0 / 339200.0,
        22.0 / 525.0,
        -1.0 / 40.0,
    ];
    let combine = |k: &[S], a: &[f64]| {
        k.iter()
            .zip(a)
            .fold(*x, |acc, (ki, ai)| acc.add_scaled(ki, h * ai))
    };
    let k1 = rhs(t, x)?;
    let k2 = rhs(t + C[0] * h, &combine(&[k1], &A2))?;
    let k3 = rhs(t + C[1] * h, &combine(&[k1, k2], &A3))?;
    let k4 = rhs(t + C[2] * h, &combine(&[k1, k2, k3], &A4))?;
    let k5 = rhs(t + C[3] * h, &combine(&[k1, k2, k3, k4], &A5))?;
    let k6 = rhs(t + C[4] * h, &combine(&[k1, k2, k3, k4, k5], &A6))?;
    let next = combine(&[k1, k2, k3, k4, k5, k6], &B);
    let k7 = rhs(t + C[5] * h, &next)?;
    let stages = [k1, k2, k3, k4, k5, k6, k7];
    let zero = x.zip_map(x, |_, _| 0.0);
    let error = stages
        .iter()
        .zip(E)
        .fold(zero, |acc, (k, e)| acc.add_scaled(k, h * e));
    let scale = x.zip_map(&next, |a, b| {
        tol.atol + tol.rtol * libm::fmax(libm::fabs(a), libm::fabs(b))
    });
    let ratio = error.zip_map(&scale, |e, s| (e / s) * (e / s));
    let count = x.fold(0.0, |n, _| n + 1.0);
    Ok((next, libm::sqrt(ratio.fold(0.0, |acc, r| acc + r) / count)))
}

/// Dormand–Prince 5(4) with step-size control (safety factor 0.9, growth in `[0.2, 5]`): the
/// state of the step size between calls, and the rule that changes it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveStepper {
    tolerances: Tolerances,
    min_step: f64,
    max_step: f64,
    step: f64,
}

impl AdaptiveStepper {
    /// A stepper that tries `first_step` first and keeps its steps in `[min_step, max_step]`
    /// (s); all three `> 0` (validated by the caller's configuration).
    pub const fn new(
        tolerances: Tolerances,
        min_step: f64,
        max_step: f64,
        first_step: f64,
    ) -> Self {
        Self {
            tolerances,
            min_step,
            max_step,
            step: first_step,
        }
    }

    /// One attempted step from `(t, x)` that does not pass `until` (s). Returns the new state
    /// and time if the step met the tolerances, `None` if it was rejected (the next attempt is
    /// shorter), and [`SnakeError::Diverged`] when the step size falls below `min_step`.
    pub fn step<S: OdeState>(
        &mut self,
        t: f64,
        x: &S,
        until: f64,
        rhs: impl FnMut(f64, &S) -> Result<S, SnakeError>,
    ) -> Result<Option<(S, f64)>, SnakeError> {
        let remaining = until - t;
        let h = self.step.min(remaining);
        let (candidate, error) = dormand_prince_step(t, x, h, self.tolerances, rhs)?;
        let accepted = error <= 1.0 && candidate.is_finite();
        let factor = if error.is_finite() && error > 0.0 {
            (0.9 * libm::pow(error, -0.2)).clamp(0.2, 5.0)
        } else if error == 0.0 {
            5.0
        } else {
            0.2
        };
        // A step clipped to reach an event does not shrink the steps that follow it.
        let base = if accepted && h >= remaining {
            self.step.max(h)
        } else {
            h
        };
        self.step = (base * factor).min(self.max_step);
        let reached = if h >= remaining { until } else { t + h };
        if self.step < self.min_step {
            return Err(SnakeError::Diverged {
                time: if accepted { reached } else { t },
                quantity: "adaptive step size (below simulation.integrator.dormand_prince.min_step)",
                value: self.step,
            });
        }
        Ok(accepted.then_some((candidate, reached)))
    }
}

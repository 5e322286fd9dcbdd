//! ODE integration (RK4, adaptive Dormand–Prince) over any state made of real components
//! (`f64` by default, any [`Real`]), without allocation for a state of fixed size.

use crate::error::SnakeError;
use crate::real::Real;
use nalgebra::allocator::Allocator;
use nalgebra::{Const, DefaultAllocator, Dim, OVector};

/// A state an integrator can advance: a fixed collection of components of the scalar `T`
/// (`f64` unless said) that can be combined componentwise. Rates (time derivatives) use the
/// same type; time and step sizes are `T` too. A fixed-size state is `Copy` (its clones are
/// copies); a run-time-sized one clones its heap storage.
pub trait OdeState<T: Real = f64>: Clone {
    /// Componentwise `f(self_i, other_i)`.
    fn zip_map(&self, other: &Self, f: impl FnMut(T, T) -> T) -> Self;
    /// Folds `f` over the components, in a fixed order.
    fn fold(&self, init: T, f: impl FnMut(T, T) -> T) -> T;

    /// `self + h · rate`.
    fn add_scaled(&self, rate: &Self, h: T) -> Self {
        self.zip_map(rate, |x, r| x + h * r)
    }
    /// `true` when no component is NaN or infinite.
    fn is_finite(&self) -> bool {
        self.fold(
            T::one(),
            |acc, x| if x.is_finite() { acc } else { T::zero() },
        ) == T::one()
    }
}

/// The mechanical state `(q, q̇)` of the robot, each of length `D = N + 2`: fixed at compile
/// time ([`PlantState`], on the stack and `Copy`) or at run time ([`DynPlantState`], with the
/// `alloc` feature).
#[derive(Debug, Clone, PartialEq)]
pub struct MechanicalState<D: Dim, T: Real = f64>
where
    DefaultAllocator: Allocator<D>,
{
    /// Generalised coordinates `q = [φ; θ_N; p]`, rad and m.
    pub q: OVector<T, D>,
    /// Generalised velocities `q̇`, rad/s and m/s.
    pub qd: OVector<T, D>,
}

/// The mechanical state of a robot of `D − 2` links fixed at compile time.
pub type PlantState<const D: usize, T = f64> = MechanicalState<Const<D>, T>;

/// The mechanical state of a robot whose number of links is chosen at run time.
#[cfg(feature = "alloc")]
pub type DynPlantState<T = f64> = MechanicalState<nalgebra::Dyn, T>;

impl<T: Real, const D: usize> Copy for PlantState<D, T> {}

impl<T: Real, D: Dim> OdeState<T> for MechanicalState<D, T>
where
    DefaultAllocator: Allocator<D>,
{
    fn zip_map(&self, other: &Self, mut f: impl FnMut(T, T) -> T) -> Self {
        Self {
            q: self.q.zip_map(&other.q, &mut f),
            qd: self.qd.zip_map(&other.qd, &mut f),
        }
    }
    fn fold(&self, init: T, mut f: impl FnMut(T, T) -> T) -> T {
        let acc = self.q.iter().fold(init, |a, &x| f(a, x));
        self.qd.iter().fold(acc, |a, &x| f(a, x))
    }
}

/// One classical Runge–Kutta (RK4) step of size `h` from `(t, x)` for `ẋ = rhs(t, x)`.
/// Errors from `rhs` (e.g. a failed factorisation) are passed through.
pub fn rk4_step<T: Real, S: OdeState<T>>(
    t: T,
    x: &S,
    h: T,
    mut rhs: impl FnMut(T, &S) -> Result<S, SnakeError>,
) -> Result<S, SnakeError> {
    let half = T::of(0.5) * h;
    let k1 = rhs(t, x)?;
    let k2 = rhs(t + half, &x.add_scaled(&k1, half))?;
    let k3 = rhs(t + half, &x.add_scaled(&k2, half))?;
    let k4 = rhs(t + h, &x.add_scaled(&k3, h))?;
    let (sixth, third) = (h / T::of(6.0), h / T::of(3.0));
    Ok(x.add_scaled(&k1, sixth)
        .add_scaled(&k2, third)
        .add_scaled(&k3, third)
        .add_scaled(&k4, sixth))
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
pub fn dormand_prince_step<T: Real, S: OdeState<T>>(
    t: T,
    x: &S,
    h: T,
    tol: Tolerances,
    mut rhs: impl FnMut(T, &S) -> Result<S, SnakeError>,
) -> Result<(S, T), SnakeError> {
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
    let combine = |k: &[&S], a: &[f64]| {
        k.iter().zip(a).fold(x.clone(), |acc, (ki, &ai)| {
            acc.add_scaled(ki, h * T::of(ai))
        })
    };
    let k1 = rhs(t, x)?;
    let at = |c: f64| t + T::of(c) * h;
    let k2 = rhs(at(C[0]), &combine(&[&k1], &A2))?;
    let k3 = rhs(at(C[1]), &combine(&[&k1, &k2], &A3))?;
    let k4 = rhs(at(C[2]), &combine(&[&k1, &k2, &k3], &A4))?;
    let k5 = rhs(at(C[3]), &combine(&[&k1, &k2, &k3, &k4], &A5))?;
    let k6 = rhs(at(C[4]), &combine(&[&k1, &k2, &k3, &k4, &k5], &A6))?;
    let next = combine(&[&k1, &k2, &k3, &k4, &k5, &k6], &B);
    let k7 = rhs(at(C[5]), &next)?;
    let stages = [&k1, &k2, &k3, &k4, &k5, &k6, &k7];
    let zero = x.zip_map(x, |_, _| T::zero());
    let error = stages
        .iter()
        .zip(E)
        .fold(zero, |acc, (k, e)| acc.add_scaled(k, h * T::of(e)));
    let (atol, rtol) = (T::of(tol.atol), T::of(tol.rtol));
    let scale = x.zip_map(&next, |a, b| atol + rtol * a.abs().max(b.abs()));
    let ratio = error.zip_map(&scale, |e, s| (e / s) * (e / s));
    let count = x.fold(T::zero(), |n, _| n + T::one());
    Ok((
        next,
        (ratio.fold(T::zero(), |acc, r| acc + r) / count).sqrt(),
    ))
}

/// Dormand–Prince 5(4) with step-size control (safety factor 0.9, growth in `[0.2, 5]`): the
/// state of the step size between calls, and the rule that changes it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveStepper<T = f64> {
    tolerances: Tolerances,
    min_step: T,
    max_step: T,
    step: T,
}

impl<T: Real> AdaptiveStepper<T> {
    /// A stepper that tries `first_step` first and keeps its steps in `[min_step, max_step]`
    /// (s); all three `> 0` (validated by the caller's configuration).
    pub const fn new(tolerances: Tolerances, min_step: T, max_step: T, first_step: T) -> Self {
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
    pub fn step<S: OdeState<T>>(
        &mut self,
        t: T,
        x: &S,
        until: T,
        rhs: impl FnMut(T, &S) -> Result<S, SnakeError>,
    ) -> Result<Option<(S, T)>, SnakeError> {
        let remaining = until - t;
        let h = self.step.min(remaining);
        let (candidate, error) = dormand_prince_step(t, x, h, self.tolerances, rhs)?;
        let accepted = error <= T::one() && candidate.is_finite();
        let (shrink, grow) = (T::of(0.2), T::of(5.0));
        let factor = if error.is_finite() && error > T::zero() {
            (T::of(0.9) * Real::pow(error, T::of(-0.2))).clamp(shrink, grow)
        } else if error == T::zero() {
            grow
        } else {
            shrink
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
                time: if accepted { reached } else { t }.to_f64(),
                quantity: "adaptive step size (below simulation.integrator.dormand_prince.min_step)",
                value: self.step.to_f64(),
            });
        }
        Ok(accepted.then_some((candidate, reached)))
    }
}

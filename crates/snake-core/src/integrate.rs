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

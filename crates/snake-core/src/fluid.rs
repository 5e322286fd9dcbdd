//! Water: the underwater snake robot's fluid forces (Kelasidi, Pettersen, Liljebäck, Gravdahl,
//! "Locomotion efficiency of underwater snake robots", IEEE Robotics & Automation Magazine
//! 23(1), 2016, eqs. (5)–(9)), as a [`LinkForceModel`] (docs/model.md §11).
//!
//! On link `i`, with tangent `t_i`, normal `n_i`, centre-of-mass velocity `v_i`, acceleration
//! `a_i`, angular rate `θ̇_i`, and `V` the current (constant, global frame), the link-frame
//! components of the velocity *relative to the water* are `v_t = t_i·(v_i − V)`,
//! `v_n = n_i·(v_i − V)`, and the fluid puts on the link
//! - drag: `f_t = −c_t v_t − c_t2 v_t|v_t|` along the link, `f_n = −c_n v_n − c_n2 v_n|v_n|`
//!   across it;
//! - added mass across the link: `−μ_n n_i (n_i·a_i + θ̇_i t_i·V)`;
//! - a torque: `τ_i = −λ1 θ̈_i − λ2 θ̇_i − λ3 θ̇_i|θ̇_i|`.
//!
//! The parts proportional to an acceleration (`μ_n`, `λ1`) are an [`AddedInertia`]
//! (`diag(0, μ_n)` and `λ1`) that forward dynamics moves to the left-hand side and solves in
//! `O(N)`; the rest are wrenches. The added-mass term is Kelasidi's: its `θ̇_i t_i·V` part is
//! not the rate of change of a fluid momentum, so the robot's kinetic energy plus the added
//! mass's has no balance with the drag's power in a current; none is claimed.

use crate::error::SnakeError;
use crate::links::{Links, PerLink};
use crate::loads::{AddedInertia, LinkForceModel, LinkKinematics, LinkWrenches};
use crate::real::Real;
use crate::validate::{check_each, check_finite, check_non_negative, check_positive};
use nalgebra::Vector2;
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// Drag coefficients of a link, along (`ct`) and across (`cn`) it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(deny_unknown_fields)
)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
pub struct DragCoefficients {
    /// Along the link, `>= 0`: N s/m for the linear drag, N s²/m² for the quadratic one.
    /// Required in its table.
    pub ct: f64,
    /// Across the link, `>= 0`: N s/m for the linear drag, N s²/m² for the quadratic one.
    /// Required in its table.
    pub cn: f64,
}

/// The drag of a link: linear in the relative velocity, and optionally quadratic.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(deny_unknown_fields)
)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
pub struct Drag {
    /// `c_t`, `c_n`, N s/m: `f = −(c_t v_t, c_n v_n)`. Required.
    pub linear: DragCoefficients,
    /// `c_t2`, `c_n2`, N s²/m²: `f = −(c_t2 v_t|v_t|, c_n2 v_n|v_n|)`. Default zero.
    #[cfg_attr(feature = "serde", serde(default))]
    pub quadratic: DragCoefficients,
}

/// The fluid's torque on a link: `τ = −λ1 θ̈ − λ2 θ̇ − λ3 θ̇|θ̇|`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(default, deny_unknown_fields)
)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
pub struct FluidTorque {
    /// `λ1`, kg m², `>= 0`: rotational added inertia. Default 0.
    pub added_inertia: f64,
    /// `λ2`, N m s, `>= 0`: linear rotational drag. Default 0.
    pub linear: f64,
    /// `λ3`, N m s², `>= 0`: quadratic rotational drag. Default 0.
    pub quadratic: f64,
}

/// The water a swimming robot moves in (module documentation): every link alike.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(Serialize, Deserialize),
    serde(deny_unknown_fields)
)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
pub struct Fluid {
    /// The drag on a link. Required.
    pub drag: Drag,
    /// `μ_n`, kg, `>= 0`: the added mass across a link. Default 0.
    #[cfg_attr(feature = "serde", serde(default))]
    pub added_mass: f64,
    /// The torque on a link. Default: none.
    #[cfg_attr(feature = "serde", serde(default))]
    pub torque: FluidTorque,
    /// The current `V = (V_x, V_y)`, m/s, global frame, constant. Default: still water.
    #[cfg_attr(feature = "serde", serde(default))]
    pub current: [f64; 2],
}

/// The shape and the water of [`Fluid::of_elliptic_links`]: links of elliptic cross-section.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EllipticLinks {
    /// Half the link's length `l`, m, `> 0`.
    pub half_length: f64,
    /// The cross-section's semi-axes `(a, b)`, m, `> 0`: `a` across the link in the plane of
    /// motion, `b` out of it.
    pub semi_axes: (f64, f64),
    /// The water's density `ρ`, kg/m³, `> 0` (1000 for fresh water).
    pub density: f64,
    /// The skin-friction coefficient `C_f` (0.03 in the papers).
    pub skin_friction: f64,
    /// The drag coefficient across the link `C_D` (2 in the papers).
    pub drag: f64,
    /// The added-mass coefficient `C_A` (1 in the papers).
    pub added_mass: f64,
    /// The rotational added-mass coefficient `C_M` (1 in the papers).
    pub rotational_added_mass: f64,
}

impl EllipticLinks {
    /// Links of half-length `half_length` and semi-axes `semi_axes` in fresh water with the
    /// papers' coefficients (`ρ = 1000`, `C_f = 0.03`, `C_D = 2`, `C_A = C_M = 1`).
    pub const fn in_water(half_length: f64, semi_axes: (f64, f64)) -> Self {
        Self {
            half_length,
            semi_axes,
            density: 1000.0,
            skin_friction: 0.03,
            drag: 2.0,
            added_mass: 1.0,
            rotational_added_mass: 1.0,
        }
    }
}

impl Fluid {
    /// The coefficients of links of elliptic cross-section (Kelasidi et al. 2016, after
    /// Taylor's and Morison's formulas), still water, the same `c_t`, `c_n` for the linear and
    /// the quadratic drag as the papers take them:
    /// `c_t = ½ρπC_f (a+b)/2 · 2l`, `c_n = ½ρC_D 2a · 2l`, `μ_n = ρπC_A a² · 2l`,
    /// `λ1 = ρπC_M (a²−b²)² l³/12`, `λ2 = ρπC_f (a+b) l³/6`, `λ3 = ρπC_f (a+b) l⁴/8`.
    ///
    /// # Example
    /// Kelasidi's robot: `l = 0.07` m, `(a, b) = (0.03, 0.05)` m:
    /// ```
    /// use snake_core::fluid::{EllipticLinks, Fluid};
    /// let water = Fluid::of_elliptic_links(&EllipticLinks::in_water(0.07, (0.03, 0.05)))?;
    /// assert!((water.drag.linear.ct - 0.2639).abs() < 1e-4);
    /// assert!((water.drag.linear.cn - 8.4).abs() < 1e-12);
    /// assert!((water.added_mass - 0.3958).abs() < 1e-4);
    /// # Ok::<(), snake_core::SnakeError>(())
    /// ```
    pub fn of_elliptic_links(links: &EllipticLinks) -> Result<Self, SnakeError> {
        check_positive("half_length", links.half_length)?;
        check_positive("semi_axes[0]", links.semi_axes.0)?;
        check_positive("semi_axes[1]", links.semi_axes.1)?;
        check_positive("density", links.density)?;
        check_non_negative("C_f", links.skin_friction)?;
        check_non_negative("C_D", links.drag)?;
        check_non_negative("C_A", links.added_mass)?;
        check_non_negative("C_M", links.rotational_added_mass)?;
        Ok(links.coefficients())
    }

    /// Checks every coefficient finite and `>= 0` and the current finite; errors name
    /// `robot.fluid.<field>`.
    pub fn validate(&self) -> Result<(), SnakeError> {
        self.validate_as(&FieldNames::ROBOT)
    }

    /// [`Fluid::validate`] of the water a controller believes in (`controller.nominal_fluid`):
    /// the controller does not know the current, so a current other than zero is an error too;
    /// errors name `controller.nominal_fluid.<field>`.
    pub fn validate_nominal(&self) -> Result<(), SnakeError> {
        self.validate_as(&FieldNames::NOMINAL)?;
        if self.current != [0.0, 0.0] {
            let index = usize::from(self.current[0] == 0.0);
            return Err(SnakeError::InvalidParameter {
                field: FieldNames::NOMINAL.current,
                index: Some(index),
                value: self.current[index],
                reason: "the controller does not know the current: leave it out of its nominal \
                         fluid (the integral line-of-sight guidance removes its offset)",
            });
        }
        Ok(())
    }

    fn validate_as(&self, names: &FieldNames) -> Result<(), SnakeError> {
        let drag = &self.drag;
        check_non_negative(names.linear_ct, drag.linear.ct)?;
        check_non_negative(names.linear_cn, drag.linear.cn)?;
        check_non_negative(names.quadratic_ct, drag.quadratic.ct)?;
        check_non_negative(names.quadratic_cn, drag.quadratic.cn)?;
        check_non_negative(names.added_mass, self.added_mass)?;
        let torque = &self.torque;
        check_non_negative(names.added_inertia, torque.added_inertia)?;
        check_non_negative(names.torque_linear, torque.linear)?;
        check_non_negative(names.torque_quadratic, torque.quadratic)?;
        check_each(names.current, &self.current, check_finite)
    }
}

impl EllipticLinks {
    /// The coefficients of [`Fluid::of_elliptic_links`], of links already checked.
    pub(crate) fn coefficients(&self) -> Fluid {
        let EllipticLinks {
            half_length: l,
            semi_axes: (a, b),
            density: rho,
            skin_friction: c_f,
            drag: c_d,
            added_mass: c_a,
            rotational_added_mass: c_m,
        } = *self;
        let pi = core::f64::consts::PI;
        let drag = DragCoefficients {
            ct: 0.5 * rho * pi * c_f * (a + b) / 2.0 * 2.0 * l,
            cn: 0.5 * rho * c_d * 2.0 * a * 2.0 * l,
        };
        let l3 = l * l * l;
        let squares = a * a - b * b;
        Fluid {
            drag: Drag {
                linear: drag,
                quadratic: drag,
            },
            added_mass: rho * pi * c_a * a * a * 2.0 * l,
            torque: FluidTorque {
                added_inertia: rho * pi * c_m * squares * squares * l3 / 12.0,
                linear: rho * pi * c_f * (a + b) * l3 / 6.0,
                quadratic: rho * pi * c_f * (a + b) * l3 * l / 8.0,
            },
            current: [0.0, 0.0],
        }
    }
}

/// The dotted names of a fluid's fields where it appears in a scenario.
struct FieldNames {
    linear_ct: &'static str,
    linear_cn: &'static str,
    quadratic_ct: &'static str,
    quadratic_cn: &'static str,
    added_mass: &'static str,
    added_inertia: &'static str,
    torque_linear: &'static str,
    torque_quadratic: &'static str,
    current: &'static str,
}

/// [`FieldNames`] under the table `$at`.
macro_rules! field_names {
    ($at:literal) => {
        FieldNames {
            linear_ct: concat!($at, ".drag.linear.ct"),
            linear_cn: concat!($at, ".drag.linear.cn"),
            quadratic_ct: concat!($at, ".drag.quadratic.ct"),
            quadratic_cn: concat!($at, ".drag.quadratic.cn"),
            added_mass: concat!($at, ".added_mass"),
            added_inertia: concat!($at, ".torque.added_inertia"),
            torque_linear: concat!($at, ".torque.linear"),
            torque_quadratic: concat!($at, ".torque.quadratic"),
            current: concat!($at, ".current"),
        }
    };
}

impl FieldNames {
    const ROBOT: Self = field_names!("robot.fluid");
    const NOMINAL: Self = field_names!("controller.nominal_fluid");
}

impl<T: Real, N: Links> LinkForceModel<N, T> for Fluid {
    fn add_wrenches(&self, links: &LinkKinematics<'_, N, T>, wrenches: &mut LinkWrenches<N, T>) {
        let (linear, quadratic) = (self.drag.linear, self.drag.quadratic);
        let (ct, cn) = (T::of(linear.ct), T::of(linear.cn));
        let (ct2, cn2) = (T::of(quadratic.ct), T::of(quadratic.cn));
        let mu_n = T::of(self.added_mass);
        let (lambda2, lambda3) = (T::of(self.torque.linear), T::of(self.torque.quadratic));
        let current = Vector2::new(T::of(self.current[0]), T::of(self.current[1]));
        for i in 0..links.n_links() {
            let (t, n) = (links.tangent(i), links.normal(i));
            let w = links.angular_velocity(i);
            let relative = links.velocity(i) - current;
            let (vt, vn) = (t.dot(&relative), n.dot(&relative));
            let along = -(ct * vt + ct2 * vt * vt.abs());
            let across = -(cn * vn + cn2 * vn * vn.abs()) - mu_n * w * t.dot(&current);
            wrenches.add_at_centre(i, t * along + n * across);
            wrenches.add_torque(i, -(lambda2 * w + lambda3 * w * w.abs()));
        }
    }

    fn added_inertia(
        &self,
        links: &LinkKinematics<'_, N, T>,
    ) -> Option<PerLink<N, AddedInertia<T>>> {
        let (mu_n, lambda1) = (self.added_mass, self.torque.added_inertia);
        (mu_n != 0.0 || lambda1 != 0.0).then(|| {
            links
                .links()
                .array(|_| AddedInertia::normal(T::of(mu_n), T::of(lambda1)))
        })
    }
}

//! `snakepf_rs.World`: obstacles and the contact law between them and the links (the
//! scenario's `world` section, docs/model.md §12).

use crate::errors::{scenario_err, type_err};
use crate::robot::Robot;
use crate::scenario::to_json;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde_json::Value;

/// A world of fixed obstacles and the contact law between them and the robot's links.
///
/// ``obstacles``: a list of pegs ``{"circle": {"center": [x, y], "radius": R}}`` and walls
/// ``{"segment": {"from": [x, y], "to": [x, y]}}`` (m, global frame; a channel or pipe is two
/// walls). ``contact``: a dict of the contact law's fields, each optional: ``stiffness``
/// (N/m^p, default 1e6), ``exponent`` (p, default 1.5, Hertz), ``dissipation`` (s/m, default
/// 2, Hunt and Crossley), ``friction`` (μ, default 0.2), ``smoothing`` (m/s, default 0.05, the
/// slip speed over which friction rises), ``link_radius`` (m, default 0.03, the links'
/// half-width) and ``points_per_link`` (default 5, contact circles per link, >= 2). A bad
/// world raises ``ConfigError`` naming the field (``world.obstacles[1].segment.to``).
///
/// Put it in a scenario as its ``"world"`` entry (the World itself or ``world.to_dict()``):
/// ``simulate`` then runs among the obstacles and its result has ``contact_force``.
#[pyclass(module = "snakepf_rs", frozen)]
pub(crate) struct World {
    pub(crate) world: snakepf::World,
}

impl World {
    /// The world as its JSON value, every default filled in.
    pub(crate) fn json(&self) -> Value {
        // A validated world of finite floats always serialises.
        serde_json::to_value(&self.world).unwrap_or_default()
    }
}

#[pymethods]
impl World {
    #[new]
    #[pyo3(signature = (obstacles = None, contact = None))]
    fn new(
        obstacles: Option<&Bound<'_, PyAny>>,
        contact: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let mut document = serde_json::Map::new();
        if let Some(obstacles) = obstacles.filter(|o| !o.is_none()) {
            document.insert("obstacles".into(), to_json(obstacles, "world.obstacles")?);
        }
        if let Some(contact) = contact.filter(|c| !c.is_none()) {
            if !contact.is_instance_of::<PyDict>() {
                return Err(type_err(
                    "world.contact",
                    "a dict of the contact law's fields",
                    contact,
                ));
            }
            document.insert("contact".into(), to_json(contact, "world.contact")?);
        }
        let world =
            snakepf::io::world_from_json_value(Value::Object(document)).map_err(scenario_err)?;
        Ok(Self { world })
    }

    /// The world as a dict (``{"obstacles": [...], "contact": {...}}``, every default filled
    /// in): what a scenario's ``"world"`` entry holds.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        py.import("json")?
            .call_method1("loads", (self.json().to_string(),))
    }

    /// The number of obstacles.
    fn __len__(&self) -> usize {
        self.world.obstacles.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "World({} obstacles, contact={})",
            self.world.obstacles.len(),
            serde_json::to_string(&self.world.contact).unwrap_or_default()
        )
    }

    /// The contact wrenches this world puts on `robot`'s links at the state ``(q, qd)``:
    /// ``(forces, torques)``, ``forces`` ``(N, 2)`` (N, global frame, at each link's centre of
    /// mass) and ``torques`` ``(N,)`` (N m, about it, counter-clockwise positive). What
    /// ``robot.forward_dynamics(..., world=self)`` adds to the ground's forces.
    fn link_wrenches<'py>(
        &self,
        py: Python<'py>,
        robot: &Robot,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<crate::robot::Wrenches<'py>> {
        robot.model().contact_wrenches(py, &self.world, q, qd)
    }
}

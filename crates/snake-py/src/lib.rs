//! `snakepf_rs._snakepf_rs`: the compiled half of the `snakepf_rs` Python package.
//!
//! Thin adapters only: each function converts its arguments, calls the core, and converts the
//! result back; the number of links is dispatched at run time (`2..=20`) onto the
//! monomorphised core (see `dispatch`), and a `Robot` of more links runs the run-time-sized one. The pure-Python package (`python/snakepf_rs`) adds the
//! result type, the error classes, plotting and the CLI.

mod controller;
mod convert;
mod dispatch;
mod environment;
mod errors;
mod interrupt;
mod robot;
mod scenario;
mod simulation;
mod team;
mod vector_environment;
mod world;

use pyo3::prelude::*;

/// The extension's Rust allocations (the run-time-sized core's vectors above all) go through
/// mimalloc rather than the C library's `malloc`: NumPy's arrays keep NumPy's allocator.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

#[pymodule]
mod _snakepf_rs {
    #[pymodule_export]
    use super::controller::Controller;
    #[pymodule_export]
    use super::environment::Environment;
    #[pymodule_export]
    use super::robot::{Robot, fluid_coefficients, rollout, step};
    #[pymodule_export]
    use super::scenario::{
        paper_scenario_json, path_points, preset_scenario_json, scenario_schema_json,
        scenario_to_toml_text, scenario_toml_to_json, validate_scenario_json,
    };
    #[pymodule_export]
    use super::simulation::{simulate_batch_raw, simulate_raw};
    #[pymodule_export]
    use super::vector_environment::VectorEnvironment;
    #[pymodule_export]
    use super::world::World;

    use pyo3::prelude::*;

    #[pymodule_init]
    fn init(m: &Bound<'_, PyModule>) -> PyResult<()> {
        m.add("__version__", env!("CARGO_PKG_VERSION"))?;
        m.add("MIN_LINKS", *super::dispatch::LINKS.start())?;
        m.add("MAX_LINKS", *super::dispatch::LINKS.end())?;
        let presets: Vec<_> = snakepf::PRESETS
            .iter()
            .chain(&snakepf::WORLD_PRESETS)
            .collect();
        m.add("PRESETS", presets)?;
        // The per-sample series of a run, in order: `(name, shape, column stem, step key)`
        // (`snakepf::Series`), read by the Python result and its writers.
        // Then the normal contact force on each link (`(T, N)`, zeros without obstacles),
        // computed from the run's world rather than from a sample alone.
        let mut series: Vec<_> = snakepf::Series::ALL
            .iter()
            .map(|s| (s.name(), s.shape().name(), s.column_stem(), s.step_key()))
            .collect();
        series.push(("contact_force", "links", Some("contact_force"), None));
        m.add("SERIES", series)?;
        // The learning environment's configuration defaults, as JSON text: the Gymnasium
        // classes' keyword defaults read it.
        let defaults = snakepf::io::environment_to_json(&snakepf::EnvironmentConfig::default())
            .map_err(super::errors::scenario_err)?;
        m.add("ENVIRONMENT_DEFAULTS", defaults)?;
        Ok(())
    }
}

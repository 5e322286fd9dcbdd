//! `snakepf_rs._snakepf_rs`: the compiled half of the `snakepf_rs` Python package.
//!
//! Thin adapters only: each function converts its arguments, calls the core, and converts the
//! result back; the number of links is dispatched at run time (`2..=20`) onto the
//! monomorphised core (see `dispatch`). The pure-Python package (`python/snakepf_rs`) adds the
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

use pyo3::prelude::*;

#[pymodule]
mod _snakepf_rs {
    #[pymodule_export]
    use super::controller::Controller;
    #[pymodule_export]
    use super::environment::{Environment, VectorEnvironment};
    #[pymodule_export]
    use super::robot::{Robot, rollout, step};
    #[pymodule_export]
    use super::scenario::{
        paper_scenario_json, path_points, preset_scenario_json, scenario_schema_json,
        scenario_to_toml_text, scenario_toml_to_json, validate_scenario_json,
    };
    #[pymodule_export]
    use super::simulation::{simulate_batch_raw, simulate_raw};

    use pyo3::prelude::*;

    #[pymodule_init]
    fn init(m: &Bound<'_, PyModule>) -> PyResult<()> {
        m.add("__version__", env!("CARGO_PKG_VERSION"))?;
        m.add("MIN_LINKS", *super::dispatch::LINKS.start())?;
        m.add("MAX_LINKS", *super::dispatch::LINKS.end())?;
        Ok(())
    }
}

"""snakepf_rs: sliding-mode path following of planar snake robots, in Rust, from Python.

>>> import snakepf_rs as sp
>>> robot = sp.Robot(n_links=4, link_mass=0.5, half_length=0.1, link_inertia=0.0016, ct=1.0, cn=10.0)
>>> robot.n_dof
6
>>> result = sp.simulate(sp.paper_scenario())     # doctest: +SKIP
"""

from snakepf_rs._errors import ConfigError, NumericalError, SimulationError, SimulationInterrupted, SnakeError
from snakepf_rs._snakepf_rs import MAX_LINKS, MIN_LINKS, Controller, Robot, World, __version__, fluid_coefficients, rollout, step
from snakepf_rs._api import (
    PRESETS,
    Scenario,
    SimulationResult,
    load_scenario,
    paper_scenario,
    path_points,
    preset_scenario,
    save_scenario,
    scenario_schema,
    scenario_to_toml,
    simulate,
    simulate_batch,
    validate_scenario,
)
from snakepf_rs.identify import identify_ground
from snakepf_rs.studies import SweepResult, sweep

__all__ = [
    "MAX_LINKS",
    "MIN_LINKS",
    "PRESETS",
    "ConfigError",
    "NumericalError",
    "Controller",
    "Robot",
    "World",
    "Scenario",
    "SimulationError",
    "SimulationInterrupted",
    "SimulationResult",
    "SnakeError",
    "SweepResult",
    "__version__",
    "fluid_coefficients",
    "identify_ground",
    "load_scenario",
    "paper_scenario",
    "path_points",
    "preset_scenario",
    "rollout",
    "save_scenario",
    "scenario_schema",
    "scenario_to_toml",
    "simulate",
    "simulate_batch",
    "step",
    "sweep",
    "validate_scenario",
]

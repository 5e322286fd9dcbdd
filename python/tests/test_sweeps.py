"""Batch runs in Rust threads, and sweeps on dask.distributed."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

import snakepf_rs as sp

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def load_example(name: str):
    sys.path.insert(0, str(EXAMPLES))
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def short(n_links: int = 4, duration: float = 5.0, cn: float = 20.0) -> dict:
    scenario = sp.paper_scenario(n_links)
    scenario["simulation"]["duration"] = duration
    scenario["robot"]["cn"] = cn
    return scenario


def test_batch_equals_sequential_runs_in_order_with_mixed_sizes() -> None:
    scenarios = [short(4, cn=10.0), short(7), short(4, cn=40.0), short(2)]
    expected = [sp.simulate(s) for s in scenarios]
    for threads in (1, 2, None):
        results = sp.simulate_batch(scenarios, threads=threads)
        assert [r.n_links for r in results] == [4, 7, 4, 2]
        for got, want in zip(results, expected):
            assert np.array_equal(got.q, want.q) and got.summary() == want.summary()


def test_batch_progress_and_errors() -> None:
    scenarios = [short(duration=2.0) for _ in range(5)]
    calls = []
    sp.simulate_batch(scenarios, threads=2, progress=lambda done, total: calls.append((done, total)), chunk_size=2)
    assert calls == [(1, 5), (2, 5), (3, 5), (4, 5), (5, 5)], "one report per finished scenario"

    diverging = short(duration=10.0)
    diverging["controller"]["joint_control"]["k"] = [1e6] * 3
    diverging["controller"]["joint_control"]["gamma"] = [1e6] * 3
    diverging["simulation"]["integrator"] = {"rk4": {"step": 0.05}}
    batch = [short(duration=2.0), diverging, short(duration=2.0)]
    with pytest.raises(sp.SimulationError) as info:
        sp.simulate_batch(batch)
    assert info.value.result is not None
    returned = sp.simulate_batch(batch, errors="return")
    assert isinstance(returned[1], sp.SimulationError) and returned[1].time > 0
    assert isinstance(returned[0], sp.SimulationResult) and isinstance(returned[2], sp.SimulationResult)


def test_batch_validates_everything_first() -> None:
    bad = short()
    bad["robot"]["link_mass"] = -1.0
    with pytest.raises(sp.ConfigError) as info:
        sp.simulate_batch([short(), bad])
    assert "scenarios[1]" in str(info.value) and info.value.field == "robot.link_mass"
    with pytest.raises(sp.ConfigError):
        sp.simulate_batch([short()], threads=0)


def test_friction_sweep_example_runs() -> None:
    example = load_example("friction_sweep")
    over = example.friction_grid([0.5, 2.0], [1.0, 4.0])
    assert over == {"robot.ct": [0.5, 2.0], "robot.cn": [10.0, 40.0]}
    study = sp.sweep(example.base(10.0), over, progress=False)
    assert [(c["robot.ct"], c["robot.cn"]) for c in study.cases] == [(0.5, 10.0), (0.5, 40.0), (2.0, 10.0), (2.0, 40.0)]
    rows = example.summary_rows(study)
    assert len(rows) == 4 and all(row["error"] is None for row in rows)
    # Near the nominal friction the head angle settles within 5 s (and stays so for the gait
    # period a settling time needs before the end); in 10 s no robot has gone far from its
    # start, 5 m off the path.
    assert rows[0]["head_settling_time"] is not None and rows[0]["head_settling_time"] < 5.0
    assert all(abs(row["final_cross_track"] + 5.0) < 0.25 for row in rows)


def test_friction_sweep_example_on_a_dask_local_cluster(capsys) -> None:
    pytest.importorskip("dask.distributed")
    example = load_example("friction_sweep")
    assert example.main(["--grid", "2", "--duration", "5", "--dask"]) == 0
    on_dask = capsys.readouterr().out
    assert example.main(["--grid", "2", "--duration", "5"]) == 0
    assert capsys.readouterr().out == on_dask and on_dask.count("\n") == 5

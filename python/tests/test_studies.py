"""Parameter studies (snakepf_rs.sweep): the cases, the executors, the store and its resume."""

from __future__ import annotations

import concurrent.futures
import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

import snakepf_rs as sp
from snakepf_rs import studies

pd = pytest.importorskip("pandas")

FRICTION = {"robot.ct": [1.0, 2.0, 4.0], "robot.cn": [10.0, 20.0, 40.0]}


def short(duration: float = 5.0) -> dict:
    scenario = sp.paper_scenario()
    scenario["simulation"]["duration"] = duration
    return scenario


def comparable(table):
    """The table without the wall times (the only column that differs between runs)."""
    return table.drop(columns=["wall_time"])


def assert_same_results(a: sp.SweepResult, b: sp.SweepResult) -> None:
    pd.testing.assert_frame_equal(comparable(a.table), comparable(b.table))
    for i in range(len(a)):
        x, y = a.result(i), b.result(i)
        assert x.scenario == y.scenario and x.summary_json == y.summary_json
        for name in sp._api.SERIES:
            assert np.array_equal(getattr(x, name), getattr(y, name)), (i, name)


def test_a_grid_is_the_product_and_every_row_has_its_values_and_metrics() -> None:
    study = sp.sweep(short(), FRICTION, progress=False)
    assert len(study) == 9 and study.ran == 9
    assert study.table["robot.ct"].tolist() == [1.0] * 3 + [2.0] * 3 + [4.0] * 3
    assert study.table["robot.cn"].tolist() == [10.0, 20.0, 40.0] * 3
    assert (study.table["status"] == "completed").all() and (study.table["wall_time"] > 0).all()
    assert study.result(0).wall_time == study.table["wall_time"][0]
    for column in ("final_cross_track", "peak_torque", "cross_track_at_10", "phi_o_min", "stopped_at", "error"):
        assert column in study.table
    # Each row is the run of its own scenario.
    alone = sp.simulate(studies.scenario_of(sp.validate_scenario(short()), study.cases[5]))
    assert study.result(5).summary_json == alone.summary_json
    assert study.result(5).scenario["robot"]["ct"] == 2.0 and study.result(5).scenario["robot"]["cn"] == 40.0
    zipped = studies.cases(FRICTION, mode="zip")
    assert zipped == [{"robot.ct": 1.0, "robot.cn": 10.0}, {"robot.ct": 2.0, "robot.cn": 20.0}, {"robot.ct": 4.0, "robot.cn": 40.0}]


def test_a_process_pool_and_a_dask_cluster_give_the_same_table_and_results_to_the_bit() -> None:
    here = sp.sweep(short(), FRICTION, progress=False)
    with concurrent.futures.ProcessPoolExecutor(2) as pool:
        pooled = sp.sweep(short(), FRICTION, executor=pool, chunk_size=2, progress=False)
    assert_same_results(here, pooled)
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            on_dask = sp.sweep(short(), FRICTION, executor=client.get_executor(), progress=False)
    assert_same_results(here, on_dask)


def test_ray_runs_the_same_cases(tmp_path) -> None:
    ray = pytest.importorskip("ray", reason="Ray is an optional extra (pip install ray); the test command does not install it")
    ray.init(num_cpus=2, include_dashboard=False)
    try:
        on_ray = sp.sweep(short(), FRICTION, executor="ray", progress=False)
    finally:
        ray.shutdown()
    assert_same_results(sp.sweep(short(), FRICTION, progress=False), on_ray)


def test_samples_are_the_same_in_two_processes() -> None:
    over = {"robot.ct": {"uniform": [0.5, 4.0]}, "robot.cn": {"log_uniform": [5.0, 80.0]},
            "initial.q[5]": {"normal": [-5.0, 0.5]}, "robot.n_links": [3, 4, 5]}
    program = f"import json; from snakepf_rs import studies; print(json.dumps(studies.cases({over!r}, samples=20, seed=3)))"
    drawn = [json.loads(subprocess.run([sys.executable, "-c", program], capture_output=True, text=True, check=True).stdout) for _ in range(2)]
    assert drawn[0] == drawn[1] == studies.cases(over, samples=20, seed=3)
    assert drawn[0] != studies.cases(over, samples=20, seed=4)
    assert all(0.5 <= case["robot.ct"] < 4.0 and 5.0 <= case["robot.cn"] < 80.0 for case in drawn[0])
    assert {case["robot.n_links"] for case in drawn[0]} == {3, 4, 5}


def test_sweeping_the_number_of_links_resizes_the_per_joint_fields() -> None:
    study = sp.sweep(short(2.0), {"robot.n_links": [3, 6]}, progress=False)
    assert [study.result(i).n_links for i in range(2)] == [3, 6]
    assert study.result(1).scenario["controller"]["joint_control"]["gamma"] == [15.0] * 5
    assert study.result(1).scenario["initial"]["q"][-3:] == [0.0, 0.0, -5.0]


@pytest.mark.parametrize(
    ("over", "options", "field", "words"),
    [
        ({"robot.nope.x": [1]}, {}, "robot.nope.x", "the scenario has no `robot.nope`"),
        ({"robot.ct": []}, {}, "robot.ct", "an empty list"),
        ({"robot.ct": [1, 2], "robot.cn": [10]}, {"mode": "zip"}, "robot.ct", "one length"),
        ({"robot.ct": [1.0, -1.0]}, {}, "robot.ct", "case 1 (robot.ct = -1.0)"),
        ({"controller.joint_control.gamma[7]": [1.0]}, {}, "controller.joint_control.gamma[7]", "not an entry"),
        ({"robot.ct": {"uniform": [3, 1]}}, {"samples": 4}, "robot.ct", "lo < hi"),
        ({"robot.ct": {"beta": [1, 2]}}, {"samples": 4}, "robot.ct", "a distribution is one of"),
        ({"robot.ct": [1.0]}, {"mode": "cross"}, "mode", "'grid' or 'zip'"),
    ],
)
def test_every_bad_specification_names_the_path_and_the_case_before_any_run(over, options, field, words, tmp_path) -> None:
    with pytest.raises(sp.ConfigError) as info:
        sp.sweep(short(), over, store=tmp_path / "store", progress=False, **options)
    assert info.value.field == field and words in str(info.value), str(info.value)
    assert not (tmp_path / "store").exists()  # nothing ran, nothing was written


def test_a_path_through_the_viscous_ground_works_on_a_robot_given_by_ct_and_cn() -> None:
    study = sp.sweep(short(1.0), {"robot.ground.viscous.ct": [1.5]}, progress=False)
    robot = study.result(0).scenario["robot"]
    assert robot["ground"]["viscous"] == {"ct": 1.5, "cn": 20.0} and "ct" not in robot


def test_a_diverging_case_is_a_row_not_a_lost_sweep(tmp_path) -> None:
    over = {"robot.ct": [2.0, 0.2], "robot.cn": [20.0, 2.0]}
    study = sp.sweep(short(20.0), over, mode="zip", store=tmp_path, progress=False)
    assert study.table["status"].tolist() == ["completed", "diverged"]
    assert study.table["stopped_at"][1] < 20.0 and "diverged" in study.table["error"][1]
    assert len(study.result(1).t) > 1  # the samples before the divergence
    again = sp.sweep(short(20.0), over, mode="zip", store=tmp_path, progress=False)
    assert again.ran == 0 and again.table["status"].tolist() == ["completed", "diverged"]
    with pytest.raises(sp.SimulationError, match="case 1"):
        sp.sweep(short(20.0), over, mode="zip", store=tmp_path, progress=False, errors="raise")
    # As simulate_batch(errors="return") gives it: the error, with what diverged.
    batch = sp.simulate_batch([again.result(0).scenario, again.result(1).scenario], errors="return")
    outcome = again.outcome(1)
    assert isinstance(outcome, sp.SimulationError) and isinstance(batch[1], sp.SimulationError)
    assert (str(outcome), outcome.time, outcome.quantity) == (str(batch[1]), batch[1].time, batch[1].quantity)
    assert again.outcome(0).summary_json == batch[0].summary_json


def test_the_store_resumes_reruns_a_truncated_case_and_never_reuses_a_stale_one(tmp_path) -> None:
    first = sp.sweep(short(), FRICTION, store=tmp_path, progress=False)
    files = sorted((tmp_path / "cases").glob("*.npz"))
    assert first.ran == 9 and len(files) == 9 and (tmp_path / "sweep.json").exists()
    again = sp.sweep(short(), FRICTION, store=tmp_path, progress=False)
    assert again.ran == 0
    assert_same_results(first, again)
    assert again.table["wall_time"].tolist() == first.table["wall_time"].tolist()  # the stored ones
    files[3].write_bytes(files[3].read_bytes()[:100])  # truncated
    repaired = sp.sweep(short(), FRICTION, store=tmp_path, progress=False)
    assert repaired.ran == 1
    assert_same_results(first, repaired)
    changed = short()
    changed["controller"]["head_control"]["lambda"] = 3.0
    assert sp.sweep(changed, FRICTION, store=tmp_path, progress=False).ran == 9
    assert not list((tmp_path / "cases").glob("*.tmp"))


#: 12 cases of about 0.2 s each, stored one by one: a signal after the second lands mid-sweep.
#: A process started in the background may inherit SIGINT ignored: the script restores Python's
#: handler, as an interactive shell gives it.
SCRIPT = """
import signal, sys, snakepf_rs as sp
signal.signal(signal.SIGINT, signal.default_int_handler)
scenario = sp.paper_scenario()
scenario["simulation"]["duration"] = 200.0
sp.sweep(scenario, {"robot.ct": [1.0, 1.5, 2.0, 3.0], "robot.cn": [10.0, 20.0, 30.0]}, store=sys.argv[1],
         threads=1, chunk_size=1, progress=False)
"""


@pytest.mark.parametrize("how", [signal.SIGINT, signal.SIGKILL])
def test_an_interrupted_or_killed_sweep_continues_where_it_stopped(how, tmp_path) -> None:
    store = tmp_path / "store"
    process = subprocess.Popen([sys.executable, "-c", textwrap.dedent(SCRIPT), str(store)], stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 300
    while len(list((store / "cases").glob("*.npz"))) < 2:
        assert process.poll() is None, process.stderr.read()
        assert time.monotonic() < deadline
        time.sleep(0.02)
    process.send_signal(how)
    process.wait(timeout=60)
    assert process.returncode != 0
    stored = len(list((store / "cases").glob("*.npz")))
    assert 2 <= stored < 12
    scenario = sp.paper_scenario()
    scenario["simulation"]["duration"] = 200.0
    over = {"robot.ct": [1.0, 1.5, 2.0, 3.0], "robot.cn": [10.0, 20.0, 30.0]}
    resumed = sp.sweep(scenario, over, store=store, progress=False)
    assert resumed.ran == 12 - stored
    assert_same_results(resumed, sp.sweep(scenario, over, progress=False))


def test_the_table_writes_and_draws(tmp_path) -> None:
    matplotlib = pytest.importorskip("matplotlib")
    study = sp.sweep(short(), FRICTION, progress=False)
    study.to_csv(tmp_path / "t.csv")
    assert pd.read_csv(tmp_path / "t.csv")["robot.cn"].tolist() == study.table["robot.cn"].tolist()
    pytest.importorskip("pyarrow")
    study.to_parquet(tmp_path / "t.parquet")
    assert pd.read_parquet(tmp_path / "t.parquet")["final_cross_track"].tolist() == study.table["final_cross_track"].tolist()
    heat = study.figure("final_cross_track")
    assert isinstance(heat, matplotlib.figure.Figure) and heat.axes[0].images
    line = study.figure("peak_torque", x="robot.ct")
    assert line.axes[0].lines
    with pytest.raises(sp.ConfigError, match="no metric"):
        study.figure("nonsense")
    assert repr(study) == "SweepResult(9 cases: 9 completed; 9 run by this call)"
    assert os.path.getsize(tmp_path / "t.csv") > 0


def test_the_cli_sweeps_and_resumes(tmp_path) -> None:
    command = [sys.executable, "-m", "snakepf_rs", "sweep", "paper", "--over", "robot.ct=1,2", "--over", "robot.cn=10,20",
               "--duration", "2", "--store", str(tmp_path / "store"), "--out", str(tmp_path / "out")]
    first = subprocess.run(command, capture_output=True, text=True)
    assert first.returncode == 0, first.stderr
    assert "4 cases (4 run now, 0 from the store)" in first.stdout
    table = pd.read_csv(tmp_path / "out" / "sweep.csv")
    assert table["robot.ct"].tolist() == [1, 1, 2, 2] and (table["status"] == "completed").all()
    second = subprocess.run(command, capture_output=True, text=True)
    assert "4 cases (0 run now, 4 from the store)" in second.stdout, second.stdout
    bad = subprocess.run([*command[:4], "--over", "robot.ct"], capture_output=True, text=True)
    assert bad.returncode == 2 and "PATH=v1,v2" in bad.stderr


def test_numpy_values_sweep_and_are_recorded(tmp_path) -> None:
    study = sp.sweep(short(1.0), {"robot.ct": np.array([1.0, 2.0]), "robot.n_links": np.arange(3, 5)}, store=tmp_path, progress=False)
    assert study.table["robot.n_links"].tolist() == [3, 4, 3, 4]
    recorded = json.loads((tmp_path / "sweep.json").read_text())
    assert recorded["over"] == {"robot.ct": [1.0, 2.0], "robot.n_links": [3, 4]} and len(recorded["keys"]) == 4


class _Elsewhere(concurrent.futures.ThreadPoolExecutor):
    """Workers whose filesystem is not the caller's: they write the store somewhere else."""

    def __init__(self, elsewhere: Path) -> None:
        super().__init__(1)
        self.elsewhere = elsewhere

    def submit(self, fn, chunk, store=None, keys=None):  # type: ignore[override]
        return super().submit(fn, chunk, None if store is None else str(self.elsewhere), keys)


def test_workers_can_write_the_store_themselves(tmp_path) -> None:
    here = sp.sweep(short(), FRICTION, progress=False)
    with concurrent.futures.ProcessPoolExecutor(2) as pool:
        written = sp.sweep(short(), FRICTION, executor=pool, store=tmp_path / "s", workers_write=True, progress=False)
    assert written.ran == 9 and len(list((tmp_path / "s" / "cases").glob("*.npz"))) == 9
    assert_same_results(here, written)
    with pytest.raises(sp.ConfigError) as info:
        sp.sweep(short(), FRICTION, executor=_Elsewhere(tmp_path / "other"), store=tmp_path / "t", workers_write=True, progress=False)
    assert info.value.field == "store" and "cannot read" in str(info.value)
    with pytest.raises(sp.ConfigError) as info:
        sp.sweep(short(), FRICTION, workers_write=True, progress=False)
    assert info.value.field == "workers_write"

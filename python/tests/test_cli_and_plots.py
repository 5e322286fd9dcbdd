"""The command line and the figures."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np

import snakepf_rs as sp


def run_cli(*args: str, cwd=None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "snakepf_rs", *args], capture_output=True, text=True, cwd=cwd)


def test_cli_prints_the_preset_as_toml_that_loads_back(tmp_path) -> None:
    done = run_cli("scenario", "paper")
    assert done.returncode == 0, done.stderr
    path = tmp_path / "paper.toml"
    path.write_text(done.stdout)
    assert sp.load_scenario(path) == sp.paper_scenario()


def test_cli_run_writes_summary_series_and_figures(tmp_path, short_paper) -> None:
    scenario = tmp_path / "short.toml"
    sp.save_scenario(short_paper, scenario)
    out = tmp_path / "out"
    done = run_cli("run", str(scenario), "--out", str(out), "--gif")
    assert done.returncode == 0, done.stderr
    assert "joint errors settle after" in done.stdout
    summary = json.loads((out / "summary.json").read_text())
    assert summary == sp.simulate(short_paper).summary()
    series = np.load(out / "timeseries.npz")
    assert series["q"].shape == (401, 6)
    header = (out / "timeseries.csv").read_text().splitlines()[0].split(",")
    assert header[:8] == ["t", "phi_1", "phi_2", "phi_3", "theta_N", "p_x", "p_y", "phi_1_dot"] and "cross_track" in header
    assert "torque_1" in header and "torque_limited" in header
    for name in ("fig2_compensator.png", "fig3_joints.png", "fig4_head_error.png", "fig5_path.png", "snapshots.png", "snake.gif"):
        data = (out / name).read_bytes()
        assert len(data) > 5000, name
    assert (out / "fig5_path.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (out / "snake.gif").read_bytes()[:6] in (b"GIF89a", b"GIF87a")


def test_cli_reports_a_bad_scenario(tmp_path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text(sp.scenario_to_toml(sp.paper_scenario()).replace("link_mass = 0.5", "link_mass = -0.5"))
    done = run_cli("run", str(bad), "--out", str(tmp_path / "out"))
    assert done.returncode == 2
    assert "robot.link_mass" in done.stderr


def test_cli_keeps_the_samples_of_a_diverged_run(tmp_path) -> None:
    scenario = sp.paper_scenario()
    scenario["controller"]["joint_control"]["k"] = [1e6] * 3
    scenario["controller"]["joint_control"]["gamma"] = [1e6] * 3
    scenario["simulation"]["integrator"] = {"rk4": {"step": 0.05}}
    path = tmp_path / "diverge.json"
    sp.save_scenario(scenario, path)
    done = run_cli("run", str(path), "--out", str(tmp_path / "out"), "--no-figures")
    assert done.returncode == 1
    assert "diverged" in done.stderr
    assert (tmp_path / "out" / "timeseries.npz").exists()


def test_body_segments_join_at_the_joints(short_paper) -> None:
    from snakepf_rs import plotting

    result = sp.simulate(short_paper)
    segments = plotting.body_segments(result, 200)
    assert np.allclose(segments[:-1, 1], segments[1:, 0], atol=1e-12)
    lengths = np.linalg.norm(segments[:, 1] - segments[:, 0], axis=1)
    assert np.allclose(lengths, 2 * short_paper["robot"]["half_length"])
    robot = sp.Robot(**short_paper["robot"])
    assert np.allclose(plotting.link_angles(result)[200], robot.link_angles(result.q[200]))

"""What got in a new user's way (the researcher's-first-hour issue): messages that name what is
wrong without a made-up value, a syntax error that is the document's, the CLI's run length, a
short run's summary."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import snakepf_rs as sp


def error_of(scenario: dict) -> sp.ConfigError:
    with pytest.raises(sp.ConfigError) as info:
        sp.validate_scenario(scenario)
    return info.value


def test_choices_that_cannot_be_made_name_the_field_and_no_value() -> None:
    both = sp.paper_scenario()
    both["robot"]["ground"] = {"viscous": {"ct": 1.0, "cn": 10.0}}
    missing = sp.paper_scenario()
    del missing["robot"]["cn"]
    adaptive = sp.paper_scenario()
    adaptive["simulation"]["integrator"] = "dormand_prince"  # with the paper's sign switching
    swimming_on_ground = sp.preset_scenario("swimming")
    swimming_on_ground["robot"]["ct"] = 1.0
    for scenario, field in [
        (both, "robot.ground"),
        (missing, "robot.cn"),
        (adaptive, "simulation.integrator"),
        (swimming_on_ground, "robot.fluid"),
    ]:
        error = error_of(scenario)
        assert error.field == field
        assert "NaN" not in str(error) and f"invalid `{field}`:" in str(error), str(error)


def test_a_syntax_error_is_the_documents(tmp_path) -> None:
    path = tmp_path / "broken.toml"
    path.write_text("[robot\nn_links = 4\n")
    with pytest.raises(sp.ConfigError) as info:
        sp.load_scenario(path)
    assert info.value.field is None
    assert str(info.value).startswith("scenario: line 1, column 7")


def test_the_cli_runs_for_the_duration_asked(tmp_path) -> None:
    done = subprocess.run(
        [sys.executable, "-m", "snakepf_rs", "run", "paper", "--duration", "3", "--out", str(tmp_path), "--no-figures"],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
    assert "(N = 4, 3 s)" in done.stdout
    # The checkpoints past the end of a short run take one line.
    assert done.stdout.count("run ended before") == 1 and "(run ended before 10 s)" in done.stdout
    help_text = subprocess.run([sys.executable, "-m", "snakepf_rs", "scenario", "--help"], capture_output=True, text=True).stdout
    assert "--n-links" in help_text and "default: the preset's" in help_text


def test_a_result_prints_in_one_short_line() -> None:
    scenario = sp.paper_scenario()
    scenario["simulation"]["duration"] = 2.0
    result = sp.simulate(scenario)
    assert repr(result) == "SimulationResult(N=4, 41 samples, t = 0 to 2 s of 2 s)"


def test_compare_on_ones_own_scenario_keeps_its_ground(tmp_path) -> None:
    from snakepf_rs import compare

    mine = sp.paper_scenario()
    mine["robot"]["ct"], mine["robot"]["cn"] = 1.5, 15.0
    assert list(compare.default_grounds(mine))[0] == compare.OWN
    # The paper's own ground is one of the fixed ones: the table stays as it was.
    assert compare.OWN not in compare.default_grounds(sp.paper_scenario())
    cells = compare.scenarios(duration=2.0, base=mine, grounds={compare.OWN: None})
    assert [c[2]["robot"]["ct"] for c in cells] == [1.5, 1.5, 1.5]
    path = tmp_path / "mine.toml"
    sp.save_scenario(mine, path)
    done = subprocess.run(
        [sys.executable, "-m", "snakepf_rs", "compare", str(path), "--duration", "2", "--grounds", "own,coulomb",
         "--out", str(tmp_path), "--no-figures"],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
    rows = [line for line in done.stdout.splitlines() if line.startswith("| the scenario's own") or line.startswith("| coulomb")]
    assert len(rows) == 6 and rows[0].startswith("| the scenario's own"), done.stdout
    # A swimming robot compares in its own water.
    cells = compare.scenarios(duration=2.0, base=sp.preset_scenario("swimming"), grounds={compare.OWN: None})
    assert all("fluid" in c[2]["robot"] for c in cells)


def test_the_summary_says_how_the_run_ended() -> None:
    scenario = sp.paper_scenario()
    scenario["simulation"]["duration"] = 1.0
    summary = sp.simulate(scenario).summary()
    assert (summary["status"], summary["stopped_at"], summary["error"]) == ("completed", None, None)
    # On a ground much lighter than the controller's model the paper's law diverges (docs/guide.md).
    light = sp.paper_scenario()
    light["robot"]["ct"], light["robot"]["cn"] = 0.2, 2.0
    light["simulation"]["duration"] = 20.0
    with pytest.raises(sp.SimulationError) as info:
        sp.simulate(light)
    summary = info.value.result.summary()
    assert summary["status"] == "diverged" and summary["stopped_at"] == pytest.approx(info.value.time)
    assert "diverged" in summary["error"]


def test_plots_return_figures_and_draw_where_asked(tmp_path) -> None:
    matplotlib = pytest.importorskip("matplotlib")
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from snakepf_rs import plotting

    scenario = sp.paper_scenario()
    scenario["simulation"]["duration"] = 6.0
    result = sp.simulate(scenario)
    # No path: the Figure, for a notebook.
    figure = plotting.compensator_figure(result)
    assert isinstance(figure, matplotlib.figure.Figure) and len(figure.axes) == 2
    # Into one's own axes.
    fig, (left, right) = plt.subplots(1, 2)
    assert plotting.head_error_figure(result, ax=left) is fig and left.lines and not right.lines
    assert plotting.path_figure(result, ax=right) is fig and right.lines
    with pytest.raises(TypeError):  # two panels: fig=, not ax=
        plotting.joints_figure(result, ax=left)
    # With a path: written, and the path returned, as before.
    written = plotting.joints_figure(result, tmp_path / "joints.png")
    assert written == tmp_path / "joints.png" and written.stat().st_size > 10_000
    plt.close("all")


def test_a_long_runs_compensator_figure_shows_its_gait_and_the_animation_never_aliases_it() -> None:
    matplotlib = pytest.importorskip("matplotlib")
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from snakepf_rs import plotting

    scenario = sp.paper_scenario()
    scenario["simulation"]["duration"] = 60.0  # 13 gait periods of 4.5 s
    result = sp.simulate(scenario)
    period = plotting.gait_period(scenario)
    figure = plotting.compensator_figure(result)
    whole, zoom = figure.axes[0], figure.axes[1]
    assert len(figure.axes) == 4
    assert whole.get_xlim()[1] - whole.get_xlim()[0] > 55.0
    low, high = zoom.lines[0].get_xdata()[[0, -1]]
    assert high == pytest.approx(60.0) and high - low == pytest.approx(3 * period, abs=0.05)
    plt.close("all")
    # Frames a whole number of periods plus an eighth apart: the gait advances an eighth a frame.
    times = plotting.animation_times(result, frames=12)
    steps = np.diff(times)
    assert np.allclose(steps, steps[0]) and times[-1] <= 60.0
    assert (steps[0] / period) % 1.0 == pytest.approx(1 / 8) and steps[0] > period
    fine = plotting.animation_times(result, frames=200, window=(0.0, 10.0))
    assert np.diff(fine)[0] == pytest.approx(10.0 / 199)  # already finer than an eighth of a period
    # The view follows the robot: centred on its centre of mass, four body lengths wide.
    (x0, x1), (y0, y1) = plotting.follow_view(result, len(result.t) - 1)
    assert (x0 + x1) / 2 == pytest.approx(result.q[-1, -2]) and (y0 + y1) / 2 == pytest.approx(result.q[-1, -1])
    assert x1 - x0 == pytest.approx(4 * 0.8)


def test_scaled_presets_keep_a_long_robots_torque_plausible() -> None:
    # The paper's preset at 20 links: sign switching chatters through a mass matrix ~N³.
    runs = []
    for n_links, scaled in ((20, False), (10, True), (20, True)):
        scenario = sp.preset_scenario("paper", n_links=n_links, scaled=scaled)
        scenario["simulation"]["duration"] = 60.0
        runs.append(scenario)
    plain, ten, twenty = sp.simulate_batch(runs)
    summary = plain.summary()
    assert summary["holding_torque"] == pytest.approx(20**2 * 0.5 * 9.80665 * 0.1 / 4)
    assert summary["implausible_torque"] and summary["peak_torque"] > 2 * summary["holding_torque"]
    assert "implausible for its actuators" in plain.summary_table
    for result in (ten, twenty):
        summary = result.summary()
        assert not summary["implausible_torque"] and summary["peak_torque"] < 0.6 * summary["holding_torque"]
        assert "implausible" not in result.summary_table
    assert runs[1]["controller"]["switching"] == {"saturation": {"boundary_layer": 0.05}}
    # At a preset's own size, and for a preset that does not switch by sign, nothing changes.
    assert sp.preset_scenario("paper", scaled=True) == sp.paper_scenario()
    assert sp.preset_scenario("swimming", n_links=6, scaled=True) == sp.preset_scenario("swimming", n_links=6)
    # The paper's own run is plausible: 0.50 N m against 1.96 N m.
    short = sp.paper_scenario()
    short["simulation"]["duration"] = 5.0
    assert not sp.simulate(short).summary()["implausible_torque"]
    listed = subprocess.run(
        [sys.executable, "-m", "snakepf_rs", "scenario", "paper", "--n-links", "12", "--scaled", "--format", "json"],
        capture_output=True,
        text=True,
    )
    assert listed.returncode == 0 and '"saturation"' in listed.stdout, listed.stderr


def test_compare_takes_the_scenarios_baseline_gains_or_retunes_them(tmp_path, monkeypatch) -> None:
    from snakepf_rs import compare
    from snakepf_rs.__main__ import main

    mine = sp.paper_scenario()
    mine["controller"]["law"] = {"pd": {"kp": 3.0, "kd": 0.02, "heading_gain": 0.15}}
    laws = compare.default_laws(mine)
    assert laws["PD"] == mine["controller"]["law"] and laws["linear (PFL)"] == "linear"
    assert compare.default_laws(sp.paper_scenario()) == compare.LAWS
    # The tuning rule on a small grid and a short run (the full grids are the defaults' own).
    monkeypatch.setattr(
        compare,
        "TUNING_GRIDS",
        {"linear": {"joint_gain": [5, 200], "head_gain": [1, 50]}, "pd": {"kp": [0.5, 10.0], "kd": [0.01], "heading_gain": [0.1]}},
    )
    mine["simulation"]["duration"] = 10.0
    tuning = compare.tune_baselines(mine)
    assert tuning.budget > 0
    for law_name, key in (("linear (PFL)", "linear"), ("PD", "pd")):
        chosen = tuning.laws[law_name][key]
        rows = dict((tuple(g.values()), row) for g, row in tuning.grids[key])
        assert rows[tuple(chosen.values())]["peak_torque"] <= tuning.budget
        # No gain within the budget tracks the joints better (none reaches the path in 10 s).
        feasible = [row for row in rows.values() if row is not None and row["peak_torque"] <= tuning.budget]
        best = min(round(row["rms_joint_error"], 4) for row in feasible)
        assert round(rows[tuple(chosen.values())]["rms_joint_error"], 4) == best
    path = tmp_path / "mine.toml"
    sp.save_scenario(mine, path)
    assert main(["compare", str(path), "--tune", "--grounds", "own", "--out", str(tmp_path), "--no-figures"]) == 0
    table = (tmp_path / "compare.md").read_text()
    assert table.count("| the scenario's own") == 3


def _law_defaults(law: str) -> dict:
    """The compiled defaults of a baseline's gains, from the scenario's JSON Schema."""
    schema = sp.scenario_schema()
    for variant in schema["$defs"]["ControlLaw"]["oneOf"]:
        if law in variant.get("properties", {}):
            reference = variant["properties"][law]
            if "$ref" in reference:
                reference = schema["$defs"][reference["$ref"].split("/")[-1]]
            return {name: field["default"] for name, field in reference["properties"].items()}
    raise KeyError(law)


def test_the_tuning_rule_chose_the_baselines_defaults(monkeypatch) -> None:
    """compare.tune_baselines on the paper's scenario gives the gains the core compiles as the
    baselines' defaults: one rule, in one place. On the part of the grids round the defaults
    (each gain and its neighbours, 17 runs of 1000 s; the whole grids, 82 runs, are
    examples/tune_baselines.py's)."""
    from snakepf_rs import compare

    monkeypatch.setattr(
        compare,
        "TUNING_GRIDS",
        {"linear": {"joint_gain": [20, 50, 100], "head_gain": [5, 10, 20]},
         "pd": {"kp": [0.5, 1.0], "kd": [0.01, 0.05], "heading_gain": [0.1, 0.2]}},
    )
    laws = compare.tune_baselines(sp.paper_scenario()).laws
    assert laws["linear (PFL)"] == {"linear": _law_defaults("linear")}
    assert laws["PD"] == {"pd": _law_defaults("pd")}

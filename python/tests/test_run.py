"""Scenarios, runs, comparisons and sweeps: Python against the command line, bit for bit."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import mobman

from conftest import shipped_scenarios


def short_copy(root: Path, tmp_path: Path, name: str, duration: float) -> Path:
    """The shipped scenario `name` cut to `duration`, written where the command line can run it."""
    s = mobman.Scenario.load(root / "scenarios" / f"{name}.toml", duration=duration)
    text = s.text.replace('"../', f'"{root}/')
    path = tmp_path / f"{name}.toml"
    path.write_text(text)
    return path


def read_log(path: Path):
    with path.open() as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return header, data


@pytest.mark.parametrize("plant", mobman.PLANTS)
@pytest.mark.parametrize("name", ["mini_drive", "ch4_sim1", "big_reach"])
def test_a_run_from_python_is_the_command_lines_run_bit_for_bit(name, plant, root, tmp_path, cli):
    path = short_copy(root, tmp_path, name, 0.4)
    out = tmp_path / "cli"
    code, _, err = cli("run", str(path), "--plant", plant, "--out", str(out), "--no-plots")
    assert code == 0, err
    run = mobman.run(mobman.Scenario.load(path), plant=plant)
    header, data = read_log(out / "log.csv")
    assert run.columns == header
    for i, column in enumerate(header):
        assert np.array_equal(run.log[column], data[:, i], equal_nan=True), column
    # The manifest names the build (the package's release against the command line's test
    # build): the rest of the summary, and the manifest's scenario, robot and seeds, are equal.
    summary = json.loads((out / "summary.json").read_text())
    ours = run.summary
    mine, theirs = ours.pop("manifest"), summary.pop("manifest")
    assert ours == summary
    for key in ("scenario", "robot_sha256", "seeds", "plant", "mobman_version"):
        assert mine[key] == theirs[key], key
    assert run.signals == json.loads((out / "signals.json").read_text())["signals"]
    assert run.failure is None
    assert "rms" in run.summary_text()


def test_every_shipped_scenario_loads_and_names_its_controller(root):
    for path in shipped_scenarios():
        s = mobman.Scenario.load(path)
        assert s.controller_kind in mobman.CONTROLLERS, (path, s.controller_kind)
        q0, nu0 = s.initial()
        assert len(q0) == len(s.robot.coordinates) and len(nu0) == len(s.robot.reduced_coordinates)


def test_overrides_use_the_scenarios_own_key_names(root):
    path = root / "scenarios/ch4_sim1.toml"
    s = mobman.Scenario.load(path, plant_step=0.0005, duration=2.0, rapier__solver_substeps=2)
    assert (s.plant_step, s.duration) == (0.0005, 2.0)
    assert "solver_substeps = 2" in s.text
    # The key's old name is still read, with a DeprecationWarning naming the new one.
    with pytest.warns(DeprecationWarning, match=r"\[rapier\] substeps is deprecated: write solver_substeps"):
        old = mobman.Scenario.load(path, rapier__substeps=2)
    assert "substeps = 2" in old.text
    # Values Python holds as NumPy types reach the file as TOML numbers and lists.
    s = mobman.Scenario.load(path, overrides={"duration": np.float64(1.5), "controller.kd": np.array([30.0, 31.0])})
    assert s.duration == 1.5 and "kd = [30.0, 31.0]" in s.text
    s = mobman.Scenario.load(path, overrides={"controller.kd": [30.0, 30.0]}, hold=0.5)
    assert "kd = [30.0, 30.0]" in s.text and "hold = 0.5" in s.text
    # A bare key that is not in the file, with the closest one named.
    with pytest.raises(mobman.ScenarioError, match=r"did you mean 'plant_step'"):
        mobman.Scenario.load(path, plant_stepp=1e-3)
    # A misspelt key under its table: the loader's own message.
    with pytest.raises(mobman.ScenarioError, match=r"unknown field `substep`.*overrides applied"):
        mobman.Scenario.load(path, rapier__substep=2)
    # A value the loader refuses.
    with pytest.raises(mobman.ScenarioError, match="positive time"):
        mobman.Scenario.load(path, plant_step=-1.0)
    # inf reaches the file as TOML's inf.
    s = mobman.Scenario.load(
        root / "scenarios/mini_drive.toml", controller__max_acceleration=[np.inf, np.inf]
    )
    assert "max_acceleration = [inf, inf]" in s.text


MALFORMED_SCENARIOS = [
    "control_period_too_long",
    "misspelt_key",
    "missing_trajectory_csv",
    "nan_trajectory",
    "negative_step",
    "unknown_controller",
    "unknown_joint",
]


@pytest.mark.parametrize("name", MALFORMED_SCENARIOS)
def test_a_malformed_scenario_raises_the_loaders_message(name, root, monkeypatch):
    monkeypatch.chdir(root)
    path = f"tests/malformed/{name}.toml"
    expected = (root / f"{path}.expected").read_text().strip()
    with pytest.raises(mobman.ScenarioError) as e:
        mobman.Scenario.load(path)
    assert str(e.value) == expected


def test_a_plant_that_refuses_its_settings_raises_a_plant_error(root, monkeypatch):
    monkeypatch.chdir(root)
    path = "tests/malformed/bad_rapier_setting.toml"
    expected = (root / f"{path}.expected").read_text().strip()
    s = mobman.Scenario.load(path)
    with pytest.raises(mobman.PlantError) as e:
        mobman.Simulation(s, plant="rapier")
    assert str(e.value) == expected
    with pytest.raises(mobman.ScenarioError):
        mobman.run(s, plant="rapier")
    with pytest.raises(mobman.ArgumentError, match="not one of mobman's plants"):
        mobman.run(s, plant="mujoco")


def test_a_run_that_tips_over_has_a_typed_failure(root):
    run = mobman.run(root / "tests/data/tippy_reach.toml", plant="analytic")
    failure = run.failure
    assert failure is not None and failure.kind == "tipped_over", failure
    assert failure.t is not None and 2.0 < failure.t < 2.6
    assert "tips over the edge" in failure.message
    assert failure.details, failure
    assert len(run.log["t"]) > 100  # the log up to the failure is kept


def test_a_run_saved_from_python_reads_back_in_the_command_line(root, tmp_path, cli):
    path = short_copy(root, tmp_path, "mini_reach", 0.5)
    run = mobman.run(mobman.Scenario.load(path), plant="slip")
    folder = run.save(tmp_path / "saved", plots=False)
    assert sorted(p.name for p in folder.iterdir()) == [
        "log.csv",
        "robot.json",
        "robot.urdf",
        "signals.json",
        "summary.json",
    ]
    code, out, err = cli("plot", str(folder))
    assert code == 0, err
    assert list(folder.glob("*.png")), out
    other = mobman.run(mobman.Scenario.load(path), plant="analytic")
    other.save(tmp_path / "analytic", plots=False)
    code, out, err = cli("compare", str(tmp_path / "analytic"), str(folder), "--out", str(tmp_path / "cmp"))
    assert code == 0, err
    from_cli = json.loads((tmp_path / "cmp" / "comparison.json").read_text())
    from_python = mobman.compare(other, run)
    for key in ("end_effector", "platform_position", "heading_deg", "tracking_a", "tracking_b"):
        assert from_python[key] == from_cli[key], key


def test_to_pandas_gives_the_log_as_a_data_frame(root, tmp_path):
    pandas = pytest.importorskip("pandas")
    path = short_copy(root, tmp_path, "mini_drive", 0.1)
    frame = mobman.run(mobman.Scenario.load(path), plant="analytic").to_pandas()
    assert isinstance(frame, pandas.DataFrame)
    assert len(frame) == 101 and frame["t"].iloc[-1] == pytest.approx(0.1)


def test_a_sweep_from_python_is_the_command_lines_table(root, tmp_path, cli):
    scenario = short_copy(root, tmp_path, "mini_interaction", 0.3)
    sweep_file = tmp_path / "payload.toml"
    sweep_file.write_text(
        f'scenario = "{scenario}"\nmetric = "rms_error"\nx = "payload"\n\n'
        '[grid]\nplant = ["analytic", "slip"]\npayload = [0.0, 0.05]\n'
    )
    table = mobman.sweep(sweep_file, threads=2)
    assert list(table["plant"]) == ["analytic", "analytic", "slip", "slip"]
    code, _, err = cli("sweep", str(sweep_file), "--out", str(tmp_path / "cli"), "--threads", "1")
    assert code == 0, err
    header, data = None, None
    import csv

    with (tmp_path / "cli" / "sweep.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 4
    for i, row in enumerate(rows):
        for key, value in row.items():
            if key in ("plant", "platform", "failure_kind", "failure"):
                assert table[key][i] == (value or None), key
            else:
                expected = float(value) if value else np.nan
                assert np.array_equal(table[key][i], expected, equal_nan=True), key


def test_ctrl_c_stops_a_long_run_at_its_next_step_and_keeps_its_log(root, tmp_path):
    # A 1000 s run (about ten seconds of work), interrupted after half a second.
    script = tmp_path / "interrupt.py"
    script.write_text(
        f"""
import os, signal, threading, time
import mobman
s = mobman.Scenario.load({str(root / "scenarios/ch4_sim1.toml")!r}, duration=1000.0)
threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
start = time.perf_counter()
try:
    mobman.run(s, plant="analytic")
    print("not interrupted")
except KeyboardInterrupt as e:
    run = e.run
    print("interrupted", run.failure.kind, len(run.log["t"]), round(time.perf_counter() - start, 2))
# The next run is not stopped by the old request.
again = mobman.run(mobman.Scenario.load({str(root / "scenarios/ch4_sim1.toml")!r}, duration=0.1), plant="analytic")
print("again", again.failure)
"""
    )
    import subprocess
    import sys

    p = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    first, second = p.stdout.strip().splitlines()
    words = first.split()
    assert words[:2] == ["interrupted", "interrupted"], first
    assert int(words[2]) > 100, first  # the log so far
    assert float(words[3]) < 5.0, first  # it stopped soon, not at the end
    assert second == "again None", second

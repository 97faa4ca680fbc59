"""mobman.Batch: many simulations of one scenario in lockstep (issue 36)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import mobman

ROOT = Path(__file__).resolve().parents[2]
CH4 = ROOT / "scenarios/ch4_sim1.toml"


def hold(batch_size: int) -> np.ndarray:
    scenario = mobman.Scenario.load(CH4)
    q0, _ = scenario.initial()
    d = scenario.robot.dynamics(q=q0)
    return np.tile(d.S.T @ d.g, (batch_size, 1))


def test_a_member_equals_a_simulation_stepped_alone_bit_for_bit():
    members = [{}, {"overrides": {"slip.mu": 0.3}}, {"overrides": {"initial.base": [0.1, 0.0, 0.0]}}]
    batch = mobman.Batch(CH4, "slip", members=members, threads=2)
    assert len(batch) == 3 and batch.threads == 2 and batch.plant == "slip"
    tau = hold(3)
    tau[:, 0] += 2.0  # a push on the right wheel: the members roll
    alone = mobman.Simulation(mobman.Scenario.load(CH4, overrides={"initial.base": [0.1, 0.0, 0.0]}), "slip")
    for _ in range(200):
        running = batch.step(tau)
        alone.step(tau[2])
    assert running.dtype == np.bool_ and running.tolist() == [True, True, True]
    t, q, v, nu = batch.sense()
    assert t.shape == (3,) and q.shape == (3, len(batch.coordinates)) and nu.shape == (3, 5)
    mine = alone.sense()
    assert q[2].tobytes() == mine.q.tobytes() and v[2].tobytes() == mine.v.tobytes()
    assert t[2] == mine.t
    assert q[0].tobytes() != q[2].tobytes()


def test_a_failing_member_stops_alone_with_its_failure_and_resets():
    batch = mobman.Batch(CH4, "analytic", members=3)
    tau = hold(3)
    start = batch.sense()[1].copy()
    tau[1, 0] = 1e9
    assert batch.step(tau).tolist() == [True, False, True]
    failure = batch.failure(1)
    assert failure is not None and failure.kind == "diverged"
    assert batch.failure(0) is None
    tau[1, 0] = 0.0
    assert batch.step(tau).tolist() == [True, False, True]
    batch.reset(1)
    assert batch.failure(1) is None
    assert batch.sense()[1][1].tobytes() == start[1].tobytes()
    assert batch.step(tau).tolist() == [True, True, True]


def test_bad_arguments_are_clear_errors():
    batch = mobman.Batch(CH4, "analytic", members=2)
    with pytest.raises(mobman.ArgumentError, match=r"needs \(2, 5\)"):
        batch.step(np.zeros((3, 5)))
    with pytest.raises(mobman.ArgumentError, match="shape"):
        batch.step(np.zeros(10))
    with pytest.raises(mobman.ArgumentError, match="NaN"):
        batch.step(np.full((2, 5), np.nan))
    with pytest.raises(mobman.ArgumentError):
        batch.reset(5)
    with pytest.raises(mobman.ArgumentError):
        mobman.Batch(CH4, "analytic", members=0)
    with pytest.raises(mobman.ArgumentError, match="unknown keys"):
        mobman.Batch(CH4, "analytic", members=[{"overides": {}}])
    with pytest.raises(mobman.ArgumentError, match="give the scenario's file"):
        mobman.Batch(mobman.Scenario.load(CH4, duration=1.0), "analytic", members=1)
    with pytest.raises(mobman.ScenarioError, match="member 1"):
        mobman.Batch(CH4, "analytic", members=[{}, {"overrides": {"controller.no_such_gain": 1.0}}])

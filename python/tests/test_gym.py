"""mobman.gym: Gymnasium environments over a Batch (issue 36): the checker passes on both
tasks, episodes end and restart as the vector API says, and a member steps as a Simulation."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

# CI installs gymnasium (.ci/run): there this test must run, not skip.
if os.environ.get("MOBMAN_REQUIRE_CLI"):
    import gymnasium  # noqa: F401
else:
    gymnasium = pytest.importorskip("gymnasium")
from gymnasium.utils.env_checker import check_env  # noqa: E402

import mobman  # noqa: E402
from mobman.gym import BatchEnv, BatchVectorEnv, DriveTask, ReachTask  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
REACH = ROOT / "scenarios/mini_reach.toml"
DRIVE = ROOT / "tests/published/scenarios/turtlebot3_burger_drive.toml"


@pytest.mark.parametrize("task", [ReachTask(REACH, horizon=20), DriveTask(DRIVE, horizon=20)])
def test_the_gymnasium_checker_passes_on_both_tasks(task):
    check_env(BatchEnv(task, randomize={"slip.mu": (0.4, 0.9)}), skip_render_check=True)


def test_the_vector_env_truncates_resets_in_the_same_step_and_keeps_the_final_observation():
    env = BatchVectorEnv(DriveTask(DRIVE, horizon=3), num_envs=4, action_repeat=5, threads=2)
    obs, _ = env.reset(seed=7)
    assert obs.shape == (4, env.single_observation_space.shape[0])
    assert env.action_space.shape == (4, 2)
    start = obs.copy()
    for k in range(3):
        obs, rewards, terminated, truncated, infos = env.step(np.full((4, 2), 0.5))
        assert rewards.shape == (4,) and not terminated.any()
    assert truncated.all()
    assert infos["_final_obs"].all()
    # The final observation moved from the start; the returned one is a new episode's first.
    assert not np.allclose(infos["final_obs"][:, :2], start[:, :2])
    np.testing.assert_array_equal(obs[:, :4], start[:, :4])
    again, _ = env.reset(seed=7)
    np.testing.assert_array_equal(again, start)


def test_a_member_steps_as_a_simulation_of_its_scenario():
    env = BatchVectorEnv(DriveTask(DRIVE, horizon=100), num_envs=2, action_repeat=4)
    env.reset(seed=1)
    action = np.array([[0.3, -0.2], [0.3, -0.2]])
    sim = mobman.Simulation(mobman.Scenario.load(DRIVE), "slip")
    for _ in range(5):
        env.step(action)
        for _ in range(4):
            sim.step(action[0] * env._scale)
    q = env.batch.sense()[1]
    assert q[0].tobytes() == sim.sense().q.tobytes()
    assert q[1].tobytes() == q[0].tobytes()


def test_a_randomized_payload_loads_each_member_with_its_own():
    # A payload is a scenario key ([robot] payload): a member drawn with one moves as the
    # scenario loaded with it, and unlike one without.
    env = BatchVectorEnv(ReachTask(REACH, horizon=100), num_envs=2, action_repeat=2,
                         randomize={"robot.payload": (0.05, 0.05)})
    env.reset(seed=2)
    plain = BatchVectorEnv(ReachTask(REACH, horizon=100), num_envs=1, action_repeat=2)
    plain.reset(seed=2)
    sim = mobman.Simulation(mobman.Scenario.load(REACH, overrides={"robot.payload": 0.05}), "slip")
    for _ in range(5):
        env.step(np.zeros(env.action_space.shape))
        plain.step(np.zeros(plain.action_space.shape))
        for _ in range(2):
            sim.step(np.zeros(env.action_space.shape[1]))
    q = env.batch.sense()[1]
    assert q[0].tobytes() == sim.sense().q.tobytes()
    assert q[0].tobytes() != plain.batch.sense()[1][0].tobytes()


def test_a_failing_member_ends_its_episode_with_the_penalty_and_its_kind():
    env = BatchVectorEnv(ReachTask(REACH, horizon=50), num_envs=2, failure_penalty=-5.0)
    env.reset(seed=3)
    env._scale[:] = 1e9  # a push past what the robot can take: member stops, typed
    actions = np.zeros(env.action_space.shape)
    actions[0] = 1.0
    _, rewards, terminated, _, infos = env.step(actions)
    assert terminated[0] and rewards[0] == -5.0 and infos["failure"][0] == "diverged"
    assert not terminated[1]


def test_bad_randomization_is_refused():
    with pytest.raises(mobman.ArgumentError):
        BatchVectorEnv(DriveTask(DRIVE), num_envs=1, randomize={"slip.mu": (0.9, 0.1)})
    env = BatchVectorEnv(DriveTask(DRIVE), num_envs=1, randomize={"slip.no_such_key": (0.1, 0.2)})
    with pytest.raises(mobman.ScenarioError, match="no_such_key"):
        env.reset(seed=0)


def test_the_example_runs_a_random_and_a_scripted_policy_and_reports_their_rates():
    import subprocess
    import sys

    p = subprocess.run([sys.executable, str(ROOT / "python/examples/gym_batch.py"), "--envs", "4", "--steps", "420"],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    rows = {tuple(line.split()[:2]): line.split() for line in p.stdout.splitlines()[2:]}
    assert set(rows) == {("drive", "random"), ("drive", "scripted"), ("reach", "random")}
    scripted, random = rows[("drive", "scripted")], rows[("drive", "random")]
    # The scripted policy drives Burgers to their goals without a failure, and its return beats
    # the random policy's.
    assert int(scripted[5]) >= 1 and int(scripted[6]) == 0
    assert float(scripted[3]) > float(random[3])
    assert all(float(r[2]) > 0 for r in rows.values())

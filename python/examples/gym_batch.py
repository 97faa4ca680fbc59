"""Gymnasium vector environments over a mobman batch (issue 36): a random policy and a scripted
one on the drive task (the TurtleBot3 Burger as published, on the slip plant), and a random
policy on the reach task (the small mobile manipulator); prints each one's environment steps
per second, its mean return and how its episodes ended. Nothing is trained.

    python python/examples/gym_batch.py [--envs 16] [--steps 600]

Needs gymnasium (pip install gymnasium) and the package built in release (pip install ./python).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from mobman.gym import BatchVectorEnv, DriveTask, ReachTask

ROOT = Path(__file__).resolve().parents[2]


# The Burger's wheels, which the scripted policy knows: radius and half the track, m.
WHEEL_RADIUS, HALF_TRACK = 0.033, 0.08


def scripted_drive(obs: np.ndarray) -> np.ndarray:
    """Turn towards the goal and drive at it: a speed v and a turn rate ω proportional to the
    distance ahead and the heading error, as wheel rates (the Burger's), tracked by a
    proportional law on each wheel (obs: x, y, cos ψ, sin ψ, ω_right, ω_left, dx, dy). It has no
    traction control: on a slippery floor a spinning wheel meets its rate and the robot stays."""
    c, s, rates, d = obs[:, 2], obs[:, 3], obs[:, 4:6], obs[:, 6:8]
    ahead = c * d[:, 0] + s * d[:, 1]
    heading = np.arctan2(-s * d[:, 0] + c * d[:, 1], ahead)
    v = np.clip(1.5 * ahead, -0.2, 0.2) * np.cos(np.clip(heading, -np.pi / 2, np.pi / 2))
    omega = np.clip(3.0 * heading, -2.0, 2.0)
    wanted = np.stack([v + omega * HALF_TRACK, v - omega * HALF_TRACK], axis=1) / WHEEL_RADIUS
    return np.clip(0.2 * (wanted - rates), -1.0, 1.0)


def episode_stats(env, policy, steps, seed):
    obs, _ = env.reset(seed=seed)
    returns = np.zeros(env.num_envs)
    finished, reached, failed, total = [], 0, 0, 0
    start = time.perf_counter()
    for _ in range(steps):
        obs, rewards, terminated, truncated, infos = env.step(policy(obs))
        returns += rewards
        total += env.num_envs
        for i in np.flatnonzero(terminated | truncated):
            finished.append(returns[i])
            returns[i] = 0.0
            if infos["failure"][i] is not None:
                failed += 1
            elif terminated[i]:
                reached += 1
    seconds = time.perf_counter() - start
    mean = float(np.mean(finished)) if finished else float("nan")
    return total / seconds, mean, len(finished), reached, failed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--envs", type=int, default=16)
    parser.add_argument("--steps", type=int, default=600)
    args = parser.parse_args()
    # The Burger's URDF gives no effort limits: 0.1 N m a unit of action. The small arm's limits
    # (0.5-1.5 N m) swing it into a joint limit within a step; a tenth of them for the reach.
    drive = BatchVectorEnv(DriveTask(ROOT / "tests/published/scenarios/turtlebot3_burger_drive.toml", horizon=400),
                           num_envs=args.envs, randomize={"slip.mu": (0.6, 0.9)}, torque_scale=0.1)
    reach_task = ReachTask(ROOT / "scenarios/mini_reach.toml", horizon=100)
    limits = BatchVectorEnv(reach_task, num_envs=1).batch.torque_limits
    reach = BatchVectorEnv(reach_task, num_envs=args.envs, torque_scale=0.1 * limits,
                           randomize={"robot.payload": (0.0, 0.05)})
    rng = np.random.default_rng(0)
    rows = [
        ("drive", "random", drive, lambda o: rng.uniform(-1.0, 1.0, size=drive.action_space.shape)),
        ("drive", "scripted", drive, scripted_drive),
        ("reach", "random", reach, lambda o: rng.uniform(-1.0, 1.0, size=reach.action_space.shape)),
    ]
    print(f"{args.envs} environments, {args.steps} vector steps each (10 control periods a step)")
    print(f"{'task':6} {'policy':9} {'env-steps/s':>12} {'mean return':>12} {'episodes':>9} {'reached':>8} {'failed':>7}")
    for task, policy_name, env, policy in rows:
        rate, mean, episodes, reached, failed = episode_stats(env, policy, args.steps, seed=0)
        print(f"{task:6} {policy_name:9} {rate:12.0f} {mean:12.2f} {episodes:9d} {reached:8d} {failed:7d}")


if __name__ == "__main__":
    main()

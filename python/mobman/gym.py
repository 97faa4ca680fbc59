"""Gymnasium environments over :class:`mobman.Batch` (``pip install gymnasium``): N members of
one scenario stepped in lockstep on mobman's plants, with real wheel-ground contact on the slip
and Rapier plants.

- :class:`BatchVectorEnv` is a ``gymnasium.vector.VectorEnv`` of ``num_envs`` members; it resets
  a finished member in the same step (``AutoresetMode.SAME_STEP``: the step's observation is the
  new episode's first, the finished one's last is in ``infos["final_obs"]``).
- :class:`BatchEnv` is one member as a ``gymnasium.Env``, for ``gymnasium.utils.env_checker``.
- A :class:`Task` says what is observed and rewarded, on a scenario file it is given:
  :class:`ReachTask` (the end effector to a goal; the repository's ``scenarios/mini_reach.toml``
  is the small robot for it) and :class:`DriveTask` (the platform to a goal on the floor;
  ``scenarios/mini_drive.toml``).

Actions are the reduced coordinates' commands in [-1, 1], scaled by ``torque_scale`` (N m per
unit; default the URDF's effort limits, the torques the run allows, and 1 N m where the URDF
gives none), held for ``action_repeat`` control periods. A member whose
plant stops (a tip-over, a wheel lifting, a joint past its limit: the typed failure of
``mobman run``) ends its episode as terminated, with ``failure_penalty`` as its reward and the
failure's kind in ``infos["failure"]``. ``randomize`` draws each member's parameters at every
reset: ``{"slip.mu": (0.3, 0.9)}`` sets the key to a uniform draw (any key a scenario takes:
friction, a drivetrain's gains, the ground's grade).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Dict, Mapping, Optional, Tuple

import numpy as np

try:
    import gymnasium
    from gymnasium import spaces
    from gymnasium.vector import AutoresetMode, VectorEnv
except ImportError as e:  # pragma: no cover - gymnasium is optional
    raise ImportError("mobman.gym needs gymnasium: pip install gymnasium") from e

import mobman

__all__ = ["BatchEnv", "BatchVectorEnv", "DriveTask", "ReachTask", "Task"]


class Task:
    """What an environment observes and rewards. A task has its ``scenario`` file and its
    ``plant``, draws ``goals`` (N, k) at resets, and maps the members' state to observations,
    rewards and whether each reached its goal."""

    scenario: Path
    plant: str = "slip"
    #: Episode length, in environment steps.
    horizon: int = 200

    def goals(self, rng: np.random.Generator, start: Dict[str, np.ndarray]) -> np.ndarray:
        raise NotImplementedError

    def observation_size(self, nq: int, nu: int) -> int:
        raise NotImplementedError

    def observe(self, state: Dict[str, np.ndarray], goals: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def reward(self, state: Dict[str, np.ndarray], goals: np.ndarray, actions: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """``(rewards, reached)``, each (N,)."""
        raise NotImplementedError


class ReachTask(Task):
    """The end effector to a goal drawn within ``radius`` of where it starts: observation
    ``[q, nu, ee - goal]``, reward ``-|ee - goal| - effort |a|²``, reached within ``tolerance``."""

    def __init__(self, scenario: os.PathLike, plant: str = "slip", radius: float = 0.05,
                 tolerance: float = 0.01, effort: float = 1e-3, horizon: int = 200) -> None:
        self.scenario = Path(scenario)
        self.plant, self.radius, self.tolerance, self.effort, self.horizon = plant, radius, tolerance, effort, horizon

    def goals(self, rng: np.random.Generator, start: Dict[str, np.ndarray]) -> np.ndarray:
        n = len(start["ee"])
        offsets = rng.uniform(-1.0, 1.0, size=(n, 3))
        offsets *= self.radius / np.maximum(np.linalg.norm(offsets, axis=1, keepdims=True), 1e-12)
        return start["ee"] + offsets * rng.uniform(0.2, 1.0, size=(n, 1))

    def observation_size(self, nq: int, nu: int) -> int:
        return nq + nu + 3

    def observe(self, state: Dict[str, np.ndarray], goals: np.ndarray) -> np.ndarray:
        return np.concatenate([state["q"], state["nu"], state["ee"] - goals], axis=1)

    def reward(self, state, goals, actions):
        distance = np.linalg.norm(state["ee"] - goals, axis=1)
        return -distance - self.effort * np.sum(actions * actions, axis=1), distance < self.tolerance


class DriveTask(Task):
    """The platform to a goal on the floor drawn within ``radius`` of its start: observation
    ``[x, y, cos ψ, sin ψ, nu, goal - (x, y)]``, reward ``-|goal - (x, y)| - effort |a|²``,
    reached within ``tolerance``."""

    def __init__(self, scenario: os.PathLike, plant: str = "slip", radius: float = 0.5,
                 tolerance: float = 0.05, effort: float = 1e-3, horizon: int = 300) -> None:
        self.scenario = Path(scenario)
        self.plant, self.radius, self.tolerance, self.effort, self.horizon = plant, radius, tolerance, effort, horizon

    def goals(self, rng: np.random.Generator, start: Dict[str, np.ndarray]) -> np.ndarray:
        n = len(start["q"])
        angle = rng.uniform(-np.pi, np.pi, size=n)
        r = self.radius * np.sqrt(rng.uniform(0.1, 1.0, size=n))
        return start["q"][:, :2] + np.stack([r * np.cos(angle), r * np.sin(angle)], axis=1)

    def observation_size(self, nq: int, nu: int) -> int:
        return 4 + nu + 2

    def observe(self, state, goals):
        q = state["q"]
        return np.concatenate([q[:, :2], np.cos(q[:, 2:3]), np.sin(q[:, 2:3]), state["nu"], goals - q[:, :2]], axis=1)

    def reward(self, state, goals, actions):
        distance = np.linalg.norm(goals - state["q"][:, :2], axis=1)
        return -distance - self.effort * np.sum(actions * actions, axis=1), distance < self.tolerance


class BatchVectorEnv(VectorEnv):
    """``num_envs`` members of ``task``'s scenario as a Gymnasium vector environment (see the
    module's notes)."""

    metadata = {"autoreset_mode": AutoresetMode.SAME_STEP, "render_modes": []}

    def __init__(self, task: Task, num_envs: int = 8, randomize: Optional[Mapping[str, Tuple[float, float]]] = None,
                 action_repeat: int = 10, failure_penalty: float = -10.0, threads: Optional[int] = None,
                 torque_scale: Any = None) -> None:
        if int(action_repeat) < 1:
            raise mobman.ArgumentError(f"action_repeat = {action_repeat}: give at least 1")
        self.task = task
        self.randomize = dict(randomize or {})
        for key, bounds in self.randomize.items():
            low, high = (float(b) for b in bounds)
            if not (np.isfinite(low) and np.isfinite(high) and low <= high):
                raise mobman.ArgumentError(f"randomize[{key!r}] = {bounds}: give finite (low, high), low <= high")
        self.action_repeat, self.failure_penalty = int(action_repeat), float(failure_penalty)
        self.num_envs = int(num_envs)
        self.batch = mobman.Batch(task.scenario, task.plant, members=self.num_envs, threads=threads)
        nq, _, nu = self.batch.dimensions
        limits = self.batch.torque_limits
        if torque_scale is None:
            self._scale = np.where(np.isfinite(limits), limits, 1.0)
        else:
            self._scale = np.broadcast_to(np.asarray(torque_scale, dtype=np.float64), (nu,)).copy()
            if not (np.all(np.isfinite(self._scale)) and np.all(self._scale > 0)):
                raise mobman.ArgumentError(f"torque_scale = {torque_scale}: give positive torques (N m per unit action)")
        size = task.observation_size(nq, nu)
        self.single_observation_space = spaces.Box(-np.inf, np.inf, shape=(size,), dtype=np.float64)
        self.single_action_space = spaces.Box(-1.0, 1.0, shape=(nu,), dtype=np.float64)
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(self.num_envs, size), dtype=np.float64)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(self.num_envs, nu), dtype=np.float64)
        self._rng = np.random.default_rng()
        self._goals = np.zeros((self.num_envs, 0))
        self._steps = np.zeros(self.num_envs, dtype=np.int64)

    def _state(self) -> Dict[str, np.ndarray]:
        t, q, v, nu = self.batch.sense()
        return {"t": t, "q": q, "v": v, "nu": nu, "ee": self.batch.end_effectors()}

    def _draw(self, members) -> None:
        """New parameters for `members` (each restarted from its scenario)."""
        for i in members:
            if self.randomize:
                overrides = {k: float(self._rng.uniform(*v)) for k, v in self.randomize.items()}
                self.batch.reset(int(i), overrides=overrides)
            else:
                self.batch.reset(int(i))

    def reset(self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None):
        if seed is not None:
            self._rng = np.random.default_rng(seed)
        self._draw(range(self.num_envs))
        state = self._state()
        self._goals = self.task.goals(self._rng, state)
        self._steps[:] = 0
        return self.task.observe(state, self._goals), {}

    def step(self, actions):
        actions = np.clip(np.asarray(actions, dtype=np.float64).reshape(self.action_space.shape), -1.0, 1.0)
        tau = np.ascontiguousarray(actions * self._scale)
        running = self.batch.step_many(tau, self.action_repeat)
        self._steps += 1
        state = self._state()
        observations = self.task.observe(state, self._goals)
        rewards, reached = self.task.reward(state, self._goals, actions)
        failed = ~running
        rewards = np.where(failed, self.failure_penalty, rewards)
        terminated = reached | failed
        truncated = (self._steps >= self.task.horizon) & ~terminated
        infos: Dict[str, Any] = {}
        done = np.flatnonzero(terminated | truncated)
        if len(done):
            failures = np.array([None] * self.num_envs, dtype=object)
            for i in np.flatnonzero(failed):
                failure = self.batch.failure(int(i))
                failures[i] = failure.kind if failure is not None else None
            infos = {"final_obs": observations.copy(), "_final_obs": terminated | truncated,
                     "failure": failures, "_failure": failed}
            self._draw(done)
            fresh = self._state()
            self._goals[done] = self.task.goals(self._rng, {k: v[done] for k, v in fresh.items()})
            observations[done] = self.task.observe(fresh, self._goals)[done]
            self._steps[done] = 0
        return observations, rewards, terminated, truncated, infos


class BatchEnv(gymnasium.Env):
    """One member of ``task``'s scenario as a Gymnasium environment (a batch of one)."""

    metadata = {"render_modes": []}

    def __init__(self, task: Task, **options: Any) -> None:
        self._vector = BatchVectorEnv(task, num_envs=1, **options)
        self.observation_space = self._vector.single_observation_space
        self.action_space = self._vector.single_action_space

    def reset(self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None):
        super().reset(seed=seed)
        observations, _ = self._vector.reset(seed=seed)
        return observations[0], {}

    def step(self, action):
        o, r, terminated, truncated, infos = self._vector.step(np.asarray(action)[None, :])
        info = {}
        if infos:
            info = {"final_obs": infos["final_obs"][0], "failure": infos["failure"][0]}
            # The episode ended: the member was reset, so the returned observation is its last.
            o = infos["final_obs"]
        return o[0], float(r[0]), bool(terminated[0]), bool(truncated[0]), info

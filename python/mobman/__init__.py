"""mobman from Python: co-simulation of wheeled mobile manipulators.

A robot arm on a differential-drive platform, loaded from URDF, simulated on three plants:

- ``"analytic"``: the Lagrange–d'Alembert reduced dynamics (ideal rolling, no slip);
- ``"slip"``: the full model with the platform free in the plane and Dugoff tyre forces;
- ``"rapier"``: a Rapier multibody on a ground plane with wheel–ground friction contacts.

Every number comes from the same Rust code as the ``mobman`` command line (``inspect``,
``check``, ``pose``, ``dynamics``, ``run``, ``compare``, ``sweep``), so the two cannot disagree::

    import mobman
    robot = mobman.Robot("urdf/report_ch4.urdf")
    d = robot.dynamics(q=robot.neutral())          # d.M, d.h, d.g, d.S, d.M_reduced, ...
    scenario = mobman.Scenario.load("scenarios/ch4_sim1.toml", plant_step=0.0005)
    run = mobman.run(scenario, plant="rapier")      # run.log["base_x"], run.summary, run.failure
    run.save("out/ch4_sim1_from_python")            # what `mobman run` writes

    sim = mobman.Simulation(scenario, plant="slip") # a controller written in Python:
    model = scenario.robot                          # hold the posture, damp every rate
    while sim.t < 1.0:
        s = sim.sense()
        d = model.dynamics(q=s.q, nu=s.nu)
        sim.step(d.h_reduced - 2.0 * d.M_reduced @ s.nu)

Errors raise :class:`Error` subclasses with the command line's messages.
"""

from __future__ import annotations

import csv
import json
import math
import os
import tempfile
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _native
from ._native import (
    ArgumentError,
    Error,
    PlantError,
    RobotError,
    RunStopped,
    ScenarioError,
)

__all__ = [
    "ArgumentError",
    "Batch",
    "CONTROLLERS",
    "Controller",
    "Dynamics",
    "Error",
    "Failure",
    "PLANTS",
    "PlantError",
    "Robot",
    "RobotError",
    "Run",
    "RunStopped",
    "Scenario",
    "ScenarioError",
    "Sensed",
    "Simulation",
    "Table",
    "check",
    "compare",
    "read_log",
    "run",
    "sweep",
]

__version__: str = _native.__version__

#: The plants, in the order a multi-plant run of the command line compares them.
PLANTS = tuple(_native.plant_names())

#: The controllers a scenario's ``[controller] kind`` can name.
CONTROLLERS = tuple(_native.controller_kinds())

PathLike = Union[str, "os.PathLike[str]"]
ArrayLike = Union[Sequence[float], np.ndarray]


class Table(dict):
    """Named columns (a ``dict`` of NumPy arrays) with :meth:`to_pandas`."""

    def to_pandas(self) -> Any:
        """The columns as a ``pandas.DataFrame`` (needs pandas: ``pip install pandas``)."""
        try:
            import pandas
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("to_pandas needs pandas: pip install pandas") from e
        return pandas.DataFrame(dict(self))


@dataclass(frozen=True)
class Failure:
    """Why a run or a simulation stopped early, typed as ``summary.json`` records it.

    ``kind`` is the failure's tag: the model left (``"tipped_over"``, ``"support_lift_off"`` (in
    ``violations`` only), ``"wheel_lift_off"``,
    ``"joint_limit"``, ``"ground_contact"``), the run ended (``"diverged"``, ``"torque_limit"``,
    ``"singular"``, ``"control"``, ``"plant"``, ``"interrupted"``, ``"io"``); new kinds may
    join. ``t`` is its time when it has one, ``message`` the sentence the command line prints,
    ``details`` every other field (the edge, the joint, the configuration, ...).
    """

    kind: str
    message: str
    t: Optional[float] = None
    details: Dict[str, Any] = field(default_factory=dict)

    @staticmethod
    def _from(value: Optional[Mapping[str, Any]], message: str) -> Optional["Failure"]:
        if value is None:
            return None
        details = dict(value)
        kind = str(details.pop("kind", "unknown"))
        t = details.pop("t", None)
        return Failure(kind=kind, message=message, t=t, details=details)

    def __str__(self) -> str:
        return self.message


def _failure_of(error: BaseException) -> Optional[Failure]:
    text = getattr(error, "failure_json", None)
    return Failure._from(json.loads(text), str(error)) if text else None


@dataclass(frozen=True)
class Dynamics:
    """The dynamics at one state, as ``mobman dynamics`` computes them.

    ``mass_matrix`` M(q), ``bias`` h(q, v) (Coriolis, centrifugal and gravity terms),
    ``gravity`` g(q), ``constraint_basis`` S(q) (v = S ν with rolling), and the reduced model
    ``reduced_mass_matrix`` Sᵀ M S and ``reduced_bias`` Sᵀ(M S' ν + h); all NumPy arrays in the
    robot's ``coordinates`` (full) and ``reduced_coordinates`` order.
    """

    q: np.ndarray
    v: np.ndarray
    nu: np.ndarray
    mass_matrix: np.ndarray
    bias: np.ndarray
    gravity: np.ndarray
    constraint_basis: np.ndarray
    reduced_mass_matrix: np.ndarray
    reduced_bias: np.ndarray

    @property
    def M(self) -> np.ndarray:
        """M(q), the joint-space mass matrix."""
        return self.mass_matrix

    @property
    def h(self) -> np.ndarray:
        """h(q, v), the bias forces."""
        return self.bias

    @property
    def g(self) -> np.ndarray:
        """g(q), the gravity forces."""
        return self.gravity

    @property
    def S(self) -> np.ndarray:
        """S(q), the basis of the rolling constraint's null space."""
        return self.constraint_basis

    @property
    def M_reduced(self) -> np.ndarray:
        """Sᵀ M S, the reduced mass matrix."""
        return self.reduced_mass_matrix

    @property
    def h_reduced(self) -> np.ndarray:
        """Sᵀ(M S' ν + h), the reduced bias."""
        return self.reduced_bias


def _robot_of(native: Any) -> "Robot":
    robot = Robot.__new__(Robot)
    robot._native = native
    return robot


class Robot:
    """A mobile manipulator loaded from a URDF (or a ``.urdf.xacro``, with ``xacro`` installed).

    ``roles`` names what detection would decide, with the keys of a sidecar file's ``[roles]``
    table (``right_wheel``, ``left_wheel``, ``wheel_radius``, ``end_effector``, ``casters``,
    ``supports``); ``repair_inertia`` makes non-physical inertias physical instead of refusing
    them; ``package_path`` gives folders searched first for ``package://`` meshes;
    ``xacro_args`` are ``name:=value`` arguments of a xacro expansion; ``gravity`` is in m/s².
    Raises :class:`RobotError` with the loader's message.
    """

    _native: Any

    def __init__(
        self,
        urdf: PathLike,
        roles: Optional[Mapping[str, Any]] = None,
        repair_inertia: bool = False,
        package_path: Union[None, PathLike, Sequence[PathLike]] = None,
        xacro_args: Optional[Sequence[str]] = None,
        gravity: float = 9.81,
    ) -> None:
        table: Dict[str, Any] = dict(roles or {})
        if repair_inertia:
            table["repair_inertia"] = True
        if package_path is not None:
            paths = [package_path] if isinstance(package_path, (str, os.PathLike)) else package_path
            table["package_path"] = [str(Path(p).resolve()) for p in paths]
        if xacro_args:
            table["xacro_args"] = list(xacro_args)
        roles_json = json.dumps(table) if table else None
        self._native = _native.Robot(os.fspath(urdf), roles_json, float(gravity))

    @property
    def name(self) -> str:
        """The URDF's robot name."""
        return self._native.name

    @property
    def file(self) -> str:
        """The file it was loaded from."""
        return self._native.file

    @property
    def coordinates(self) -> List[str]:
        """The generalized coordinates' names: ``base_x, base_y, base_yaw``, then the joints."""
        return self._native.coordinates

    @property
    def reduced_coordinates(self) -> List[str]:
        """The reduced rates' names: right wheel, left wheel, the arm, the other joints."""
        return self._native.reduced_coordinates

    @property
    def gravity(self) -> float:
        """The gravitational acceleration, m/s²."""
        return self._native.gravity

    def base_from_wheels(self) -> np.ndarray:
        """``K`` (3 × 2): the platform's velocity ``(v_x, v_y, ω)`` in its own frame per unit
        wheel rates ``(φ'_right, φ'_left)``, the rolling constraints solved for its wheels."""
        return self._native.base_from_wheels()

    def neutral(self) -> np.ndarray:
        """The zero configuration (every coordinate at 0, a mimic joint at its offset)."""
        return self._native.neutral()

    def inspect(self) -> Dict[str, Any]:
        """What loading decided: wheels, radius, casters, arm, end effector, notes
        (``mobman inspect --json``)."""
        return json.loads(self._native.inspect_json())

    def check(self) -> Dict[str, Any]:
        """The plausibility report: loads at rest, tip-over margins, warnings
        (``mobman check --json``)."""
        return json.loads(self._native.check_json())

    def pose(self, q: Optional[ArrayLike] = None) -> Dict[str, Any]:
        """Every link frame, the end effector's pose, ``J`` and ``J S`` at ``q`` (default: the
        zero configuration), as ``mobman pose --json``; the matrices as NumPy arrays."""
        report = json.loads(self._native.pose_json(None if q is None else _real("q", q)))
        for key in ("jacobian", "reduced_jacobian", "end_effector_rotation"):
            if report.get(key) is not None:
                report[key] = np.array(report[key], dtype=float)
        report["q"] = np.array(report["q"], dtype=float)
        return report

    def dynamics(
        self,
        q: Optional[ArrayLike] = None,
        v: Optional[ArrayLike] = None,
        nu: Optional[ArrayLike] = None,
    ) -> Dynamics:
        """M, h, g, S and the reduced model at ``q`` with full rates ``v`` or reduced rates
        ``nu`` (default: the zero configuration at rest), the numbers of ``mobman dynamics``.
        ``v`` must satisfy the rolling constraint (:class:`ArgumentError` otherwise)."""
        arrays = self._native.dynamics(
            None if q is None else _real("q", q),
            None if v is None else _real("v", v),
            None if nu is None else _real("nu", nu),
        )
        return Dynamics(**arrays)

    def __repr__(self) -> str:
        return f"Robot({self.name!r}, {len(self.coordinates)} coordinates, file={self.file!r})"


def _real(name: str, values: ArrayLike) -> np.ndarray:
    """``values`` as a 1-D float array; a complex one is refused (casting would drop its
    imaginary parts silently), and anything else that is not numbers says so."""
    array = np.asarray(values)
    if np.iscomplexobj(array):
        raise ArgumentError(f"{name}: give real numbers; a complex array would lose its imaginary parts")
    try:
        return np.ascontiguousarray(array, dtype=float)
    except (TypeError, ValueError) as e:
        raise ArgumentError(f"{name}: give a sequence or a 1-D array of numbers ({e})") from None


def _override_items(overrides: Optional[Mapping[str, Any]], keywords: Mapping[str, Any]) -> Dict[str, Any]:
    merged: Dict[str, Any] = {}
    for key, value in (overrides or {}).items():
        merged[str(key)] = value
    for key, value in keywords.items():
        merged[key.replace("__", ".")] = value
    return {key: _plain(value) for key, value in merged.items()}


def _plain(value: Any) -> Any:
    """NumPy scalars and arrays as Python numbers and lists (what the loader reads)."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, Mapping):
        return {k: _plain(v) for k, v in value.items()}
    return value


class Scenario:
    """A scenario file (TOML), loaded and checked as ``mobman run`` loads it."""

    _native: Any

    @classmethod
    def load(
        cls,
        path: PathLike,
        overrides: Optional[Mapping[str, Any]] = None,
        **keywords: Any,
    ) -> "Scenario":
        """Loads ``path`` with overrides by the scenario's own key names.

        A bare key (``plant_step=5e-4``, ``mu=0.3``, ``duration=2``) sets the one key of that
        name in the file (``[simulation]`` keys also when the file leaves them out); name the
        table when a key is ambiguous or new: ``rapier__solver_substeps=4``, or
        ``overrides={"rapier.solver_substeps": 4, "controller.k1": [25, 25, 25]}``. The keys are
        set by the library's override function, the one ``mobman run --set`` uses. Raises
        :class:`ScenarioError` with the loader's message (a misspelt key names the closest).
        """
        merged = _override_items(overrides, keywords)
        scenario = cls.__new__(cls)
        scenario._native = _native.Scenario.load(os.fspath(path), merged or None)
        for note in scenario._native.deprecations:
            warnings.warn(f"{scenario._native.file}: {note}", DeprecationWarning, stacklevel=2)
        return scenario

    @property
    def name(self) -> str:
        """The scenario's name."""
        return self._native.name

    @property
    def file(self) -> str:
        """The scenario file."""
        return self._native.file

    @property
    def text(self) -> str:
        """The scenario as loaded (overrides applied), as TOML."""
        return self._native.text

    @property
    def duration(self) -> float:
        """Simulated time, s."""
        return self._native.duration

    @property
    def control_period(self) -> float:
        """The controller's period, s."""
        return self._native.control_period

    @property
    def plant_step(self) -> float:
        """The plant's integration step, s."""
        return self._native.plant_step

    @property
    def controller_kind(self) -> str:
        """The ``[controller] kind`` (one of :data:`CONTROLLERS`)."""
        return self._native.controller_kind

    @property
    def robot(self) -> Robot:
        """The robot the plants simulate (the scenario's URDF, roles and gravity)."""
        return _robot_of(self._native.robot())

    def initial(self) -> "tuple[np.ndarray, np.ndarray]":
        """The initial coordinates q₀ and reduced rates ν₀."""
        return self._native.initial()

    def __repr__(self) -> str:
        return f"Scenario({self.name!r}, file={self.file!r})"


def _scenario(scenario: Union[Scenario, PathLike]) -> Scenario:
    return scenario if isinstance(scenario, Scenario) else Scenario.load(scenario)


def _plant(plant: str) -> str:
    if plant not in PLANTS:
        raise ArgumentError(
            f"plant {plant!r} is not one of mobman's plants: give one of {', '.join(PLANTS)}"
        )
    return plant


class Run:
    """A finished run: its log, signals, summary and failure, as ``mobman run`` writes them."""

    def __init__(self, native: Any) -> None:
        self._native = native
        self._log: Optional[Table] = None

    @property
    def plant(self) -> str:
        """The plant it ran on."""
        return self._native.plant

    @property
    def columns(self) -> List[str]:
        """The log's column names, in order."""
        return self._native.columns

    @property
    def log(self) -> Table:
        """The log: one NumPy column per signal (``t``, coordinates, rates, torques, the end
        effector, the controller's and the plant's signals), one row per control step."""
        if self._log is None:
            data = self._native.log_array()
            self._log = Table((name, np.ascontiguousarray(data[:, i])) for i, name in enumerate(self.columns))
        return self._log

    def to_pandas(self) -> Any:
        """The log as a ``pandas.DataFrame`` (needs pandas)."""
        return self.log.to_pandas()

    @property
    def signals(self) -> List[Dict[str, Any]]:
        """What each column is: name, unit and kind (``signals.json``)."""
        return json.loads(self._native.signals_json())["signals"]

    @property
    def summary(self) -> Dict[str, Any]:
        """The metrics (``summary.json``)."""
        return json.loads(self._native.summary_json())

    @property
    def failure(self) -> Optional[Failure]:
        """Why the run stopped early (``None``: it ran to its end)."""
        summary = json.loads(self._native.summary_json())
        return Failure._from(summary.get("failure"), self._native.failure_text() or "")

    def summary_text(self) -> str:
        """The short summary the command line prints."""
        return self._native.summary_text()

    def save(self, directory: PathLike, plots: bool = True, parquet: bool = False) -> Path:
        """Writes ``log.csv``, ``signals.json``, ``summary.json``, the robot as loaded
        (``robot.urdf``, ``robot.json``), with ``parquet`` also ``log.parquet`` (typed columns
        that pandas, polars and pyarrow read; docs/cli.md) and (with ``plots``) the figures
        into ``directory``, as ``mobman run`` does; ``mobman plot``, ``compare`` and ``animate``
        read it back, as :func:`read_log` does."""
        path = Path(directory)
        self._native.save(os.fspath(path), plots, parquet)
        return path

    def __repr__(self) -> str:
        failure = self.failure
        state = f"failed: {failure.kind}" if failure else "complete"
        return f"Run({self._native.scenario.name!r} on {self.plant}, {len(self.log['t'])} rows, {state})"


def read_log(directory: PathLike) -> Table:
    """A run folder's log as :class:`Table` (one NumPy column per signal): its ``log.csv``, or
    its ``log.parquet`` where the CSV is gone, read and checked as ``mobman plot`` reads it."""
    columns, data = _native.read_log(os.fspath(directory))
    return Table((name, np.ascontiguousarray(data[:, i])) for i, name in enumerate(columns))


def check(urdf: PathLike, roles: Optional[Mapping[str, Any]] = None) -> Dict[str, Any]:
    """``mobman check URDF --json``: the plausibility report of a URDF as the command line makes
    it. A URDF that loading refuses for a non-physical inertia or mass is checked as
    ``repair_inertia`` would load it, and the first warning says so (where
    :meth:`Robot.check` needs a robot that loads). Raises :class:`RobotError` otherwise."""
    roles_json = json.dumps(dict(roles)) if roles else None
    return json.loads(_native.check_file_json(os.fspath(urdf), roles_json))


def run(
    scenario: Union[Scenario, PathLike], plant: str = "rapier", allow_large: bool = False
) -> Run:
    """Runs ``scenario`` (a :class:`Scenario` or a path) with its own controller on ``plant``.

    A run whose log would pass the stated budget (2 GB estimated, docs/cli.md "Limits") stops
    before its first step with the failure ``"over_budget"``; ``allow_large=True`` runs it.

    The run never raises for a failure of the run itself (a tip-over, a divergence): the log up
    to it is kept and :attr:`Run.failure` says why. It raises :class:`ScenarioError` or
    :class:`PlantError` when the run cannot start. Ctrl-C stops it at its next step and raises
    ``KeyboardInterrupt``, whose ``run`` is the run so far (its failure ``"interrupted"``).
    """
    s = _scenario(scenario)
    try:
        return Run(_native.run(s._native, _plant(plant), bool(allow_large)))
    except KeyboardInterrupt as e:
        # Ctrl-C stopped the run at its next step: its log so far rides on the exception.
        native = getattr(e, "run", None)
        if native is not None:
            e.run = Run(native)  # type: ignore[attr-defined]
        raise


class Sensed:
    """One sensed state of a :class:`Simulation`.

    ``q`` the coordinates, ``v`` the full rates, ``nu`` the reduced rates (wheels, arm, other
    joints), ``signal_values`` the plant's own signals as an array (wheel loads, contact slip,
    ..., in :attr:`Simulation.signal_names` order) and ``signals`` the same by name,
    ``end_effector`` its world position (``None`` without an arm).
    """

    __slots__ = ("t", "q", "v", "nu", "signal_values", "end_effector", "_names")

    def __init__(
        self,
        t: float,
        q: np.ndarray,
        v: np.ndarray,
        nu: np.ndarray,
        signal_values: np.ndarray,
        end_effector: Optional[np.ndarray],
        names: Sequence[str],
    ) -> None:
        self.t, self.q, self.v, self.nu = t, q, v, nu
        self.signal_values, self.end_effector, self._names = signal_values, end_effector, names

    @property
    def signals(self) -> Dict[str, float]:
        """The plant's signals by name (``load_<wheel>``, ``slip_long_<wheel>``, ...)."""
        return dict(zip(self._names, self.signal_values.tolist()))

    def __repr__(self) -> str:
        return f"Sensed(t={self.t}, q={self.q}, nu={self.nu})"


class Simulation:
    """A plant stepped from Python, for controllers written in Python.

    ``sense()`` reads the state, ``step(commands)`` holds the reduced commands (one per
    ``reduced_coordinates``, each in its joint's interface, :attr:`command_interfaces`: a
    torque for ``effort``, a rate for ``velocity``, a position for ``position``, as the
    scenario's ``[actuators]`` say; all torques without them) for one control period (the
    scenario's ``control_period``, that many plant steps), with the checks of ``mobman run``'s
    loop: a state that diverges, a torque past its limit or the plant leaving its model
    (tip-over, a wheel lifting, a joint past its limit, a link in the floor, a motor at its
    limit too long) raises :class:`RunStopped`, whose ``failure`` says which.
    """

    def __init__(self, scenario: Union[Scenario, PathLike], plant: str = "rapier") -> None:
        self.scenario = _scenario(scenario)
        self._native = _native.Simulation(self.scenario._native, _plant(plant))
        self._signal_names = self._native.signal_names

    @property
    def plant(self) -> str:
        """The plant."""
        return self._native.plant

    @property
    def t(self) -> float:
        """Simulated time, s."""
        return self._native.t

    @property
    def control_period(self) -> float:
        """The time one :meth:`step` advances, s."""
        return self._native.control_period

    @property
    def coordinates(self) -> List[str]:
        """Names of ``q`` (and ``v``)."""
        return self._native.coordinates

    @property
    def reduced_coordinates(self) -> List[str]:
        """Names of ``nu`` and of the torques ``step`` takes."""
        return self._native.reduced_coordinates

    @property
    def signal_names(self) -> List[str]:
        """Names of :attr:`Sensed.signal_values`: the plant's own signals."""
        return list(self._signal_names)

    def sense(self) -> Sensed:
        """The state now."""
        t, q, v, nu, values, ee = self._native.sense()
        return Sensed(t, q, v, nu, values, ee, self._signal_names)

    @property
    def command_interfaces(self) -> List[str]:
        """The interface of each reduced coordinate's command: ``effort``, ``velocity`` or
        ``position`` (the scenario's ``[actuators]``; ``effort`` without them)."""
        return list(self._native.command_interfaces)

    def drive(self) -> Dict[str, float]:
        """The drivetrain at the start of the last step, by signal name: each driven joint's
        ``command_<joint>`` (in its interface's unit), its motor's ``current_<joint>`` (A) and
        ``voltage_<joint>`` (V), and the limits it is at, ``saturation_<joint>`` (bits: 1
        current, 2 voltage, 4 velocity); empty without a drivetrain."""
        names, values = self._native.drive()
        return dict(zip(names, values.tolist()))

    def sensed(self) -> Optional[Sensed]:
        """What the scenario's ``[sensors]`` read at the start of the last step: joint angles in
        whole encoder counts, their rates from the counts' difference, the platform pose from
        wheel odometry (``None`` without ``[sensors]``). :meth:`sense` is the plant's truth."""
        got = self._native.sensed()
        if got is None:
            return None
        t, q, v, nu = got
        return Sensed(t, q, v, nu, np.zeros(0), None, [])

    def imu(self) -> Optional[Dict[str, Any]]:
        """The IMU's last reading: ``gyro_z`` (rad/s) and ``accel`` (the specific force in the
        platform frame, m/s²); ``None`` without ``[sensors.imu]``."""
        got = self._native.imu()
        if got is None:
            return None
        return {"gyro_z": got[0], "accel": list(got[1])}

    def saturation(self) -> List[Dict[str, Any]]:
        """How long each driven joint was at its current, voltage and velocity limits so far,
        s (``first``: when it first reached one; ``longest``: its longest stretch)."""
        return json.loads(self._native.saturation_json())

    def step(self, tau: ArrayLike) -> None:
        """Holds the commands ``tau`` (reduced order, each in its :attr:`command_interfaces`
        unit: N m or N, rad/s or m/s, rad or m) for one control period."""
        try:
            self._native.step(tau)
        except RunStopped as e:
            e.failure = _failure_of(e)  # type: ignore[attr-defined]
            raise

    def step_many(self, tau: ArrayLike, n: int) -> None:
        """``n`` control periods with ``tau`` held, looped in Rust (the baseline of the
        per-step overhead benchmark: the same work as ``n`` calls of :meth:`step`)."""
        try:
            self._native.step_many(tau, int(n))
        except RunStopped as e:
            e.failure = _failure_of(e)  # type: ignore[attr-defined]
            raise

    def stability(self) -> Dict[str, Any]:
        """The model monitor's assessment at the start of the last step, with its torques: the
        force-angle margin ``stability_margin`` (N m) and its angle, the critical edge
        ``tip_edge_from`` and ``tip_edge_to`` by the names of its two supports, the centre of
        pressure, the platform's roll and pitch and each support's load (NaN, and no edge,
        before the first step and where the plant reports no ground reaction)."""
        names, values = self._native.stability()
        supports = self._native.support_names()
        out: Dict[str, Any] = {}
        for name, value in zip(names, values.tolist()):
            if name.startswith("tip_edge_"):
                index = None if math.isnan(value) else int(value)
                value = supports[index] if index is not None and 0 <= index < len(supports) else None
            out[name] = value
        return out

    @property
    def failure(self) -> Optional[Failure]:
        """Why the simulation stopped (``None`` while it runs)."""
        text = self._native.failure_json()
        return None if text is None else Failure._from(json.loads(text), "")

    @property
    def violations(self) -> List[Dict[str, Any]]:
        """Model violations recorded with ``on_model_violation = "warn"``."""
        return json.loads(self._native.violations_json())

    def __repr__(self) -> str:
        return f"Simulation({self.scenario.name!r} on {self.plant}, t = {self.t:.4f} s)"


class Batch:
    """Many simulations of one scenario stepped in lockstep across cores, with NumPy arrays
    of shape (N, ...) in and out (the GIL released while the members step).

    ``members`` is the number N of identical members, or a list of N dicts, each with its
    ``overrides`` (scenario keys, as :meth:`Scenario.load` takes them: ``{"slip.mu": 0.3}``)
    and its ``seed`` (of its ``[sensors]`` noise). :meth:`step` holds each member's torques (a
    row of ``tau``, in :attr:`reduced_coordinates` order) for one control period with the checks
    of ``mobman run``'s loop; a member that fails stops alone, keeps its typed
    :meth:`failure`, and runs again after :meth:`reset`. A member's results equal its scenario
    stepped alone (:class:`Simulation`) bit for bit, whatever ``threads``.
    """

    def __init__(
        self,
        scenario: PathLike,
        plant: str = "analytic",
        members: Union[int, Sequence[Mapping[str, Any]]] = 1,
        threads: Optional[int] = None,
    ) -> None:
        if isinstance(scenario, Scenario):
            # A loaded Scenario may carry overrides the file does not: they would be lost.
            raise ArgumentError(
                f"Batch({scenario.name!r}): give the scenario's file ({scenario.file!r}); each "
                "member's overrides go in members=[{'overrides': {...}}]")
        if isinstance(members, (int, np.integer)):
            if members < 1:
                raise ArgumentError(f"members = {members}: give at least one")
            listed: List[Dict[str, Any]] = [{} for _ in range(int(members))]
        else:
            listed = []
            for i, m in enumerate(members):
                if not isinstance(m, Mapping):
                    raise ArgumentError(f"members[{i}]: give a dict with 'overrides' and 'seed'")
                unknown = set(m) - {"overrides", "seed"}
                if unknown:
                    raise ArgumentError(f"members[{i}]: unknown keys {sorted(unknown)}; give 'overrides' and 'seed'")
                listed.append({
                    "overrides": _override_items(m.get("overrides"), {}),
                    "seed": m.get("seed"),
                })
        if threads is not None and int(threads) < 1:
            raise ArgumentError(f"threads = {threads}: give at least one")
        self._native = _native.Batch(os.fspath(scenario), _plant(plant), listed,
                                     None if threads is None else int(threads))
        self._nu = self.dimensions[2]

    def __len__(self) -> int:
        return self._native.size

    @property
    def plant(self) -> str:
        """The plant every member runs."""
        return self._native.plant

    @property
    def threads(self) -> int:
        """The threads the members step on."""
        return self._native.threads

    @property
    def control_period(self) -> float:
        """The time one :meth:`step` advances, s."""
        return self._native.control_period

    @property
    def dimensions(self) -> Tuple[int, int, int]:
        """``(nq, nv, nu)``: the columns of ``q``, ``v`` and ``nu`` (and of ``tau``)."""
        return self._native.dimensions

    @property
    def coordinates(self) -> List[str]:
        """Names of the columns of ``q`` (and ``v``)."""
        return self._native.coordinates

    @property
    def reduced_coordinates(self) -> List[str]:
        """Names of the columns of ``nu`` and of ``tau``."""
        return self._native.reduced_coordinates

    def sense(self) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(t, q, v, nu)`` of every member: shapes (N,), (N, nq), (N, nv), (N, nu)."""
        return self._native.sense()

    def step(self, tau: ArrayLike) -> np.ndarray:
        """One control period of every running member with its row of ``tau`` (N, nu) held;
        returns which members still run, (N,) booleans."""
        array = np.asarray(tau)
        if np.iscomplexobj(array):
            raise ArgumentError("tau: give real numbers; a complex array would lose its imaginary parts")
        if array.dtype != np.float64 or not array.flags.c_contiguous:
            array = np.ascontiguousarray(array, dtype=np.float64)
        if array.ndim != 2:
            raise ArgumentError(f"tau: give an array of shape ({len(self)}, {self._nu}), not {array.shape}")
        return self._native.step(array)

    def step_many(self, tau: ArrayLike, n: int) -> np.ndarray:
        """``n`` control periods with ``tau`` held, looped in Rust (the same work as ``n`` calls
        of :meth:`step`, the baseline of the overhead benchmark); returns which members still
        run, (N,) booleans."""
        return self._native.step_many(np.ascontiguousarray(tau, dtype=np.float64), int(n))

    def reset(self, i: int, overrides: Optional[Mapping[str, Any]] = None, seed: Optional[int] = None) -> None:
        """Starts member ``i`` again from its scenario's initial state; with ``overrides`` or
        ``seed``, from the scenario file loaded again with them (a new draw of its parameters)."""
        if overrides is None and seed is None:
            self._native.reset(int(i))
        else:
            self._native.reset_with(int(i), {"overrides": _override_items(overrides, {}), "seed": seed})

    def end_effectors(self) -> np.ndarray:
        """Every member's end-effector position now, (N, 3) (NaN for a robot without an arm)."""
        return self._native.end_effectors()

    @property
    def torque_limits(self) -> np.ndarray:
        """The largest |τ| of each reduced coordinate, (nu,) (``inf``: none), as the run checks."""
        return np.asarray(self._native.torque_limits, dtype=float)

    def failure(self, i: int) -> Optional[Failure]:
        """Why member ``i`` stopped (``None`` while it runs)."""
        text = self._native.failure_json(int(i))
        return None if text is None else Failure._from(json.loads(text), "")

    def __repr__(self) -> str:
        return f"Batch({len(self)} members on {self.plant}, {self.threads} threads)"


class Controller:
    """The scenario's own controller (any of :data:`CONTROLLERS`, by its ``[controller] kind``)
    driven from Python: ``controller.torques(sim)`` is what ``mobman run`` would apply at the
    simulation's state (the task's clock kept as the command line keeps it). Pick another
    controller or gains with :meth:`Scenario.load`'s overrides."""

    def __init__(self, scenario: Union[Scenario, PathLike]) -> None:
        self.scenario = _scenario(scenario)
        self._native = _native.Controller(self.scenario._native)

    @property
    def kind(self) -> str:
        """The controller's kind."""
        return self.scenario.controller_kind

    def torques(self, simulation: Simulation) -> np.ndarray:
        """The reduced torques for ``simulation``'s current state."""
        try:
            return self._native.torques(simulation._native)
        except RunStopped as e:
            e.failure = _failure_of(e)  # type: ignore[attr-defined]
            raise


def compare(run_a: Run, run_b: Run) -> Dict[str, Any]:
    """Run B against run A on the same time grid, as ``mobman compare``: end-effector, platform,
    heading, wheel-angle and torque differences (rms and max), both tracking errors and the
    contact slip."""
    return json.loads(_native.compare_json(run_a._native, run_b._native))


_TEXT_COLUMNS = ("plant", "platform", "failure_kind", "failure")


def _table_of_csv(path: Path) -> Table:
    with path.open(newline="") as f:
        rows = list(csv.DictReader(f))
    columns: Dict[str, List[str]] = {}
    for row in rows:
        for k, v in row.items():
            columns.setdefault(k, []).append(v)
    table = Table()
    for name, values in columns.items():
        if name in _TEXT_COLUMNS:
            table[name] = np.array([v or None for v in values], dtype=object)
            continue
        try:
            table[name] = np.array([float(v) if v != "" else math.nan for v in values])
        except ValueError:
            table[name] = np.array(values, dtype=object)
    return table


def sweep(path: PathLike, threads: int = 0, out: Optional[PathLike] = None) -> Table:
    """Runs a sweep file (every grid point, on ``threads`` threads, 0: all cores) and returns
    its table, one row per run (``sweep.csv``'s columns: the variation, the metrics, the
    failure). ``out`` keeps ``sweep.csv`` and the sweep's figure; without it they go to a
    temporary folder. Ctrl-C stops it after the runs under way and raises ``KeyboardInterrupt``;
    with ``out`` its finished rows stay there."""
    if out is not None:
        csv_path = _native.sweep(os.fspath(path), os.fspath(out), int(threads))
        return _table_of_csv(Path(csv_path))
    with tempfile.TemporaryDirectory(prefix="mobman-sweep-") as folder:
        csv_path = _native.sweep(os.fspath(path), folder, int(threads))
        return _table_of_csv(Path(csv_path))

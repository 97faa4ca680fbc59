"""Stepping from Python: a controller written in Python closes the loop on every plant, the
shipped controllers drive a simulation exactly as `mobman run` does, and a simulation that
leaves its model stops with a typed failure."""

from __future__ import annotations

import numpy as np
import pytest

import mobman

INF = float("inf")


def twist_scenario(root, duration=1.0):
    """The small platform's drive with gains the Python law below knows, no ramp."""
    return mobman.Scenario.load(
        root / "scenarios/mini_drive.toml",
        duration=duration,
        overrides={
            "controller.twist": [{"t": 0.0, "v": 0.15}, {"t": 0.5, "v": 0.15, "omega": 0.6}],
            "controller.wheel_bandwidth": 10.0,
            "controller.posture_frequency": 5.0,
            "controller.max_acceleration": [INF, INF],
        },
    )


class PythonTwist:
    """The twist controller's law in NumPy: the wheels track the commanded twist at k_w, every
    other joint holds its initial posture critically damped at ω_n, both through the reduced
    model: τ = M_r ν''_c + b_r (computed torque; the URDF's effort limits are not reached)."""

    def __init__(self, robot: mobman.Robot, kw: float, wn: float):
        self.robot, self.kw, self.wn = robot, kw, wn
        k = robot.base_from_wheels()
        self.wheels_from_twist = np.linalg.inv(np.array([k[0], k[2]]))
        self.columns = [robot.coordinates.index(n) for n in robot.reduced_coordinates]
        self.posture = None

    def command(self, t: float) -> np.ndarray:
        return np.array([0.15, 0.0 if t < 0.5 else 0.6])

    def __call__(self, s: mobman.Sensed) -> np.ndarray:
        q, nu = s.q, s.nu
        if self.posture is None:
            self.posture = q[self.columns].copy()
        accel = np.empty_like(nu)
        accel[:2] = self.kw * (self.wheels_from_twist @ self.command(s.t) - nu[:2])
        accel[2:] = self.wn**2 * (self.posture[2:] - q[self.columns][2:]) - 2 * self.wn * nu[2:]
        d = self.robot.dynamics(q=q, nu=nu)
        return d.M_reduced @ accel + d.h_reduced


@pytest.mark.parametrize("plant", mobman.PLANTS)
def test_a_python_controller_closes_the_loop_as_the_same_law_in_rust(plant, root):
    scenario = twist_scenario(root)
    rust = mobman.run(scenario, plant=plant)
    assert rust.failure is None
    sim = mobman.Simulation(scenario, plant=plant)
    law = PythonTwist(scenario.robot, kw=10.0, wn=5.0)
    rows = len(rust.log["t"])
    q = []
    for k in range(rows):
        s = sim.sense()
        q.append(s.q)
        if k < rows - 1:
            sim.step(law(s))
    q = np.array(q)
    for i, name in enumerate(sim.coordinates):
        assert np.allclose(q[:, i], rust.log[name], rtol=0, atol=1e-12), name
    # It really drove: 0.15 m/s for a second, turning from 0.5 s.
    assert 0.1 < q[-1, 0] < 0.2 and q[-1, 2] > 0.1


@pytest.mark.parametrize("plant", mobman.PLANTS)
@pytest.mark.parametrize("name", ["ch4_sim1", "mini_interaction", "big_reach"])
def test_a_shipped_controller_stepped_from_python_is_mobman_run_bit_for_bit(name, plant, root):
    scenario = mobman.Scenario.load(root / "scenarios" / f"{name}.toml", duration=0.5)
    rust = mobman.run(scenario, plant=plant)
    sim = mobman.Simulation(scenario, plant=plant)
    controller = mobman.Controller(scenario)
    assert controller.kind == scenario.controller_kind
    rows = len(rust.log["t"])
    for k in range(rows):
        s = sim.sense()
        for i, coordinate in enumerate(sim.coordinates):
            assert s.q[i] == rust.log[coordinate][k], (k, coordinate)
        tau = controller.torques(sim)
        for i, joint in enumerate(sim.reduced_coordinates):
            assert tau[i] == rust.log[f"tau_{joint}"][k], (k, joint)
        if k < rows - 1:
            sim.step(tau)
    assert sim.t == pytest.approx(0.5)


def test_the_contact_plants_sense_their_wheels(root):
    scenario = mobman.Scenario.load(root / "scenarios/mini_drive.toml", duration=0.2)
    for plant in ("slip", "rapier"):
        sim = mobman.Simulation(scenario, plant=plant)
        for _ in range(100):
            sim.step(np.zeros(len(sim.reduced_coordinates)))
        s = sim.sense()
        loads = [v for k, v in s.signals.items() if k.startswith("load_")]
        assert len(loads) == 2 and all(f > 0 for f in loads), s.signals
        assert any(k.startswith("slip_long_") for k in s.signals)
        assert s.end_effector is not None and s.end_effector.shape == (3,)
        assert s.signal_values.shape == (len(sim.signal_names),)
        assert list(s.signals) == sim.signal_names


def test_a_simulation_that_tips_over_stops_with_a_typed_failure(root):
    scenario = mobman.Scenario.load(root / "tests/data/tippy_reach.toml")
    sim = mobman.Simulation(scenario, plant="analytic")
    controller = mobman.Controller(scenario)
    with pytest.raises(mobman.RunStopped) as e:
        while sim.t < scenario.duration:
            sim.step(controller.torques(sim))
    assert e.value.failure.kind == "tipped_over"
    assert sim.failure is not None and sim.failure.kind == "tipped_over"
    # A stopped simulation stays stopped.
    with pytest.raises(mobman.RunStopped):
        sim.step(controller.torques(sim))


def test_bad_torques_raise_and_change_nothing(root):
    scenario = mobman.Scenario.load(root / "scenarios/ch4_sim1.toml", duration=0.1)
    sim = mobman.Simulation(scenario, plant="analytic")
    n = len(sim.reduced_coordinates)
    with pytest.raises(mobman.ArgumentError, match=f"tau has 2 values, the model needs {n}"):
        sim.step([0.0, 0.0])
    bad = np.zeros(n)
    bad[1] = np.nan
    with pytest.raises(mobman.ArgumentError, match="not finite"):
        sim.step(bad)
    with pytest.raises(mobman.ArgumentError):
        sim.step("torques")
    assert sim.t == 0.0
    sim.step([0.0] * n)  # a list works as well as an array
    assert sim.t == pytest.approx(scenario.control_period)


def test_a_torque_past_the_divergence_bound_stops_the_simulation(root):
    scenario = mobman.Scenario.load(root / "scenarios/ch4_sim1.toml", duration=0.1)
    sim = mobman.Simulation(scenario, plant="analytic")
    tau = np.zeros(len(sim.reduced_coordinates))
    tau[0] = 1e12
    with pytest.raises(mobman.RunStopped) as e:
        sim.step(tau)
    assert e.value.failure.kind == "diverged", e.value.failure


def test_stability_names_the_tip_edge_by_its_supports(root):
    scenario = mobman.Scenario.load(root / "scenarios/mini_drive.toml")
    sim = mobman.Simulation(scenario, plant="analytic")
    for _ in range(10):
        sim.step(np.zeros(len(sim.reduced_coordinates)))
    s = sim.stability()
    supports = [k[len("support_load_"):] for k in s if k.startswith("support_load_")]
    assert len(supports) >= 3, s
    assert s["tip_edge_from"] in supports and s["tip_edge_to"] in supports, s
    assert s["tip_edge_from"] != s["tip_edge_to"]
    assert s["stability_margin"] > 0


def interfaces_scenario(root, tmp_path):
    """The small platform with its wheels behind velocity loops, its arm behind position loops
    (ideal torque sources within the URDF's effort limits) and encoders on both."""
    text = (root / "scenarios/mini_drive.toml").read_text()
    text = text.replace('urdf = "../urdf/mini_mm.urdf"', f'urdf = "{root / "urdf/mini_mm.urdf"}"')
    text += (
        '\n[actuators.wheels]\ninterface = "velocity"\n'
        '[actuators.arm]\ninterface = "position"\n'
        "[sensors]\nencoders = { wheels = 4096, arm = 4096 }\n"
    )
    path = tmp_path / "mini_interfaces.toml"
    path.write_text(text)
    return mobman.Scenario.load(path, duration=1.0)


def test_a_simulation_steps_commands_in_each_interface_and_reads_sensed_and_true_state(
    root, tmp_path
):
    sim = mobman.Simulation(interfaces_scenario(root, tmp_path), plant="analytic")
    interfaces = dict(zip(sim.reduced_coordinates, sim.command_interfaces))
    assert interfaces["wheel_left_joint"] == "velocity"
    assert interfaces["joint1"] == "position"
    assert interfaces["finger_left_joint"] == "effort"
    start = sim.sense()
    columns = [sim.coordinates.index(n) for n in sim.reduced_coordinates]
    target = start.q[columns].copy()
    arm = [i for i, n in enumerate(sim.reduced_coordinates) if interfaces[n] == "position"]
    target[arm] += 0.2
    # Ramped over half a second (a step would tip this light robot: its motors are strong).
    for k in range(800):
        ramp = min(1.0, k / 500)
        commands = np.zeros(len(columns))
        for i, name in enumerate(sim.reduced_coordinates):
            if interfaces[name] == "velocity":
                commands[i] = 3.0 * ramp  # rad/s
            elif interfaces[name] == "position":
                commands[i] = start.q[columns][i] + (target[i] - start.q[columns][i]) * ramp
        sim.step(commands)
    truth, sensed = sim.sense(), sim.sensed()
    assert sensed is not None
    wheels = [i for i, n in enumerate(sim.reduced_coordinates) if interfaces[n] == "velocity"]
    assert np.allclose(truth.nu[wheels], 3.0, atol=0.05), truth.nu[wheels]
    assert np.allclose(truth.q[columns][arm], target[arm], atol=0.01), truth.q[columns][arm]
    # The encoders read whole counts below the truth (of the step's start, one period ago).
    quantum = 2 * np.pi / 4096
    joint1 = sim.coordinates.index("joint1")
    assert abs(sensed.q[joint1] / quantum - round(sensed.q[joint1] / quantum)) < 1e-6
    assert abs(sensed.q[joint1] - truth.q[joint1]) < quantum + 0.01
    drive = sim.drive()
    assert set(drive) >= {"command_wheel_left_joint", "saturation_joint1"}
    assert drive["command_wheel_left_joint"] == 3.0
    assert all(s["joint"] for s in sim.saturation())
    # Without [sensors] or [actuators]: nothing sensed apart, every command a torque.
    plain = mobman.Simulation(twist_scenario(root), plant="analytic")
    assert plain.sensed() is None and plain.imu() is None and plain.drive() == {}
    assert set(plain.command_interfaces) == {"effort"}

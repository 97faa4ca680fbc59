"""Robot: the Python numbers against the command line's JSON on every shipped robot, the mass
matrix's properties, and the loader's errors as Python exceptions."""

from __future__ import annotations

import numpy as np
import pytest

import mobman

from conftest import ROBOTS


def random_state(robot: mobman.Robot, seed: int):
    rng = np.random.default_rng(seed)
    q = rng.uniform(-1.0, 1.0, len(robot.coordinates))
    nu = rng.uniform(-1.0, 1.0, len(robot.reduced_coordinates))
    return q, nu


def csv(values) -> str:
    return "--q=" + ",".join(repr(float(x)) for x in values)


@pytest.mark.parametrize("urdf", ROBOTS)
def test_inspect_and_check_are_the_command_lines(urdf, root, cli_json, monkeypatch):
    monkeypatch.chdir(root)  # the same relative path in both reports
    robot = mobman.Robot(urdf)
    assert robot.inspect() == cli_json("inspect", urdf, "--json")
    assert robot.check() == cli_json("check", urdf, "--json")


@pytest.mark.parametrize("urdf", ROBOTS)
def test_pose_and_dynamics_are_the_command_lines_at_random_states(urdf, root, cli_json):
    robot = mobman.Robot(root / urdf)
    for seed in range(3):
        q, nu = random_state(robot, seed)
        pose = robot.pose(q)
        expected = cli_json("pose", urdf, csv(q), "--json")
        assert np.array_equal(pose["q"], np.array(expected["q"]))
        assert pose["links"] == expected["links"]
        assert pose["end_effector"] == expected["end_effector"]
        if expected["jacobian"] is not None:
            assert np.array_equal(pose["jacobian"], np.array(expected["jacobian"]))
            assert np.array_equal(pose["reduced_jacobian"], np.array(expected["reduced_jacobian"]))
        d = robot.dynamics(q=q, nu=nu)
        e = cli_json("dynamics", urdf, csv(q), "--nu=" + ",".join(repr(float(x)) for x in nu))
        for key in (
            "mass_matrix",
            "bias",
            "gravity",
            "constraint_basis",
            "reduced_mass_matrix",
            "reduced_bias",
            "v",
        ):
            assert np.array_equal(getattr(d, key), np.array(e[key])), key


@pytest.mark.parametrize("urdf", ROBOTS)
def test_the_mass_matrix_is_symmetric_positive_definite_and_reduces_as_s_t_m_s(urdf, root):
    robot = mobman.Robot(root / urdf)
    for seed in range(5):
        q, nu = random_state(robot, seed)
        d = robot.dynamics(q=q, nu=nu)
        assert np.allclose(d.M, d.M.T, rtol=0, atol=1e-12 * np.abs(d.M).max())
        assert np.linalg.eigvalsh(d.M).min() > 0
        # The reduced mass matrix from the full one and the rolling basis, in NumPy.
        assert np.allclose(d.M_reduced, d.S.T @ d.M @ d.S, rtol=1e-12, atol=1e-12)
        assert np.linalg.eigvalsh(d.M_reduced).min() > 0
        # v = S ν, and the same dynamics from the full rates.
        assert np.allclose(d.v, d.S @ nu, rtol=0, atol=1e-15)
        by_v = robot.dynamics(q=q, v=d.v)
        assert np.allclose(by_v.reduced_bias, d.reduced_bias, rtol=1e-10, atol=1e-10)
        # At rest the bias is gravity.
        at_rest = robot.dynamics(q=q)
        assert np.array_equal(at_rest.h, at_rest.g)


def test_rolling_kinematics_give_the_platform_twist_of_the_wheels(root):
    robot = mobman.Robot(root / "urdf/report_ch4.urdf")
    r = robot.inspect()["wheel_radius"]["value"]
    k = robot.base_from_wheels()
    assert k.shape == (3, 2)
    # Both wheels forward at 1 rad/s: v = r, no turn; opposite: a turn on the spot.
    assert np.allclose(k @ [1.0, 1.0], [r, 0.0, 0.0])
    assert abs((k @ [1.0, -1.0])[0]) < 1e-15 and (k @ [1.0, -1.0])[2] != 0


MALFORMED_URDFS = [
    "deeply_nested",
    "floating_joint",
    "missing_parent_link",
    "negative_mass",
    "no_wheels",
    "not_positive_definite",
    "not_xml",
    "triangle_inequality",
    "two_parents",
    "unclosed",
    "wheels_not_coaxial",
]


@pytest.mark.parametrize("name", MALFORMED_URDFS)
def test_a_malformed_urdf_raises_the_loaders_message(name, root, monkeypatch):
    monkeypatch.chdir(root)
    path = f"tests/malformed/{name}.urdf"
    expected = (root / f"{path}.expected").read_text().strip()
    with pytest.raises(mobman.RobotError) as e:
        mobman.Robot(path)
    assert str(e.value) == expected
    assert isinstance(e.value, mobman.Error)


def test_bad_arguments_raise_argument_errors_that_name_the_coordinates(root):
    robot = mobman.Robot(root / "urdf/report_ch4.urdf")
    with pytest.raises(mobman.ArgumentError, match="q has 3 values, the model needs 8"):
        robot.dynamics(q=[0.0, 0.0, 0.0])
    q = robot.neutral()
    q[5] = np.nan
    with pytest.raises(mobman.ArgumentError, match="arm_yaw = NaN is not finite|is not finite"):
        robot.pose(q)
    v = np.zeros(len(robot.coordinates))
    v[1] = 1.0  # sideways: the wheels cannot do that
    with pytest.raises(mobman.ArgumentError):
        robot.dynamics(v=v)
    with pytest.raises(mobman.ArgumentError, match="not both"):
        robot.dynamics(v=np.zeros(8), nu=np.zeros(5))
    with pytest.raises(mobman.RobotError, match="roles"):
        mobman.Robot(root / "urdf/report_ch4.urdf", roles={"right_weel": "x"})
    with pytest.raises(mobman.RobotError, match="cannot read the file"):
        mobman.Robot(root / "no_such.urdf")


def test_roles_and_repair_reach_the_loader(root):
    big = root / "urdf/big_mm_description/urdf/big_mm.urdf"
    robot = mobman.Robot(big, roles={"casters": []})
    assert robot.inspect()["casters"]["links"] == []
    assert mobman.Robot(big, repair_inertia=True).name == robot.name


def test_package_path_finds_the_meshes_of_a_urdf_moved_out_of_its_package(root, tmp_path):
    # big_mm's wheels are meshes under package://big_mm_description: alone, the URDF cannot
    # find them; package_path names the folder that holds the package.
    lone = tmp_path / "big_mm.urdf"
    lone.write_text((root / "urdf/big_mm_description/urdf/big_mm.urdf").read_text())
    with pytest.raises(mobman.RobotError, match="package_path"):
        mobman.Robot(lone, repair_inertia=True)
    robot = mobman.Robot(lone, package_path=root / "urdf", repair_inertia=True)
    assert robot.inspect()["wheel_radius"]["source"] != ""
    assert robot.inspect()["wheel_radius"]["value"] == pytest.approx(0.1)


def test_check_of_a_urdf_that_loading_refuses_is_the_command_lines(root, cli_json):
    """`mobman.check` runs the command line's check policy: a non-physical inertia is checked
    as repaired, the first warning says so, and the report equals `mobman check --json`'s."""
    urdf = root / "tests/malformed/not_positive_definite.urdf"
    with pytest.raises(mobman.RobotError):
        mobman.Robot(urdf)
    report = mobman.check(urdf)
    assert report == cli_json("check", str(urdf), "--json")
    assert report["warnings"][0].startswith("loading refuses this URDF"), report["warnings"][0]
    with pytest.raises(mobman.RobotError):
        mobman.check(root / "tests/malformed/negative_mass.urdf")

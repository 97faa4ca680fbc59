"""Hostile and careless inputs from Python: each gives a mobman.Error (or works, where the input
is legitimate), never a PanicException, a SIGSEGV or an abort. The probes that once crashed the
interpreter run in a child interpreter of their own, so that a crash is a failed test, not a
lost suite."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import mobman

EXTRA_LINK = """<link name="extra"><collision><geometry><mesh filename="{mesh}"/></geometry>
</collision></link><joint name="extra_joint" type="fixed"><parent link="base_link"/>
<child link="extra"/></joint></robot>"""


def robot_with_mesh(root: Path, folder: Path, mesh: str) -> Path:
    """The Chapter 4 robot with one more link whose collision is the mesh file `mesh`."""
    text = (root / "urdf/report_ch4.urdf").read_text().replace("</robot>", EXTRA_LINK.format(mesh=mesh))
    path = folder / "m.urdf"
    path.write_text(text)
    return path


COLLADA = """<?xml version="1.0"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
<library_geometries><geometry id="g"><mesh>
<source id="p"><float_array id="pa" count="{count}">0 0 0 1 0 0 0 1 0</float_array>
<technique_common><accessor source="#pa" count="{accessor}" stride="{stride}">
<param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
</accessor></technique_common></source>
<vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
<triangles count="{triangles}"><input semantic="VERTEX" source="#v" offset="{offset}"/><p>0 1 {index}</p></triangles>
</mesh></geometry></library_geometries>
<library_visual_scenes><visual_scene id="s"><node><instance_geometry url="#g"/></node></visual_scene></library_visual_scenes>
<scene><instance_visual_scene url="#s"/></scene></COLLADA>"""


def child(code: str) -> subprocess.CompletedProcess:
    """Runs ``code`` in a child interpreter (bounded in time) and returns what it did."""
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        capture_output=True,
        text=True,
        timeout=120,
    )


def test_a_deep_override_key_is_a_scenario_error_not_a_stack_overflow(root: Path):
    done = child(
        f"""
        import mobman
        try:
            mobman.Scenario.load({str(root / "scenarios/mini_drive.toml")!r},
                                 overrides={{"a" + ".b" * 30000: 1}})
        except mobman.ScenarioError as e:
            print("refused:", e)
        """
    )
    assert done.returncode == 0, done.stderr
    assert "refused:" in done.stdout, done.stdout
    assert "levels deep" in done.stdout or "characters" in done.stdout, done.stdout


@pytest.mark.parametrize(
    "fields",
    [
        dict(triangles="4000000000"),
        dict(count="4000000000"),
        dict(accessor="3000000000"),
        dict(stride="4000000000"),
        dict(offset="3000000000"),
        dict(index="4000000000"),
    ],
)
def test_a_collada_mesh_with_hostile_numbers_never_crashes_the_interpreter(root: Path, tmp_path: Path, fields):
    values = dict(count="9", accessor="3", stride="3", triangles="1", offset="0", index="2")
    values.update(fields)
    (tmp_path / "m.dae").write_text(COLLADA.format(**values))
    urdf = robot_with_mesh(root, tmp_path, "m.dae")
    done = child(
        f"""
        import mobman
        try:
            robot = mobman.Robot({str(urdf)!r})
            print("loaded:", robot.inspect()["notes"])
        except mobman.Error as e:
            print("refused:", e)
        """
    )
    assert done.returncode == 0, done.stderr
    assert "PanicException" not in done.stderr, done.stderr
    # The mesh is named as unreadable, with why.
    assert "m.dae" in done.stdout and "damaged or crafted" in done.stdout, done.stdout


def test_a_sane_collada_mesh_still_loads(root: Path, tmp_path: Path):
    values = dict(count="9", accessor="3", stride="3", triangles="1", offset="0", index="2")
    (tmp_path / "m.dae").write_text(COLLADA.format(**values))
    robot = mobman.Robot(robot_with_mesh(root, tmp_path, "m.dae"))
    assert not any("m.dae" in note for note in robot.inspect()["notes"])


def test_arrays_strided_complex_and_counts_get_clear_answers(root: Path):
    robot = mobman.Robot(root / "urdf/report_ch4.urdf")
    n = len(robot.coordinates)
    q = np.linspace(-0.3, 0.3, 2 * n)[::2]  # a strided view
    assert not q.flags["C_CONTIGUOUS"]
    strided = robot.dynamics(q=q)
    contiguous = robot.dynamics(q=np.ascontiguousarray(q))
    assert np.array_equal(strided.M, contiguous.M)
    with pytest.raises(mobman.ArgumentError, match="complex"):
        robot.dynamics(q=np.zeros(n) + 1j)
    with pytest.raises(mobman.ArgumentError, match="complex"):
        robot.pose(q=np.zeros(n, dtype=complex))
    scenario = mobman.Scenario.load(root / "scenarios/mini_drive.toml", duration=0.1)
    sim = mobman.Simulation(scenario, plant="analytic")
    tau = np.zeros(2 * len(sim.reduced_coordinates))[::2]
    sim.step(tau)  # a strided torque array is read, not refused
    with pytest.raises(mobman.ArgumentError, match="complex"):
        sim.step(np.zeros(len(sim.reduced_coordinates), dtype=complex))
    with pytest.raises(mobman.ArgumentError, match="n >= 0"):
        sim.step_many(np.zeros(len(sim.reduced_coordinates)), -1)


def test_a_run_over_the_log_budget_stops_before_its_first_step_unless_allowed(root: Path):
    scenario = mobman.Scenario.load(root / "scenarios/mini_drive.toml", duration=1e5)
    run = mobman.run(scenario, plant="analytic")
    assert run.failure is not None and run.failure.kind == "over_budget", run.failure
    assert "allow_large" in run.failure.message
    with pytest.raises(mobman.ScenarioError, match="control steps"):
        mobman.Scenario.load(root / "scenarios/mini_drive.toml", duration=1e300)


def test_random_overrides_load_or_raise_a_scenario_error(root: Path):
    """200 overrides drawn as a careless or hostile caller would (dotted, deep, long, odd
    values): each loads or raises ScenarioError, nothing else."""
    import random

    rng = random.Random(31)
    names = ["duration", "mu", "simulation", "rapier", "substeps", "controller", "k1", "", "a", "é"]

    def value(depth: int):
        kind = rng.randrange(6 if depth < 40 else 4)
        if kind == 0:
            return rng.choice([0, 1, -1, 10**30, 2**64])
        if kind == 1:
            return rng.choice([0.5, 1e-300, 1e300, -0.0])
        if kind == 2:
            return rng.choice(["x", "", "../../etc/passwd", "a" * 1000])
        if kind == 3:
            return rng.choice([True, False])
        if kind == 4:
            return [value(depth + 1) for _ in range(rng.randrange(3))]
        return {rng.choice(names): value(depth + 1)}

    for _ in range(200):
        parts = [rng.choice(names) for _ in range(rng.choice([1, 2, 3, 40, 300]))]
        key = ".".join(parts) if rng.random() < 0.8 else rng.choice(names) * rng.randrange(1, 400)
        try:
            mobman.Scenario.load(root / "scenarios/mini_drive.toml", overrides={key: value(0)})
        except mobman.ScenarioError:
            pass

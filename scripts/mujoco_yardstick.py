#!/usr/bin/env python3
"""A second contact engine as a yardstick for mobman's plants: MuJoCo replays a run's torques.

    python3 scripts/mujoco_yardstick.py RUN_DIR [--out FILE.csv] [--mu 0.8]

RUN_DIR is a mobman run folder (`log.csv`, `summary.json`, `robot.urdf`, `robot.json`): the
robot is loaded as mobman loaded it, its meshes resolved as mobman resolved them
(`yardstick_robot.py`), with the roles `mobman inspect` finds, and set at the log's first state. MuJoCo then steps at the log's period with the log's `tau_<joint>`
columns as generalized forces: open loop on the wheels, and on every other joint around a stiff
servo to its logged path (an arm replayed open loop falls off its posture). A joint with a
drivetrain (a motor, a velocity or position loop: the summary's `actuators`) takes the log's
`command_<joint>` through mobman's drive written again in Python (`yardstick_robot.Drive`), its
back-EMF and loop damping as MuJoCo's joint damping. It writes a CSV with
mobman's column names (`t`, `base_x`, `base_y`, `base_yaw`, the joints).

The model, as the yardstick the issue asks for: a free root; the driven wheels as spheres of the
wheel radius at the wheel frames (point contacts, friction mu); the casters' geometry (mobman's
supports) frictionless (condim 1), no other geometry touching anything; stiff contacts (solref
0.002, elliptic cones, Newton); no self collisions. The ground is the run's: its grade (gravity
tilted), its friction map (each ball's μ set every step), its obstacles and its heightfield
(`add_terrain`). On uneven ground the planar plants stop, so `yardstick.sh` replays the Rapier
run's torques there (RUN_DIR its rapier folder). `scripts/mujoco_yardstick.sh` makes the virtual environment (MuJoCo and NumPy from
the registry) and runs it; it is not part of CI.
"""

import math
import os
import sys
import time

import mujoco
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import yardstick_robot  # noqa: E402


def build(urdf, facts, mu, dt):
    spec = mujoco.MjSpec.from_file(urdf)
    # A link whose inertia is degenerate (a finger of big_mm) is bounded as mobman's model
    # bounds it, rather than refused.
    spec.compiler.balanceinertia = True
    spec.compiler.boundinertia = 1e-9
    spec.compiler.boundmass = 1e-6
    # A link without <inertial> is massless, as in mobman, not given its geometry's mass at
    # water's density (MuJoCo's default: the report's 3 cm caster sphere weighed 0.113 kg).
    spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
    spec.option.timestep = dt
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.solver = mujoco.mjtSolver.mjSOL_NEWTON
    # The scenario's g, tilted in the ground's frame on a grade (yardstick_robot.gravity).
    spec.option.gravity = facts["gravity"]
    root = spec.worldbody.first_body()
    root.add_freejoint()
    # The joints' <dynamics> as mobman integrates them: viscous damping and Coulomb friction
    # (MuJoCo's frictionloss, a constraint with stiction, as mobman's law).
    import xml.etree.ElementTree as ET
    for joint in ET.parse(urdf).getroot().iter("joint"):
        dynamics = joint.find("dynamics")
        if dynamics is None or joint.get("type") == "fixed":
            continue
        for j in spec.joints:
            if j.name == joint.get("name"):
                j.damping = [float(dynamics.get("damping", "0"))] * len(j.damping)
                j.frictionloss = float(dynamics.get("friction", "0"))
    # The run's actuators ([actuators]): the reflected rotor inertia as MuJoCo's armature, the
    # gear's friction and damping on the joint.
    for applied in facts.get("actuators", []):
        gear = yardstick_robot.actuator_of(applied)
        for j in spec.joints:
            if j.name == applied["joint"]:
                j.armature = j.armature + applied["reflected_inertia"]
                j.frictionloss = j.frictionloss + gear.get("friction", 0.0)
                j.damping = [d + gear.get("damping", 0.0) for d in j.damping]
    wheels = {facts["right_wheel"]["joint"], facts["left_wheel"]["joint"]}
    radius = facts["wheel_radius"]["value"]
    wheel_bodies = [j.parent.name for j in spec.joints if j.name in wheels]
    supports = set(facts["casters"]["links"])
    for body in spec.bodies:
        if body.name == "world":
            continue
        for geom in body.geoms:
            if body.name in wheel_bodies or body.name not in supports:
                geom.contype, geom.conaffinity = 0, 0
            else:
                geom.contype, geom.conaffinity = 1, 2
                geom.condim = 1
                geom.friction = [0.0, 0.0, 0.0]
                geom.solref = [0.002, 1.0]
        if body.name in wheel_bodies:
            ball = body.add_geom()
            ball.name = f"mobman_wheel_ball_{body.name}"
            ball.type = mujoco.mjtGeom.mjGEOM_SPHERE
            ball.size = [radius, 0.0, 0.0]
            ball.contype, ball.conaffinity = 1, 2
            ball.condim = 3
            ball.friction = [mu, 0.0, 0.0]
            ball.solref = [0.002, 1.0]
            ball.mass = 0.0
            ball.density = 0.0
    floor = spec.worldbody.add_geom()
    floor.type = mujoco.mjtGeom.mjGEOM_PLANE
    floor.size = [0.0, 0.0, 1.0]
    ground(floor)
    add_terrain(spec, facts)
    return spec.compile()


def ground(geom):
    """A geom of the ground: touched by the wheel balls and supports only, frictionless itself
    (a pair takes the larger geom's friction: the ball's), stiff."""
    geom.contype, geom.conaffinity = 2, 1
    geom.condim = 1
    geom.friction = [0.0, 0.0, 0.0]
    geom.solref = [0.002, 1.0]


def add_terrain(spec, facts):
    """The run's uneven ground (its `[terrain]`) as ground geoms: each box obstacle a box, each
    wedge a convex mesh of its six corners (src/terrain/obstacles.rs), and the heightfield the
    run drove on (the run folder's `heightfield.csv`) as MuJoCo's hfield. MuJoCo's hfield cells
    are split into two triangles along the same diagonal as parry's, and its elevations are
    normalised to [0, 1]: the geom is put at the lowest height with the range as its scale."""
    terrain = facts["terrain"]
    for i, obstacle in enumerate(terrain.get("obstacles", [])):
        shape = "box" if "box" in obstacle else "wedge"
        block = obstacle[shape]
        (cx, cy), (length, width, height) = block["center"], block["size"]
        yaw = float(block.get("yaw", 0.0))
        geom = spec.worldbody.add_geom()
        geom.name = f"mobman_obstacle_{i}"
        geom.quat = [math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]
        if shape == "box":
            geom.type = mujoco.mjtGeom.mjGEOM_BOX
            geom.size = [length / 2, width / 2, height / 2]
            geom.pos = [cx, cy, height / 2]
        else:
            mesh = spec.add_mesh()
            mesh.name = f"mobman_wedge_{i}"
            a, b = length / 2, width / 2
            mesh.uservert = [c for y in (-b, b)
                             for c in (-a, y, 0.0, a, y, 0.0, a, y, height)]
            geom.type = mujoco.mjtGeom.mjGEOM_MESH
            geom.meshname = mesh.name
            geom.pos = [cx, cy, 0.0]
        ground(geom)
    config = terrain.get("heightfield")
    if config:
        path = os.path.join(facts["run"], "heightfield.csv")
        if not os.path.exists(path):
            raise SystemExit(f"{path}: the run's heightfield is missing (a run over a "
                             "heightfield writes it; run the scenario again)")
        rows = [[float(h) for h in line.split(",")] for line in open(path)
                if line.strip() and not line.startswith("#")]
        low = min(min(r) for r in rows)
        high = max(max(r) for r in rows)
        if high > low:
            nrow, ncol, cell = len(rows), len(rows[0]), float(config["cell"])
            field = spec.add_hfield()
            field.name = "mobman_heightfield"
            field.nrow, field.ncol = nrow, ncol
            field.size = [cell * (ncol - 1) / 2, cell * (nrow - 1) / 2, high - low, 0.01]
            # MuJoCo's first row lies at -y; mobman's first row at +y.
            field.userdata = [h for r in reversed(rows) for h in r]
            geom = spec.worldbody.add_geom()
            geom.type = mujoco.mjtGeom.mjGEOM_HFIELD
            geom.hfieldname = field.name
            center = config.get("center", [0.0, 0.0])
            geom.pos = [center[0], center[1], low]
            ground(geom)


def wheel_body_names(model):
    """The bodies that carry a wheel ball (`build`)."""
    prefix = "mobman_wheel_ball_"
    names = [model.geom(i).name for i in range(model.ngeom)]
    return [n[len(prefix):] for n in names if n.startswith(prefix)]


def main():
    args = yardstick_robot.arguments(__doc__)
    rows, dt, urdf, facts = yardstick_robot.load_run(args.run)
    model = build(urdf, facts, args.mu, dt)
    data = mujoco.MjData(model)
    joints = facts["coordinates"][3:]
    first = rows[0]
    yaw0 = float(first["base_yaw"])
    data.qpos[:3] = [float(first["base_x"]), float(first["base_y"]), facts["base_height"]]
    data.qpos[3:7] = [math.cos(yaw0 / 2), 0.0, 0.0, math.sin(yaw0 / 2)]
    qadr = {j: model.jnt_qposadr[model.joint(j).id] for j in joints}
    dadr = {j: model.jnt_dofadr[model.joint(j).id] for j in joints}
    for j in joints:
        data.qpos[qadr[j]] = float(first[j])
    mujoco.mj_forward(model, data)
    # A joint with a drivetrain (a motor, a velocity or position loop) runs the run's commands
    # through mobman's drive written again (yardstick_robot.Drive), its damping as MuJoCo's
    # joint damping (implicit in MuJoCo's Euler integrator); every other joint replays its
    # torques.
    drives = {a["joint"]: yardstick_robot.Drive(a, dt)
              for a in facts.get("actuators", []) if yardstick_robot.Drive.drives(a)}
    base_damping = {j: model.dof_damping[dadr[j]] for j in drives}
    torques = [c[len("tau_"):] for c in rows[0]
               if c.startswith("tau_") and c[len("tau_"):] not in drives]
    wheels = {facts["right_wheel"]["joint"], facts["left_wheel"]["joint"]}
    # Every joint but the wheels follows its logged path (yardstick_robot.servo).
    servoed = [j for j in joints if j not in wheels]
    # A friction map ([terrain] regions): each wheel ball's μ set every step to the μ at its
    # contact point (MuJoCo's pair friction is the larger of the two geoms'; the floor's is 0).
    terrain = facts.get("terrain", {})
    balls = [(model.geom(f"mobman_wheel_ball_{b}").id, model.geom_size[model.geom(f"mobman_wheel_ball_{b}").id][0])
             for b in wheel_body_names(model)] if terrain.get("regions") or "mu" in terrain else []
    dense = np.zeros((model.nv, model.nv))
    out_rows = []
    started = time.perf_counter()
    for row in rows:
        w, z = data.qpos[3], data.qpos[6]
        x_, y_ = data.qpos[4], data.qpos[5]
        yaw = math.atan2(2 * (w * z + x_ * y_), 1 - 2 * (y_ * y_ + z * z))
        out_rows.append([data.time, data.qpos[0], data.qpos[1], yaw]
                        + [data.qpos[qadr[j]] for j in joints] + [data.qpos[2]])
        data.qfrc_applied[:] = 0.0
        for geom, radius in balls:
            x, y = data.geom_xpos[geom][0], data.geom_xpos[geom][1]
            model.geom_friction[geom][0] = yardstick_robot.mu_at(terrain, args.mu, x, y)
        for j in torques:
            data.qfrc_applied[dadr[j]] = float(row[f"tau_{j}"])
        for j, drive in drives.items():
            offset, damping = drive.step(float(row[f"command_{j}"]), data.qpos[qadr[j]],
                                         data.qvel[dadr[j]])
            data.qfrc_applied[dadr[j]] = offset
            model.dof_damping[dadr[j]] = base_damping[j] + damping
        mujoco.mj_fullM(model, data, dense)
        mobility = np.linalg.inv(dense)
        yardstick_robot.servo(data.qfrc_applied, mobility, row, [
            (j, data.qpos[qadr[j]], data.qvel[dadr[j]], dadr[j]) for j in servoed])
        mujoco.mj_step(model, data)
    # The root's height after the joints: how far the platform climbed on uneven ground.
    yardstick_robot.finish(args.run, args.out, "MuJoCo", "mujoco.csv", joints + ["base_z"], out_rows,
                           time.perf_counter() - started)


if __name__ == "__main__":
    main()

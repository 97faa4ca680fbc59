#!/usr/bin/env python3
"""A third contact engine as a yardstick for mobman's plants: Drake replays a run's torques.

    python3 scripts/drake_yardstick.py RUN_DIR [--out FILE.csv] [--mu 0.8]

RUN_DIR is a mobman run folder: the robot is loaded as mobman loaded it, its meshes resolved as
mobman resolved them (`yardstick_robot.py`, shared with the MuJoCo yardstick), and set at the
log's first state. Drake then steps at the log's period with the log's `tau_<joint>` columns as
generalized forces: open loop on the wheels, and on every other joint around a stiff servo to
its logged path, as the MuJoCo yardstick does. It writes `drake.csv` with mobman's column names.

The model: Drake's MultibodyPlant, discrete at the log's period, with the SAP solver and its
near-rigid softening off (`set_sap_near_rigid_threshold(0)`), point contact; a free root; every
collision of the URDF removed and, instead, the driven wheels as spheres of the wheel radius at
the wheel frames (friction mu) and the casters' shapes, mobman's supports, frictionless (a
cylinder as a sphere of its radius, as the Rapier plant has it; an STL mesh as its convex hull;
another mesh is left out and said so);
stiff contacts (point stiffness 1e7 N/m); a half-space floor. `scripts/drake_yardstick.sh` makes
the virtual environment (Drake and NumPy from the registry) and runs it; it is not part of CI.
"""

import os
import sys
import time
import xml.etree.ElementTree as ET

import numpy as np
from pydrake.geometry import (AddContactMaterial, Box, Convex, HalfSpace, ProximityProperties,
                              Sphere)
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import (AddMultibodyPlantSceneGraph, ContactModel, CoulombFriction,
                                     DiscreteContactApproximation)
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import yardstick_robot  # noqa: E402

STIFFNESS = 1e7


def contact(mu):
    properties = ProximityProperties()
    AddContactMaterial(None, STIFFNESS, CoulombFriction(mu, mu), properties)
    return properties


def origin(element):
    o = element.find("origin")
    xyz = [float(v) for v in (o.get("xyz", "0 0 0") if o is not None else "0 0 0").split()]
    rpy = [float(v) for v in (o.get("rpy", "0 0 0") if o is not None else "0 0 0").split()]
    return RigidTransform(RollPitchYaw(rpy), xyz)


def stl_as_obj(path):
    """The vertices and triangles of an STL file (binary or ASCII) as an OBJ file beside a
    temporary name, which Drake's Convex reads (it takes their convex hull, as the Rapier plant
    does)."""
    import struct
    import tempfile
    data = open(path, "rb").read()
    points = []
    if data[:5] == b"solid" and b"facet" in data[:512]:
        for line in data.decode("ascii", "replace").splitlines():
            words = line.split()
            if words[:1] == ["vertex"]:
                points.append(tuple(float(v) for v in words[1:4]))
    else:
        count = struct.unpack("<I", data[80:84])[0]
        for i in range(count):
            v = struct.unpack("<12f", data[84 + 50 * i:84 + 50 * i + 48])
            points += [v[3:6], v[6:9], v[9:12]]
    out = tempfile.NamedTemporaryFile("w", suffix=".obj", prefix="drake-yardstick.", delete=False)
    with out:
        for p in points:
            out.write(f"v {p[0]} {p[1]} {p[2]}\n")
        for k in range(0, len(points) - 2, 3):
            out.write(f"f {k + 1} {k + 2} {k + 3}\n")
    return out.name


def scale_of(mesh):
    scale = [float(v) for v in mesh.get("scale", "1 1 1").split()]
    return scale[0]


def build(urdf, facts, mu, dt):
    """The plant of `urdf` (collisions replaced, see the module's notes) in a diagram."""
    tree = ET.parse(urdf)
    supports = {}
    for link in tree.getroot().iter("link"):
        for c in list(link.findall("collision")):
            if link.get("name") in facts["casters"]["links"]:
                supports.setdefault(link.get("name"), []).append(c)
            link.remove(c)
        # Nothing is drawn: the visuals' meshes need not be formats Drake reads.
        for visual in list(link.findall("visual")):
            link.remove(visual)
    # Drake needs the file's folder for relative names; the meshes are absolute already.
    text = ET.tostring(tree.getroot(), encoding="unicode")
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlantSceneGraph(builder, time_step=dt)
    plant.set_discrete_contact_approximation(DiscreteContactApproximation.kSap)
    plant.set_sap_near_rigid_threshold(0.0)
    plant.set_contact_model(ContactModel.kPoint)
    Parser(plant).AddModelsFromString(text, "urdf")
    wheels = [facts["right_wheel"]["joint"], facts["left_wheel"]["joint"]]
    radius = facts["wheel_radius"]["value"]
    for name in wheels:
        body = plant.GetJointByName(name).child_body()
        plant.RegisterCollisionGeometry(body, RigidTransform(), Sphere(radius),
                                        f"{name}_ball", contact(mu))
    left_out = []
    for link, collisions in supports.items():
        body = plant.GetBodyByName(link)
        for k, c in enumerate(collisions):
            g = c.find("geometry")[0]
            if g.tag == "sphere":
                shape = Sphere(float(g.get("radius")))
            elif g.tag == "cylinder":
                shape = Sphere(float(g.get("radius")))
            elif g.tag == "box":
                shape = Box(*[float(v) for v in g.get("size").split()])
            elif g.tag == "mesh" and g.get("filename", "").lower().endswith(".stl"):
                shape = Convex(stl_as_obj(g.get("filename")), scale_of(g))
            else:
                left_out.append(f"{link} ({g.tag})")
                continue
            plant.RegisterCollisionGeometry(body, origin(c), shape, f"{link}_{k}", contact(0.0))
    plant.RegisterCollisionGeometry(plant.world_body(), RigidTransform(), HalfSpace(), "floor",
                                    contact(mu))
    plant.Finalize()
    frictions = [j.get("name") for j in tree.getroot().iter("joint")
                 if j.find("dynamics") is not None and float(j.find("dynamics").get("friction", "0")) > 0]
    if frictions:
        print(f"note: Drake's URDF joints have no Coulomb friction; the replay leaves out that of "
              f"{', '.join(frictions)} (mobman's plants and MuJoCo have it)")
    if left_out:
        print(f"note: supports left out of the Drake model (meshes): {', '.join(left_out)}")
    return plant, builder.Build()


def main():
    args = yardstick_robot.arguments(__doc__)
    rows, dt, urdf, facts = yardstick_robot.load_run(args.run)
    terrain = facts["terrain"]
    if any(terrain.get(k) for k in ("grade", "mu", "regions", "obstacles", "heightfield")):
        raise SystemExit(f"{args.run}: the run has a [terrain]; the Drake yardstick models the "
                         "flat floor with one μ only (scripts/mujoco_yardstick.sh models terrain)")
    plant, diagram = build(urdf, facts, args.mu, dt)
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    plant_context = plant.GetMyMutableContextFromRoot(context)
    joints = facts["coordinates"][3:]
    root = plant.GetBodyByName(facts["root_link"])
    first = rows[0]
    plant.SetFreeBodyPose(plant_context, root, RigidTransform(
        RollPitchYaw(0.0, 0.0, float(first["base_yaw"])),
        [float(first["base_x"]), float(first["base_y"]), facts["base_height"]]))
    joint = {j: plant.GetJointByName(j) for j in joints}
    for j in joints:
        q = plant.GetPositions(plant_context)
        q[joint[j].position_start()] = float(first[j])
        plant.SetPositions(plant_context, q)
    torques = [c[len("tau_"):] for c in rows[0] if c.startswith("tau_")]
    wheels = {facts["right_wheel"]["joint"], facts["left_wheel"]["joint"]}
    servoed = [j for j in joints if j not in wheels]
    force_port = plant.get_applied_generalized_force_input_port()
    simulator.Initialize()
    out_rows = []
    started = time.perf_counter()
    for row in rows:
        pose = plant.GetFreeBodyPose(plant_context, root)
        q, v = plant.GetPositions(plant_context), plant.GetVelocities(plant_context)
        out_rows.append([context.get_time(), pose.translation()[0], pose.translation()[1],
                         RollPitchYaw(pose.rotation()).yaw_angle()]
                        + [q[joint[j].position_start()] for j in joints])
        tau = np.zeros(plant.num_velocities())
        for j in torques:
            tau[joint[j].velocity_start()] = float(row[f"tau_{j}"])
        if servoed:
            mobility = np.linalg.inv(plant.CalcMassMatrix(plant_context))
            yardstick_robot.servo(tau, mobility, row, [
                (j, q[joint[j].position_start()], v[joint[j].velocity_start()],
                 joint[j].velocity_start()) for j in servoed])
        force_port.FixValue(plant_context, tau)
        simulator.AdvanceTo(context.get_time() + dt)
    yardstick_robot.finish(args.run, args.out, "Drake", "drake.csv", joints, out_rows,
                           time.perf_counter() - started)


if __name__ == "__main__":
    main()

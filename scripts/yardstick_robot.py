#!/usr/bin/env python3
"""What the second-engine yardsticks (`mujoco_yardstick.py`, `drake_yardstick.py`) share: the
robot of a mobman run folder as mobman loaded it, and the replay's inputs.

The robot is the run folder's own `robot.urdf` (a `.xacro` already expanded) with every mesh
name replaced by the file mobman resolved it to (`robot.json`'s `meshes`), and every visual or
collision whose mesh mobman could not resolve dropped, as mobman drops it (a published robot's
`package://` meshes of a package that is not there stop an engine's own loader, not mobman).
Its roles and facts are `mobman inspect --json` on that file with the run's roles, through the
`mobman` binary: `$MOBMAN`, else target/release/mobman, else target/debug/mobman, else `mobman`
on the PATH.
"""

import csv
import json
import os
import subprocess
import xml.etree.ElementTree as ET

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def mobman_binary():
    for candidate in (os.environ.get("MOBMAN"),
                      os.path.join(ROOT, "target/release/mobman"),
                      os.path.join(ROOT, "target/debug/mobman")):
        if candidate and os.path.exists(candidate):
            return candidate
    return "mobman"


def inspect(urdf, roles):
    args = [mobman_binary(), "inspect", urdf, "--json"]
    flags = {"right_wheel": "--right-wheel", "left_wheel": "--left-wheel",
             "wheel_radius": "--wheel-radius", "end_effector": "--end-effector"}
    for key, flag in flags.items():
        named = roles.get(key)
        if named is not None:
            args += [flag, str(named["value"])]
    if roles.get("casters") is not None:
        args += ["--casters", ",".join(roles["casters"]["value"])]
    if roles.get("repair_inertia") is not None and roles["repair_inertia"]["value"]:
        args += ["--repair-inertia"]
    return json.loads(subprocess.run(args, check=True, capture_output=True, text=True).stdout)


def resolved_urdf(run):
    """`robot.urdf` of the run folder with its meshes resolved as mobman resolved them, written
    beside it as `yardstick_robot.urdf`; returns its path and the run's roles."""
    provenance = json.load(open(os.path.join(run, "robot.json")))
    meshes = provenance.get("meshes", {})
    tree = ET.parse(os.path.join(run, "robot.urdf"))
    for link in tree.getroot().iter("link"):
        for tag in ("visual", "collision"):
            for element in list(link.findall(tag)):
                mesh = element.find("geometry/mesh")
                if mesh is None:
                    continue
                found = meshes.get(mesh.get("filename"))
                if found is None:
                    link.remove(element)
                else:
                    mesh.set("filename", os.path.abspath(found))
    path = os.path.join(run, "yardstick_robot.urdf")
    tree.write(path)
    return path, provenance.get("roles", {})


def load_run(run):
    """The run's log rows, its control period, the resolved URDF's path and its inspect facts."""
    summary = json.load(open(os.path.join(run, "summary.json")))
    with open(os.path.join(run, "log.csv")) as f:
        rows = list(csv.DictReader(f))
    urdf, roles = resolved_urdf(run)
    return rows, summary["control_period"], urdf, inspect(urdf, roles)


def write_replay(path, joints, out_rows):
    """Writes a replay with mobman's column names, the heading unwrapped as mobman logs it."""
    import math
    for k in range(1, len(out_rows)):
        d = out_rows[k][3] - out_rows[k - 1][3]
        out_rows[k][3] -= 2 * math.pi * round(d / (2 * math.pi))
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["t", "base_x", "base_y", "base_yaw"] + joints)
        w.writerows(out_rows)

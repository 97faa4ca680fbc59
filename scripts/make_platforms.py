#!/usr/bin/env python3
"""Writes mobman's two example platforms besides the report's robots (standard library only).

    python3 scripts/make_platforms.py

- urdf/mini_mm.urdf: a small robot (about 30 cm, 1.6 kg, wheels of 3 cm radius, two ball
  casters, a yaw-pitch-pitch-pitch arm with a mimicked two-finger gripper).
- urdf/big_mm_description/: a ROS-style package for a large robot (about 100 kg): package.xml,
  urdf/big_mm.urdf with package:// STL meshes for the wheels and the base (the casters exist only
  as bumps of the base mesh), a prismatic torso, a pan-tilt head, a seven-joint arm with roll
  joints and <dynamics> damping and friction, two prismatic fingers with degenerate inertias
  (a zero principal moment, as thin-plate fingers are often written), and the sidecar that asks
  for their repair.

Masses are realistic; every inertia is that of the solid primitive the link is drawn as.
"""
import math
import os
import struct

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "urdf")


def box_inertia(m, x, y, z):
    return (m * (y * y + z * z) / 12, m * (x * x + z * z) / 12, m * (x * x + y * y) / 12)


def cylinder_inertia(m, r, length, axis):
    radial = m * (3 * r * r + length * length) / 12
    axial = m * r * r / 2
    return tuple(axial if a == axis else radial for a in "xyz")


def sphere_inertia(m, r):
    i = 0.4 * m * r * r
    return (i, i, i)


def inertial(m, com, diag):
    return (
        f'    <inertial>\n      <origin xyz="{com[0]:g} {com[1]:g} {com[2]:g}"/>\n'
        f'      <mass value="{m:g}"/>\n'
        f'      <inertia ixx="{diag[0]:.6g}" ixy="0" ixz="0" iyy="{diag[1]:.6g}" iyz="0" izz="{diag[2]:.6g}"/>\n'
        f"    </inertial>\n"
    )


def collision(geometry, xyz=(0, 0, 0), rpy=(0, 0, 0)):
    return (
        f'    <collision>\n      <origin xyz="{xyz[0]:g} {xyz[1]:g} {xyz[2]:g}" rpy="{rpy[0]:g} {rpy[1]:g} {rpy[2]:g}"/>\n'
        f"      <geometry>{geometry}</geometry>\n    </collision>\n"
    )


def link(name, body=""):
    return f'  <link name="{name}">\n{body}  </link>\n'


def joint(name, kind, parent, child, xyz, axis=None, limit=None, dynamics=None, mimic=None):
    s = f'  <joint name="{name}" type="{kind}">\n    <parent link="{parent}"/>\n    <child link="{child}"/>\n'
    s += f'    <origin xyz="{xyz[0]:g} {xyz[1]:g} {xyz[2]:g}"/>\n'
    if axis:
        s += f'    <axis xyz="{axis[0]:g} {axis[1]:g} {axis[2]:g}"/>\n'
    if limit:
        s += "    <limit " + " ".join(f'{k}="{v:g}"' for k, v in limit.items()) + "/>\n"
    if dynamics:
        s += "    <dynamics " + " ".join(f'{k}="{v:g}"' for k, v in dynamics.items()) + "/>\n"
    if mimic:
        s += f'    <mimic joint="{mimic}" multiplier="1" offset="0"/>\n'
    return s + "  </joint>\n"


def box_link(name, m, size, center):
    return link(
        name,
        inertial(m, center, box_inertia(m, *size))
        + collision(f'<box size="{size[0]:g} {size[1]:g} {size[2]:g}"/>', center),
    )


def mini():
    r = 0.03
    out = ['<?xml version="1.0"?>\n<!-- Written by scripts/make_platforms.py: a small mobile manipulator, 1.6 kg. -->\n<robot name="mini_mm">\n']
    out.append(box_link("base_link", 0.9, (0.26, 0.18, 0.05), (0, 0, 0.02)))
    for side, y in (("left", 0.11), ("right", -0.11)):
        out.append(link(f"wheel_{side}_link", inertial(0.04, (0, 0, 0), cylinder_inertia(0.04, r, 0.02, "y"))
                        + collision(f'<cylinder radius="{r:g}" length="0.02"/>', rpy=(1.5708, 0, 0))))
        out.append(joint(f"wheel_{side}_joint", "continuous", "base_link", f"wheel_{side}_link", (0, y, 0), (0, 1, 0),
                         {"effort": 0.6, "velocity": 30}))
    for side, x in (("front", 0.11), ("back", -0.11)):
        out.append(link(f"caster_{side}_link", inertial(0.01, (0, 0, 0), sphere_inertia(0.01, 0.01))
                        + collision('<sphere radius="0.01"/>')))
        out.append(joint(f"caster_{side}_joint", "fixed", "base_link", f"caster_{side}_link", (x, 0, -0.02)))
    out.append(link("arm_base_link", inertial(0.05, (0, 0, 0.01), cylinder_inertia(0.05, 0.025, 0.02, "z"))))
    out.append(joint("arm_mount", "fixed", "base_link", "arm_base_link", (0.06, 0, 0.045)))
    arm = [
        ("joint1", "arm_base_link", "link1", (0, 0, 0.02), (0, 0, 1), 0.08, (0.04, 0.04, 0.04), (0, 0, 0.02), 1.0, (-2.8, 2.8)),
        ("joint2", "link1", "link2", (0, 0, 0.04), (0, 1, 0), 0.07, (0.025, 0.025, 0.12), (0, 0, 0.06), 1.5, (-1.8, 1.8)),
        ("joint3", "link2", "link3", (0, 0, 0.12), (0, 1, 0), 0.05, (0.02, 0.02, 0.10), (0, 0, 0.05), 1.0, (-2.2, 2.2)),
        ("joint4", "link3", "link4", (0, 0, 0.10), (0, 1, 0), 0.04, (0.02, 0.03, 0.04), (0, 0, 0.02), 0.5, (-1.9, 1.9)),
    ]
    for name, parent, child, xyz, axis, m, size, center, effort, (lo, hi) in arm:
        out.append(box_link(child, m, size, center))
        out.append(joint(name, "revolute", parent, child, xyz, axis,
                         {"lower": lo, "upper": hi, "effort": effort, "velocity": 3}))
    out.append(box_link("gripper_link", 0.03, (0.02, 0.04, 0.02), (0, 0, 0.01)))
    out.append(joint("gripper_mount", "fixed", "link4", "gripper_link", (0, 0, 0.04)))
    for side, sign in (("left", 1), ("right", -1)):
        out.append(box_link(f"finger_{side}_link", 0.005, (0.005, 0.005, 0.02), (0, 0, 0.01)))
        out.append(joint(f"finger_{side}_joint", "prismatic", "gripper_link", f"finger_{side}_link",
                         (0, 0.005 * sign, 0.02), (0, sign, 0), {"lower": 0, "upper": 0.015, "effort": 5, "velocity": 0.05},
                         mimic="finger_left_joint" if side == "right" else None))
    out.append(link("tool_link"))
    out.append(joint("tool_joint", "fixed", "gripper_link", "tool_link", (0, 0, 0.04)))
    out.append("</robot>\n")
    with open(os.path.join(ROOT, "mini_mm.urdf"), "w") as f:
        f.write("".join(out))


def write_stl(path, triangles):
    with open(path, "wb") as f:
        f.write(b"mobman scripts/make_platforms.py".ljust(80, b" "))
        f.write(struct.pack("<I", len(triangles)))
        for a, b, c in triangles:
            u = [b[i] - a[i] for i in range(3)]
            v = [c[i] - a[i] for i in range(3)]
            n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
            norm = math.sqrt(sum(x * x for x in n)) or 1.0
            f.write(struct.pack("<3f", *[x / norm for x in n]))
            for p in (a, b, c):
                f.write(struct.pack("<3f", *p))
            f.write(b"\0\0")


def box_triangles(lo, hi):
    corners = [(x, y, z) for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
    faces = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    tris = []
    for a, b, c, d in faces:
        tris += [(corners[a], corners[b], corners[c]), (corners[a], corners[c], corners[d])]
    return tris


def sphere_triangles(center, r, rings=6, segments=12):
    def point(i, j):
        theta = math.pi * i / rings
        phi = 2 * math.pi * j / segments
        return (center[0] + r * math.sin(theta) * math.cos(phi),
                center[1] + r * math.sin(theta) * math.sin(phi),
                center[2] + r * math.cos(theta))
    tris = []
    for i in range(rings):
        for j in range(segments):
            a, b, c, d = point(i, j), point(i + 1, j), point(i + 1, j + 1), point(i, j + 1)
            if i > 0:
                tris.append((a, b, d))
            if i < rings - 1:
                tris.append((b, c, d))
    return tris


def wheel_triangles(r, width, segments=32):
    """A cylinder along y, centred on the origin, with a vertex at the bottom (-z)."""
    tris = []
    ring = [(r * math.cos(2 * math.pi * k / segments), r * math.sin(2 * math.pi * k / segments)) for k in range(segments)]
    for k in range(segments):
        (x0, z0), (x1, z1) = ring[k], ring[(k + 1) % segments]
        a, b = (x0, -width / 2, z0), (x1, -width / 2, z1)
        c, d = (x1, width / 2, z1), (x0, width / 2, z0)
        tris += [(a, b, c), (a, c, d)]
        tris.append(((0, -width / 2, 0), b, a))
        tris.append(((0, width / 2, 0), d, c))
    return tris


def big():
    pkg = os.path.join(ROOT, "big_mm_description")
    os.makedirs(os.path.join(pkg, "urdf"), exist_ok=True)
    os.makedirs(os.path.join(pkg, "meshes"), exist_ok=True)
    with open(os.path.join(pkg, "package.xml"), "w") as f:
        f.write('<?xml version="1.0"?>\n<package format="3">\n  <name>big_mm_description</name>\n'
                "  <version>0.1.0</version>\n  <description>mobman's large example platform (meshes written by scripts/make_platforms.py)</description>\n"
                "  <maintainer email=\"mobman@example.org\">mobman</maintainer>\n  <license>MIT</license>\n</package>\n")
    r = 0.1
    base_lo, base_hi = (-0.3, -0.22, -0.04), (0.3, 0.22, 0.30)
    base = box_triangles(base_lo, base_hi)
    for x in (0.25, -0.25):
        base += sphere_triangles((x, 0, -0.07), 0.03)
    write_stl(os.path.join(pkg, "meshes", "base.stl"), base)
    write_stl(os.path.join(pkg, "meshes", "wheel.stl"), wheel_triangles(r, 0.05))

    def mesh(name):
        return f'<mesh filename="package://big_mm_description/meshes/{name}.stl"/>'

    out = ['<?xml version="1.0"?>\n<!-- Written by scripts/make_platforms.py: a large mobile manipulator, about 100 kg. -->\n<robot name="big_mm">\n']
    size = [base_hi[i] - base_lo[i] for i in range(3)]
    center = [(base_hi[i] + base_lo[i]) / 2 for i in range(3)]
    out.append(link("base_link", inertial(75, center, box_inertia(75, *size)) + collision(mesh("base"))))
    for side, y in (("left", 0.26), ("right", -0.26)):
        out.append(link(f"wheel_{side}_link", inertial(2.0, (0, 0, 0), cylinder_inertia(2.0, r, 0.05, "y")) + collision(mesh("wheel"))))
        out.append(joint(f"wheel_{side}_joint", "continuous", "base_link", f"wheel_{side}_link", (0, y, 0), (0, 1, 0),
                         {"effort": 40, "velocity": 15}))
    out.append(box_link("torso_lift_link", 10, (0.2, 0.3, 0.6), (0, 0, 0.1)))
    out.append(joint("torso_lift_joint", "prismatic", "base_link", "torso_lift_link", (-0.1, 0, 0.30), (0, 0, 1),
                     {"lower": 0, "upper": 0.35, "effort": 500, "velocity": 0.1}, {"damping": 100}))
    out.append(box_link("head_pan_link", 1.0, (0.1, 0.1, 0.05), (0, 0, 0.025)))
    out.append(joint("head_pan_joint", "revolute", "torso_lift_link", "head_pan_link", (0, 0, 0.42), (0, 0, 1),
                     {"lower": -1.6, "upper": 1.6, "effort": 5, "velocity": 2}))
    out.append(box_link("head_tilt_link", 0.8, (0.08, 0.2, 0.08), (0.02, 0, 0)))
    out.append(joint("head_tilt_joint", "revolute", "head_pan_link", "head_tilt_link", (0.03, 0, 0.07), (0, 1, 0),
                     {"lower": -0.8, "upper": 1.4, "effort": 5, "velocity": 2}))
    # Seven joints: pan, lift, roll, flex, roll, flex, roll (the arm stretches along +x at zero).
    arm = [
        ("shoulder_pan_joint", "torso_lift_link", "shoulder_pan_link", (0.15, 0, 0.30), (0, 0, 1), 2.5, (0.12, 0.12, 0.1), (0, 0, 0.0), 60, (-1.6, 1.6), 0.0),
        ("shoulder_lift_joint", "shoulder_pan_link", "shoulder_lift_link", (0.1, 0, 0.05), (0, 1, 0), 2.2, (0.1, 0.1, 0.1), (0.02, 0, 0), 120, (-1.2, 1.5), 0.0),
        ("upperarm_roll_joint", "shoulder_lift_link", "upperarm_roll_link", (0.08, 0, 0), (1, 0, 0), 2.0, (0.3, 0.08, 0.08), (0.15, 0, 0), 40, (-3.0, 3.0), 0.0),
        ("elbow_flex_joint", "upperarm_roll_link", "elbow_flex_link", (0.3, 0, 0), (0, 1, 0), 1.6, (0.1, 0.08, 0.08), (0.03, 0, 0), 60, (-2.2, 2.2), 0.0),
        ("forearm_roll_joint", "elbow_flex_link", "forearm_roll_link", (0.08, 0, 0), (1, 0, 0), 1.4, (0.25, 0.07, 0.07), (0.12, 0, 0), 30, (-3.0, 3.0), 0.05),
        ("wrist_flex_joint", "forearm_roll_link", "wrist_flex_link", (0.25, 0, 0), (0, 1, 0), 0.8, (0.08, 0.06, 0.06), (0.02, 0, 0), 20, (-2.1, 2.1), 0.05),
        ("wrist_roll_joint", "wrist_flex_link", "wrist_roll_link", (0.07, 0, 0), (1, 0, 0), 0.5, (0.05, 0.06, 0.06), (0.02, 0, 0), 10, (-3.0, 3.0), 0.05),
    ]
    for name, parent, child, xyz, axis, m, size, center, effort, (lo, hi), friction in arm:
        out.append(box_link(child, m, size, center))
        out.append(joint(name, "revolute", parent, child, xyz, axis,
                         {"lower": lo, "upper": hi, "effort": effort, "velocity": 2},
                         {"damping": 0.5, "friction": friction}))
    out.append(box_link("gripper_link", 0.6, (0.06, 0.12, 0.05), (0.03, 0, 0)))
    out.append(joint("gripper_mount", "fixed", "wrist_roll_link", "gripper_link", (0.05, 0, 0)))
    for side, sign in (("left", 1), ("right", -1)):
        # A thin plate written with a zero principal moment: degenerate, repaired on request.
        body = ('    <inertial>\n      <origin xyz="0.03 0 0"/>\n      <mass value="0.05"/>\n'
                '      <inertia ixx="1e-05" ixy="0" ixz="0" iyy="1e-05" iyz="0" izz="0"/>\n    </inertial>\n')
        out.append(link(f"finger_{side}_link", body))
        out.append(joint(f"finger_{side}_joint", "prismatic", "gripper_link", f"finger_{side}_link",
                         (0.06, 0.01 * sign, 0), (0, sign, 0), {"lower": 0, "upper": 0.04, "effort": 60, "velocity": 0.05},
                         mimic="finger_left_joint" if side == "right" else None))
    out.append(link("gripper_tool_frame"))
    out.append(joint("gripper_tool_joint", "fixed", "gripper_link", "gripper_tool_frame", (0.12, 0, 0)))
    out.append("</robot>\n")
    with open(os.path.join(pkg, "urdf", "big_mm.urdf"), "w") as f:
        f.write("".join(out))
    with open(os.path.join(pkg, "urdf", "big_mm.mobman.toml"), "w") as f:
        f.write("# What detection cannot decide for big_mm.urdf (read by mobman next to the URDF).\n"
                "[roles]\n"
                "# The fingers are written with a zero principal moment (izz = 0): repair them by the\n"
                "# smallest change that makes them physical, printed by `mobman inspect`.\n"
                "repair_inertia = true\n")


if __name__ == "__main__":
    mini()
    big()

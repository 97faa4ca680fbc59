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
import math
import os
import subprocess
import sys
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


def arguments(doc):
    """The command line both yardsticks take: RUN_DIR [--out FILE.csv] [--mu 0.8]."""
    import argparse
    parser = argparse.ArgumentParser(description=doc.split("\n\n")[0])
    parser.add_argument("run")
    parser.add_argument("--out")
    parser.add_argument("--mu", type=float, default=0.8)
    return parser.parse_args()


def freeze_joints(urdf, coordinates):
    """Makes every movable joint of `urdf` that is none of mobman's `coordinates` fixed, in place:
    the joints mobman holds rigid (a caster's swivel and wheel, which it models as a support) are
    rigid in the engine too. Left free, a frictionless caster's swivel keeps its own yaw inertia
    out of the platform's, and the engine's platform turned 7 mrad further on the Pioneer 3-DX."""
    tree = ET.parse(urdf)
    for joint in tree.getroot().iter("joint"):
        if joint.get("type") not in ("fixed", "floating") and joint.get("name") not in coordinates:
            joint.set("type", "fixed")
            for tag in ("axis", "limit", "dynamics", "mimic"):
                for element in joint.findall(tag):
                    joint.remove(element)
    tree.write(urdf)


def load_run(run):
    """The run's log rows, its control period, the resolved URDF's path and its inspect facts
    (the URDF's joints that mobman holds rigid made fixed: `freeze_joints`)."""
    summary = json.load(open(os.path.join(run, "summary.json")))
    with open(os.path.join(run, "log.csv")) as f:
        rows = list(csv.DictReader(f))
    urdf, roles = resolved_urdf(run)
    facts = inspect(urdf, roles)
    freeze_joints(urdf, set(facts["coordinates"]))
    # The actuators the run's joints had ([actuators]): their reflected rotor inertia, the
    # gear's friction and damping, and the drivetrains that `Drive` runs again.
    facts["actuators"] = summary.get("actuators", [])
    facts["terrain"] = summary.get("terrain") or {}
    facts["run"] = run
    facts["gravity"] = gravity(summary)
    return rows, summary["control_period"], urdf, facts


def gravity(summary):
    """The run's gravity in the ground's frame: the scenario's `[robot] gravity` (default 9.81)
    tilted by its `[terrain]` grade towards `uphill` (docs/terrain.md), as mobman's plants have it."""
    import math
    import tomllib
    g = 9.81
    scenario = summary.get("scenario_file")
    if scenario and os.path.exists(scenario):
        with open(scenario, "rb") as f:
            g = float(tomllib.load(f).get("robot", {}).get("gravity", g))
    terrain = summary.get("terrain") or {}
    slope = math.atan(float(terrain.get("grade", 0.0)))
    uphill = float(terrain.get("uphill", 0.0))
    if slope == 0.0:
        return [0.0, 0.0, -g]
    return [-g * math.sin(slope) * math.cos(uphill), -g * math.sin(slope) * math.sin(uphill),
            -g * math.cos(slope)]


def uneven(record):
    """Whether the ground of a run's summary (or a scenario's table) has obstacles or a
    heightfield: the planar plants stop there."""
    terrain = record.get("terrain") or {}
    return bool(terrain.get("obstacles") or terrain.get("heightfield"))


def region_contains(region, x, y):
    """Whether the ground point (x, y) lies on a `[[terrain.regions]]` entry (src/terrain/friction.rs)."""
    import math
    if "rectangle" in region:
        r = region["rectangle"]
        return r["min"][0] <= x <= r["max"][0] and r["min"][1] <= y <= r["max"][1]
    if "disc" in region:
        d = region["disc"]
        return math.hypot(x - d["center"][0], y - d["center"][1]) <= d["radius"]
    if "strip" in region:
        s = region["strip"]
        a = s.get("direction", 0.0)
        across = -math.sin(a) * x + math.cos(a) * y
        return float(s["from"]) <= across <= float(s["to"])
    inside, v = False, region.get("polygon", [])
    for i in range(len(v)):
        (ax, ay), (bx, by) = v[i], v[i - 1]
        if (ay > y) != (by > y) and x < ax + (y - ay) / (by - ay) * (bx - ax):
            inside = not inside
    return inside


def mu_at(terrain, own, x, y):
    """The μ at (x, y): the last region containing it, else the table's `mu`, else `own`."""
    for region in reversed(terrain.get("regions", [])):
        if region_contains(region, x, y):
            return float(region["mu"])
    return float(terrain.get("mu", own))


def write_replay(path, joints, out_rows):
    """Writes a replay with mobman's column names, the heading unwrapped as mobman logs it."""
    for k in range(1, len(out_rows)):
        d = out_rows[k][3] - out_rows[k - 1][3]
        out_rows[k][3] -= 2 * math.pi * round(d / (2 * math.pi))
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["t", "base_x", "base_y", "base_yaw"] + joints)
        w.writerows(out_rows)


# Every joint but the wheels follows its logged path: a stiff servo (20 Hz, critically damped,
# scaled by the joint's own inertia) around the logged torque as feed-forward. An arm replayed
# open loop falls off its unstable posture within a second; the wheels, whose motion is the
# comparison, get their logged torques alone.
SERVO = 2 * math.pi * 20.0


def servo(tau, mobility, row, servoed):
    """Adds the servo's force to `tau` for each `(name, q, v, index)` of `servoed` (the joint's
    position and rate now, its velocity index), `mobility` the inverse mass matrix."""
    for name, q, v, i in servoed:
        inertia = 1.0 / mobility[i, i]  # the joint's effective inertia
        error = float(row[name]) - q
        rate = float(row[f"{name}_rate"]) - v
        tau[i] += inertia * (SERVO * SERVO * error + 2 * SERVO * rate)


def finish(run, out, engine, file, joints, out_rows, seconds):
    """Writes the replay (`out`, else RUN/FILE) and says what was done."""
    out = out or os.path.join(run, file)
    write_replay(out, joints, out_rows)
    print(f"{run}: {len(out_rows)} {engine} steps in {seconds:.3f} s "
          f"({1e6 * seconds / len(out_rows):.1f} µs a step); final heading "
          f"{out_rows[-1][3]:.4f} rad, platform ({out_rows[-1][1]:.4f}, {out_rows[-1][2]:.4f}) m; "
          f"wrote {out}")


def actuator_of(applied):
    """The `[actuators]` entry of one summary record (`actuator`; `gearbox` in older runs)."""
    return applied.get("actuator", applied.get("gearbox", {}))


class Drive:
    """mobman's drivetrain (docs/drivetrains.md) written again, for an engine to run a run's
    commands (`command_<joint>`) through: the driver's continuous PI (velocity) or PID
    (position), then the DC motor's current and voltage limits on the torque-speed line. Each
    step gives the joint torque as `offset - damping * rate_after`, `damping` for the engine to
    integrate implicitly (its joint damping), decided at the step's start rate, as mobman's
    plants do. An independent transcription: a sampled driver (`rate`) is not supported."""

    def __init__(self, applied, dt):
        a = actuator_of(applied)
        self.joint = applied["joint"]
        self.interface = a.get("interface", "effort")
        self.n = a.get("gear_ratio") or 1.0
        self.eta = a.get("efficiency") or 1.0
        self.eta_back = a.get("backdrive_efficiency") or self.eta
        self.motor = a.get("motor")
        if self.motor and (self.motor.get("inductance") or 0.0) >= dt * self.motor["resistance"]:
            raise SystemExit(f"{self.joint}: an inductive winding (L/R >= the step) is not "
                             "transcribed here")
        driver = a.get("driver") or {}
        if driver.get("rate") is not None:
            raise SystemExit(f"{self.joint}: a sampled driver (rate) is not transcribed here")
        self.kp, self.ki, self.kd = (driver.get(k) or 0.0 for k in ("kp", "ki", "kd"))
        limit = a.get("velocity_limit")
        self.velocity_limit = math.inf if limit is None else float(limit)
        self.dt = dt
        self.integral = 0.0
        self.held = 0.0

    @staticmethod
    def drives(applied):
        a = actuator_of(applied)
        return a.get("motor") is not None or a.get("interface", "effort") != "effort"

    def step(self, command, position, rate):
        """The drive `(offset, damping)` of one step for `command` at the joint's state."""
        if self.interface == "velocity":
            command = max(-self.velocity_limit, min(self.velocity_limit, command))
            error = command - rate
            desired = (self.kp * command + self.ki * self.integral, self.kp)
        elif self.interface == "position":
            error = command - position
            desired = (self.kp * error + self.ki * self.integral, self.kd)
        else:
            error = 0.0
            desired = (command, 0.0)
        offset, damping, saturated = self.limit(desired, rate)
        # Anti-windup as mobman's: no integration while the last step's drive was held at a
        # limit in the direction the error pushes.
        if self.interface != "effort" and not (self.held != 0.0 and error * self.held > 0.0):
            self.integral += error * self.dt
        self.held = math.copysign(1.0, offset - damping * rate) if saturated else 0.0
        return offset, damping

    def limit(self, desired, rate):
        """The motor's limits on the desired `(offset, damping)`, and whether one binds."""
        if self.motor is None:
            return desired[0], desired[1], False
        k, r, v = (self.motor[x] for x in ("torque_constant", "resistance", "supply_voltage"))
        limit = self.motor.get("current_limit")
        limit = math.inf if limit is None else float(limit)

        def gain(current):
            return self.eta * self.n * k if current * rate >= 0.0 else self.n * k / self.eta_back

        torque = desired[0] - desired[1] * rate
        wanted = torque / gain(torque)
        emf = k * self.n * rate
        high, low = (v - emf) / r, (-v - emf) / r
        if wanted > min(high, limit):
            if high <= limit:
                g = gain(high)
                return g * v / r, g * k * self.n / r, True
            return gain(limit) * limit, 0.0, True
        if wanted < max(low, -limit):
            if low >= -limit:
                g = gain(low)
                return -g * v / r, g * k * self.n / r, True
            return -gain(-limit) * limit, 0.0, True
        return desired[0], desired[1], False


if __name__ == "__main__":
    # `yardstick_robot.py --uneven SCENARIO.toml`: exit 0 where the scenario's ground has
    # obstacles or a heightfield (yardstick.sh then replays the Rapier run).
    if len(sys.argv) == 3 and sys.argv[1] == "--uneven":
        import tomllib
        with open(sys.argv[2], "rb") as f:
            sys.exit(0 if uneven(tomllib.load(f)) else 1)
    sys.exit("usage: yardstick_robot.py --uneven SCENARIO.toml")

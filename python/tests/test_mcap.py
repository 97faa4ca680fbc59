"""run.mcap (issue 37): a three-plant run's MCAP decodes entirely with the registry's mcap
reader, its time range is the run's, and its transforms are `mobman pose`'s link frames at
sampled rows of the log."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

# CI installs the reader (.ci/run): there this test must run, not skip.
if os.environ.get("MOBMAN_REQUIRE_CLI"):
    from mcap.reader import make_reader
else:
    make_reader = pytest.importorskip("mcap.reader").make_reader

ROOT = Path(__file__).resolve().parents[2]
CH4 = ROOT / "scenarios/ch4_sim1.toml"


def rotation_of_rpy(r: float, p: float, y: float) -> np.ndarray:
    """URDF's roll, pitch, yaw (fixed x, y, z axes): R = Rz(y) Ry(p) Rx(r)."""
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def rotation_of_quaternion(x: float, y: float, z: float, w: float) -> np.ndarray:
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def test_a_three_plant_mcap_decodes_and_its_transforms_are_mobman_pose(tmp_path):
    binary = os.environ.get("MOBMAN_BIN")
    if not binary:
        pytest.skip("MOBMAN_BIN names the mobman binary")
    out = tmp_path / "ch4"
    subprocess.run([binary, "run", str(CH4), "--plant", "analytic,rapier,slip", "--out", str(out),
                    "--no-plots", "--mcap", "--set", "duration=0.5"], check=True, capture_output=True)
    topics, times, tf = {}, [], {}
    with open(out / "run.mcap", "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        for schema, channel, message in reader.iter_messages():
            decoded = json.loads(message.data)  # every message decodes
            topics[channel.topic] = topics.get(channel.topic, 0) + 1
            times.append(message.log_time)
            if channel.topic.endswith("/tf"):
                tf.setdefault(channel.topic, []).append(decoded)
        names = sorted(a.name for a in reader.iter_attachments())
    rows = 501
    for plant in ("analytic", "rapier", "slip"):
        for topic in ("tf", "joint_states", "platform/pose", "platform/twist", "signals"):
            assert topics[f"/{plant}/{topic}"] == rows, (plant, topic)
        assert topics[f"/{plant}/robot_description"] == 1
    assert "robot.urdf" in names
    # The time range is the run's.
    assert min(times) == 0 and max(times) == 500_000_000
    assert summary.statistics.message_end_time == 500_000_000
    # The transforms at sampled rows: `mobman pose` at that row's coordinates.
    for plant, tolerance in (("analytic", 1e-9), ("slip", 1e-9), ("rapier", 2e-3)):
        header = (out / plant / "log.csv").read_text().splitlines()[0].split(",")
        data = np.loadtxt(out / plant / "log.csv", delimiter=",", skiprows=1)
        pose_q = None
        coordinates = json.loads(subprocess.run(
            [binary, "pose", str(out / plant / "robot.urdf"), "--json"],
            check=True, capture_output=True, text=True).stdout)["coordinates"]
        for row in (0, 123, 500):
            q = [data[row, header.index(c)] for c in coordinates]
            pose_q = json.loads(subprocess.run(
                [binary, "pose", str(out / plant / "robot.urdf"),
                 "--q=" + ",".join(repr(float(x)) for x in q), "--json"], check=True, capture_output=True, text=True).stdout)
            transforms = {t["child_frame_id"]: t for t in tf[f"/{plant}/tf"][row]["transforms"]}
            assert transforms[f"{plant}/{pose_q['links'][0]['name']}"]["parent_frame_id"] == "world"
            for link in pose_q["links"]:
                t = transforms[f"{plant}/{link['name']}"]
                p = [t["translation"][k] for k in "xyz"]
                np.testing.assert_allclose(p, link["position"], atol=tolerance, rtol=0)
                r = t["rotation"]
                np.testing.assert_allclose(rotation_of_quaternion(r["x"], r["y"], r["z"], r["w"]),
                                           rotation_of_rpy(*link["rpy"]), atol=max(tolerance, 1e-12) * 10, rtol=0)
        assert pose_q is not None

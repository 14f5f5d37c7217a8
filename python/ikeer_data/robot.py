"""The robot a run targeted, as a trainer needs it: joint order and URDF limits, and the checks
ikeer's `robot_attributes` filter applies to joint trajectories, for checking what a model
generates before it goes to a robot.

    robot = RobotLimits.from_robot_yaml("configs/robots/unitree_g1_29dof/robot.yaml")
    order = robot.check_joint_order(meta["joint_names"])     # raises unless it is the SDK order
    report = robot.check(dof, fps=30)                        # limits and velocities, per joint
    dof = robot.clip(dof)                                    # into [lower, upper]
"""

import os
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from typing import Dict, List, Sequence

import numpy as np


def _robot_yaml(path: str) -> Dict[str, object]:
    """The `urdf` and `joints` keys of an ikeer robot.yaml (PyYAML when present)."""
    with open(path) as f:
        text = f.read()
    try:
        import yaml  # Debian's python3-yaml; optional
        doc = yaml.safe_load(text)
        return {"urdf": doc.get("urdf"), "joints": list(doc.get("joints") or []),
                "name": doc.get("name")}
    except ImportError:
        pass
    doc = {"urdf": None, "joints": [], "name": None}
    in_joints = False
    for line in text.splitlines():
        line = line.split("#", 1)[0].rstrip()
        if not line:
            continue
        m = re.match(r"^(\w+):\s*(.*)$", line)
        if m:
            in_joints = m.group(1) == "joints"
            if m.group(1) in ("urdf", "name"):
                doc[m.group(1)] = m.group(2).strip() or None
            continue
        m = re.match(r"^\s+-\s+(\S+)$", line)
        if in_joints and m:
            doc["joints"].append(m.group(1))
    return doc


@dataclass
class RobotLimits:
    joint_names: List[str]  # the robot's q order (SDK order for the G1)
    lower: np.ndarray  # rad
    upper: np.ndarray  # rad
    velocity: np.ndarray  # rad/s

    @staticmethod
    def from_urdf(urdf_path: str, joint_names: Sequence[str]) -> "RobotLimits":
        """Limits of `joint_names` (in that order) from a URDF's <limit> elements."""
        try:
            root = ET.parse(urdf_path).getroot()
        except (ET.ParseError, OSError) as e:
            raise ValueError(f"{urdf_path}: not a readable URDF ({e})") from None
        found = {}
        for j in root.iter("joint"):
            lim = j.find("limit")
            if j.get("type") in ("revolute", "prismatic") and lim is not None:
                found[j.get("name")] = (float(lim.get("lower")), float(lim.get("upper")),
                                        float(lim.get("velocity", "inf")))
        missing = [n for n in joint_names if n not in found]
        if missing:
            raise ValueError(f"{urdf_path}: no limited joint(s) {missing}")
        arr = np.array([found[n] for n in joint_names], dtype=np.float64)
        return RobotLimits(list(joint_names), arr[:, 0], arr[:, 1], arr[:, 2])

    @staticmethod
    def from_robot_yaml(robot_yaml: str) -> "RobotLimits":
        doc = _robot_yaml(robot_yaml)
        if not doc["urdf"] or not doc["joints"]:
            raise ValueError(f"{robot_yaml}: needs `urdf` and `joints`")
        urdf = os.path.join(os.path.dirname(robot_yaml), doc["urdf"])
        return RobotLimits.from_urdf(urdf, doc["joints"])

    def check_joint_order(self, joint_names: Sequence[str]) -> List[str]:
        """Raises ValueError unless `joint_names` (a shard's metadata) is this robot's order."""
        if list(joint_names) != self.joint_names:
            diff = [(i, a, b) for i, (a, b) in enumerate(zip(joint_names, self.joint_names))
                    if a != b]
            raise ValueError(f"joint order differs from the robot's: {len(joint_names)} vs "
                             f"{len(self.joint_names)} joints, first differences {diff[:3]}")
        return list(joint_names)

    def clip(self, dof: np.ndarray) -> np.ndarray:
        return np.clip(dof, self.lower, self.upper)

    def check(self, dof: np.ndarray, fps: float, limit_tolerance_rad: float = 0.01,
              velocity_limit_scale: float = 1.0) -> Dict[str, object]:
        """robot_attributes' joint_limits and joint_velocity checks on (T, joints) angles:
        a frame violates a limit when a joint is beyond [lower, upper] by more than the
        tolerance, a velocity when |q[t+1] - q[t]| * fps exceeds scale x the URDF limit."""
        dof = np.asarray(dof, dtype=np.float64)
        if dof.ndim != 2 or dof.shape[1] != len(self.joint_names):
            raise ValueError(f"dof has shape {dof.shape}, expected (T, {len(self.joint_names)})")
        excess = np.maximum(self.lower - dof, dof - self.upper)  # > 0 outside
        limit_frames = (excess > limit_tolerance_rad).any(axis=1)
        speed = np.abs(np.diff(dof, axis=0)) * fps
        ratio = speed / (velocity_limit_scale * self.velocity)
        velocity_frames = (ratio > 1).any(axis=1) if len(speed) else np.zeros(0, bool)
        worst = int(np.argmax(excess.max(axis=0))) if dof.size else 0
        return {
            "frames": int(dof.shape[0]),
            "limit_violation_frames": int(limit_frames.sum()),
            "max_limit_excess_rad": float(max(0.0, excess.max())) if dof.size else 0.0,
            "worst_limit_joint": self.joint_names[worst],
            "velocity_violation_frames": int(velocity_frames.sum()),
            "max_velocity_ratio": float(ratio.max()) if ratio.size else 0.0,
            "ok": bool(not limit_frames.any() and not velocity_frames.any()),
        }

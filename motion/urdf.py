"""URDF text as altplan reads it: joints with their limits, links, and joints locked in place.

Drake parses the result (:mod:`motion.drake_model`); this module only reads and rewrites XML so
that what reaches Drake is the robot as tested: a joint that does not move in the test (gripper
fingers, an extra axis) becomes a ``fixed`` joint whose origin includes its locked displacement,
so Drake welds the two links exactly there. Nothing else in the file is changed.

Units are the URDF's: radians, metres, rad/s or m/s, N m or N.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np

from .spatial import skew

MOVABLE = ("revolute", "continuous", "prismatic")


class UrdfError(ValueError):
    """A URDF that cannot be read or locked as asked; ``str()`` is one line naming the field."""


@dataclass(frozen=True)
class UrdfJoint:
    """One ``<joint>``: type, links, and its ``<limit>`` (None where the file gives none)."""

    name: str
    type: str
    parent: str
    child: str
    lower: float | None = None
    upper: float | None = None
    velocity: float | None = None
    effort: float | None = None
    mimic: str | None = None  # name of the leader joint
    mimic_multiplier: float = 1.0
    mimic_offset: float = 0.0

    @property
    def movable(self) -> bool:
        return self.type in MOVABLE


def _number(text, what: str) -> float:
    """A number read from the URDF, or a one-line UrdfError naming where it is."""
    try:
        v = float(text)
    except (TypeError, ValueError):
        raise UrdfError(f"robot.urdf: {what}: {text!r} is not a number") from None
    if not np.isfinite(v):
        raise UrdfError(f"robot.urdf: {what}: {text!r} is not finite")
    return v


def _floats(text: str | None, n: int, what: str, default: float = 0.0) -> np.ndarray:
    if text is None:
        return np.full(n, default)
    values = np.array([_number(v, what) for v in text.split()], dtype=float)
    if values.size != n:
        raise UrdfError(f"robot.urdf: {what}: {text!r} must hold {n} numbers")
    return values


def _positive(el: ET.Element | None, key: str, joint: str) -> float | None:
    """A ``<limit>`` attribute; 0 or absent means the file sets no such limit."""
    if el is None or el.get(key) is None:
        return None
    v = _number(el.get(key), f"joint {joint!r} <limit {key}>")
    return v if v > 0 else None


def parse(text: str, where: str = "robot.urdf") -> tuple[ET.Element, dict[str, UrdfJoint]]:
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise UrdfError(f"{where}: not valid XML ({exc})") from None
    if root.tag != "robot":
        raise UrdfError(f"{where}: the root element is <{root.tag}>, not <robot>")
    joints = {}
    for el in root.findall("joint"):
        if el.find("parent") is None or el.find("child") is None or not el.get("name"):
            raise UrdfError(f"{where}: joint {el.get('name')!r} needs a name, a <parent link> "
                            "and a <child link>")
        lim, mimic = el.find("limit"), el.find("mimic")
        kind, name = el.get("type", ""), el.get("name")
        lower = upper = None
        if kind in ("revolute", "prismatic") and lim is not None:
            lower = _number(lim.get("lower", 0.0), f"joint {name!r} <limit lower>")
            upper = _number(lim.get("upper", 0.0), f"joint {name!r} <limit upper>")
            if not lower < upper:  # URDF's "no limits" convention for a zero range
                lower = upper = None
        ax = el.find("axis")
        if kind in MOVABLE and ax is not None and not np.linalg.norm(
                _floats(ax.get("xyz"), 3, f"joint {name!r} <axis xyz>", 1.0)) > 0:
            raise UrdfError(f"robot.urdf: joint {name!r} <axis xyz>: must not be zero")
        joints[name] = UrdfJoint(
            name, kind, el.find("parent").get("link"), el.find("child").get("link"),
            lower, upper, _positive(lim, "velocity", name), _positive(lim, "effort", name),
            None if mimic is None else mimic.get("joint"),
            1.0 if mimic is None else _number(mimic.get("multiplier", 1.0),
                                              f"joint {name!r} <mimic multiplier>"),
            0.0 if mimic is None else _number(mimic.get("offset", 0.0),
                                              f"joint {name!r} <mimic offset>"))
    return root, joints


def link_names(root: ET.Element) -> list[str]:
    return [el.get("name") for el in root.findall("link")]


def rpy_matrix(rpy) -> np.ndarray:
    """URDF's fixed-axis roll, pitch, yaw: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = (math.cos(r), math.sin(r), math.cos(p), math.sin(p),
                              math.cos(y), math.sin(y))
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def _matrix_rpy(R) -> tuple[float, float, float]:
    """Inverse of :func:`rpy_matrix` (pitch in [-pi/2, pi/2])."""
    pitch = math.asin(max(-1.0, min(1.0, -R[2, 0])))
    if abs(R[2, 0]) < 1.0 - 1e-12:
        return math.atan2(R[2, 1], R[2, 2]), pitch, math.atan2(R[1, 0], R[0, 0])
    return 0.0, pitch, math.atan2(-R[0, 1], R[1, 1])  # gimbal lock: roll folded into yaw


def _axis_rotation(axis, angle: float) -> np.ndarray:
    K = skew(axis)
    return np.eye(3) + math.sin(angle) * K + (1.0 - math.cos(angle)) * K @ K


def lock(text: str, locked: dict[str, float], where: str = "robot.locked_joints") -> str:
    """The URDF with each joint of ``locked`` (name -> value, rad or m) welded at that value.

    The joint's origin becomes ``origin * displacement(axis, value)`` and its type ``fixed``;
    its ``<axis>``, ``<limit>``, ``<mimic>``, ``<dynamics>`` and ``<safety_controller>`` go.
    """
    root, joints = parse(text)
    by_name = {el.get("name"): el for el in root.findall("joint")}
    for name, value in locked.items():
        j = joints.get(name)
        if j is None or not j.movable:
            valid = ", ".join(n for n, k in joints.items() if k.movable)
            raise UrdfError(f"{where}.{name}: no movable joint of that name in the URDF; "
                            f"movable joints: {valid}")
        lo, hi = j.lower, j.upper
        if lo is not None and not lo - 1e-12 <= value <= hi + 1e-12:
            # in the study's units: m for prismatic joints, deg for revolute ones
            shown = (lambda v: v) if j.type == "prismatic" else math.degrees
            unit = "m" if j.type == "prismatic" else "deg"
            raise UrdfError(f"{where}.{name}: {shown(value):g} {unit} is outside the URDF limits "
                            f"[{shown(lo):g}, {shown(hi):g}] {unit}")
        el = by_name[name]
        origin = el.find("origin")
        xyz = _floats(None if origin is None else origin.get("xyz"), 3, f"joint {name!r} <origin xyz>")
        rpy = _floats(None if origin is None else origin.get("rpy"), 3, f"joint {name!r} <origin rpy>")
        ax = el.find("axis")
        axis = _floats(None if ax is None else ax.get("xyz"), 3, f"joint {name!r} <axis xyz>") \
            if ax is not None else np.array([1.0, 0.0, 0.0])  # URDF's default axis
        if not np.linalg.norm(axis) > 0:
            raise UrdfError(f"robot.urdf: joint {name!r} <axis xyz>: must not be zero")
        axis = axis / np.linalg.norm(axis)
        R = rpy_matrix(rpy)
        if j.type == "prismatic":
            xyz = xyz + R @ (axis * value)
        else:
            R = R @ _axis_rotation(axis, value)
        for tag in ("axis", "limit", "mimic", "dynamics", "safety_controller", "calibration"):
            for child in el.findall(tag):
                el.remove(child)
        if origin is None:
            origin = ET.SubElement(el, "origin")
        origin.set("xyz", " ".join(repr(float(v)) for v in xyz))
        origin.set("rpy", " ".join(repr(float(v)) for v in _matrix_rpy(R)))
        el.set("type", "fixed")
    return ET.tostring(root, encoding="unicode")

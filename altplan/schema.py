"""The study and robot files as pydantic models: fields, units, defaults, field-level checks.

Two files describe a case. A *robot file* (``robots/NAME.yaml``) holds the robot (a screw table
or a URDF) and its joints' limits and gearboxes; a *study* refers to it with
``robot: {file: ...}`` and holds what it chooses: payload, poses, cycle times, reliability,
assumptions, and any override. A study may also carry the whole robot inline.
:mod:`altplan.study` merges the two and checks what needs both (names, URDF limits).
``altplan schema`` prints the JSON Schema of either file (``docs/*.schema.json``).
"""

from __future__ import annotations

from typing import Annotated, Literal, Union

import numpy as np
from pydantic import (BaseModel, ConfigDict, Discriminator, Field, PrivateAttr, Tag,
                      field_validator, model_validator)

from motion.robot import RigidBody
from motion.spatial import transform

Pos = Annotated[float, Field(gt=0)]
Fraction = Annotated[float, Field(gt=0, lt=1)]
Vec3 = tuple[float, float, float]
Matrix3 = tuple[Vec3, Vec3, Vec3]
IDENTITY: Matrix3 = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
PAYLOAD_FIELDS = "{parent_link, p_m, R, mass_kg, com_m, inertia_kgm2}"


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class Inertia(_Model):
    """Inertia tensor entries about the CoM (Table 2's Ixy, Ixz, Iyz are off-diagonal entries)."""

    Ixx: float
    Ixy: float
    Ixz: float
    Iyy: float
    Iyz: float
    Izz: float


def _rotation(R):
    R_ = np.asarray(R, dtype=float)
    if not (np.allclose(R_ @ R_.T, np.eye(3), atol=1e-6) and np.linalg.det(R_) > 0):
        raise ValueError("must be a rotation matrix (orthonormal rows, determinant +1)")
    return R


class Body(_Model):
    mass_kg: Pos
    com_m: Vec3
    inertia_kgm2: Inertia | Matrix3 = Field(
        description="about the CoM, in the body's axes: {Ixx, Ixy, Ixz, Iyy, Iyz, Izz} or a "
                    "symmetric 3x3 matrix")

    @field_validator("inertia_kgm2")
    @classmethod
    def _symmetric(cls, I):
        if isinstance(I, tuple) and not np.allclose(np.asarray(I), np.asarray(I).T,
                                                    rtol=1e-9, atol=1e-12):
            raise ValueError("must be symmetric (I[i][j] = I[j][i])")
        return I

    def rigid_body(self) -> RigidBody:
        I = self.inertia_kgm2
        if isinstance(I, Inertia):
            return RigidBody.from_products(self.mass_kg, self.com_m, I.Ixx, I.Iyy, I.Izz,
                                           I.Ixy, I.Ixz, I.Iyz)
        return RigidBody(float(self.mass_kg), tuple(map(float, self.com_m)),
                         tuple(tuple(map(float, r)) for r in I))


class Link(Body):
    """One row of the paper's Tables 1-2: home transform in the previous link, screw, inertia."""

    R: Matrix3
    p_m: Vec3
    screw: tuple[float, float, float, float, float, float]

    _R = field_validator("R")(_rotation)

    @field_validator("screw")
    @classmethod
    def _revolute(cls, S):
        w = np.asarray(S[:3], dtype=float)
        if not np.isclose(np.linalg.norm(w), 1.0, atol=1e-9) or abs(np.dot(w, S[3:])) > 1e-9:
            raise ValueError("must be a revolute screw (w, v) with |w| = 1 and w . v = 0")
        return S

    @property
    def M(self) -> np.ndarray:
        return transform(np.asarray(self.R, float), np.asarray(self.p_m, float))


def _positive3(v):
    if not all(x > 0 for x in v):
        raise ValueError(f"{list(v)}: every size must be > 0 m")
    return v


class Shape(_Model):
    """The payload's collision shape, centred at its CoM with the payload frame's axes: give
    exactly one of ``box_m`` (edge lengths) and ``sphere_m`` (radius)."""

    box_m: Vec3 | None = None
    sphere_m: Pos | None = None

    _box = field_validator("box_m")(lambda v: v if v is None else _positive3(v))

    @model_validator(mode="after")
    def _one(self):
        if (self.box_m is None) == (self.sphere_m is None):
            raise ValueError("give exactly one of box_m: [sx, sy, sz] and sphere_m: r")
        return self


class Payload(Body):
    """The test payload, rigidly mounted: ``p_m``/``R`` place its frame in the parent link's
    frame; ``com_m`` and ``inertia_kgm2`` are in the payload frame."""

    parent_link: int | str = Field(description="screw table: link number (1 = first moving "
                                               "link); URDF: the name of any link, e.g. tool0")
    p_m: Vec3 = (0.0, 0.0, 0.0)
    R: Matrix3 = IDENTITY
    shape: Shape | None = Field(default=None, description="collision shape for the clearance "
                                                          "checks (URDF robots)")

    _R = field_validator("R")(_rotation)

    @property
    def M(self) -> np.ndarray:
        return transform(np.asarray(self.R, float), np.asarray(self.p_m, float))


def _no_payload_kg(data):
    if isinstance(data, dict) and "payload_kg" in data:
        raise ValueError(f"payload_kg: removed, it changed no torque; give the payload as "
                         f"robot.payload: {PAYLOAD_FIELDS}")
    return data


class ScrewTableRobot(_Model):
    source: Literal["screw_table"]
    name: str
    gravity_m_s2: Pos = 9.81
    links: list[Link] = Field(min_length=1)
    payload: Payload | None = None

    _kg = model_validator(mode="before")(_no_payload_kg)

    @model_validator(mode="after")
    def _payload_parent(self):
        p = self.payload
        if p and (not isinstance(p.parent_link, int) or not 1 <= p.parent_link <= len(self.links)):
            raise ValueError(f"payload.parent_link: {p.parent_link!r} but the robot has links "
                             f"1..{len(self.links)}; give a link number")
        return self

    @property
    def dof(self) -> int:
        return len(self.links)


class UrdfRobot(_Model):
    source: Literal["urdf"]
    name: str
    urdf: str = Field(description="path of the URDF, relative to the file that names it")
    gravity_m_s2: Pos = 9.81
    payload: Payload | None = None
    locked_joints: dict[str, float] = Field(
        default_factory=dict, description="URDF joints welded for the test: revolute in deg, "
                                          "prismatic in m; a <mimic> joint must be locked too")
    srdf: str | None = Field(default=None, description="SRDF whose disable_collisions pairs "
                                                       "are not checked, relative like urdf")

    _kg = model_validator(mode="before")(_no_payload_kg)


RobotSpec = Annotated[Union[ScrewTableRobot, UrdfRobot], Field(discriminator="source")]


class Gearbox(_Model):
    """A joint's reducer as its catalogue rates it (Eqs. 7-10 use the first six figures)."""

    type: str = ""
    source: str = Field("", description="where the figures come from (catalogue, page)")
    rated_torque_Nm: Pos
    rated_speed_rpm: Pos = Field(description="rated output speed")
    alpha: Pos = Field(3.0, description="life exponent of Eq. 8: 3 ball, 10/3 roller")
    life_h: Pos = Field(description="rated life at rated torque and speed (B_100p)")
    life_p: Fraction = Field(0.10, description="failure fraction of life_h: 0.10 for L10/B10")
    weibull_beta: Pos
    peak_torque_Nm: Pos | None = Field(
        None, description="allowable start/stop (repeated peak) torque: caps the motion")
    momentary_torque_Nm: Pos | None = Field(
        None, description="momentary maximum: must never occur in a test cycle")
    avg_torque_max_Nm: Pos | None = Field(
        None, description="limit for the average (equivalent, Eq. 8) torque")
    avg_speed_max_rpm: Pos | None = Field(None, description="limit for the average output speed")

    @model_validator(mode="after")
    def _order(self):
        if self.peak_torque_Nm is not None and self.peak_torque_Nm < self.rated_torque_Nm:
            raise ValueError(f"peak_torque_Nm: {self.peak_torque_Nm:g} is below rated_torque_Nm "
                             f"{self.rated_torque_Nm:g}; give the catalogue's start/stop torque")
        if (self.momentary_torque_Nm is not None and self.peak_torque_Nm is not None
                and self.momentary_torque_Nm < self.peak_torque_Nm):
            raise ValueError(f"momentary_torque_Nm: {self.momentary_torque_Nm:g} is below "
                             f"peak_torque_Nm {self.peak_torque_Nm:g}")
        return self


LIMIT_FIELDS = ("q_min_deg", "q_max_deg", "qd_max_rpm", "tau_max_Nm")


class RobotJoint(_Model):
    """A joint in a robot file: its name, limits (URDF: optional, read from <limit>), gearbox."""

    name: str = Field(min_length=1)
    q_min_deg: float | None = None
    q_max_deg: float | None = None
    qd_max_rpm: Pos | None = None
    tau_max_Nm: Pos | None = None
    gearbox: Gearbox | None = None

    @model_validator(mode="after")
    def _range(self):
        if None not in (self.q_min_deg, self.q_max_deg) and not self.q_min_deg < self.q_max_deg:
            raise ValueError(f"q_min_deg: {self.q_min_deg} must be below q_max_deg "
                             f"{self.q_max_deg}")
        return self


class StudyJoint(RobotJoint):
    """A joint in a study: its start and end pose, and any override of the robot file."""

    start_deg: float
    end_deg: float


class JointSpec(StudyJoint):
    """A joint after merging study and robot file; limits are filled in by altplan.study."""

    gearbox: Gearbox


Objective = Literal["equalize", "shortest"]
MIN_SAMPLES = 20
Margin = Annotated[float, Field(gt=0, le=1)]


def on_grid(t_f_s: float, dt_s: float, min_samples: int = MIN_SAMPLES) -> bool:
    """A cycle time is usable if it is a multiple of dt_s with at least MIN_SAMPLES steps."""
    k = round(t_f_s / dt_s)
    return k >= min_samples and abs(k * dt_s - t_f_s) <= 1e-9 * max(t_f_s, 1.0)


class CycleTimeRange(_Model):
    """``cycle_times_s: {min_s, max_s}``: the tool searches t_f in this interval (issue 9)."""

    min_s: Pos
    max_s: Pos
    resolution_s: Pos | None = Field(
        None, description="t_f is refined until neighbouring cycle times are this close "
                          "(a multiple of dt_s; default (max_s - min_s) / 16, at least dt_s)")

    @model_validator(mode="after")
    def _order(self):
        if self.max_s < self.min_s:
            raise ValueError(f"max_s: {self.max_s} s is below min_s = {self.min_s} s; give "
                             "min_s <= max_s")
        return self


ControlPoints = Annotated[int, Field(ge=5, le=40)]


def _either(one, many, is_many):
    """A union whose branch is chosen by the input's shape, so an error names that branch's
    field (not the other form's); the ``tag:`` parts are dropped from error paths."""
    return Annotated[Union[Annotated[one, Tag("tag:one")], Annotated[many, Tag("tag:many")]],
                     Discriminator(lambda v: "tag:many" if is_many(v) else "tag:one")]


CycleTimes = _either(list[Pos], CycleTimeRange, lambda v: isinstance(v, (dict, CycleTimeRange)))
ControlPointsSpec = _either(_either(ControlPoints, Literal["auto"], lambda v: isinstance(v, str)),
                            list[ControlPoints], lambda v: isinstance(v, list))
AUTO = 0  # the m of a case whose control points the tool chooses (motion.control_points)


class MotionSpec(_Model):
    cycle_times_s: CycleTimes = Field(
        description="a list of cycle times, each solved; or {min_s, max_s}: the search "
                    "chooses t_f in the interval")
    control_points: ControlPointsSpec = Field(
        "auto", description="B-spline control points per joint m: 'auto' (the tool raises m "
                            "from 10 while a case is not found or its shortest test still gains; "
                            "motion/control_points.py), a number, or a list (e.g. [10, 15, 20]) "
                            "that designs every m and recommends over all")
    starts: Annotated[int, Field(ge=1, le=20, strict=True)] = Field(
        1, description="starts per case: start 0 is the deterministic route set, start k >= 1 "
                       "replaces the uniform motion by a seeded perturbation of it")
    spline_order: Literal[3] = 3
    dt_s: Pos = 0.01
    objectives: list[Objective] = Field(default=["equalize"], min_length=1)
    torque_margin: Margin | list[Margin] | dict[str, Margin] = Field(
        1.0, description="allowed fraction of the torque cap: one value, a list in joint "
                         "order, or {joint name: value} (others 1.0)")
    torque_rate_max_Nm_s: Pos | list[Pos | None] | dict[str, Pos] | None = Field(
        None, description="bound on |dtau/dt|: one value, a list in joint order, or "
                          "{joint name: value} (others unbounded)")

    @model_validator(mode="after")
    def _grid(self):
        if isinstance(self.control_points, list) and not self.control_points:
            raise ValueError("control_points: list at least one value, e.g. [10, 15]")
        if isinstance(self.cycle_times_s, CycleTimeRange):
            r = self.cycle_times_s
            for key in ("min_s", "max_s", "resolution_s"):
                t = getattr(r, key)
                if t is not None and not on_grid(t, self.dt_s, 1 if key == "resolution_s"
                                                 else MIN_SAMPLES):
                    raise ValueError(f"cycle_times_s.{key}: {t} s must be a multiple of dt_s = "
                                     f"{self.dt_s} s" + ("" if key == "resolution_s" else
                                                         f" with at least {MIN_SAMPLES} samples"))
            return self
        if not self.cycle_times_s:
            raise ValueError("cycle_times_s: list at least one cycle time, or give {min_s, max_s}")
        for i, t in enumerate(self.cycle_times_s):
            if not on_grid(t, self.dt_s):
                raise ValueError(f"cycle_times_s[{i}]: {t} s must be a multiple of dt_s = "
                                 f"{self.dt_s} s with at least {MIN_SAMPLES} samples")
        return self

    @property
    def searched(self) -> bool:
        """Whether the tool chooses t_f (a range) rather than solving a given list."""
        return isinstance(self.cycle_times_s, CycleTimeRange)

    def control_points_list(self) -> list[int]:
        """The m of the study's cases: :data:`AUTO` (0) for ``auto``."""
        m = self.control_points
        return sorted(set(m)) if isinstance(m, list) else [AUTO if m == "auto" else m]


class ReliabilitySpec(_Model):
    confidence: Fraction
    samples: Annotated[int, Field(ge=1, strict=True)] = 1
    duty_h_per_day: Annotated[float, Field(gt=0, le=24)] = 24.0
    max_calendar_days: Pos = Field(365.0, description="a plan longer than this is shown but "
                                   "not recommended as it is (the report gives the n that fits)")


class Assumption(_Model):
    item: str
    value: str
    source: str


class RobotFile(_Model):
    """``robots/NAME.yaml``: one robot, its joints' limits and gearboxes, and their sources."""

    description: str = ""
    robot: RobotSpec
    joints: list[RobotJoint] = Field(min_length=1)
    assumptions: list[Assumption] = []

    @model_validator(mode="after")
    def _unique(self):
        names = [j.name for j in self.joints]
        dup = sorted({x for x in names if names.count(x) > 1})
        if dup:
            raise ValueError(f"joints: {', '.join(dup)} listed more than once; list each joint once")
        return self


class RobotRef(_Model):
    """A study's ``robot:`` when the robot lives in its own file; the rest overrides it."""

    file: str = Field(description="robot file, relative to the study")
    name: str | None = None
    gravity_m_s2: Pos | None = None
    payload: Payload | None = None
    locked_joints: dict[str, float] | None = None
    srdf: str | None = None

    _kg = model_validator(mode="before")(_no_payload_kg)


class KeepOut(_Model):
    """A keep-out box in the robot's base frame; ``rpy_deg`` rotates it about its centre."""

    name: str | None = Field(default=None, description="default box1, box2, ...")
    center_m: Vec3
    size_m: Vec3
    rpy_deg: Vec3 = (0.0, 0.0, 0.0)

    _size = field_validator("size_m")(_positive3)


class Workcell(_Model):
    """Where the robot stands: every checked pair keeps ``clearance_m`` at every 1 ms sample."""

    floor_z_m: float = Field(default=0.0, description="mounting plane, base frame")
    clearance_m: float = Field(default=0.02, ge=0)
    boxes: list[KeepOut] = []
    ignore_pairs: list[tuple[str, str]] = Field(
        default=[], description="[[body, body], ...]: link names, payload, floor, box names")

    @model_validator(mode="after")
    def _names(self):
        names = [b.name or f"box{i + 1}" for i, b in enumerate(self.boxes)]
        dup = sorted({n for n in names if names.count(n) > 1} | ({"floor", "payload"} & set(names)))
        if dup:
            raise ValueError(f"boxes: name {', '.join(dup)} used twice or reserved; name each "
                             "box once")
        return self

    def box_names(self) -> list[str]:
        return [b.name or f"box{i + 1}" for i, b in enumerate(self.boxes)]


class _StudyBase(_Model):
    name: str = Field(min_length=1)
    description: str = ""
    motion: MotionSpec
    reliability: ReliabilitySpec
    workcell: Workcell = Workcell()
    assumptions: list[Assumption] = []


class StudyFile(_StudyBase):
    """A study as written (the JSON Schema editors use)."""

    robot: Union[RobotRef, RobotSpec]
    joints: list[StudyJoint] = Field(min_length=1)


class Study(_StudyBase):
    """A study with its robot file merged in: what the rest of altplan reads."""

    robot: RobotSpec
    joints: list[JointSpec] = Field(min_length=1)
    _origin: object = PrivateAttr(default=None)  # altplan.study.Origin: where it was read from

    @property
    def origin(self):
        return self._origin

    @model_validator(mode="after")
    def _counts(self):
        n = len(self.joints)
        if isinstance(self.robot, ScrewTableRobot) and self.robot.dof != n:
            raise ValueError(f"joints: {n} entries for a robot with {self.robot.dof} links; "
                             "give one joint entry per link")
        names = [j.name for j in self.joints]
        dup = sorted({x for x in names if names.count(x) > 1})
        if dup:
            raise ValueError(f"joints: {', '.join(dup)} listed more than once; list each joint once")
        for key in ("torque_margin", "torque_rate_max_Nm_s"):
            v = getattr(self.motion, key)
            if isinstance(v, list) and len(v) != n:
                raise ValueError(f"motion.{key}: {len(v)} values for {n} joints")
            if isinstance(v, dict) and set(v) - set(names):
                bad = ", ".join(sorted(set(v) - set(names)))
                raise ValueError(f"motion.{key}: no joint named {bad}; joints: {', '.join(names)}")
        return self

    def per_joint(self, key: str, none=np.inf) -> np.ndarray:
        """A per-joint motion setting as an array in joint order (``none`` where unset)."""
        v = getattr(self.motion, key)
        default = 1.0 if key == "torque_margin" else None
        if isinstance(v, dict):
            v = [v.get(j.name, default) for j in self.joints]
        v = v if isinstance(v, list) else [v] * len(self.joints)
        return np.array([none if x is None else x for x in v], dtype=float)


def json_schema(which: str = "study") -> dict:
    """JSON Schema (draft 2020-12) of a study file or a robot file, as written by a user."""
    model = {"study": StudyFile, "robot": RobotFile}[which]
    schema = model.model_json_schema()
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    schema["title"] = f"altplan {which} file"
    return schema

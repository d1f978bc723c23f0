"""The study and robot files as pydantic models: fields, units, defaults, field-level checks.

Two files describe a case. A *robot file* (``robots/NAME.yaml``) holds the robot (a screw table
or a URDF) and its joints' limits and gearboxes; a *study* refers to it with
``robot: {file: ...}`` and holds what it chooses: payload, poses, cycle times, reliability,
assumptions, and any override. A study may also carry the whole robot inline.
:mod:`altplan.study` merges the two and checks what needs both (names, URDF limits).
``altplan schema`` prints the JSON Schema of either file (``docs/*.schema.json``).
"""

from __future__ import annotations

from datetime import date
from typing import Annotated, Literal, Union

import numpy as np
from pydantic import Discriminator, Field, Tag, field_validator, model_validator
from pydantic.json_schema import SkipJsonSchema

from .robotfile import (Assumption, Fraction, Gearbox, Payload, PayloadDesign, Pos, RobotFile, RobotJoint,
                        RobotSpec, ScrewTableRobot, Vec3, _Model, _no_payload_kg, _positive3)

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
    speed_margin: Margin | list[Margin] | dict[str, Margin] = Field(
        1.0, description="allowed fraction of qd_max (keeps the motion below a safety "
                         "controller's speed limit): one value, a list in joint order, or "
                         "{joint name: value} (others 1.0)")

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


class PriorUnits(_Model):
    """Units that already ran ``hours`` at rated torque and speed (field-equivalent: an earlier
    accelerated test's hours x the joint's AF; the smallest over the joints if they differ)
    without failure; counted for every joint's gearbox."""

    units: Annotated[int, Field(ge=1, strict=True)]
    hours: Annotated[float, Field(ge=0)]


class ReliabilitySpec(_Model):
    confidence: Fraction
    samples: Annotated[int, Field(ge=1, strict=True)] = 1
    failures_allowed: Annotated[int, Field(ge=0, strict=True)] = Field(
        0, description="r: at most r of the n units of a joint may fail (exact binomial test)")
    size_at: Literal["conservative", "nominal"] | None = Field(
        None, description="the Weibull shape the plan is sized at when a gearbox gives "
        "weibull_beta_range: the end needing the longest test (default) or the nominal")
    prior_units: list[PriorUnits] = Field(
        [], description="units that already ran without failure (Weibayes; failures_allowed 0)")
    failure_criteria: list[Annotated[str, Field(min_length=1)]] = Field(
        [], description="what counts as a failure at an inspection (backlash, torque ripple, ...)")
    inspection_every_h: Pos | None = Field(None, description="inspection interval in test hours")
    start_date: date | None = Field(None, description="first test day (ISO date): dates the "
                                    "inspection checkpoints")
    duty_h_per_day: Annotated[float, Field(gt=0, le=24)] = 24.0
    max_calendar_days: Pos = Field(365.0, description="a plan longer than this is shown but "
                                   "not recommended as it is (the report gives the n that fits)")

    @model_validator(mode="after")
    def _claim(self):
        if self.failures_allowed >= self.samples:
            raise ValueError(f"failures_allowed: {self.failures_allowed} must be below samples "
                             f"= {self.samples} (at most n - 1 of n units may fail); test more "
                             "units or allow fewer failures")
        if self.prior_units and self.failures_allowed:
            raise ValueError(f"prior_units: hours already run count only in a zero-failure "
                             f"demonstration, and failures_allowed is {self.failures_allowed}; "
                             "remove one of the two")
        return self


class RobotRef(_Model):
    """A study's ``robot:`` when the robot lives in its own file; the rest overrides it."""

    file: str = Field(description="robot file, relative to the study")
    name: str | None = None
    gravity_m_s2: Pos | None = None
    mount_rpy_deg: Vec3 | None = None
    payload: Payload | None = None
    payload_design: PayloadDesign | None = None
    locked_joints: dict[str, float] | None = None
    srdf: str | None = None
    package_dirs: dict[str, str] | None = None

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
    # where each part was read from (altplan.study.Origin): given by load_study to the value it
    # returns, never read from a file; kept by model_copy, left out of dumps and the JSON Schema
    origin: SkipJsonSchema[object] = Field(default=None, exclude=True)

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
        for key in ("torque_margin", "torque_rate_max_Nm_s", "speed_margin"):
            v = getattr(self.motion, key)
            if isinstance(v, list) and len(v) != n:
                raise ValueError(f"motion.{key}: {len(v)} values for {n} joints")
            if isinstance(v, dict) and set(v) - set(names):
                bad = ", ".join(sorted(set(v) - set(names)))
                raise ValueError(f"motion.{key}: no joint named {bad}; joints: {', '.join(names)}")
        return self

    def torque_rate_bound(self) -> np.ndarray:
        """|dtau/dt| bound per joint: the smaller of motion.torque_rate_max_Nm_s and the
        robot's own tau_rate_max_Nm_s (inf: none)."""
        own = np.array([np.inf if j.tau_rate_max_Nm_s is None else j.tau_rate_max_Nm_s
                        for j in self.joints])
        return np.minimum(self.per_joint("torque_rate_max_Nm_s"), own)

    def per_joint(self, key: str, none=np.inf) -> np.ndarray:
        """A per-joint motion setting as an array in joint order (``none`` where unset)."""
        v = getattr(self.motion, key)
        default = 1.0 if key in ("torque_margin", "speed_margin") else None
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

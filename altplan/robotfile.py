"""The robot file as pydantic models (``robots/NAME.yaml``): bodies, payload, screw-table or
URDF robot, joints' limits and gearboxes, assumptions; the types the study's models share.
:mod:`altplan.schema` builds the study on them.
"""

from __future__ import annotations

from typing import Annotated, Literal, Union

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator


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
        return _pose(self.R, self.p_m)


def _pose(R, p_m) -> np.ndarray:
    """The homogeneous transform ``[R p; 0 1]`` (4 x 4)."""
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = np.asarray(R, float), np.asarray(p_m, float)
    return T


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
        return _pose(self.R, self.p_m)


class KgRange(_Model):
    min_kg: Pos
    max_kg: Pos

    @model_validator(mode="after")
    def _order(self):
        if self.max_kg < self.min_kg:
            raise ValueError(f"max_kg: {self.max_kg} kg is below min_kg = {self.min_kg} kg")
        return self


class MetreRange(_Model):
    min_m: Annotated[float, Field(ge=0)]
    max_m: Annotated[float, Field(ge=0)]

    @model_validator(mode="after")
    def _order(self):
        if self.max_m < self.min_m:
            raise ValueError(f"max_m: {self.max_m} m is below min_m = {self.min_m} m")
        return self


class BlockEdges(_Model):
    """Edges of the block the lab fixes (e.g. the plate it has): the rest follow from the mass."""

    radial_m: Pos | None = Field(None, description="along the CoM's offset from the flange axis")
    tangential_m: Pos | None = Field(None, description="across the offset, in the flange plane")
    axial_m: Pos | None = Field(None, description="along the flange axis (2 x the CoM height)")


class PayloadDesign(_Model):
    """A test payload for the tool to design (issue 18): a solid block on the flange face of
    ``parent_link`` (its z axis the flange axis), CoM ``com_offset_m`` off that axis and
    ``com_height_m`` above the face, of ``mass_kg``, turned ``angles_deg`` about the axis."""

    parent_link: int | str = Field(description="the flange frame the block is bolted to "
                                               "(z: the flange axis), e.g. tool0")
    density_kg_m3: Pos = Field(7850.0, description="the block's material (steel 7850)")
    mass_kg: KgRange
    com_offset_m: MetreRange = Field(description="the CoM's distance from the flange axis")
    com_height_m: MetreRange = Field(MetreRange(min_m=0.02, max_m=0.05),
                                     description="the CoM's height above the flange face (> 0)")
    angles_deg: list[float] = Field(default=[0, 45, 90, 135, 180, 225, 270, 315], min_length=1,
                                    description="offset directions tried, about the flange "
                                                "axis from the parent frame's x axis")
    block_m: BlockEdges = BlockEdges()
    max_flange_moment_Nm: Pos | None = Field(
        None, description="the maker's static moment limit at the flange: mass x g x the CoM's "
                          "distance from the flange centre")
    designs: int = Field(3, ge=1, le=12, description="candidates designed in full (the best "
                                                     "of the screening)")

    @model_validator(mode="after")
    def _edges(self):
        if self.com_height_m.min_m <= 0:
            raise ValueError("com_height_m.min_m: must be > 0 m (the block sits on the flange "
                             "face: its CoM is half its axial edge above it)")
        e = self.block_m
        if e.radial_m is not None and e.tangential_m is not None and e.axial_m is not None:
            raise ValueError("block_m: fix at most two edges; the mass sets the third")
        if e.radial_m is not None and e.tangential_m is not None:
            raise ValueError("block_m: fix at most one of radial_m and tangential_m (the mass "
                             "and the height set the other)")
        return self


class ChartPoint(_Model):
    """One point of a maker's payload chart: the largest payload at a CoG offset (the distance
    from the centre of the tool flange to the payload's CoM)."""

    cog_offset_m: Annotated[float, Field(ge=0)]
    max_kg: Pos


def _chart(points):
    if points is not None:
        d = [p.cog_offset_m for p in points]
        if d != sorted(d) or len(set(d)) != len(d):
            raise ValueError("list the points by increasing cog_offset_m, each offset once")
    return points


def _within_rating(robot):
    """A payload heavier than the maker's rated payload (``rated_payload_kg``) is refused; so is
    a payload design whose heaviest block is, or a payload and a design at once."""
    p, rated = robot.payload, robot.rated_payload_kg
    d = getattr(robot, "payload_design", None)
    if d is not None and p is not None:
        raise ValueError("payload_design: give either payload (a block you have) or "
                         "payload_design (a block for the tool to design), not both")
    if d is not None and rated is not None and d.mass_kg.max_kg > rated * (1 + 1e-9):
        raise ValueError(f"payload_design.mass_kg.max_kg: {d.mass_kg.max_kg:g} kg is above the "
                         f"robot's rated payload {rated:g} kg (rated_payload_kg); lower max_kg")
    if p is not None and rated is not None and p.mass_kg > rated * (1 + 1e-9):
        raise ValueError(f"payload.mass_kg: {p.mass_kg:g} kg is above the robot's rated payload "
                         f"{rated:g} kg (rated_payload_kg); a lighter block, or the maker's "
                         "written approval and a rating that says so")
    return robot


def _no_payload_kg(data):
    if isinstance(data, dict) and "payload_kg" in data:
        raise ValueError(f"payload_kg: removed, it changed no torque; give the payload as "
                         f"robot.payload: {PAYLOAD_FIELDS}")
    return data


class _RobotBase(_Model):
    """What both robot sources carry: the test payload (or its design) and the maker's limits
    on it."""

    name: str
    gravity_m_s2: Pos = 9.81
    mount_rpy_deg: Vec3 = Field(
        (0.0, 0.0, 0.0), description="the base's orientation in the world, roll-pitch-yaw as "
        "in URDF: (0, 0, 0) on the floor, (180, 0, 0) on the ceiling, (0, 90, 0) on a wall; "
        "gravity in the base frame follows. The work cell (floor plane, boxes) stays in the "
        "base frame: its floor is the surface the robot is mounted on")
    payload: Payload | None = None
    payload_design: PayloadDesign | None = None
    rated_payload_kg: Pos | None = Field(None, description="the maker's rated payload: no "
                                         "payload above it")
    rated_payload_source: str = Field("", description="where the rating comes from")
    payload_chart: list[ChartPoint] | None = Field(
        None, min_length=2, description="the maker's payload vs CoG-offset curve, read off its "
        "chart: a designed payload stays under it (linear between points, none beyond the last)")
    payload_chart_source: str = ""
    _chart = field_validator("payload_chart")(_chart)

    _kg = model_validator(mode="before")(_no_payload_kg)
    _rated = model_validator(mode="after")(_within_rating)


class ScrewTableRobot(_RobotBase):
    source: Literal["screw_table"]
    links: list[Link] = Field(min_length=1)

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


class UrdfRobot(_RobotBase):
    source: Literal["urdf"]
    urdf: str = Field(description="path of the URDF, relative to the file that names it")
    locked_joints: dict[str, float] = Field(
        default_factory=dict, description="URDF joints welded for the test: revolute in deg, "
                                          "prismatic in m; a <mimic> joint must be locked too")
    srdf: str | None = Field(default=None, description="SRDF whose disable_collisions pairs "
                                                       "are not checked, relative like urdf")
    package_dirs: dict[str, str] = Field(
        default_factory=dict, description="{NAME: folder} for package://NAME/ URIs of the URDF "
                                          "and its meshes, relative to the file that names them")
    controller: Literal["universal_robots"] | None = Field(
        None, description="the robot's controller: universal_robots also gets URScript programs")
    controller_period_s: Pos | None = Field(
        None, description="the controller's servo period (UR CB3 0.008, e-Series 0.002): the "
                          "URScript's servoj period unless altplan run --ur-period says")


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
    weibull_beta_range: tuple[Pos, Pos] | None = Field(
        None, description="[lo, hi] the shape may lie in (lo <= weibull_beta <= hi): the plan is "
        "sized at the end that needs the longest test (reliability.size_at)")
    peak_torque_Nm: Pos | None = Field(
        None, description="allowable start/stop (repeated peak) torque: caps the motion")
    momentary_torque_Nm: Pos | None = Field(
        None, description="momentary maximum: must never occur in a test cycle")
    avg_torque_max_Nm: Pos | None = Field(
        None, description="limit for the average (equivalent, Eq. 8) torque")
    avg_speed_max_rpm: Pos | None = Field(None, description="limit for the average output speed")
    min_stroke_deg: Annotated[float, Field(ge=0)] = Field(
        5.0, description="a joint moving less than this at the output is flagged: its rolling "
        "elements no longer roll over, fretting and not fatigue sets the life")

    @model_validator(mode="after")
    def _order(self):
        lo_hi = self.weibull_beta_range
        if lo_hi is not None and not lo_hi[0] <= self.weibull_beta <= lo_hi[1]:
            raise ValueError(f"weibull_beta_range: [{lo_hi[0]:g}, {lo_hi[1]:g}] does not contain "
                             f"weibull_beta {self.weibull_beta:g}; give [lo, hi] with lo <= "
                             "weibull_beta <= hi")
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
    qdd_max_rad_s2: Pos | None = Field(
        None, description="the robot's own joint acceleration limit (e.g. its controller's); "
                          "a hard constraint of every solve, checked at 1 ms (none: unbounded)")
    qddd_max_rad_s3: Pos | None = Field(
        None, description="the robot's own joint jerk limit, as qdd_max_rad_s2")
    tau_rate_max_Nm_s: Pos | None = Field(
        None, description="the robot's own joint torque-rate limit; the smaller of it and "
                          "motion.torque_rate_max_Nm_s bounds |dtau/dt|")
    limits_source: str | None = Field(
        None, description="where the limits written for this joint come from (a maker's "
                          "datasheet, its controller's documentation)")
    gearbox: Gearbox | None = None

    @model_validator(mode="after")
    def _range(self):
        if None not in (self.q_min_deg, self.q_max_deg) and not self.q_min_deg < self.q_max_deg:
            raise ValueError(f"q_min_deg: {self.q_min_deg} must be below q_max_deg "
                             f"{self.q_max_deg}")
        return self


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

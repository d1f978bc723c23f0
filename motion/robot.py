"""The robot: a serial chain of revolute joints in screw form plus per-joint limits and ratings.

Two sources end in the same :class:`Robot`:

* the paper's screw table (Tables 1-3): home transforms ``M_i = [R_i p_i; 0 1]``, screws ``S_i``,
  link inertia about the CoG, CoG and mass, payload rigidly fixed to the last link (Section 5.1);
* a URDF file, parsed by Drake; the same chain is read off the parsed ``MultibodyPlant``
  (see :mod:`motion.drake_model`).

The chain feeds the vectorised numpy RNEA (:mod:`motion.rnea`); Drake builds its own plant from
the same source and stays the authority (:mod:`motion.drake_model`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .spatial import adjoint, inverse, spatial_inertia

RPM_TO_RAD_S = 2.0 * np.pi / 60.0


def rpy_matrix(rpy_rad) -> np.ndarray:
    """URDF's roll-pitch-yaw: ``R = Rz(yaw) Ry(pitch) Rx(roll)`` (fixed axes x, y, z)."""
    r, p, y = (float(a) for a in rpy_rad)
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


@dataclass(frozen=True)
class Joint:
    """Limits and gearbox rating of one joint (Table 3), SI units.

    The paper sets the rated torque equal to the maximum torque; real catalogs do not, so the two
    are separate. ``alpha`` is the bearing-life exponent of Eq. (8): 3 ball, 10/3 roller.
    ``tau_max_Nm`` is the largest torque a test motion may use: the smaller of the robot's
    maximum and the gearbox's allowable repeated-peak (start/stop) torque. The catalogue's
    momentary maximum must never occur in a cycle; its average torque (the equivalent torque
    of Eq. 8) and average output speed may be limited too. ``inf`` means no such limit.
    """

    name: str
    q_min_rad: float
    q_max_rad: float
    qd_max_rad_s: float
    tau_max_Nm: float
    tau_rate_Nm: float
    speed_rate_rad_s: float
    alpha: float = 3.0
    tau_momentary_Nm: float = np.inf
    tau_avg_max_Nm: float = np.inf
    speed_avg_max_rad_s: float = np.inf
    qdd_max_rad_s2: float = np.inf  # the robot's own acceleration and jerk limits
    qddd_max_rad_s3: float = np.inf


@dataclass(frozen=True)
class RigidBody:
    """Mass, CoG and inertia about the CoG, expressed in the body frame (one row of Table 2)."""

    mass_kg: float
    com_m: tuple[float, float, float]
    inertia_cog_kgm2: tuple[tuple[float, ...], ...]

    @property
    def spatial_inertia(self) -> np.ndarray:
        return spatial_inertia(self.mass_kg, self.com_m, self.inertia_cog_kgm2)

    @staticmethod
    def from_products(mass_kg, com_m, Ixx, Iyy, Izz, Ixy, Ixz, Iyz) -> "RigidBody":
        """Table 2's Ixy, Ixz, Iyz are the tensor's off-diagonal entries (NOTES.md §1)."""
        rows = ((Ixx, Ixy, Ixz), (Ixy, Iyy, Iyz), (Ixz, Iyz, Izz))
        return RigidBody(float(mass_kg), tuple(map(float, com_m)),
                         tuple(tuple(map(float, r)) for r in rows))


@dataclass(frozen=True)
class FixedBody:
    """A body welded to a link at transform ``M`` in the link's frame (e.g. the test payload).

    ``parent`` is the 0-based link index in a :class:`ScrewChain`, or the link's name in a URDF.
    The body's CoM and inertia are expressed in its own frame (the payload frame).
    """

    parent: int | str
    M: np.ndarray
    body: RigidBody


@dataclass(frozen=True)
class ScrewChain:
    """Serial chain in the paper's form: ``T_{i-1,i}(q_i) = M_i exp([S_i] q_i)`` (Eq. 2)."""

    M: np.ndarray  # (N, 4, 4) home transform of link i in link i-1
    S: np.ndarray  # (N, 6) joint screw of link i in link i's frame
    links: tuple[RigidBody, ...]
    fixed: tuple[FixedBody, ...] = ()
    gravity_m_s2: float = 9.81
    # orientation of the base in the world (3 x 3, rows as tuples; None: upright on the floor)
    mount_R: tuple | None = None

    @property
    def dof(self) -> int:
        return len(self.links)

    @property
    def gravity_base_m_s2(self) -> np.ndarray:
        """Gravity in the base frame: ``R^T (0, 0, -g)`` for a base rotated by ``R`` in the
        world (a wall or ceiling mount); ``(0, 0, -g)`` upright."""
        g = np.array([0.0, 0.0, -self.gravity_m_s2])
        return g if self.mount_R is None else np.asarray(self.mount_R, float).T @ g

    @property
    def G(self) -> np.ndarray:
        """Spatial inertia per link with welded bodies merged: ``J_i += Ad^T J_w Ad`` (Sec. 5.1)."""
        G = np.array([b.spatial_inertia for b in self.links])
        for w in self.fixed:
            A = adjoint(inverse(np.asarray(w.M, dtype=float)))
            G[w.parent] += A.T @ w.body.spatial_inertia @ A
        return G

    @property
    def total_mass_kg(self) -> float:
        return sum(b.mass_kg for b in self.links) + sum(w.body.mass_kg for w in self.fixed)


def _column(attr: str) -> property:
    """A Robot property: ``attr`` of every joint as a float array."""
    return property(lambda self: np.array([getattr(j, attr) for j in self.joints], dtype=float))


@dataclass(frozen=True)
class Robot:
    """A robot ready for dynamics: chain, joint data, and where Drake should build it from."""

    name: str
    chain: ScrewChain
    joints: tuple[Joint, ...]
    urdf_text: str | None = None  # the URDF as Drake parses it (locked joints already welded)
    payload: FixedBody | None = None
    source: str = field(default="screw_table")
    model_notes: tuple[str, ...] = ()  # what the parser ignored that can matter for dynamics
    geometry: object | None = None  # motion.collision.Geometry: None means no clearance check

    @property
    def payload_kg(self) -> float | None:
        return None if self.payload is None else self.payload.body.mass_kg

    def __post_init__(self):
        if len(self.joints) != self.chain.dof:
            raise ValueError(f"joints: {len(self.joints)} joint entries for a robot with "
                             f"{self.chain.dof} revolute joints")

    @property
    def dof(self) -> int:
        return self.chain.dof

    # per-joint columns of the Joint fields, as arrays in joint order
    q_min_rad = _column("q_min_rad")
    q_max_rad = _column("q_max_rad")
    qd_max_rad_s = _column("qd_max_rad_s")
    tau_max_Nm = _column("tau_max_Nm")
    tau_rate_Nm = _column("tau_rate_Nm")
    speed_rate_rad_s = _column("speed_rate_rad_s")
    alpha = _column("alpha")
    tau_momentary_Nm = _column("tau_momentary_Nm")
    tau_avg_max_Nm = _column("tau_avg_max_Nm")
    speed_avg_max_rad_s = _column("speed_avg_max_rad_s")
    qdd_max_rad_s2 = _column("qdd_max_rad_s2")
    qddd_max_rad_s3 = _column("qddd_max_rad_s3")

"""The payload's lever on a case not found: equal life with the block's CoM further off the
flange axis, followed back to its own offset (issue 15).

Every UR10 case not found in robustness seeds 35 and 36 had wrist_3 behind the other joints in
its closest motion together: a block whose CoM is 4-9 cm off the flange axis loads wrist_3 too
little for it to rise with them. Probed at m = 31 (2026-12-25) with the CoM moved ``k`` times
as far off the axis (the same mass, inertia about the CoM and collision shape):

* at k = 3, Equalize found equal life from the uniform motion (seed 35 case01, 8.8 cm; seed 36
  case02, 5.2 cm: 49-86 iterations, 2-3 s) or from the band's motion (seed 35 case19, 5.3 cm);
* lowering k in steps, each Equalize from the last equal-life motion (the band first where it
  did not converge), kept equal life down to k = 1.6, 3 and 2.3; one step lower the band's
  optimum came to 1.03-1.08x and Equalize stalled: a fold, where that family of motions ends.

So a case not found gets the lever a lab can act on, measured: the offset at which equal life
was found. A path that reaches k = 1 is an equal-life motion of the case itself, a route like
any other (:func:`motion.control_points._together`). The dynamics change, not the geometry:
each step's clearance is the real block's.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

import numpy as np

from .drake_model import build_plant, chain_from_plant
from .modes import _found, _level
from .objective import Equalize
from .payload_screen import MountError, mount_of
from .problem import Problem
from .ranges import level_ratio
from .relaxations import Band
from .robot import FixedBody, RigidBody, Robot
from .solver import MAXITER
from .trajectory import SplineMotion

# The CoM's offsets tried, as multiples of the block's own, from the largest down: steps of
# 10-15 % (seed 35 case01 at m = 31: every step from 3 to 1.6 was found by Equalize from the
# step before, in 60-107 iterations; a step from 2.6 straight to 2.0 at m = 17 was not).
FACTORS = (3.0, 2.6, 2.3, 2.0, 1.8, 1.6, 1.45, 1.3, 1.2, 1.1, 1.05, 1.0)
# Below this offset (m) moving the CoM off the axis changes nothing worth a search.
MIN_OFFSET_M = 1e-3


@dataclass
class Step:
    """One offset tried: whether equal life was found there, and the closest the joints'
    levels came there (max / min) in a motion within every limit (inf: none)."""

    factor: float
    found: bool
    ratio: float
    iterations: int


@dataclass
class PayloadLever:
    """What moving the block's CoM off the flange axis gave: the lowest factor of its offset
    with equal life found (None: not even at the first), its common level (1 / h) and motion."""

    offset_m: float
    factor: float | None = None
    level_per_h: float | None = None
    x: np.ndarray | None = None
    steps: list = field(default_factory=list)
    wall_s: float = 0.0

    @property
    def offset_found_m(self) -> float | None:
        return None if self.factor is None else self.factor * self.offset_m

    def to_json(self) -> dict:
        return {"offset_m": self.offset_m, "factor_found": self.factor,
                "offset_found_m": self.offset_found_m, "level_per_h": self.level_per_h,
                "steps": [{**vars(s), "ratio": s.ratio if np.isfinite(s.ratio) else None}
                          for s in self.steps], "wall_s": round(self.wall_s, 3)}


def _mounting(robot: Robot) -> tuple[int, np.ndarray] | None:
    """The moving link that carries the payload and the payload frame in that link's frame."""
    pl = robot.payload
    if pl is None:
        return None
    if isinstance(pl.parent, str):  # a URDF robot: the payload welded to a named link
        try:
            mount = mount_of(robot, pl.parent)
        except MountError:
            return None
        return mount.link, mount.X_LP @ np.asarray(pl.M, float)
    return int(pl.parent), np.asarray(pl.M, float)


def _offset(robot: Robot, link: int, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The payload's CoM in ``link``'s frame and its offset vector from that joint's axis."""
    w, v = np.asarray(robot.chain.S[link, :3], float), np.asarray(robot.chain.S[link, 3:], float)
    c = X[:3, :3] @ np.asarray(robot.payload.body.com_m, float) + X[:3, 3]
    rel = c - np.cross(w, v)
    return c, rel - (rel @ w) * w


def offset_m(robot: Robot) -> float | None:
    """The payload's CoM distance from the axis of the joint that carries it (None: no
    payload, or none on a flange frame)."""
    at = _mounting(robot)
    return None if at is None else float(np.linalg.norm(_offset(robot, *at)[1]))


def moved(robot: Robot, factor: float) -> Robot:
    """``robot`` with its payload's CoM ``factor`` times as far off the flange axis (the same
    mass and inertia about the CoM, the same collision shape): only the dynamics change."""
    link, X = _mounting(robot)
    c, d = _offset(robot, link, X)
    pl = robot.payload
    com = X[:3, :3].T @ (c + (factor - 1.0) * d - X[:3, 3])
    new = FixedBody(pl.parent, pl.M, RigidBody(pl.body.mass_kg, tuple(map(float, com)),
                                               pl.body.inertia_cog_kgm2))
    if isinstance(pl.parent, str):  # merged into the links, as the study's own chain was
        chain = chain_from_plant(build_plant(replace(robot, payload=new)),
                                 robot.chain.gravity_m_s2, robot.chain.mount_R)
    else:
        chain = replace(robot.chain, fixed=tuple(new if f is pl else f for f in robot.chain.fixed))
    return replace(robot, chain=chain, payload=new)


def _equal_life(p: Problem, motion: SplineMotion, x0, maxiter: int):
    """Equalize from ``x0``, and from the band's motion from ``x0`` if that is not found:
    (the equal-life result or None, iterations, the closest ratio of a motion within every
    limit met, inf if none)."""
    kw = dict(verify_drake=False, maxiter=maxiter)
    runs = [p.optimize(motion, [Equalize], x0=x0, **kw)]
    if not _found(runs[0]):
        runs.append(p.optimize(motion, [Band], x0=x0, **kw))
        runs.append(p.optimize(motion, [Equalize], x0=runs[-1].x, **kw))
    found = next((c for c in runs if c.objective == "equalize" and _found(c)), None)
    ratios = [level_ratio(c.verification.af, c.T_n_h) for c in runs if c.feasible] or [np.inf]
    return found, sum(c.solve.iterations for c in runs), min(ratios)


def follow(p: Problem, motion: SplineMotion, starts: list, *, maxiter: int = MAXITER,
           factors=FACTORS) -> PayloadLever | None:
    """Equal life with the CoM ``factors[0]`` times as far off the flange axis, from each of
    ``starts`` until found, then at each lower factor from the last equal-life motion, until a
    factor is not found or 1 (the block itself) is. None: no payload to move."""
    off = offset_m(p.robot)
    if off is None or off < MIN_OFFSET_M:
        return None
    t0 = time.perf_counter()
    lever = PayloadLever(off)
    for k in factors:
        pk = p if k == 1.0 else replace(p, robot=moved(p.robot, k))
        c, its, ratio = None, 0, np.inf
        for x0 in ([lever.x] if lever.x is not None else starts):
            c, n, r = _equal_life(pk, motion, x0, maxiter)
            its, ratio = its + n, min(ratio, r)
            if c is not None:
                break
        lever.steps.append(Step(float(k), c is not None, ratio, its))
        if c is None:
            break
        lever.factor, lever.level_per_h, lever.x = float(k), _level(c), np.asarray(c.x, float)
    lever.wall_s = time.perf_counter() - t0
    return lever

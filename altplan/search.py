"""Which cases a study asks for: cycle times (a list, or a search in a range), control points,
starts (issue 9).

A case is a :class:`Point` ``(t_f, m, start)``. With ``cycle_times_s: [..]`` the points are that
grid for every m and start. With ``cycle_times_s: {min_s, max_s}`` the tool chooses t_f: each
``(m, start)`` series begins on a coarse grid of :data:`COARSE_POINTS` cycle times, then every
round bisects the gaps next to the series' best cycle time (its largest common level of equal
life) until they are no wider than ``resolution_s``. The level is the optimum of a non-convex
problem over the motion, so it is not smooth in t_f: the paper robot at m = 15 gave 0.509 at
2 s, 0.408 at 2.5 s and 0.470 at 3 s from the same routes. A derivative with respect to t_f would
follow one local optimum; bracketing keeps every evaluated cycle time a verified case instead,
and the runner starts each new one also from its neighbours' optima (the same control points,
played faster or slower), which lifts such dips.

Everything here is a pure function of the study and of the levels found, so the same study
gives the same points on any number of workers in any completion order.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .results import TIE_TOLERANCE
from .schema import MotionSpec

COARSE_POINTS = 5  # [2, 10] s -> 2, 4, 6, 8, 10 s
RESOLUTION_DIVISIONS = 16  # default resolution: (max_s - min_s) / 16, 0.5 s on [2, 10] s


@dataclass(frozen=True, order=True)
class Point:
    """One case: cycle time, control points per joint, start (0: the deterministic routes)."""

    m: int
    start: int
    t_f_s: float

    @property
    def series(self) -> tuple[int, int]:
        return self.m, self.start

    def key(self) -> str:
        """A name for files: unique per point."""
        return f"tf_{self.t_f_s:g}_m{self.m}_s{self.start}"


def _snap(t: float, step: float) -> float:
    return round(round(t / step) * step, 9)


def resolution_s(spec: MotionSpec) -> float:
    r = spec.cycle_times_s
    if r.resolution_s is not None:
        return float(r.resolution_s)
    return max(spec.dt_s, _snap((r.max_s - r.min_s) / RESOLUTION_DIVISIONS, spec.dt_s))


def first_times(spec: MotionSpec, override: list[float] | None = None) -> list[float]:
    """The cycle times every series starts with: the list (or ``override``), or the coarse
    grid of the range snapped to dt_s."""
    if override:
        return sorted({round(float(t), 9) for t in override})
    if not spec.searched:
        return sorted({round(float(t), 9) for t in spec.cycle_times_s})
    r = spec.cycle_times_s
    grid = np.linspace(r.min_s, r.max_s, COARSE_POINTS)
    return sorted({_snap(float(t), spec.dt_s) for t in grid} | {float(r.min_s), float(r.max_s)})


def first_points(spec: MotionSpec, override: list[float] | None = None) -> list[Point]:
    return [Point(m, k, t) for m in spec.control_points_list() for k in range(spec.starts)
            for t in first_times(spec, override)]


def best(levels: dict[float, float | None]) -> float | None:
    """The best cycle time of a series: the largest common level of equal life, near-ties
    (results.TIE_TOLERANCE, 0.5 %) to the longer t_f as in the recommendation; None if no
    cycle time has an equal-life mode."""
    found = {t: v for t, v in levels.items() if v is not None}
    if not found:
        return None
    top = max(found.values())
    return max(t for t, v in found.items() if v >= top * (1 - TIE_TOLERANCE))


def refine(levels: dict[float, float | None], resolution: float, dt_s: float) -> list[float]:
    """New cycle times of one series: the midpoints of the gaps on either side of its
    :func:`best` cycle time, while wider than ``resolution``. ``levels`` maps every evaluated
    t_f to its common level (None: no equal-life mode). Nothing is refined around a series with
    no equal-life mode at all."""
    top = best(levels)
    if top is None:
        return []
    ts = sorted(levels)
    i = ts.index(top)
    new = []
    for k in (i - 1, i + 1):
        if not 0 <= k < len(ts):
            continue
        a, b = sorted((ts[k], top))
        if b - a <= resolution * (1 + 1e-9):
            continue
        mid = _snap((a + b) / 2, dt_s)
        if a < mid < b:
            new.append(mid)
    return new

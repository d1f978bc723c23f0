"""What a design holds: its test modes, the routes tried to them, and the tests a mode is kept
by (found, its common level; one objective's mode standing in for the other's), shared by
:mod:`motion.testmode` (the routes of one m), :mod:`motion.control_points` (the auto-m ladder)
and :mod:`altplan` (results, tasks)."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from .ranges import JointRanges
from .solver import CaseResult

# A shortest route that ended within every limit but short of equal life (its solve stopped on
# the iteration limit) and no more than this far from it (CV of the test times at 1 ms) is
# finished by one equalize solve from where it stopped (motion.testmode.finish_shortest).
# Robustness seed 5, the 10 cases found at m = 31: 31 of their 70 shortest routes stopped so, at
# CV 0.03-3.7 %; in 3 cases no route reached equal life and the equalize mode stood in at
# 1.3-2.9x lower mean AF. Finished, 27 paired reruns gave 1.03-2.44x higher levels in 7, lower
# in none.
FINISH_CV = 0.05


@dataclass
class Route:
    """One way tried to a test mode, and how it ended (for the report's route table)."""

    name: str
    equal: bool
    feasible: bool
    af_mean: float
    t_accel_cv: float
    message: str

    @staticmethod
    def of(name: str, c: CaseResult) -> "Route":
        return Route(name, bool(c.converged_equal), bool(c.feasible),
                     float(np.mean(c.verification.af)), float(c.t_accel_cv), c.solve.message)


@dataclass
class Design:
    """The test modes of one cycle time, the routes tried and the joints' reachable ranges."""

    cases: dict[str, CaseResult]
    routes: dict[str, list[Route]] = field(default_factory=dict)
    chosen: dict[str, str] = field(default_factory=dict)  # objective -> why this route
    ranges: JointRanges | None = None
    m: int = 0  # control points of its motion when the tool chose them (0: the case's own)
    m_tried: list = field(default_factory=list)  # motion.control_points.Trial per m tried
    # the best shortest route that stopped short of equal life (:func:`motion.testmode.finish_shortest`):
    # (route name, motion x, its lowest level 1 / h); None: none within FINISH_CV
    unfinished: tuple | None = None
    # its shortest mode was found only by finishing such a route: the auto-m ladder then still
    # runs the next m's full design (motion.control_points), as it would for a case not found
    finished_only: bool = False
    # each joint's m when one joint was refined beyond the others (motion.refine); None: one m
    joint_m: list | None = None
    # wall clock of the shortest routes from the motions that maximise each joint, after the
    # ranges (motion.testmode.add_ranges): the ranges' own searches are ``ranges.wall_s``
    ranges_routes_wall_s: float = 0.0
    # a case not found: what moving the payload's CoM off the flange axis gave
    # (motion.payload_lever.PayloadLever); None: not searched
    payload_lever: object | None = None

    def note_unfinished(self, name: str, c: CaseResult) -> None:
        """Remember route ``c`` if it is the best one so far that stopped within every limit
        and within :data:`FINISH_CV` of equal life without reaching it."""
        if _found(c) or not c.feasible or not c.t_accel_cv <= FINISH_CV:
            return
        if self.unfinished is None or _level(c) > self.unfinished[2]:
            self.unfinished = (name, np.asarray(c.x, float), _level(c))


def _with_totals(chosen: CaseResult, attempts: list[CaseResult], note: str = "") -> CaseResult:
    """The chosen result, with work counters and wall time summed over every attempt."""
    s = chosen.solve
    total = replace(s, message=s.message + note,
                    iterations=sum(a.solve.iterations for a in attempts),
                    nfev=sum(a.solve.nfev for a in attempts),
                    njev=sum(a.solve.njev for a in attempts),
                    wall_s=sum(a.solve.wall_s for a in attempts))
    return replace(chosen, solve=total)


def distinct(motions) -> list[np.ndarray]:
    """``motions`` each once (by value), in order; None left out."""
    seen, out = set(), []
    for x in motions:
        if x is not None and x.tobytes() not in seen:
            seen.add(x.tobytes())
            out.append(x)
    return out


def _found(c: CaseResult) -> bool:
    return bool(c.converged_equal and c.feasible)


def _level(c: CaseResult) -> float:
    """Common level of an equal-life result: 1 / its longest accelerated test time."""
    return float(np.min(np.asarray(c.verification.af) / c.T_n_h))


def equalize_as_shortest(d: Design, eq: CaseResult | None = None) -> bool:
    """When no ``shortest`` route reached equal life but ``equalize`` did, the equalize test
    mode is the shortest equal-life test found: kept as the shortest mode, and said so (its
    routes and their work stay on record). Measured before this rule (robustness seeds 2-4):
    of the objective cases not found, about a third were a shortest one whose equalize mode
    was found. ``eq``: the equalize mode when the study did not ask for it (a shortest-only
    study's design still solves it). Returns whether it applied."""
    return _stand_in(d, "shortest", d.cases.get("equalize", eq))


def shortest_as_equalize(d: Design) -> bool:
    """When no ``equalize`` route reached equal life but ``shortest`` did, the shortest test mode
    is an equalize mode: an equal-life motion within every limit is a minimum of Eq. (16)
    (log AM = log GM, no torque overrun). Kept as the equalize mode, and said so (its routes
    stay on record). Measured (robustness seed 21 case00, UR5 2.67 kg at 2.8 s): shortest found
    at m = 59 / 31, equalize from it stopped on its iteration limit, and the case reported
    equalize `not found` beside a found equal-life mode. Returns whether it applied."""
    return _stand_in(d, "equalize", d.cases.get("shortest"))


def stand_ins(d: Design, eq: CaseResult | None = None) -> None:
    """Each objective not found takes the other's found mode (:func:`equalize_as_shortest`,
    then :func:`shortest_as_equalize`)."""
    equalize_as_shortest(d, eq)
    shortest_as_equalize(d)


def _stand_in(d: Design, missing: str, mode: CaseResult | None) -> bool:
    """``mode`` (the other objective's, found) kept as objective ``missing``'s mode if that one
    is not found, said so in its message, routes and choice; its own work stays counted."""
    own = d.cases.get(missing)
    if own is None or mode is None or _found(own) or not _found(mode):
        return False
    other = mode.objective
    note = f"; no {missing} route reached equal life: the {other} test mode is the {missing} found"
    d.cases[missing] = replace(_with_totals(mode, [own], note), objective=missing,
                               alternatives=list(own.alternatives))
    d.routes.setdefault(missing, []).append(Route.of(f"the {other} test mode, as it is", mode))
    d.chosen[missing] = (f"no {missing} route reached equal life; kept the {other} test mode "
                         f"(an equal-life motion within every limit) as the {missing} found")
    return True

"""A case not found below the auto-m ladder's last m: its ranges first, then the last m's design
only if they leave equal life open (issue 15).

Before this step the ranges were searched once, at the m kept, after every m's design. Two things
were wrong with that, both measured on robustness seed 15 case01 (Panda, 1.44 kg 0.4 cm off the
flange axis, t_f = 1.8 s; not found at m = 10 and 17):

* the verdict could contradict a lower m. At m = 31 its ranges did not overlap (joint 5 no lower
  than AF 0.00212, joint 7 no higher than 0.000297), so it was called ``impossible``; searched
  at m = 17 they do overlap (joint 5 down to 2.2e-12 1 / h, joint 4's minimum, the highest,
  4.6e-10, joint 7's maximum, the bound, 3.6e-9). Every m = 17 motion is an m = 31 motion (the
  knots nest), so the m = 31 searches had only missed them;
* the verdict came last: the m = 31 design took 2047 s of that case's 4308 s, the m = 31 ranges
  1589 s, the ranges at m = 17 135 s.

So a case not found at the m below the last gets its ranges there (lazy, as at the m kept; 135
s on that case), carried to the last m as motions met (:func:`carried`). If they do not
overlap, the joints are also searched together there (as a case not found at the m kept is:
the band's motions widen the ranges), and the deciding extremes (the weakest joint's maximum,
the highest minimum) are searched again at the last m, each from its carried extreme
(:func:`from_extremes`); if they still do not overlap, the case is ``impossible`` at the last m
without its design, its modes the lower m's, carried. Otherwise the last m's design runs as
before, and the carried extremes widen its ranges (case01's overlap is then the m = 17
motions', and its minima need no search).

If they overlap one by one, the ceiling is searched there (:func:`motion.ranges.ceiling`: how
low every joint can be held at once); a ceiling :data:`motion.ranges.APART` or more above the
bound is carried to the last m, where the bound and the ceiling are searched again from their
carried motions, and if it still is the case is ``impossible`` there without its design, as
above ("ranges held together do not overlap"). Measured on robustness seed 34's cases not
found (2026-12-25; probes from the uniform motion, converged within every limit, against the
bounds of their m = 59 runs): case05 (UR10, 5.37 kg 1.1 cm off the flange axis) 5.2x and case20
5.2x at m = 17, case06 (Panda) 13.9x at m = 17, case09 12.9x and case25 3.1x at m = 31; case13
and case19 came 4.5x and 10x below theirs (left not found). End to end, case09 and case05 were
impossible in 97 s and 192 s, where they had run the m = 31 design and the m = 59 refinement
and ended not found in 580 s and 1014 s.

Not done: deciding joints that overlap one by one but stay apart together the same way. Both
such probes (seed 15 case01 and case03, 85x and 29x apart together at m = 17, converged) ran the
band at m = 31 from the carried closest motion to its 500-iteration limit, 396 s and 371 s,
ending 44.7x and 21.3x apart and not converged, so not shown apart (:meth:`JointRanges.apart`).
"""

from __future__ import annotations

import copy
from dataclasses import replace

import numpy as np

from .modes import Design, distinct
from .problem import Problem
from .ranges import JointRanges, _lazy, _Rounds, ceiling, closest, reachable, witnessed
from .solver import drake_checked
from .trajectory import SplineMotion

HELD_APART = "ranges held together do not overlap"


def carried(p: Problem, coarse: SplineMotion, fine: SplineMotion,
            ranges: JointRanges) -> JointRanges:
    """``ranges`` searched at ``coarse``, as ranges of ``fine`` (nesting knots: the same curves,
    re-verified at 1 ms). Their searches' counts are kept and marked as ``coarse.m``'s; their
    closest motion together is a motion met at ``fine`` and its searches' count is kept, but
    not their convergence (a band converged at ``coarse`` does not make ``fine``'s joints
    apart: ``closest_converged`` speaks for searches at ``fine``)."""
    lift = [None if x is None else fine.carry(coarse, x) for x in ranges.lo_x + ranges.hi_x]
    out = witnessed(p, fine, [x for x in lift if x is not None])
    for name in ("lo_searched", "hi_searched", "lo_starts", "hi_starts", "solves",
                 "iterations", "wall_s"):
        setattr(out, name, copy.copy(getattr(ranges, name)))
    out.coarse_m = coarse.m
    for what in ("closest", "ceiling"):  # the searches together: their motions and counts
        if getattr(ranges, f"{what}_x") is not None:
            x = fine.carry(coarse, getattr(ranges, f"{what}_x"))
            out.met(x, p.verify(fine, x), p.T_n_h)
            setattr(out, f"{what}_starts", getattr(ranges, f"{what}_starts"))
    return out


class _FromExtremes(_Rounds):
    """The lazy searches with one start per joint and sense: its extreme when first asked."""

    def _queue(self, j: int, sense: float) -> list:
        key = (j, sense > 0)
        if key not in self.queue:
            x = (self.ranges.hi_x if sense > 0 else self.ranges.lo_x)[j]
            self.queue[key] = [] if x is None else [x]
        return self.queue[key]


def from_extremes(p: Problem, motion: SplineMotion, ranges: JointRanges,
                  minima: bool = True) -> None:
    """Widen ``ranges`` by the lazy searches of :func:`motion.ranges.reachable` (the bound, then,
    with ``minima``, the highest minimum until they overlap), each joint and sense from its own
    extreme only."""
    af0 = p.verify(motion, motion.initial_x()).af
    _lazy(ranges, p.T_n_h, _FromExtremes(p, motion, [], ranges, 0, 0, af0), minima=minima)


def decided_below(p: Problem, coarse: SplineMotion, fine: SplineMotion,
                  starts: list, *, seed: int, perturbed: int
                  ) -> tuple[JointRanges, JointRanges, str | None]:
    """The ranges of a design not found at ``coarse`` (from ``starts``: its start motion and
    modes) searched there, the same carried to ``fine`` and searched there as the module says,
    and why the case is impossible at ``fine`` (None: the last m's design is still to run)."""
    r = reachable(p, coarse, starts, seed=seed, perturbed=perturbed, lazy=True)
    finite = np.all(np.isfinite(r.lo)) and np.all(np.isfinite(r.hi))
    if finite and not r.overlap(p.T_n_h)[0]:
        # searched together too, as a case not found at the m kept is: the band's motions
        # widen every joint's range (robustness seed 2's UR10 case08: the elbow below its
        # searched minimum), and its figure is in results.json
        closest(p, coarse, together_starts(p, starts, r), r)
    elif finite:  # overlapping one by one: can the joints be held that low at once?
        ceiling(p, coarse, ceiling_starts(p, starts, r), r)
    up = carried(p, coarse, fine, r)
    overlap = r.overlap(p.T_n_h)[0]  # with the motions those searches met
    if not finite or r.undecided(p.T_n_h):
        # overlap: the last m's design decides; a joint with no motion within every limit:
        # that design may find one
        return r, up, None
    if overlap:  # held apart: the bound and the ceiling searched again here
        from_extremes(p, fine, up, minima=False)
        ceiling(p, fine, distinct([up.ceiling_x]), up)
        return r, up, (None if not up.held_apart(p.T_n_h) else HELD_APART)
    from_extremes(p, fine, up)
    return r, up, (None if up.overlap(p.T_n_h)[0] else "ranges do not overlap")


def impossible_at(p: Problem, d: Design, coarse: SplineMotion, fine: SplineMotion,
                  ranges: JointRanges) -> Design:
    """``d`` carried to ``fine`` unchanged (the same curves, verified there), with ``ranges``."""
    cases = {}
    for name, c in d.cases.items():
        x = fine.carry(coarse, c.x)
        cases[name] = drake_checked(p.robot, fine, replace(c, x=x, verification=p.verify(fine, x)))
    return replace(d, cases=cases, ranges=ranges, unfinished=None)


def ceiling_starts(p: Problem, starts: list, r: JointRanges) -> list:
    """The starts of a ceiling search: ``starts``, the lowest ceiling's motion met so far and
    the motion that minimises the joint whose minimum is highest, each once (by value)."""
    j = r.overlap(p.T_n_h)[1]
    return distinct(list(starts) + [r.ceiling_x, r.lo_x[j]])


def together_starts(p: Problem, starts: list, r: JointRanges) -> list:
    """The starts of a search together: ``starts`` and the motion maximising the weakest
    joint, each once (by value)."""
    return distinct(list(starts) + [r.hi_x[r.level_bound(p.T_n_h)[1]]])

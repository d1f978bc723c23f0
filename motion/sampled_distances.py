"""The 1 ms clearance check's distances, computed only where they can decide its minima.

The 1 ms verification (:func:`motion.collision.check`) reports the smallest distance of every
checked pair over every sample, overall and per class of pair. Querying every pair at every
millisecond took 10 % of a Panda case's run (robustness seed 14 case05, py-spy). Most of those
queries cannot matter: a distance changes at most as fast as the bodies move, so from every
``STRIDE``-th sample a lower bound holds for the samples between, and only a window whose
bound is not above its class's smallest distance so far needs its samples queried.

The bound: a point ``p`` of a body moved by revolute joints ``i`` moves by at most
``sum_i |dq_i| |p - o_i|`` between two configurations (``o_i`` on joint i's axis), and
``|p - o_i|`` is at most the lengths of the joint placements from joint i to the body's joint
plus the radius of the body's bounding sphere about that joint. A pair's distance depends only
on the joints that move one body and not the other (a joint that moves both moves them
together), so it changes by no more than the sum of those joints' bounds (static bodies do not
move). Every distance that is
not queried is therefore above its class's minimum, so the minima, their pairs and their times
are those of querying every sample (tests/test_clearance.py compares the two).
"""

from __future__ import annotations

import numpy as np

STRIDE = 20  # samples between the queried ones (20 ms on the 1 ms grid)
# The queries' own error is ~3e-8 m (motion/collision.py): a window within this of a class's
# minimum is queried, so no distance left out can tie with it or fall below it by rounding.
NOISE_M = 1e-6


def lever_arms(scene) -> np.ndarray | None:
    """(pairs, N): for each checked pair, how far its distance can change per radian of each
    chain joint (the two bodies' bounds added; 0 for a joint that moves neither). None for a
    chain with a joint that is not revolute (a prismatic one stretches the lengths)."""
    model, gm = scene.model, scene.gm
    chain = [model.getJointId(name) for name in scene.joint_names]
    if not all(model.joints[j].shortname().startswith("JointModelR") for j in chain):
        return None
    parents = list(model.parents)
    offset = [float(np.linalg.norm(model.jointPlacements[j].translation))
              for j in range(model.njoints)]
    arm = np.zeros((len(gm.geometryObjects), len(chain)))
    for g, obj in enumerate(gm.geometryObjects):
        j_body = obj.parentJoint
        if j_body == 0:
            continue  # the floor and the boxes stay where they are
        geom = obj.geometry
        geom.computeLocalAABB()
        X = obj.placement  # in the parent joint's frame
        radius = float(np.linalg.norm(X.translation + X.rotation @ np.asarray(geom.aabb_center))
                       + geom.aabb_radius)
        reach, j = {}, j_body
        length = radius
        while j > 0:  # from the body's joint up the chain: the lengths from each joint
            reach[j] = length
            length += offset[j]
            j = parents[j]
        for c, jid in enumerate(chain):
            if jid in reach:
                arm[g, c] = reach[jid]
    moves = arm > 0
    # a joint that moves both bodies moves them together: their distance depends only on the
    # joints that move one of them and not the other
    return np.array([arm[a] * ~moves[b] + arm[b] * ~moves[a] for a, b in scene.pairs])


def sampled_distances(scene, Q, classes) -> np.ndarray:
    """Signed distances (pairs, K) at configurations Q (N, K): queried at every STRIDE-th sample
    and the last, and between them only where the lower bound of the window is not above the
    smallest distance of the pair's class so far; +inf where not queried (each such distance is
    above its class's minimum)."""
    Q = np.asarray(Q, float)
    K = Q.shape[1]
    coarse = np.unique(np.append(np.arange(0, K, STRIDE), K - 1))
    arms = scene.lever_arms
    if arms is None or coarse.size * 2 > K:  # no bound, or too few samples to gain anything
        return scene.distances(Q)
    D = np.full((len(scene.pairs), K), np.inf)
    D[:, coarse] = scene.distances(Q[:, coarse])
    # per window (between two queried samples): how far each joint moves from either end
    starts, ends = coarse[:-1], coarse[1:]
    lower = np.empty((len(scene.pairs), starts.size))
    for w, (a, b) in enumerate(zip(starts, ends)):
        inner = Q[:, a + 1:b]
        if inner.shape[1] == 0:
            lower[:, w] = np.inf
            continue
        from_a = arms @ np.abs(inner - Q[:, [a]]).max(axis=1)
        from_b = arms @ np.abs(inner - Q[:, [b]]).max(axis=1)
        lower[:, w] = np.maximum(D[:, a] - from_a, D[:, b] - from_b)
    cls = np.asarray(classes)
    done = np.zeros_like(lower, dtype=bool)
    while True:  # the class minima only fall, so windows may join: until none is left
        best = {c: D[cls == c].min() for c in set(classes)}
        need = ~done & (lower <= np.array([best[c] for c in classes])[:, None] + NOISE_M)
        if not need.any():
            return D
        for w in np.flatnonzero(need.any(axis=0)):
            pairs = np.flatnonzero(need[:, w])
            a, b = starts[w], ends[w]
            D[pairs, a + 1:b] = scene.distances(Q[:, a + 1:b], pairs)
        done |= need

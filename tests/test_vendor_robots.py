"""Vendor URDF robots (robots/*.urdf from example-robot-data) as the shipped studies use them.

The torques altplan computes (numpy RNEA on the screw chain read off Drake's plant, payload
welded, locked joints welded) are checked against an independent model of the same URDF:
Pinocchio builds it from the file as shipped, locks joints with ``buildReducedModel`` and
mounts the payload with ``appendBodyToJoint``, sharing no code with altplan.
"""

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from altplan.study import build_robot, load_study, rigid_body
from motion.drake_model import DrakeInverseDynamics
from motion.rnea import InverseDynamics

ROOT = Path(__file__).resolve().parents[1]
STUDIES = {"ur5": ROOT / "studies" / "ur5_payload.yaml",
           "panda": ROOT / "studies" / "panda_payload.yaml"}


def _pinocchio_model(study):
    """Pinocchio model of the study's URDF, its locked joints and payload, built independently."""
    origin = study.origin
    model = pin.buildModelFromUrdf(str(origin.urdf_path))
    locked = study.robot.locked_joints
    if locked:
        q_ref = pin.neutral(model)
        ids = []
        for name, value in locked.items():
            jid = model.getJointId(name)
            ids.append(jid)
            q_ref[model.joints[jid].idx_q] = value  # prismatic fingers: metres
        model = model.copy() if hasattr(model, "copy") else model
        model = pin.buildReducedModel(model, ids, q_ref)
    p = study.robot.payload
    if p is not None:
        frame = model.frames[model.getFrameId(p.parent_link)]
        placement = frame.placement * pin.SE3(np.asarray(p.R, float), np.asarray(p.p_m, float))
        body = rigid_body(p)
        inertia = pin.Inertia(body.mass_kg, np.asarray(body.com_m),
                              np.asarray(body.inertia_cog_kgm2))
        model.appendBodyToJoint(frame.parentJoint, inertia, placement)
    return model


def _random_states(n, k, seed):
    rng = np.random.default_rng(seed)
    return (rng.uniform(-np.pi, np.pi, (n, k)), rng.uniform(-3, 3, (n, k)),
            rng.uniform(-10, 10, (n, k)))


@pytest.mark.parametrize("name", list(STUDIES))
def test_torques_agree_with_pinocchio(name):
    study = load_study(STUDIES[name])
    robot = build_robot(study)
    model = _pinocchio_model(study)
    data = model.createData()
    assert [model.names[i] for i in range(1, model.njoints)] == [j.name for j in robot.joints]
    q, qd, qdd = _random_states(robot.dof, 50, seed=1)
    ours = InverseDynamics(robot.chain).torques(q, qd, qdd)
    ref = np.column_stack([pin.rnea(model, data, q[:, k], qd[:, k], qdd[:, k])
                           for k in range(q.shape[1])])
    assert np.max(np.abs(ours - ref)) <= 1e-9 * np.max(np.abs(ref))
    drake = DrakeInverseDynamics(robot).torques(q[:, :5], qd[:, :5], qdd[:, :5])
    assert np.max(np.abs(drake - ref[:, :5])) <= 1e-9 * np.max(np.abs(ref))

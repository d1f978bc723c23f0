"""``robot.mount_rpy_deg`` (issue 19): a wall- or ceiling-mounted robot's gravity in its base
frame, against an independent Pinocchio model of the URDF with gravity written by hand."""

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import yaml

from altplan.study import build_robot, load_study
from motion.drake_model import DrakeInverseDynamics
from motion.pin_dynamics import PinocchioDynamics
from motion.rnea import InverseDynamics

ROOT = Path(__file__).resolve().parents[1]
# gravity in the base frame, by hand: on the ceiling (roll 180) the base z axis points down;
# on a wall (pitch 90) the base x axis points down
MOUNTS = {"ceiling": ((180, 0, 0), (0.0, 0.0, 9.81)), "wall": ((0, 90, 0), (9.81, 0.0, 0.0)),
          "floor": ((0, 0, 0), (0.0, 0.0, -9.81))}


def _study(tmp_path, rpy):
    names = ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint",
             "wrist_2_joint", "wrist_3_joint"]
    data = {"name": "ur5_mounted",
            "robot": {"file": str(ROOT / "robots" / "ur5.yaml"), "mount_rpy_deg": list(rpy)},
            "joints": [{"name": n, "start_deg": a, "end_deg": b} for n, a, b in
                       zip(names, (0, -90, 30, -90, 10, 0), (20, -80, 40, -100, 20, 30))],
            "motion": {"cycle_times_s": [2.0]}, "reliability": {"confidence": 0.9}}
    path = tmp_path / "study.yaml"
    path.write_text(yaml.safe_dump(data))
    return load_study(path)


@pytest.mark.parametrize("mount", sorted(MOUNTS))
def test_mounted_ur5_torques_equal_an_independent_pinocchio_model(tmp_path, mount):
    rpy, g_base = MOUNTS[mount]
    robot = build_robot(_study(tmp_path, rpy))
    np.testing.assert_allclose(robot.chain.gravity_base_m_s2, g_base, atol=1e-12)
    model = pin.buildModelFromUrdf(str(ROOT / "robots" / "ur5.urdf"))
    model.gravity = pin.Motion(np.array(g_base), np.zeros(3))
    data = model.createData()
    rng = np.random.default_rng(5)
    q, qd, qdd = (rng.uniform(-2, 2, (6, 40)) for _ in range(3))
    ref = np.array([pin.rnea(model, data, q[:, k], qd[:, k], qdd[:, k]) for k in range(40)]).T
    scale = np.abs(ref).max()
    for name, dyn in (("pinocchio", PinocchioDynamics(robot.chain)), ("numpy", InverseDynamics(robot.chain)),
                      ("drake", DrakeInverseDynamics(robot))):
        err = np.abs(dyn.torques(q, qd, qdd) - ref).max() / scale
        assert err < 1e-9, (name, err)
    # at rest only gravity acts: a ceiling-mounted arm's static torques change sign
    if mount == "ceiling":
        upright = build_robot(_study(tmp_path, (0, 0, 0)))
        z = np.zeros((6, 1))
        q0 = np.array([[0.3], [-1.0], [1.2], [-0.5], [0.4], [0.0]])
        np.testing.assert_allclose(PinocchioDynamics(robot.chain).torques(q0, z, z),
                                   -PinocchioDynamics(upright.chain).torques(q0, z, z),
                                   rtol=1e-9, atol=1e-9)


def test_mount_is_recorded_in_the_results_inputs(tmp_path):
    from altplan.document import inputs
    study = _study(tmp_path, (180, 0, 0))
    robot = build_robot(study)
    doc = inputs(study, robot, ["equalize"], [2.0], False)
    assert doc["robot"]["mount_rpy_deg"] == [180, 0, 0]
    assert doc["robot"]["gravity_base_m_s2"] == pytest.approx([0, 0, 9.81], abs=1e-12)

"""The payload's lever on a case not found (issue 15): equal life with the block's CoM further
off the flange axis, followed back to its own offset (``motion.payload_lever``)."""

import numpy as np
import pytest
import yaml

from altplan.results import NOT_FOUND, _status
from conftest import ROOT, not_equal
from motion.payload_lever import PayloadLever, Step, follow, moved, offset_m
from motion.ranges import JointRanges

NAMES = ["shoulder", "elbow"]


def _planar2_payload(tmp_path, com_m=(0.06, 0.0, 0.02)):
    """(Problem, SplineMotion) of planar2 at 1 s with a 1 kg block on its flange frame (z on
    the elbow's axis), its CoM ``com_m`` in that frame."""
    from altplan.tasks import _case

    data = yaml.safe_load((ROOT / "tests/studies/planar2.yaml").read_text())
    data["robot"]["urdf"] = str((ROOT / "tests/robots/planar2_flange.urdf").resolve())
    data["robot"]["payload"] = {
        "parent_link": "flange", "p_m": [0, 0, 0], "mass_kg": 1.0, "com_m": list(com_m),
        "inertia_kgm2": {"Ixx": 1e-3, "Iyy": 1e-3, "Izz": 1e-3, "Ixy": 0, "Ixz": 0, "Iyz": 0}}
    path = tmp_path / "p.yaml"
    path.write_text(yaml.safe_dump(data))
    _, problem, motion = _case(str(path), 1.0)
    return problem, motion


def test_moved_changes_the_offset_only(tmp_path):
    p, _ = _planar2_payload(tmp_path)
    r = p.robot
    assert abs(offset_m(r) - 0.06) < 1e-9
    assert np.allclose(moved(r, 1.0).chain.G, r.chain.G, rtol=0, atol=1e-12)
    r2 = moved(r, 2.0)
    assert abs(offset_m(r2) - 0.12) < 1e-9
    assert r2.payload.body.mass_kg == 1.0 and r2.payload.body.com_m[2] == 0.02
    assert r2.payload.body.inertia_cog_kgm2 == r.payload.body.inertia_cog_kgm2
    assert r2.geometry is r.geometry  # the real block's clearance
    # the elbow carries it: only its link's inertia changed, by the payload's share
    dG = np.abs(r2.chain.G - r.chain.G).reshape(2, -1).max(axis=1)
    assert dG[0] < 1e-12 and dG[1] > 1e-3
    assert abs(r2.chain.G[1][3, 3] - r.chain.G[1][3, 3]) < 1e-12  # the same mass


def test_the_path_ends_at_the_block_itself_where_equal_life_exists(tmp_path):
    """planar2 at 1 s, where equal life exists: from twice the offset down to the block's own,
    each step found; the end is an equal-life motion of the case itself."""
    p, motion = _planar2_payload(tmp_path)
    lever = follow(p, motion, [motion.initial_x()], factors=(2.0, 1.0))
    assert [s.factor for s in lever.steps] == [2.0, 1.0] and all(s.found for s in lever.steps)
    assert lever.factor == 1.0 and abs(lever.offset_found_m - 0.06) < 1e-9
    a = np.asarray(p.verify(motion, lever.x).af) / np.asarray(p.T_n_h)
    assert a.max() / a.min() < 1.01 and p.verify(motion, lever.x).feasible
    assert abs(lever.level_per_h - a.min()) <= 1e-6 * a.min()


def test_a_block_on_the_axis_has_no_lever(tmp_path):
    p, motion = _planar2_payload(tmp_path, com_m=(0.0, 0.0, 0.03))
    assert offset_m(p.robot) < 1e-12
    assert follow(p, motion, [motion.initial_x()]) is None


def _overlapping() -> JointRanges:
    return JointRanges(np.array([1e-4, 1e-4]), np.array([1.0, 0.01]), [None] * 2, [None] * 2,
                       [True] * 2, [True] * 2, solves=9)


def test_the_advice_names_the_offset_found_and_the_one_that_failed():
    lever = PayloadLever(0.088, 1.6, 4.7e-7, None,
                         [Step(3.0, True, 1.0, 79), Step(1.6, True, 1.0, 60),
                          Step(1.45, False, 1.031, 900)], 41.0)
    status, _, advice = _status(not_equal(), _overlapping(), NAMES, lever=lever)
    assert status == NOT_FOUND
    assert advice[0].startswith("a payload that loads elbow more: with the block's CoM 1.6x")
    assert "(14.1 cm instead of 8.8 cm" in advice[0] and "T_accel 2.128e+06 h" in advice[0]
    assert "not at 1.45x (the joints 1.03x apart there)" in advice[0]
    near = PayloadLever(0.022, 2.0, 5.7e-8, None,
                        [Step(2.0, True, 1.0, 30), Step(1.8, False, 1.0041, 500)], 92.0)
    near_words = _status(not_equal(), _overlapping(), NAMES, lever=near)[2][0]
    assert "not at 1.8x (the joints 0.41 % apart there)" in near_words  # not "1x apart"
    none = PayloadLever(0.05, None, None, None, [Step(3.0, False, 4.2, 700)], 30.0)
    words = _status(not_equal(), _overlapping(), NAMES, lever=none)[2][0]
    assert "not even with the block's CoM 3x" in words and "15.0 cm instead of 5.0 cm" in words
    # without a lever: the ranges' words
    assert "reaches at most AF 0.01" in _status(not_equal(), _overlapping(), NAMES)[2][0]
    js = lever.to_json()
    assert js["factor_found"] == 1.6 and abs(js["offset_found_m"] - 0.1408) < 1e-12
    assert js["steps"][2] == {"factor": 1.45, "found": False, "ratio": 1.031, "iterations": 900}


def test_moved_on_a_screw_table_and_a_vendor_robot():
    """The paper robot (its payload in the screw chain's welded bodies, 10.0 cm off the axis)
    and the Panda study (URDF, fingers locked, 8 cm): the same rule on both kinds of chain."""
    from altplan.tasks import _case

    for study, off in (("yoo2020.yaml", 0.10013), ("panda_payload.yaml", 0.08)):
        _, p, _ = _case(str(ROOT / "studies" / study), 2.0, 10)
        r = p.robot
        assert offset_m(r) == pytest.approx(off, abs=1e-9)
        assert np.allclose(moved(r, 1.0).chain.G, r.chain.G, rtol=0, atol=1e-12)
        r2 = moved(r, 2.0)
        assert offset_m(r2) == pytest.approx(2 * off, abs=1e-9)
        assert r2.chain.total_mass_kg == pytest.approx(r.chain.total_mass_kg, abs=1e-12)

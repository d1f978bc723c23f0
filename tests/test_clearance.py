"""Collision geometry and clearance (issue 10): gradients, the optimizer's constraints, bad input,
and the shipped vendor studies checked by an independent forward-kinematics pass."""

import json
import shutil
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import yaml

from altplan.cli import main
from altplan.study import build_robot, load_study
from fk_clearance import WorldHulls, box_corners, separation
from motion.clearance_grid import ClearanceGrid
from motion.collision import check, minima, robot_scene
from motion.sampled_distances import sampled_distances
from motion.trajectory import SplineMotion

ROOT = Path(__file__).resolve().parents[1]
UR5 = ROOT / "studies" / "ur5_payload.yaml"
PANDA = ROOT / "studies" / "panda_payload.yaml"
PREFIX = "altplan: error: "


def _robot(path=UR5):
    study = load_study(path)
    return study, build_robot(study)


def test_distance_gradients_match_finite_differences():
    _, robot = _robot()
    scene = robot_scene(robot)
    rng = np.random.default_rng(3)
    for _ in range(3):
        q = rng.uniform(-2, 2, robot.dof)
        d, G = scene.gradients(q, range(scene.n_pairs))
        h = 1e-5
        fd = np.stack([(scene.distances((q + h * e)[:, None])[:, 0]
                        - scene.distances((q - h * e)[:, None])[:, 0]) / (2 * h)
                       for e in np.eye(robot.dof)], axis=1)
        assert np.allclose(d, scene.distances(q[:, None])[:, 0], atol=1e-9)
        assert np.max(np.abs(G - fd)) < 1e-4 * max(1.0, np.abs(G).max())


def test_gradient_rows_are_each_configurations_own():
    """Rows asked at several configurations at once (the clearance Jacobian's one query per
    sample) are each that configuration's distance and gradient, in the order asked."""
    _, robot = _robot()
    scene = robot_scene(robot)
    Q = np.random.default_rng(4).uniform(-2, 2, (robot.dof, 3))
    cols = [2, 0, 2, 1, 0]
    pairs = [0, 3, scene.n_pairs - 1, 3, 1]
    d, G = scene.gradient_rows(Q, cols, pairs)
    for r, (k, p) in enumerate(zip(cols, pairs)):
        d1, g1 = scene.gradients(Q[:, k], [p])
        assert d[r] == pytest.approx(d1[0], abs=1e-12)
        assert np.allclose(G[r], g1[0], atol=1e-12)
        assert d[r] == pytest.approx(scene.distances(Q[:, k:k + 1])[p, 0], abs=1e-9)


def test_clearance_constraint_jacobian_matches_finite_differences():
    study, robot = _robot()
    scene = robot_scene(robot)
    q0, qf = np.radians([j.start_deg for j in study.joints]), np.radians([j.end_deg for j in study.joints])
    motion = SplineMotion(q0, qf, 2.0, 8)
    grid = ClearanceGrid(scene, motion, 0.01, 0.02)
    x = motion.initial_x() + np.random.default_rng(1).uniform(-0.05, 0.05, motion.initial_x().size)
    v, J = grid.values(x), grid.jacobian(x)
    assert v.size == J.shape[0] > 0
    h = 1e-6
    for i in range(0, x.size, 5):
        e = np.zeros_like(x)
        e[i] = h
        fd = (grid.values(x + e) - grid.values(x - e)) / (2 * h)
        # a window's minimum can move to the neighbouring sample: compare where it did not
        ok = np.abs(fd - J[:, i]) < 1e-4 * max(1.0, np.abs(J).max())
        assert ok.mean() > 0.95, (i, np.abs(fd - J[:, i]).max())


def _write(tmp_path, data) -> Path:
    """The mutated study next to a copy of the robot files (meshes included)."""
    shutil.copytree(ROOT / "robots", tmp_path / "robots", dirs_exist_ok=True)
    (tmp_path / "studies").mkdir(exist_ok=True)
    path = tmp_path / "studies" / "s.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def _bad(tmp_path, capsys, data) -> str:
    out = tmp_path / "out"
    rc = main(["run", str(_write(tmp_path, data)), "-o", str(out), "--no-pdf", "--cycle-times", "2"])
    err = capsys.readouterr().err
    assert rc == 2, err
    assert err.count("\n") == 1 and err.startswith(PREFIX) and "Traceback" not in err, err
    assert not out.exists()
    return err[len(PREFIX):]


def _ur5():
    return yaml.safe_load(UR5.read_text())


def test_bad_box_size(tmp_path, capsys):
    d = _ur5()
    d["workcell"]["boxes"] = [{"center_m": [0.5, 0, 0.2], "size_m": [0.1, 0, 0.1]}]
    assert _bad(tmp_path, capsys, d).startswith("workcell.boxes[0].size_m:")


def test_unknown_pair_name(tmp_path, capsys):
    d = _ur5()
    d["workcell"]["ignore_pairs"] = [["wrist_3_link", "tabel"]]
    line = _bad(tmp_path, capsys, d)
    assert line.startswith("workcell.ignore_pairs[0]: no body named 'tabel'") and "floor" in line


def test_missing_mesh(tmp_path, capsys):
    d = _ur5()
    path = _write(tmp_path, d)
    (tmp_path / "robots" / "meshes" / "ur5" / "forearm.stl").unlink()
    out = tmp_path / "out"
    assert main(["run", str(path), "-o", str(out), "--no-pdf", "--cycle-times", "2"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "forearm_link" in err and "forearm.stl" in err, err


def test_payload_shape_needs_exactly_one_form(tmp_path, capsys):
    d = _ur5()
    d["robot"]["payload"]["shape"] = {"box_m": [0.1, 0.1, 0.1], "sphere_m": 0.1}
    assert _bad(tmp_path, capsys, d).startswith("robot.payload.shape:")


def test_start_pose_in_collision_is_refused(tmp_path, capsys):
    d = _ur5()
    d["workcell"]["floor_z_m"] = 0.5  # the floor now cuts through the start pose
    line = _bad(tmp_path, capsys, d)
    assert line.startswith("joints[].start_deg:") and "floor" in line
    # every pair too close, in both poses, at once; and the usual fix for links touching
    n_start = int(line.split("the start pose has ")[1].split()[0])
    assert n_start >= 2 and line.count(" / floor ") >= n_start
    assert "end pose has" in line and "robot.srdf" in line


def test_workcell_on_the_screw_table_is_refused(tmp_path, capsys):
    d = yaml.safe_load((ROOT / "studies" / "yoo2020.yaml").read_text())
    d["workcell"] = {"clearance_m": 0.02}
    line = _bad(tmp_path, capsys, d)
    assert line.startswith("workcell:") and "no collision geometry" in line


def test_paper_robot_has_no_clearance_check():
    _, robot = _robot(ROOT / "studies" / "yoo2020.yaml")
    assert robot.geometry is None and robot_scene(robot) is None


def check_independently(out: Path, study_path: Path) -> None:
    """Every found motion of a run keeps the clearance at 1 ms: links, payload and tool above
    the floor at every sample; from each other and from the keep-out boxes at the samples
    around the closest approach the run reports, and for the payload and boxes every 100 ms
    -- by Drake's kinematics and a QP on the hull vertices (slow: hence not every sample)."""
    study = load_study(study_path)
    robot = build_robot(study)
    need = study.workcell.clearance_m
    shape = study.robot.payload.shape if study.robot.payload else None
    hulls = WorldHulls(robot, study.origin.urdf_path, shape and shape.box_m,
                       study.robot.payload.com_m if shape else None)
    scene = robot_scene(robot)
    pairs = [tuple(n.split(" / ")) for n in scene.names]
    boxes = {n: box_corners(b.size_m, _pose(b)) for n, b in
             zip(study.workcell.box_names(), study.workcell.boxes)}
    doc = json.loads((out / "results.json").read_text())
    for c in doc["cases"]:
        if c["equal_life"] != "found":
            continue
        assert c["min_clearance_m"] >= need - 1e-6 and c["feasible"], c["violations"]
        Q = np.loadtxt(out / c["trajectory_csv"], delimiter=",", skiprows=1)[:, 1:1 + robot.dof]
        k_close = int(round(c["clearance_t_s"] / 1e-3))
        for k in range(len(Q)):
            H = hulls.at(Q[k])
            for name, V in H.items():
                if (name, "floor") in pairs:
                    assert V[:, 2].min() >= study.workcell.floor_z_m + need - 1e-6, (name, k)
            near = abs(k - k_close) <= 2
            if not near and k % 100:
                continue
            for a, b in pairs:
                if "floor" in (a, b) or not (near or {a, b} & ({"payload"} | set(boxes))):
                    continue
                A, B = (H[a] if a in H else boxes[a]), (H[b] if b in H else boxes[b])
                ca, cb = A.mean(axis=0), B.mean(axis=0)  # bounding spheres first: cheap
                gap = (np.linalg.norm(ca - cb) - np.linalg.norm(A - ca, axis=1).max()
                       - np.linalg.norm(B - cb, axis=1).max())
                if gap < need:  # Nelder-Mead's direction is good to ~1e-8 m; 1e-6 m slack
                    assert separation(A, B) >= need - 1e-6, (c["t_f_s"], c["objective"], a, b, k)


def _pose(b):
    from motion.urdf import rpy_matrix
    T = np.eye(4)
    T[:3, :3] = rpy_matrix(np.radians(b.rpy_deg))
    T[:3, 3] = b.center_m
    return T


@pytest.mark.slow  # the shipped runs, both objectives at two cycle times: minutes each
@pytest.mark.parametrize("study", ["ur5_payload.yaml", "panda_payload.yaml", pytest.param(
    "ur5_keepout.yaml", marks=pytest.mark.keepout)])
def test_found_motions_keep_the_clearance(study, shipped_run):
    out = shipped_run(study)
    doc = json.loads((out / "results.json").read_text())
    assert doc["inputs"]["workcell"]["checked"]
    assert all(c["equal_life"] == "found" for c in doc["cases"]), \
        [(c["t_f_s"], c["objective"], c["status_reason"]) for c in doc["cases"]]
    check_independently(out, ROOT / "studies" / study)
    html = (out / "report.html").read_text()
    assert 'id="clearance-case-0"' in html and "Pairs checked" in html


@pytest.mark.slow
@pytest.mark.keepout
def test_the_keep_out_box_is_avoided(shipped_run):
    """The fixture of ur5_keepout.yaml stands across the path from the start to the end pose:
    the uniform motion and ur5_payload's motions (no box) cross it, the keep-out study's
    motions keep the clearance from it. (Since the UR5 file carries UR's published 180 deg/s
    instead of the URDF's 3.15-3.2 rad/s, ur5_payload's equalize mode at 2 s passes 2.5 mm
    outside the box and its shortest mode 48 mm through it: the box is in the way of one.)"""
    free = shipped_run("ur5_payload.yaml")
    kept = shipped_run("ur5_keepout.yaml")
    study = load_study(ROOT / "studies" / "ur5_keepout.yaml")
    robot = build_robot(study)
    scene = robot_scene(robot)
    fixture = [k for k, n in enumerate(scene.names) if n.endswith("/ fixture")]

    def closest(out, objective):
        doc = json.loads((out / "results.json").read_text())
        c = next(c for c in doc["cases"] if c["t_f_s"] == 2 and c["objective"] == objective)
        Q = np.loadtxt(out / c["trajectory_csv"], delimiter=",", skiprows=1)[:, 1:1 + robot.dof]
        return scene.distances(Q.T[:, ::5], fixture).min()

    q0, qf = np.radians([j.start_deg for j in study.joints]), np.radians([j.end_deg for j in study.joints])
    uniform = SplineMotion(q0, qf, 2.0, study.motion.control_points)
    Q0 = uniform.sample(uniform.initial_x(), uniform.time_grid(0.005)).q_rad
    assert scene.distances(Q0, fixture).min() < 0  # the uniform motion goes through the box
    assert min(closest(free, "shortest"), closest(free, "equalize")) < 0
    for objective in ("equalize", "shortest"):
        assert closest(kept, objective) >= study.workcell.clearance_m - 1e-6


def test_a_clearance_violation_is_reported(tmp_path):
    """A motion through the floor: infeasible at 1 ms with the pair, time and distance."""
    study, robot = _robot()
    from motion.verification import verify
    q0, qf = np.radians([j.start_deg for j in study.joints]), np.radians([j.end_deg for j in study.joints])
    motion = SplineMotion(q0, qf, 2.0, 10)
    x = motion.initial_x().reshape(robot.dof, -1)
    x[1] += 1.2  # shoulder_lift down: the arm sweeps through the floor
    v = verify(robot, motion, x.ravel(), torque_margin=np.ones(robot.dof), drake=False)
    assert v.min_clearance_m < 0 and "floor" in v.clearance_pair
    assert any(s.startswith("clearance ") and "floor" in s for s in v.violations)
    # the smallest distance of each class of pair, the overall one among them
    by = {k: (d, pair) for k, d, pair, _ in v.clearance_by_class}
    assert {"robot-self", "robot-floor", "payload-robot", "payload-floor"} <= set(by)
    assert min(d for d, _ in by.values()) == v.min_clearance_m
    assert "floor" in by["robot-floor"][1] and "payload" not in by["robot-floor"][1]
    assert "floor" in by["payload-floor"][1] and "payload" in by["payload-floor"][1]
    assert "floor" not in by["robot-self"][1] and "payload" in by["payload-robot"][1]


def test_ur5_equalize_at_one_cycle_time_keeps_the_clearance(tmp_path):
    """The fast suite's vendor case: the UR5 with its payload on the floor, equalize at 2 s,
    found and checked by the independent clearance pass (the shipped runs, both objectives at
    two cycle times, are the slow suite's)."""
    out = tmp_path / "out"
    study = ROOT / "studies" / "ur5_payload.yaml"
    assert main(["run", str(study), "-o", str(out), "--no-pdf", "--jobs", "1", "--objective",
                 "equalize", "--cycle-times", "2"]) == 0
    doc = json.loads((out / "results.json").read_text())
    assert [c["equal_life"] for c in doc["cases"]] == ["found"]
    by = {k["class"]: k for k in doc["cases"][0]["clearance_by_class"]}
    assert min(k["min_m"] for k in by.values()) == doc["cases"][0]["min_clearance_m"]
    assert "robot-self" in by and "payload-floor" in by
    assert "smallest per class: robot–self" in (out / "report.html").read_text()
    check_independently(out, study)


def _every_sample(scene, Q, t_s, required_m):
    """check() as it was: every pair queried at every sample."""
    return minima(scene, scene.distances(Q), t_s, required_m)


@pytest.mark.parametrize("path", [UR5, PANDA])
def test_the_check_queries_less_and_finds_the_same_minima(path):
    """The 1 ms check queries a distance only where it can be its class's minimum (a lower
    bound from the joints' motion), and finds the minima, pairs and times of querying every
    sample: uniform and perturbed motions, and one through the floor (negative distances)."""
    study, robot = _robot(path)
    scene = robot_scene(robot)
    q0, qf = np.radians([j.start_deg for j in study.joints]), np.radians([j.end_deg for j in study.joints])
    motion = SplineMotion(q0, qf, 2.0, 10)
    rng = np.random.default_rng(7)
    x0 = motion.initial_x()
    down = x0.reshape(robot.dof, -1).copy()
    down[1] += 1.2
    for x in [x0, x0 + rng.uniform(-0.3, 0.3, x0.size), down.ravel()]:
        s = motion.sample(x, motion.time_grid(1e-3))
        D = sampled_distances(scene, s.q_rad, scene.classes)
        assert 0 < np.isfinite(D).mean() < 0.5  # a fraction queried
        got, every = check(scene, s.q_rad, s.t_s, 0.02), _every_sample(scene, s.q_rad, s.t_s, 0.02)
        # Coal's GJK starts from its previous query, so a distance queried in another order
        # differs by up to 5e-11 m, and a tie (wrist_2 / payload, turned about wrist_3 alone)
        # may fall at another sample: the same minima within 1e-9 m, each one a true minimum
        assert got.min_m == pytest.approx(every.min_m, abs=1e-9) and got.pair == every.pair
        full = scene.distances(s.q_rad)
        for (c, d, pair, t), (c2, d2, _, _) in zip(got.by_class, every.by_class):
            k = int(np.argmin(np.abs(s.t_s - t)))
            assert c == c2 and d == pytest.approx(d2, abs=1e-9)
            rows = [i for i, n in enumerate(scene.names) if n == pair]  # a link may have several
            assert full[rows, k].min() <= d2 + 1e-9
    # a bound that ignores the motion between the queried samples would miss minima
    arms = scene.lever_arms
    assert arms.shape == (scene.n_pairs, robot.dof) and np.all(arms >= 0) and arms.max() > 0.3


def _uniform(study, t_f_s=2.0, m=8):
    q0 = np.radians([j.start_deg for j in study.joints])
    qf = np.radians([j.end_deg for j in study.joints])
    return SplineMotion(q0, qf, t_f_s, m)


def test_a_pinned_time_is_sampled_by_the_clearance_grid():
    """The times the 1 ms check found too close are samples of the next solve's grid: there
    its constraint is the 1 ms distance, where the 40 ms grid alone missed the minimum. (A
    clearance of 1 m makes every pair a constraint, so each pair's smallest grid value shows; a
    0.5 s cycle makes the distance curves sharp.)"""
    study, robot = _robot()
    scene = robot_scene(robot)
    motion = _uniform(study, 0.5)
    x = motion.initial_x()
    t = motion.time_grid(1e-3)
    D = scene.distances(motion.control_points(x) @ motion.basis(t, 0).T)

    def per_pair(grid):
        v = grid.values(x)
        assert list(grid.active) == list(range(scene.n_pairs))
        return v.reshape(-1, scene.n_pairs).min(axis=0) + 1.0

    plain = per_pair(ClearanceGrid(scene, motion, 0.01, 1.0))
    p = int(np.argmax(plain - D.min(axis=1)))  # the pair the grid missed most
    k = int(np.argmin(D[p]))
    assert plain[p] - D[p, k] > 1e-4
    grid = ClearanceGrid(scene, motion, 0.01, 1.0, times_s=[t[k]])
    assert t[k] in grid.t_s
    assert per_pair(grid)[p] == pytest.approx(D[p, k], abs=1e-9)
    assert grid.jacobian(x).shape == (grid.values(x).size, x.size)


def test_a_clearance_miss_is_sampled_in_the_next_round(monkeypatch):
    """optimize's next round samples the clearance where the 1 ms check found it too close
    (per class), and keeps those times in the rounds after."""
    import motion.solver as S
    from motion.objective import Equalize
    study, robot = _robot()
    motion = _uniform(study)
    seen, verify = [], S.verify

    def solve(objective, x0, **kw):
        seen.append(tuple(objective.clearance.t_s))
        return S.SolveResult(np.asarray(x0, float), True, "stub", 0, 0, 0, 0.0)

    def too_close(*a, **k):
        v = verify(*a, **k)
        t = 0.777 if len(seen) == 1 else 1.333
        return replace(v, min_clearance_m=0.015, clearance_t_s=t,  # a miss between samples
                       clearance_by_class=(("payload-floor", 0.015, "payload / floor", t),
                                           ("robot-self", 0.5, "a / b", 0.1)))

    monkeypatch.setattr(S, "solve", solve)
    monkeypatch.setattr(S, "verify", too_close)
    S.optimize(robot, motion, [Equalize], np.ones(robot.dof),
               S.Safeguards(np.ones(robot.dof)), dt_s=0.01, max_rounds=3, verify_drake=False)
    assert len(seen) == 3
    assert 0.777 not in seen[0] and 0.1 not in seen[1]
    assert 0.777 in seen[1] and {0.777, 1.333} <= set(seen[2])


def test_a_second_deep_miss_restarts_the_rounds_with_its_pair_constrained(monkeypatch):
    """When a round ended deep inside an obstacle (a pair its solve did not constrain) and the
    re-solve from there did too, the rounds start again from the first one's start, with that
    pair a constraint however far it is there."""
    import motion.solver as S
    from motion.objective import Equalize
    study, robot = _robot()
    motion = _uniform(study)
    x0 = motion.initial_x()
    starts, named, verify = [], [], S.verify
    far = robot_scene(robot).names.index("payload / floor")

    def solve(objective, x, **kw):
        starts.append(np.array(x, float))
        objective.clearance.values(x)  # the grid picks its pairs at the solve's start
        named.append(far in objective.clearance.active)
        return S.SolveResult(x + 0.01 * len(starts), True, "stub", 0, 0, 0, 0.0)

    def inside(robot_, motion_, x, **k):
        v = verify(robot_, motion_, x, **k)
        if len(starts) > 2 or np.array_equal(x, x0):
            return v
        return replace(v, min_clearance_m=-0.3, clearance_pair="payload / floor", clearance_t_s=1.0,
                       clearance_by_class=(("payload-floor", -0.3, "payload / floor", 1.0),))

    monkeypatch.setattr(S, "solve", solve)
    monkeypatch.setattr(S, "verify", inside)
    S.optimize(robot, motion, [Equalize], np.ones(robot.dof), S.Safeguards(np.ones(robot.dof)),
               dt_s=0.01, max_rounds=2, verify_drake=False, af_initial=np.ones(robot.dof))
    assert len(starts) == 3 and np.array_equal(starts[2], x0)  # again from the first start
    assert not np.array_equal(starts[1], x0)  # the first deep miss re-solves from inside
    assert named == [False, False, True]

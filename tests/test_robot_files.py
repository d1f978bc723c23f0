"""Robot files, payloads, locked joints, joints by name and URDF limits: good and bad input.

Every bad input must give one line on stderr naming the field, exit status 2, and write
nothing (``altplan run`` leaves no OUTDIR and no staging folder).
"""

import copy
import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from altplan.cli import main
from altplan.study import build_robot, load_study
from motion.rnea import InverseDynamics

ROOT = Path(__file__).resolve().parents[1]
UR5 = ROOT / "studies" / "ur5_payload.yaml"
PANDA = ROOT / "studies" / "panda_payload.yaml"
PREFIX = "altplan: error: "


def _study(path) -> dict:
    return yaml.safe_load(Path(path).read_text())


def _write(tmp_path, data, like: Path) -> Path:
    """Write a mutated study next to a copy of the robot files, so relative paths hold."""
    robots = tmp_path / "robots"
    if not robots.exists():
        shutil.copytree(ROOT / "robots", robots)
    studies = tmp_path / "studies"
    studies.mkdir(exist_ok=True)
    path = studies / like.name
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def _run_bad(path, capsys, tmp_path) -> str:
    out = tmp_path / "out"
    rc = main(["run", str(path), "-o", str(out), "--no-pdf", "--cycle-times", "2"])
    captured = capsys.readouterr()
    assert rc == 2, captured.err
    err = captured.err
    assert err.count("\n") == 1 and err.startswith(PREFIX) and "Traceback" not in err, err
    assert not out.exists()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".out")]
    return err[len(PREFIX):].strip()


def _payload(d):
    return d["robot"]["payload"]


BAD = {
    "payload on an unknown link": (UR5, lambda d: _payload(d).update(parent_link="flange"),
                                   "robot.payload.parent_link", "flange"),
    "unknown joint name": (UR5, lambda d: d["joints"][2].update(name="elbow"),
                           "joints", "shoulder_pan_joint"),
    "joint missing": (UR5, lambda d: d["joints"].pop(), "joints", "wrist_3_joint missing"),
    "joint listed twice": (UR5, lambda d: d["joints"].append(copy.deepcopy(d["joints"][0])),
                           "joints", "more than once"),
    "joint locked and listed": (PANDA, lambda d: d["robot"].update(locked_joints={
        "panda_finger_joint1": 0.02, "panda_finger_joint2": 0.02, "panda_joint7": 0}),
        "joints", "panda_joint7"),
    "mimic joint not locked": (PANDA, lambda d: d["robot"].update(
        locked_joints={"panda_finger_joint1": 0.02}), "robot.locked_joints",
        "panda_finger_joint2"),
    "mimic locked elsewhere than its leader": (PANDA, lambda d: d["robot"].update(locked_joints={
        "panda_finger_joint1": 0.02, "panda_finger_joint2": 0.03}),
        "robot.locked_joints.panda_finger_joint2", "mimics panda_finger_joint1"),
    "locked value outside the URDF range": (PANDA, lambda d: d["robot"].update(locked_joints={
        "panda_finger_joint1": 0.5, "panda_finger_joint2": 0.5}),
        "robot.locked_joints.panda_finger_joint1", "outside"),
    "lock an unknown joint": (UR5, lambda d: d["robot"].update(locked_joints={"gripper": 0}),
                              "robot.locked_joints.gripper", "movable joints"),
    "torque beyond the URDF": (UR5, lambda d: d["joints"][2].update(tau_max_Nm=3300),
                               "joints[2].tau_max_Nm", "150"),
    "angle beyond the URDF": (UR5, lambda d: d["joints"][2].update(q_max_deg=270),
                              "joints[2].q_max_deg", "180"),
    "speed beyond the URDF": (PANDA, lambda d: d["joints"][0].update(qd_max_rpm=40),
                              "joints[0].qd_max_rpm", "20.7697"),
    "negative payload mass": (UR5, lambda d: _payload(d).update(mass_kg=-4),
                              "robot.payload.mass_kg", "greater than 0"),
    "non-symmetric inertia": (UR5, lambda d: _payload(d).update(
        inertia_kgm2=[[0.0045, 0.001, 0], [0, 0.0087, 0], [0, 0, 0.0108]]),
        "robot.payload.inertia_kgm2", "symmetric"),
    "non-physical inertia": (UR5, lambda d: _payload(d).update(
        inertia_kgm2={"Ixx": 0.001, "Ixy": 0, "Ixz": 0, "Iyy": 0.001, "Iyz": 0, "Izz": 0.01}),
        "robot.payload", "Drake rejects"),
    "payload rotation not a rotation": (UR5, lambda d: _payload(d).update(
        R=[[1, 0, 0], [0, 1, 0], [0, 0, -1]]), "robot.payload.R", "rotation"),
    "missing robot file": (UR5, lambda d: d["robot"].update(file="../robots/ur7.yaml"),
                           "robot.file", "ur7.yaml"),
    "payload_kg": (UR5, lambda d: d["robot"].update(payload_kg=4), "robot.payload_kg",
                   "robot.payload: {parent_link"),
    "unknown robot field": (UR5, lambda d: d["robot"].update(colour="blue"), "robot.colour",
                            "unknown field"),
    "locked value in deg outside the URDF range": (UR5, lambda d: (
        d["robot"].update(locked_joints={"wrist_3_joint": 400}), d["joints"].pop()),
        "robot.locked_joints.wrist_3_joint", "400 deg is outside the URDF limits [-360, 360] deg"),
    "pose outside URDF limits": (PANDA, lambda d: d["joints"][3].update(end_deg=10),
                                 "joints[3].end_deg", "outside the joint limits"),
}


@pytest.mark.parametrize("case", list(BAD))
def test_bad_robot_input(case, tmp_path, capsys):
    like, mutate, field, says = BAD[case]
    data = _study(like)
    mutate(data)
    line = _run_bad(_write(tmp_path, data, like), capsys, tmp_path)
    assert line.startswith(field + ": ") or line.startswith(field + "."), line
    assert says in line, line


def _bad_urdf(tmp_path, capsys, old, new):
    data = _study(UR5)
    path = _write(tmp_path, data, UR5)
    urdf = tmp_path / "robots" / "ur5.urdf"
    assert old in urdf.read_text()
    urdf.write_text(urdf.read_text().replace(old, new, 1))
    return _run_bad(path, capsys, tmp_path)


@pytest.mark.parametrize("old, new, says", [
    ('velocity="3.15"', 'velocity="fast"', "'fast' is not a number"),
    ('<axis xyz="0 0 1" />', '<axis xyz="0 0 0" />', "must not be zero"),
    ('effort="150.0"', 'effort="1e999"', "not finite"),
])
def test_bad_urdf_numbers_are_one_line_errors(old, new, says, tmp_path, capsys):
    line = _bad_urdf(tmp_path, capsys, old, new)
    assert line.startswith("robot.urdf: joint ") and says in line, line


def test_a_study_can_lock_a_joint_its_robot_file_lists(tmp_path):
    data = _study(UR5)
    data["robot"]["locked_joints"] = {"wrist_3_joint": 0}
    data["joints"] = [j for j in data["joints"] if j["name"] != "wrist_3_joint"]
    robot = build_robot(load_study(_write(tmp_path, data, UR5)))
    assert [j.name for j in robot.joints][-1] == "wrist_2_joint" and robot.dof == 5


def test_duplicate_joint_in_a_robot_file(tmp_path, capsys):
    path = _write(tmp_path, _study(UR5), UR5)
    rf = tmp_path / "robots" / "ur5.yaml"
    robot = yaml.safe_load(rf.read_text())
    robot["joints"].append(copy.deepcopy(robot["joints"][0]))
    rf.write_text(yaml.safe_dump(robot))
    line = _run_bad(path, capsys, tmp_path)
    assert line.startswith("../robots/ur5.yaml: joints: shoulder_pan_joint listed more than once")


def test_drake_rejecting_a_robot_file_link_names_the_file_and_link(tmp_path, capsys):
    like = ROOT / "studies" / "yoo2020.yaml"
    path = _write(tmp_path, _study(like), like)
    rf = tmp_path / "robots" / "yoo2020_f1.yaml"
    robot = yaml.safe_load(rf.read_text())
    robot["robot"]["links"][2]["inertia_kgm2"]["Izz"] = 5.0  # Ixx + Iyy < Izz
    rf.write_text(yaml.safe_dump(robot))
    line = _run_bad(path, capsys, tmp_path)
    assert line.startswith("../robots/yoo2020_f1.yaml: robot.links[2]: Drake rejects"), line


def test_momentary_torque_caps_the_motion_too():
    data = load_study(ROOT / "studies" / "yoo2020_catalogue.yaml")
    g = data.joints[0].gearbox.model_copy(update={"momentary_torque_Nm": 1029.0,
                                                  "peak_torque_Nm": None})
    joints = [data.joints[0].model_copy(update={"gearbox": g, "tau_max_Nm": 1500})] + \
        list(data.joints[1:])
    study = data.model_copy(update={"joints": joints})
    assert study.origin is data.origin  # the loaded value keeps where it came from
    assert build_robot(study).tau_max_Nm[0] == 1029.0


def test_no_feasible_motion_is_not_found_with_its_reason(tmp_path):
    """A torque cap below the arm's static torque: nothing is feasible, and the status says so
    without a bound (no infinities in results.json)."""
    planar = ROOT / "tests" / "studies" / "planar2.yaml"
    data = yaml.safe_load(planar.read_text())
    data["robot"]["urdf"] = str(ROOT / "tests" / "robots" / "planar2.urdf")
    data["joints"][0]["tau_max_Nm"] = 2
    data["motion"]["objectives"] = ["equalize", "shortest"]
    path = tmp_path / "p.yaml"
    path.write_text(yaml.safe_dump(data))
    out = tmp_path / "out"
    assert main(["run", str(path), "-o", str(out), "--no-pdf", "--cycle-times", "1"]) == 1
    text = (out / "results.json").read_text()
    assert "Infinity" not in text and "NaN" not in text
    for c in json.loads(text)["cases"]:
        assert c["equal_life"] == "not found" and "no motion within every limit" in c["status_reason"]
        assert c["bound"] is None and c["af_reachable"] is None


def test_bad_robot_file_names_the_file(tmp_path, capsys):
    data = _study(UR5)
    path = _write(tmp_path, data, UR5)
    rf = tmp_path / "robots" / "ur5.yaml"
    robot = yaml.safe_load(rf.read_text())
    robot["joints"][1]["gearbox"] = {**robot["joints"][1]["gearbox"], "life_h": -1}
    rf.write_text(yaml.safe_dump(robot))
    line = _run_bad(path, capsys, tmp_path)
    assert line.startswith("../robots/ur5.yaml: joints[1].gearbox.life_h: "), line


def test_study_override_error_points_at_the_study(tmp_path, capsys):
    """A gearbox given in the study is checked there (the study's own index, not the file's)."""
    data = _study(ROOT / "studies" / "yoo2020_mixed_life.yaml")
    data["joints"][4]["gearbox"]["weibull_beta"] = "steep"
    line = _run_bad(_write(tmp_path, data, ROOT / "studies" / "yoo2020_mixed_life.yaml"),
                    capsys, tmp_path)
    assert line.startswith("joints[4].gearbox.weibull_beta: "), line


# ------------------------------------------------------------------ good paths

def test_limits_come_from_the_urdf_with_their_source():
    study = load_study(PANDA)
    j4 = next(j for j in study.joints if j.name == "panda_joint4")
    assert j4.q_min_deg == pytest.approx(np.degrees(-3.0718))
    assert j4.q_max_deg == pytest.approx(np.degrees(-0.0698))
    assert j4.qd_max_rpm == pytest.approx(2.175 * 60 / (2 * np.pi))
    assert j4.tau_max_Nm == 87.0
    assert study.origin.limit_sources["panda_joint4"] == dict.fromkeys(
        ("q_min_deg", "q_max_deg", "qd_max_rpm", "tau_max_Nm"), "URDF")


def test_a_stricter_study_limit_is_kept_and_labelled(tmp_path):
    data = _study(UR5)
    data["joints"][2].update(q_min_deg=-150, tau_max_Nm=120)
    study = load_study(_write(tmp_path, data, UR5))
    elbow = next(j for j in study.joints if j.name == "elbow_joint")
    assert (elbow.q_min_deg, elbow.tau_max_Nm) == (-150, 120)
    src = study.origin.limit_sources["elbow_joint"]
    assert src["q_min_deg"] == "study" and src["q_max_deg"] == "URDF"


def test_joints_follow_the_chain_whatever_the_study_order(tmp_path):
    data = _study(UR5)
    data["joints"].reverse()
    names = [j.name for j in build_robot(load_study(_write(tmp_path, data, UR5))).joints]
    assert names == [j["name"] for j in _study(UR5)["joints"]]


def _torques(study):
    robot = build_robot(study)
    rng = np.random.default_rng(3)
    q, qd, qdd = (rng.uniform(-1, 1, (robot.dof, 20)) for _ in range(3))
    return InverseDynamics(robot.chain).torques(q, qd, qdd), robot


@pytest.mark.parametrize("like", [UR5, PANDA], ids=["ur5", "panda"])
def test_payload_changes_torques_and_removing_it_restores_them(like, tmp_path):
    with_payload, robot = _torques(load_study(like))
    data = _study(like)
    data["robot"].pop("payload")
    bare, bare_robot = _torques(load_study(_write(tmp_path, data, like)))
    assert np.max(np.abs(with_payload - bare)) > 0.1  # N m
    assert robot.chain.total_mass_kg == pytest.approx(bare_robot.chain.total_mass_kg
                                                      + _payload(_study(like))["mass_kg"])
    data["robot"]["payload"] = _payload(_study(like))
    again, _ = _torques(load_study(_write(tmp_path, data, like)))
    assert np.array_equal(again, with_payload)


def test_locked_fingers_are_welded_at_their_value(tmp_path):
    """Opening the locked fingers moves their mass: the wrist torques change, slightly."""
    closed = _study(PANDA)
    closed["robot"]["locked_joints"] = {"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0}
    a, _ = _torques(load_study(PANDA))
    b, robot = _torques(load_study(_write(tmp_path, closed, PANDA)))
    assert robot.dof == 7
    assert 0 < np.max(np.abs(a - b)) < 0.05


def test_gearbox_peak_torque_caps_the_motion(tmp_path):
    data = _study(ROOT / "studies" / "yoo2020_catalogue.yaml")
    robot = build_robot(load_study(ROOT / "studies" / "yoo2020_catalogue.yaml"))
    assert robot.tau_max_Nm.tolist() == [1029, 1029, 612, 56, 34, 34]
    data["joints"][0]["tau_max_Nm"] = 800  # the drive is weaker than the reducer allows
    robot = build_robot(load_study(_write(tmp_path, data, ROOT / "studies" / "yoo2020_catalogue.yaml")))
    assert robot.tau_max_Nm[0] == 800


def test_paper_link_tables_are_each_in_one_file():
    """Sign sets F1 and F2 are two robots; no study repeats a link table."""
    holders = sorted(str(p.relative_to(ROOT)) for d in ("studies", "robots")
                     for p in (ROOT / d).glob("*.yaml") if "71.47" in p.read_text())
    assert holders == ["robots/yoo2020_f1.yaml", "robots/yoo2020_f2.yaml"]


def _cli(*args, **kw):
    return subprocess.run([sys.executable, "-m", "altplan.cli", *args], capture_output=True,
                          text=True, cwd=ROOT, timeout=120, **kw)


@pytest.mark.parametrize("study", ["studies/panda_payload.yaml", "studies/ur5_payload.yaml"])
def test_evaluate_is_quiet_on_stderr(study):
    proc = _cli("evaluate", study)
    assert proc.returncode == 0 and proc.stderr == "", proc.stderr
    assert "panda_joint1" in proc.stdout or "shoulder_pan_joint" in proc.stdout


def test_closed_pipe_ends_quietly():
    proc = subprocess.run(f"{sys.executable} -m altplan.cli evaluate studies/yoo2020.yaml | head -1",
                          shell=True, capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert proc.stdout.startswith("study yoo2020") and proc.stderr == "", proc.stderr


@pytest.mark.parametrize("which", ["study", "robot"])
def test_shipped_json_schema_is_current(which):
    shipped = json.loads((ROOT / "docs" / f"{which}.schema.json").read_text())
    proc = _cli("schema", which)
    assert proc.returncode == 0 and json.loads(proc.stdout) == shipped, \
        f"regenerate: altplan schema {which} > docs/{which}.schema.json"


def test_parser_notes_reach_the_model():
    robot = build_robot(load_study(PANDA))
    assert len(robot.model_notes) == 1 and "damping" in robot.model_notes[0]


def test_shipped_files_validate_against_their_schema():
    """What editors check with docs/*.schema.json, checked here with the same models."""
    from altplan.schema import RobotFile, StudyFile
    for path in (ROOT / "studies").glob("*.yaml"):
        assert path.read_text().startswith("# yaml-language-server: $schema=../docs/study.schema")
        StudyFile.model_validate(yaml.safe_load(path.read_text()))
    for path in (ROOT / "robots").glob("*.yaml"):
        assert path.read_text().startswith("# yaml-language-server: $schema=../docs/robot.schema")
        RobotFile.model_validate(yaml.safe_load(path.read_text()))


@pytest.mark.parametrize("study, cites", [
    ("yoo2020_catalogue.yaml", ["Nabtesco RV-E series catalogue", "CSF-17-50 product page"]),
    pytest.param("ur5_payload.yaml", ["Harmonic Drive CSF catalogue, size 25"],
                 marks=pytest.mark.slow),
])
def test_vendor_and_catalogue_studies_run(study, cites, tmp_path, shipped_run):
    """Both objectives at t_f = 2 s (the UR5: 2 and 4 s): converged, feasible at 1 ms, the
    report cites the figures, and every limit of the catalogue (cap, momentary, averages)
    holds in results.json."""
    out = tmp_path / "out"
    if study == "ur5_payload.yaml":
        out = shipped_run(study)
    else:
        assert main(["run", str(ROOT / "studies" / study), "-o", str(out), "--no-pdf",
                     "--cycle-times", "2"]) == 0
    doc = json.loads((out / "results.json").read_text())
    html = (out / "report.html").read_text()
    for c in doc["cases"]:
        assert c["converged"] and c["feasible"], (c["objective"], c["message"], c["violations"])
        for j, jt in enumerate(doc["inputs"]["joints"]):
            assert c["peak_torque_ratio"][j] * jt["tau_max_Nm"] <= jt["tau_max_Nm"] * 1.001
            if jt["momentary_torque_Nm"]:
                assert c["peak_torque_ratio"][j] * jt["tau_max_Nm"] < jt["momentary_torque_Nm"]
            if jt["avg_torque_max_Nm"]:
                assert c["avg_torque_Nm"][j] <= jt["avg_torque_max_Nm"] * 1.001
            if jt["avg_speed_max_rpm"]:
                assert c["avg_speed_rpm"][j] <= jt["avg_speed_max_rpm"] * 1.001
    for text in cites:
        assert text in html


def test_error_names_the_study_entry_whatever_its_order(tmp_path, capsys):
    data = _study(UR5)
    data["joints"].reverse()  # elbow_joint is now the study's joints[3]
    data["joints"][3]["end_deg"] = 200
    line = _run_bad(_write(tmp_path, data, UR5), capsys, tmp_path)
    assert line.startswith("joints[3].end_deg: 200"), line


@pytest.mark.slow  # an end-to-end run of ~20 s (make test-all runs it)
def test_status_is_impossible_when_the_ranges_do_not_overlap(tmp_path):
    """planar2 with an elbow gearbox rated 100x higher: the elbow's largest AF stays far below
    the smallest the gravity-loaded shoulder can reach, so no equal-life motion exists."""
    planar = ROOT / "tests" / "studies" / "planar2.yaml"
    data = yaml.safe_load(planar.read_text())
    data["robot"]["urdf"] = str(ROOT / "tests" / "robots" / "planar2.urdf")
    data["joints"][1]["gearbox"]["rated_torque_Nm"] = 2000
    data["motion"]["objectives"] = ["equalize", "shortest"]
    path = tmp_path / "p.yaml"
    path.write_text(yaml.safe_dump(data))
    out = tmp_path / "out"
    assert main(["run", str(path), "-o", str(out), "--no-pdf", "--cycle-times", "1"]) == 1
    doc = json.loads((out / "results.json").read_text())
    for c in doc["cases"]:
        assert c["equal_life"] == "impossible", (c["objective"], c["status_reason"])
        (lo0, hi0), (lo1, hi1) = c["af_reachable"]
        assert hi1 < lo0  # the elbow's best stays below the shoulder's least
        assert "elbow" in c["status_reason"] and "shoulder" in c["status_reason"]
        assert any("load elbow" in a for a in c["advice"])
    assert doc["recommended"] is None and doc["shortest_found"] is None
    assert "IMPOSSIBLE" in (out / "report.html").read_text()


@pytest.mark.slow  # every shipped study at two cycle times, both objectives
@pytest.mark.parametrize("study", ["yoo2020.yaml", "yoo2020_f2.yaml", "ur5_payload.yaml",
                                   "panda_payload.yaml"])
def test_every_shipped_robot_gets_an_answer(study, shipped_run):
    """Issue 8's acceptance: at t_f = 2 and 4 s, both objectives, every case is "found" or
    "impossible"; every AF a case reports lies inside its joint's range."""
    out = shipped_run(study)
    doc = json.loads((out / "results.json").read_text())
    assert len(doc["cases"]) == 4
    for c in doc["cases"]:
        assert c["equal_life"] in ("found", "impossible"), (c["t_f_s"], c["objective"],
                                                            c["status_reason"])
        for af, (lo, hi) in zip(c["af_optimal"], c["af_reachable"]):
            assert lo <= af <= hi


def test_a_payload_above_the_makers_rating_is_one_line(tmp_path, capsys):
    """robots/ur5.yaml rates 5 kg (UR's specification); a 6 kg block is refused by name."""
    from altplan.cli import main
    data = yaml.safe_load((ROOT / "studies" / "ur5_payload.yaml").read_text())
    data["robot"]["file"] = str(ROOT / "robots" / "ur5.yaml")
    data["robot"]["payload"]["mass_kg"] = 6.0
    path = tmp_path / "study.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    rc = main(["evaluate", str(path)])
    out, err = capsys.readouterr()
    assert rc == 2 and out == "" and err.count("\n") == 1, err
    assert err.startswith("altplan: error: robot.payload.mass_kg: 6 kg is above the robot's "
                          "rated payload 5 kg"), err
    data["robot"]["payload"]["mass_kg"] = 5.0  # at the rating: accepted
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    assert main(["evaluate", str(path)]) == 0

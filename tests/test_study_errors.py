"""Bad study files through the CLI: one line on stderr naming the field, exit status 2, no traceback.

Bad studies are made by loading a good one with PyYAML, mutating the dict and dumping it to
tmp_path. Most cases call ``altplan.cli.main`` in-process (an escaping exception fails the test,
which is the in-process form of "no traceback"); a few run the real command in a subprocess.
"""

import copy
import json
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from altplan.cli import main
from conftest import inline_study

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "studies" / "yoo2020.yaml"
PLANAR = ROOT / "tests" / "studies" / "planar2.yaml"
PLANAR_URDF = ROOT / "tests" / "robots" / "planar2.urdf"
PAPER_DATA = inline_study(PAPER)
PLANAR_DATA = yaml.safe_load(PLANAR.read_text())
PREFIX = "altplan: error: "


def _write(tmp_path, data, name="study.yaml") -> Path:
    path = tmp_path / name
    path.write_text(data if isinstance(data, str) else yaml.safe_dump(data, sort_keys=False))
    return path


def _evaluate(path, capsys):
    rc = main(["evaluate", str(path)])
    out, err = capsys.readouterr()
    return rc, out, err


def _assert_one_line_error(rc, out, err):
    assert rc == 2, (rc, err)
    assert "Traceback" not in err
    assert out == ""
    assert err.endswith("\n") and err.count("\n") == 1, f"not exactly one line: {err!r}"
    assert err.startswith(PREFIX), err
    assert len(err) < 400, f"one line, but {len(err)} characters long: {err[:200]!r}..."
    return err[len(PREFIX):].rstrip("\n")


# ------------------------------------------------------------------ mutations of the paper study

def _pop(*keys):
    def f(d):
        for k in keys[:-1]:
            d = d[k]
        d.pop(keys[-1])
    return f


def _set(value, *keys):
    def f(d):
        for k in keys[:-1]:
            d = d[k]
        d[keys[-1]] = value
    return f


PAPER_CASES = {
    # missing field
    "missing motion.cycle_times_s": (_pop("motion", "cycle_times_s"), "motion.cycle_times_s"),
    "missing reliability": (_pop("reliability"), "reliability"),
    "missing joints[0].tau_max_Nm": (_pop("joints", 0, "tau_max_Nm"), "joints[0].tau_max_Nm"),
    "missing gearbox field": (_pop("joints", 4, "gearbox", "rated_torque_Nm"),
                              "joints[4].gearbox.rated_torque_Nm"),
    "missing link mass": (_pop("robot", "links", 3, "mass_kg"), "robot.links[3].mass_kg"),
    # unknown field
    "unknown top-level field": (_set(1, "extra"), "extra"),
    "unknown joint field": (_set("red", "joints", 2, "colour"), "joints[2].colour"),
    "misspelt motion field": (_set(0.01, "motion", "dt"), "motion.dt"),
    # wrong type
    "string mass": (_set("heavy", "robot", "links", 1, "mass_kg"), "robot.links[1].mass_kg"),
    "string control points": (_set("ten", "motion", "control_points"), "motion.control_points"),
    "float samples": (_set(1.5, "reliability", "samples"), "reliability.samples"),
    "scalar cycle times": (_set("2", "motion", "cycle_times_s"), "motion.cycle_times_s"),
    # t_f <= 0
    "t_f zero": (_set([2, 0], "motion", "cycle_times_s"), "motion.cycle_times_s[1]"),
    "t_f negative": (_set([-1.0], "motion", "cycle_times_s"), "motion.cycle_times_s[0]"),
    # poses outside the joint limits
    "start outside limits": (_set(200, "joints", 0, "start_deg"), "joints[0].start_deg"),
    "end outside limits": (_set(-181, "joints", 3, "end_deg"), "joints[3].end_deg"),
    "end above q_max": (_set(79, "joints", 1, "end_deg"), "joints[1].end_deg"),
    # joint count vs screw table
    "one joint too few": (lambda d: d["joints"].pop(), "joints"),
    "one joint too many": (lambda d: d["joints"].append(copy.deepcopy(d["joints"][0])), "joints"),
    # R not a rotation
    "R not orthonormal": (_set([[1, 0, 0], [0, 1, 0], [0, 0, 2]], "robot", "links", 2, "R"),
                          "robot.links[2].R"),
    "R a reflection": (_set([[1, 0, 0], [0, 1, 0], [0, 0, -1]], "robot", "links", 2, "R"),
                       "robot.links[2].R"),
    "payload R a reflection": (_set([[0, 1, 0], [1, 0, 0], [0, 0, 1]], "robot", "payload", "R"),
                                     "robot.payload.R"),
    # reliability values
    "confidence 1.5": (_set(1.5, "reliability", "confidence"), "reliability.confidence"),
    "samples 0": (_set(0, "reliability", "samples"), "reliability.samples"),
    "life_p 0": (_set(0, "joints", 1, "gearbox", "life_p"), "joints[1].gearbox.life_p"),
    "life_p 1": (_set(1.0, "joints", 5, "gearbox", "life_p"), "joints[5].gearbox.life_p"),
    # other bounds
    "dt zero": (_set(0, "motion", "dt_s"), "motion.dt_s"),
    "negative rated torque": (_set(-5, "joints", 0, "gearbox", "rated_torque_Nm"),
                              "joints[0].gearbox.rated_torque_Nm"),
    "payload on missing link": (_set(7, "robot", "payload", "parent_link"),
                                "robot.payload.parent_link"),
    "torque_margin list length": (_set([1.0] * 5, "motion", "torque_margin"),
                                  "motion.torque_margin"),
}


@pytest.mark.parametrize("case", list(PAPER_CASES))
def test_bad_paper_study(case, tmp_path, capsys):
    mutate, field = PAPER_CASES[case]
    data = copy.deepcopy(PAPER_DATA)
    mutate(data)
    line = _assert_one_line_error(*_evaluate(_write(tmp_path, data), capsys))
    assert line.startswith(field + ": "), line


@pytest.mark.parametrize("cycle_times, dt, index", [([2, 2.005], 0.01, 1), ([2], 0.03, 0),
                                                    ([0.1], 0.01, 0)])
def test_dt_not_dividing_t_f(cycle_times, dt, index, tmp_path, capsys):
    # The contract that holds today: one line, exit 2, naming cycle_times_s[i] and dt_s.
    data = copy.deepcopy(PAPER_DATA)
    data["motion"].update(cycle_times_s=cycle_times, dt_s=dt)
    line = _assert_one_line_error(*_evaluate(_write(tmp_path, data), capsys))
    assert line.startswith("motion"), line
    assert f"cycle_times_s[{index}]" in line and "dt_s" in line, line


def test_dt_not_dividing_t_f_names_the_field_path(tmp_path, capsys):
    data = copy.deepcopy(PAPER_DATA)
    data["motion"].update(cycle_times_s=[2, 2.005])
    line = _assert_one_line_error(*_evaluate(_write(tmp_path, data), capsys))
    assert line.startswith("motion.cycle_times_s[1]: "), line


@pytest.mark.parametrize("source", [None, "sdf"])
def test_bad_robot_source_names_robot_source(source, tmp_path, capsys):
    data = copy.deepcopy(PAPER_DATA)
    if source is None:
        data["robot"].pop("source")
    else:
        data["robot"]["source"] = source
    line = _assert_one_line_error(*_evaluate(_write(tmp_path, data), capsys))
    assert line.startswith("robot.source: "), line


def test_bad_robot_source_is_still_one_line_exit_2(tmp_path, capsys):
    # What holds today despite the defect above: exit 2, one line, no traceback.
    data = copy.deepcopy(PAPER_DATA)
    data["robot"].pop("source")
    rc, out, err = _evaluate(_write(tmp_path, data), capsys)
    assert rc == 2 and out == "" and err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith(PREFIX + "robot") and "source" in err


# ------------------------------------------------------------------ file-level problems

def test_study_file_missing(tmp_path, capsys):
    line = _assert_one_line_error(*_evaluate(tmp_path / "nope.yaml", capsys))
    assert line.startswith("study: ") and "nope.yaml" in line


def test_study_not_yaml(tmp_path, capsys):
    line = _assert_one_line_error(*_evaluate(_write(tmp_path, "name: [1, 2\n"), capsys))
    assert line.startswith("study: ") and "YAML" in line


def test_origin_is_not_a_study_field(tmp_path, capsys):
    """``origin`` belongs to the loaded value (where each part was read from), not the file."""
    data = dict(PLANAR_DATA, origin="elsewhere")
    data["robot"] = dict(data["robot"], urdf=str((ROOT / "tests/robots/planar2.urdf").resolve()))
    line = _assert_one_line_error(*_evaluate(_write(tmp_path, data), capsys))
    assert line.startswith("origin: not a study field") and line.endswith("remove it")


def test_study_not_a_mapping(tmp_path, capsys):
    line = _assert_one_line_error(*_evaluate(_write(tmp_path, "- 1\n- 2\n"), capsys))
    assert line.startswith("study: ")


# ------------------------------------------------------------------ URDF studies

def _planar(**robot):
    data = copy.deepcopy(PLANAR_DATA)
    data["robot"].update(robot)
    return data


def test_urdf_does_not_exist(tmp_path, capsys):
    path = _write(tmp_path, _planar(urdf="missing.urdf"))
    line = _assert_one_line_error(*_evaluate(path, capsys))
    assert line.startswith("robot.urdf: ") and "missing.urdf" in line


@pytest.mark.parametrize("text", ['<robot name="x"><link name="a"></robot>', "not xml at all", "",
                                  '<robot name="x"><joint name="j" type="revolute"/></robot>'])
def test_urdf_does_not_parse(text, tmp_path, capsys):
    (tmp_path / "bad.urdf").write_text(text)
    path = _write(tmp_path, _planar(urdf="bad.urdf"))
    line = _assert_one_line_error(*_evaluate(path, capsys))
    assert line.startswith("robot.urdf: "), line


def test_urdf_with_prismatic_joint(tmp_path, capsys):
    (tmp_path / "prismatic.urdf").write_text(
        PLANAR_URDF.read_text().replace('type="revolute"', 'type="prismatic"', 1))
    line = _assert_one_line_error(*_evaluate(_write(tmp_path, _planar(urdf="prismatic.urdf")),
                                             capsys))
    # names the joint and the fix: lock it
    assert line.startswith("robot.locked_joints: shoulder ") and "revolute" in line, line


@pytest.mark.parametrize("change, says", [("append", "shoulder listed more than once"),
                                          ("pop", "elbow missing")])
def test_urdf_joint_count_mismatch(change, says, tmp_path, capsys):
    data = _planar(urdf=str(PLANAR_URDF))
    if change == "append":
        data["joints"].append(copy.deepcopy(data["joints"][0]))
    else:
        data["joints"].pop()
    line = _assert_one_line_error(*_evaluate(_write(tmp_path, data), capsys))
    assert line.startswith("joints: ") and says in line, line


def test_urdf_study_rejects_screw_table_fields(tmp_path, capsys):
    data = _planar(urdf=str(PLANAR_URDF), links=[])
    line = _assert_one_line_error(*_evaluate(_write(tmp_path, data), capsys))
    assert line.startswith("robot.links: ")


def test_urdf_study_bad_joint_pose(tmp_path, capsys):
    data = _planar(urdf=str(PLANAR_URDF))
    data["joints"][1]["start_deg"] = 171
    line = _assert_one_line_error(*_evaluate(_write(tmp_path, data), capsys))
    assert line.startswith("joints[1].start_deg: ")


# ------------------------------------------------------------------ good paths

def test_planar_urdf_study_evaluates(capsys):
    assert main(["evaluate", str(PLANAR), "--json"]) == 0
    out, err = capsys.readouterr()
    result = json.loads(out)
    assert result["study"] == "planar2"
    assert [c["t_f_s"] for c in result["cases"]] == [1.0, 2.0]
    for c in result["cases"]:
        assert len(c["af_initial"]) == 2 and all(v > 0 for v in c["af_initial"])
        assert all(0 < v < 1 for v in c["peak_torque_ratio"])  # fixture is within its limits
    assert "Traceback" not in err


def test_text_output_of_paper_study(capsys):
    assert main(["evaluate", str(PAPER)]) == 0
    out, _ = capsys.readouterr()
    assert out.startswith("study yoo2020")
    assert "1.2165e-02" in out  # joint 1 at t_f = 2 s (NOTES.md §3 reference)


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "altplan.cli", *args], capture_output=True,
                          text=True, cwd=ROOT, timeout=120)


def test_cli_json_good_path():
    proc = _cli("evaluate", "studies/yoo2020.yaml", "--json")
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr
    result = json.loads(proc.stdout)
    assert list(result) == ["study", "joints", "cases"]
    assert result["joints"] == ["J1", "J2", "J3", "J4", "J5", "J6"]
    assert result["study"] == "yoo2020"
    assert len(result["cases"]) == 9
    assert [c["t_f_s"] for c in result["cases"]] == [float(t) for t in range(2, 11)]
    for c in result["cases"]:
        assert set(c) == {"t_f_s", "control_points", "af_initial", "peak_torque_ratio",
                          "peak_speed_ratio"}
        assert c["control_points"] == 10
        for key in ("af_initial", "peak_torque_ratio", "peak_speed_ratio"):
            assert len(c[key]) == 6 and all(isinstance(v, float) and v > 0 for v in c[key])
    assert result["cases"][0]["af_initial"][0] == pytest.approx(1.2165e-2, rel=5e-3)


def test_cli_subprocess_bad_study_has_no_traceback(tmp_path):
    data = copy.deepcopy(PAPER_DATA)
    data["joints"][0]["start_deg"] = 200
    proc = _cli("evaluate", str(_write(tmp_path, data)))
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    assert proc.stdout == ""
    assert proc.stderr.count("\n") == 1
    assert proc.stderr.startswith(PREFIX + "joints[0].start_deg: ")


def test_cli_subprocess_bad_urdf_has_no_traceback(tmp_path):
    (tmp_path / "bad.urdf").write_text("<robot")
    proc = _cli("evaluate", str(_write(tmp_path, _planar(urdf="bad.urdf"))))
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    assert proc.stderr.count("\n") == 1 and proc.stderr.startswith(PREFIX + "robot.urdf: ")


def test_a_joint_locked_by_the_robot_file_and_listed_says_so(tmp_path, capsys):
    """The Panda's robot file locks the fingers; a study that lists one is told exactly that,
    not that the joint is missing from the robot file."""
    data = yaml.safe_load((ROOT / "studies" / "panda_payload.yaml").read_text())
    data["robot"]["file"] = str(ROOT / "robots" / "panda.yaml")
    data["joints"].append({"name": "panda_finger_joint1", "start_deg": 0, "end_deg": 0})
    msg = _assert_one_line_error(*_evaluate(_write(tmp_path, data), capsys))
    assert msg.startswith("joints: panda_finger_joint1 is locked in robot.locked_joints and "
                          "listed here"), msg

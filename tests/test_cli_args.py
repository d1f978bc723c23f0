"""Command-line argument errors: one line on stderr, exit status 2, nothing written."""

from pathlib import Path

import pytest

from altplan.cli import main
from conftest import inline_study

STUDY = str(Path(__file__).resolve().parents[1] / "studies" / "yoo2020.yaml")


@pytest.mark.parametrize("args, names", [
    (["--jobs", "0"], "--jobs"),
    (["--jobs", "two"], "--jobs"),
    (["--cycle-times", "x"], "--cycle-times"),
    (["--cycle-times", "-1"], "--cycle-times"),
    (["--cycle-times", "2.005"], "--cycle-times"),  # not a multiple of dt_s = 0.01 s
    (["--objective", "fastest"], "--objective"),
])
def test_bad_run_arguments(args, names, tmp_path, capsys):
    out = tmp_path / "out"
    with pytest.raises(SystemExit) as exc:
        raise SystemExit(main(["run", STUDY, "-o", str(out), *args]))
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and names in err[0] and "Traceback" not in err[0], err
    assert not out.exists()


def _paper_dict():
    return inline_study(STUDY)


def _write(tmp_path, data):
    import yaml
    p = tmp_path / "study.yaml"
    p.write_text(yaml.safe_dump(data))
    return str(p)


@pytest.mark.parametrize("mutate, field", [
    (lambda d: d["robot"]["links"][1].update(p_m=[float("nan"), 0.177, 0.25]), "robot.links[1].p_m"),
    (lambda d: d["motion"].update(cycle_times_s=[float("inf")]), "motion.cycle_times_s[0]"),
    (lambda d: d["robot"].update(gravity_m_s2=-9.81), "robot.gravity_m_s2"),
    # violates the triangle inequality Ixx + Iyy >= Izz: Drake rejects it while checking the study
    (lambda d: d["robot"]["links"][2]["inertia_kgm2"].update(Izz=5.0), "robot.links"),
])
def test_unphysical_or_non_finite_study_values(mutate, field, tmp_path, capsys):
    data = _paper_dict()
    mutate(data)
    out = tmp_path / "out"
    code = main(["run", _write(tmp_path, data), "-o", str(out), "--cycle-times", "2"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and field in err[0], err
    assert not out.exists()


@pytest.mark.parametrize("value", ["nan", "inf"])
def test_non_finite_cycle_times(value, tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["run", STUDY, "-o", str(tmp_path / "o"), "--cycle-times", value])
    assert exc.value.code == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1


def test_outdir_that_is_a_file(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("x")
    assert main(["run", STUDY, "-o", str(f), "--cycle-times", "2"]) == 2
    assert "--outdir" in capsys.readouterr().err and f.read_text() == "x"


def test_non_finite_motion_is_never_feasible():
    from altplan.study import build_robot, load_study, poses_rad
    from motion.verification import verify
    from motion.trajectory import SplineMotion
    import numpy as np

    study = load_study(STUDY)
    robot = build_robot(study, STUDY)
    motion = SplineMotion(*poses_rad(study), 2.0)
    x = motion.initial_x()
    x[0] = np.nan
    v = verify(robot, motion, x, torque_margin=np.ones(6), drake=False)
    assert not v.feasible and any("not finite" in s for s in v.violations)

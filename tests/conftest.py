"""Shared test helpers (importable as ``from conftest import ...``)."""

import importlib

importlib.import_module("altplan")  # first, before numpy: one BLAS thread (altplan/__init__.py)

import copy
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]


def inline_study(path) -> dict:
    """A study with its robot file written inline, as a study may also be written.

    Bad-input tests mutate this dict, so every robot and joint field sits in one place.
    """
    path = Path(path)
    data = yaml.safe_load(path.read_text())
    ref = data["robot"]
    if "file" not in ref:
        return data
    robot_path = (path.parent / ref["file"]).resolve()
    rf = yaml.safe_load(robot_path.read_text())
    robot = {**rf["robot"], **{k: v for k, v in ref.items() if k != "file"}}
    if robot.get("source") == "urdf":
        robot["urdf"] = str((robot_path.parent / robot["urdf"]).resolve())
    if "srdf" in rf["robot"] and "srdf" not in ref:
        robot["srdf"] = str((robot_path.parent / rf["robot"]["srdf"]).resolve())
    mine = {j["name"]: j for j in data["joints"]}
    data["joints"] = [{**copy.deepcopy(j), **mine.get(j["name"], {})} for j in rf["joints"]]
    data["robot"] = robot
    data["assumptions"] = rf.get("assumptions", []) + data.get("assumptions", [])
    return data


# Shipped runs started in the background when the session's tests are known: the keep-out study
# has one cycle time, so its run uses one core for ~110 s; started at collection it overlaps the
# single-process tests instead of leaving the second core idle.
# The tests that read it carry the marker ``keepout`` (not a name: any test may say "keep").
BACKGROUND = {"ur5_keepout.yaml": ("2", lambda item: item.get_closest_marker("keepout")
                                   is not None)}
_started: dict = {}


def planar_auto_and_fixed(folder: Path) -> tuple[Path, Path]:
    """The two-link arm's study written twice into ``folder``: with ``control_points: auto``
    (the default, the field left out) and with its own fixed m."""
    data = yaml.safe_load((ROOT / "tests/studies/planar2.yaml").read_text())
    data["robot"]["urdf"] = str((ROOT / "tests/robots/planar2.urdf").resolve())
    fixed = folder / "fixed.yaml"
    fixed.write_text(yaml.safe_dump(data))
    del data["motion"]["control_points"]
    auto = folder / "auto.yaml"
    auto.write_text(yaml.safe_dump(data))
    return auto, fixed


def _command(study: str, out: Path, times: str) -> list[str]:
    return ["run", str(ROOT / "studies" / study), "-o", str(out), "--no-pdf", "--cycle-times",
            times, "--jobs", "2", "--objective", "both"]


# fixtures that each make a run or a design (session and module ones): the tests that use one
# go to one process under make test, so it is made once (shortest2 and searched, 19-21 s each,
# had been made in both processes)
SHARED_RUNS = ("shipped_run", "planar2_run", "shortest2", "searched")


def pytest_collection_modifyitems(config, items):
    """Under ``-n N --dist loadgroup`` (make test) the tests that read one session run go to
    one process: a session fixture is made once per process, and each of these is a run."""
    for item in items:
        for name in SHARED_RUNS:
            if name in getattr(item, "fixturenames", ()):
                item.add_marker(pytest.mark.xdist_group(name))


def pytest_collection_finish(session):
    for study, (times, wanted) in BACKGROUND.items():
        if any(wanted(item) for item in session.items):
            out = Path(tempfile.mkdtemp(prefix="altplan-bg-")) / "out"
            proc = subprocess.Popen([sys.executable, "-m", "altplan.cli", *_command(study, out, times)],
                                    cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
            _started[study] = (proc, out)


def pytest_sessionfinish(session, exitstatus):
    for proc, out in _started.values():
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        shutil.rmtree(out.parent, ignore_errors=True)


@pytest.fixture(scope="session")
def shipped_run(tmp_path_factory):
    """``shipped_run("ur5_payload.yaml")``: the out folder of one run of a shipped study at
    t_f = 2 and 4 s (its own cycle times if it has only 2 s), both objectives, made once per
    session and shared by the tests that read it."""
    from altplan.cli import main

    done = {}

    def run(study: str) -> Path:
        if study not in done and study in _started:
            proc, out = _started[study]
            err = proc.communicate()[1]
            assert (out / "results.json").is_file(), err.decode()[-2000:]
            done[study] = out
        if study not in done:
            out = tmp_path_factory.mktemp(study.replace(".yaml", "")) / "out"
            data = yaml.safe_load((ROOT / "studies" / study).read_text())
            times = "2" if data["motion"]["cycle_times_s"] == [2] else "2,4"
            main(_command(study, out, times))
            done[study] = out
        return done[study]

    return run


@pytest.fixture(scope="session")
def planar2_run(tmp_path_factory):
    """One run of tests/studies/planar2.yaml at t_f = 2 s (its out folder and results.json),
    shared by the tests of what a run writes beside results.json."""
    import json
    out = tmp_path_factory.mktemp("planar2") / "out"
    r = subprocess.run([sys.executable, "-m", "altplan.cli", "run", "tests/studies/planar2.yaml",
                        "-o", str(out), "--cycle-times", "2", "--jobs", "1", "--no-pdf"],
                       cwd=ROOT, capture_output=True, text=True)
    assert (out / "results.json").is_file(), r.stderr[-2000:]
    return out, json.loads((out / "results.json").read_text())


@pytest.fixture(scope="module")
def planar_design():
    """The two-link arm at t_f = 1 s, m = 10: its problem, motion and found design (both
    objectives, no ranges), for tests that build routes and results from it."""
    import numpy as np

    from altplan.plan import zero_failure_hours
    from altplan.study import build_robot, load_study, poses_rad
    from motion.modes import _found
    from motion.objective import Safeguards
    from motion.problem import Problem
    from motion.testmode import design
    from motion.trajectory import SplineMotion

    study = load_study(ROOT / "tests" / "studies" / "planar2.yaml")
    q0, qf = poses_rad(study)
    p = Problem(build_robot(study), zero_failure_hours(study), Safeguards(np.ones(2)), 0.01)
    motion = SplineMotion(q0, qf, 1.0, 10, 3)
    d = design(p, motion, ["equalize", "shortest"], ranges=False)
    assert _found(d.cases["equalize"]) and _found(d.cases["shortest"])
    return p, motion, d


def stopped(c, message="Iteration limit reached"):
    """Result ``c`` as a solve that stopped on its iteration limit (within every limit)."""
    from dataclasses import replace
    return replace(c, solve=replace(c.solve, converged=False, message=message))


def not_equal():
    """What ``altplan.results._status`` reads of a two-joint test mode that did not reach equal
    life (tests/test_together.py, tests/test_ceiling.py)."""
    from types import SimpleNamespace

    import numpy as np

    return SimpleNamespace(T_n_h=np.array([1.0, 1.0]), converged_equal=False, feasible=True,
                           t_accel_cv=0.8, solve=SimpleNamespace(message="Iteration limit"),
                           verification=SimpleNamespace(violations=[]))


def planar2_case(tmp_path, elbow_rated_Nm=None):
    """(Problem, SplineMotion) of tests/studies/planar2.yaml at 1 s, the elbow's gearbox rated
    ``elbow_rated_Nm`` if given."""
    from altplan.tasks import _case

    data = yaml.safe_load((ROOT / "tests/studies/planar2.yaml").read_text())
    data["robot"]["urdf"] = str((ROOT / "tests/robots/planar2.urdf").resolve())
    if elbow_rated_Nm:
        data["joints"][1]["gearbox"]["rated_torque_Nm"] = elbow_rated_Nm
    path = tmp_path / "p.yaml"
    path.write_text(yaml.safe_dump(data))
    _, problem, motion = _case(str(path), 1.0)
    return problem, motion

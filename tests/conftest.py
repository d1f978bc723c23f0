"""Shared test helpers (importable as ``from conftest import ...``)."""

import copy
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


@pytest.fixture(scope="session")
def shipped_run(tmp_path_factory):
    """``shipped_run("ur5_payload.yaml")``: the out folder of one run of a shipped study at
    t_f = 2 and 4 s (its own cycle times if it has only 2 s), both objectives, made once per
    session and shared by the tests that read it."""
    from altplan.cli import main

    done = {}

    def run(study: str) -> Path:
        if study not in done:
            out = tmp_path_factory.mktemp(study.replace(".yaml", "")) / "out"
            data = yaml.safe_load((ROOT / "studies" / study).read_text())
            times = "2" if data["motion"]["cycle_times_s"] == [2] else "2,4"
            main(["run", str(ROOT / "studies" / study), "-o", str(out), "--no-pdf",
                  "--cycle-times", times, "--jobs", "2", "--objective", "both"])
            done[study] = out
        return done[study]

    return run

"""package:// URIs of vendor URDFs (altplan/packages.py): the UR10 of the installed
example-robot-data package loads as it ships, and an unknown package is one line, exit 2."""

import os
import subprocess
import sys
from pathlib import Path

import yaml

from altplan import packages
from altplan.study import build_robot, load_study

ROOT = Path(__file__).resolve().parents[1]
UR10 = "package://example-robot-data/robots/ur_description/urdf/ur10_robot.urdf"


def _study(tmp_path, robot_file) -> Path:
    data = {"name": "ur10", "robot": {"file": str(robot_file)},
            "joints": [{"name": n, "start_deg": a, "end_deg": b} for n, a, b in (
                ("shoulder_pan_joint", -90, 90), ("shoulder_lift_joint", -110, -70),
                ("elbow_joint", 100, 60), ("wrist_1_joint", -80, -110),
                ("wrist_2_joint", -90, -60), ("wrist_3_joint", -90, 90))],
            "motion": {"cycle_times_s": [2]},
            "reliability": {"confidence": 0.9, "samples": 1, "duty_h_per_day": 20}}
    p = tmp_path / "study.yaml"
    p.write_text(yaml.safe_dump(data))
    return p


def test_installed_package_is_found_and_its_urdf_loads(tmp_path):
    path = packages.resolve(UR10, tmp_path, "robot.urdf")
    assert path.is_file() and "example-robot-data" in str(path)
    study_path = _study(tmp_path, ROOT / "robots/ur10.yaml")
    robot = build_robot(load_study(study_path), study_path)
    assert robot.dof == 6
    assert [round(t) for t in robot.tau_max_Nm] == [330, 330, 150, 54, 54, 54]
    assert robot.geometry is not None  # the package's collision meshes, through package://


def test_unknown_package_is_one_line(tmp_path):
    rf = yaml.safe_load((ROOT / "robots/ur10.yaml").read_text())
    rf["robot"]["urdf"] = "package://no_such_pkg/urdf/robot.urdf"
    rf["robot"]["srdf"] = str(ROOT / "robots/ur5.srdf")
    (tmp_path / "r.yaml").write_text(yaml.safe_dump(rf))
    proc = subprocess.run([sys.executable, "-m", "altplan.cli", "evaluate",
                           str(_study(tmp_path, tmp_path / "r.yaml"))], cwd=ROOT,
                          capture_output=True, text=True)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "no_such_pkg" in lines[0] and "robot.urdf" in lines[0]


def _renamed_ur10(tmp_path, share_rel):
    """The UR10 URDF with its package renamed, a robot file mapping the name to the real folder
    through ``package_dirs`` and a study using it."""
    from altplan.packages import package_dir
    root = Path(__file__).resolve().parents[1]
    share = package_dir("example-robot-data", root)
    text = (share / "robots/ur_description/urdf/ur10_robot.urdf").read_text()
    (tmp_path / "ur10.urdf").write_text(text.replace("package://example-robot-data/",
                                                     "package://my-robots/"))
    robot = yaml.safe_load((root / "robots" / "ur10.yaml").read_text())
    robot["robot"]["urdf"] = "ur10.urdf"
    robot["robot"]["srdf"] = str(root / "robots" / "ur5.srdf")
    robot["robot"]["package_dirs"] = {"my-robots": share_rel(share)}
    (tmp_path / "ur10.yaml").write_text(yaml.safe_dump(robot))
    study = yaml.safe_load((root / "studies" / "ur10_payload.yaml").read_text())
    study["robot"]["file"] = "ur10.yaml"
    (tmp_path / "s.yaml").write_text(yaml.safe_dump(study))
    return tmp_path / "s.yaml", share


def test_package_dirs_map_a_package_name_to_its_folder(tmp_path):
    f, share = _renamed_ur10(tmp_path, lambda s: os.path.relpath(s, tmp_path))
    robot = build_robot(load_study(f))  # the URDF's package://my-robots/ meshes resolve
    assert "package://" not in robot.geometry.urdf_text
    assert str(share / "robots/ur_description/meshes") in robot.geometry.urdf_text


def test_a_package_dir_that_is_no_folder_is_one_line(tmp_path):
    f, _ = _renamed_ur10(tmp_path, lambda s: "no/such/folder")
    r = subprocess.run([sys.executable, "-m", "altplan.cli", "evaluate", str(f)],
                       capture_output=True, text=True)
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1
    assert "robot.package_dirs.my-robots:" in r.stderr and "is not a folder" in r.stderr


def test_a_bundle_carries_its_packages_to_a_worker_without_them(tmp_path, monkeypatch):
    """A Dask worker on a machine without example-robot-data: the bundle holds the URDF, its
    package:// meshes and the package.xml, and its study maps the package to them."""
    from altplan.bundle import bundle_of, materialise

    path = _study(tmp_path, ROOT / "robots" / "ur10.yaml")
    study = load_study(path)
    b = bundle_of(study, path)
    assert any(k.endswith("example-robot-data/package.xml") for k in b.files)
    assert sum(k.endswith(".stl") for k in b.files) >= 7, sorted(b.files)
    copy = materialise(b)
    monkeypatch.setattr(packages, "package_dir", lambda name, base: None)  # nothing installed
    moved = load_study(copy)
    root = copy.parents[len(Path(b.study).parts) - 1]
    assert root in moved.origin.urdf_path.parents
    assert moved.origin.urdf_text == study.origin.urdf_text
    meshes = build_robot(moved).geometry
    assert meshes is not None
    # without the mapping the same worker cannot find the package: the test can fail
    bare = copy.with_name("bare.yaml")
    data = yaml.safe_load(copy.read_text())
    data["robot"].pop("package_dirs")
    bare.write_text(yaml.safe_dump(data))
    import pytest
    from altplan.studyfile import StudyError
    with pytest.raises(StudyError, match="not found"):
        load_study(bare)


def test_the_installed_ur5_loads_unchanged_and_equals_the_shipped_copy(tmp_path):
    """robots/ur5.yaml with its URDF taken from the installed package as it ships
    (package:// URI, package:// meshes): the same robot as the copy in robots/."""
    import numpy as np

    from motion.pin_dynamics import PinocchioDynamics

    rf = yaml.safe_load((ROOT / "robots/ur5.yaml").read_text())
    rf["robot"]["urdf"] = "package://example-robot-data/robots/ur_description/urdf/ur5_robot.urdf"
    rf["robot"]["srdf"] = str(ROOT / "robots" / "ur5.srdf")
    (tmp_path / "ur5.yaml").write_text(yaml.safe_dump(rf))
    shipped = build_robot(load_study(_study(tmp_path, ROOT / "robots/ur5.yaml")))
    mine = tmp_path / "pkg"
    mine.mkdir()
    study = load_study(_study(mine, tmp_path / "ur5.yaml"))
    assert "example-robot-data" in str(study.origin.urdf_path)
    installed = build_robot(study)
    assert installed.geometry is not None  # the package's meshes, through package://
    rng = np.random.default_rng(2)
    q, qd, qdd = (rng.uniform(-2, 2, (6, 20)) for _ in range(3))
    a = PinocchioDynamics(shipped.chain).torques(q, qd, qdd)
    b = PinocchioDynamics(installed.chain).torques(q, qd, qdd)
    assert np.abs(a - b).max() <= 1e-9 * np.abs(a).max()


def test_a_bundle_keeps_the_robot_files_own_package_names(tmp_path, monkeypatch):
    """A URDF whose URIs name a package the robot file maps (package_dirs: my-robots) loads
    from its bundle on a worker without the package (the review's case: the bundle's study
    mapping had replaced the robot file's)."""
    from altplan.bundle import bundle_of, materialise

    f, _ = _renamed_ur10(tmp_path, lambda s: os.path.relpath(s, tmp_path))
    copy = materialise(bundle_of(load_study(f), f))
    monkeypatch.setattr(packages, "package_dir", lambda name, base: None)
    assert build_robot(load_study(copy)).geometry is not None


def test_a_screw_table_study_under_a_ros_package_bundles_unchanged(tmp_path):
    """No package_dirs for a robot that cannot take them (a screw table), even when a
    package.xml lies above its files."""
    import shutil

    from altplan.bundle import bundle_of, materialise

    (tmp_path / "package.xml").write_text("<package><name>lab</name></package>")
    for name in ("studies/yoo2020.yaml", "robots/yoo2020_f1.yaml"):
        (tmp_path / name).parent.mkdir(exist_ok=True)
        shutil.copy(ROOT / name, tmp_path / name)
    study = tmp_path / "studies" / "yoo2020.yaml"
    b = bundle_of(load_study(study), study)
    assert b.files[b.study] == study.read_bytes()
    assert load_study(materialise(b)).robot.name


def _materialise_in_worker(b):
    from altplan.bundle import materialise
    p = materialise(b)
    return str(p.parents[len(Path(b.study).parts) - 1]), p.is_file()


def test_a_workers_bundle_folder_is_removed_when_the_worker_ends(tmp_path):
    """Each task process writes its bundle once; the folder goes with the process (a pool
    worker runs no atexit handler: without the finaliser every run left its copies in /tmp)."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    from altplan.bundle import bundle_of

    path = _study(tmp_path, ROOT / "robots" / "ur10.yaml")
    b = bundle_of(load_study(path), path)
    ctx = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(1, mp_context=ctx) as pool:
        root, written = pool.submit(_materialise_in_worker, b).result()
        assert written and Path(root).is_dir()  # there while the worker lives
    assert not Path(root).exists(), root

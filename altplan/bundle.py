"""Every input file of a study, carried by each task to its worker (issue 9).

A worker on another machine has none of the study's files: the task carries their bytes (the
study, its robot file, the URDF, the SRDF, the collision meshes), with their layout relative
to a common folder so that every relative path in them still resolves. A worker writes them
once per bundle into a temporary folder, removed when the process ends, and loads the
study from there.

``package://`` URIs (a vendor URDF as example-robot-data ships it) resolve on the worker too,
which may not have the package installed: the bundle carries each package's ``package.xml``
with the files used from it, and its copy of the study maps every such package to its
bundled folder (``robot.package_dirs``, looked in first).
"""

from __future__ import annotations

import hashlib
import multiprocessing.util
import os
import re
import shutil
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from . import kernels, packages


@dataclass(frozen=True)
class Bundle:
    files: dict = field(hash=False)  # relative path -> bytes
    study: str  # the study's relative path
    digest: str  # sha256 over paths and contents
    # the driver's numpy and OpenBLAS kernels (altplan.kernels.describe): a worker computing
    # with others refuses the task (a Dask worker started without altplan's environment)
    kernels: str = ""


def input_files(study, study_path) -> dict[str, list[Path]]:
    """Every input file of a study by what it is: study, robot file, URDF, SRDF, meshes (the
    collision meshes its URDF names, relative to it); only files that exist."""
    o = study.origin
    meshes = []
    if o.urdf_path is not None:
        dirs = packages.dirs_of(study.robot, o.study_path.parent)
        for name in re.findall(r'<mesh[^>]*filename="([^"]+)"', o.urdf_text or ""):
            try:
                meshes.append(packages.resolve(name, o.urdf_path.parent, "mesh", dirs))
            except packages.PackageError:  # the study loader has said so where it matters
                continue
    roles = {"study": [Path(study_path)], "robot file": [o.robot_path], "URDF": [o.urdf_path],
             "SRDF": [o.srdf_path], "meshes": meshes}
    return {k: sorted({Path(p).resolve() for p in v if p is not None and Path(p).is_file()})
            for k, v in roles.items()}


def used_packages(paths) -> dict[str, Path]:
    """``{NAME: folder}`` of the ROS packages that ``paths`` lie in (every folder above each
    with a ``package.xml`` naming it: a package may hold others)."""
    out = {}
    for p in paths:
        for folder in Path(p).parents:
            name = packages.package_name(folder)
            if name is not None:  # its manifest's name, and its folder's (share/NAME lookups:
                out.setdefault(name, folder)  # example-robot-data's manifest says
                out.setdefault(folder.name, folder)  # example_robot_descriptions)
    return out


def _mapped(study_bytes: bytes, study_rel: Path, found: dict[str, Path], root: Path) -> bytes:
    """The study with ``robot.package_dirs`` naming each package's bundled folder, relative
    to the study (``found`` holds every mapping the robot had too: the study's replaces the
    robot file's), and its absolute paths (``robot.file``, ``urdf``, ``srdf``) made relative:
    the worker's copies are in the bundle."""
    data = yaml.safe_load(study_bytes)
    robot = data.get("robot") if isinstance(data, dict) else None
    if not isinstance(robot, dict):
        return study_bytes
    here = (root / study_rel).parent
    absolute = [k for k in ("file", "urdf", "srdf") if isinstance(robot.get(k), str)
                and not robot[k].startswith(packages.PREFIX) and Path(robot[k]).is_absolute()]
    if not (found or absolute):
        return study_bytes
    for k in absolute:  # resolved, as the bundle's layout is (a symlinked folder otherwise)
        robot[k] = os.path.relpath(Path(robot[k]).resolve(), here)
    if found:
        # the bundle keeps the files' layout under root: relative paths hold in it too
        robot["package_dirs"] = {name: os.path.relpath(folder, here)
                                 for name, folder in found.items()}
    return yaml.safe_dump(data, sort_keys=False).encode()


def bundle_of(study, study_path, study_bytes: bytes | None = None) -> Bundle:
    """The study's files; ``study_bytes`` replaces the study file's content (a payload
    design's candidate study, whose relative paths are the study's)."""
    paths = {p for v in input_files(study, study_path).values() for p in v}
    o, found = study.origin, {}
    if o.urdf_path is not None:  # only a URDF robot has package_dirs
        found = used_packages(p for p in paths if p != Path(study_path).resolve())
        # the robot's own mappings win: they carry the names its URIs use
        found.update(packages.dirs_of(study.robot, o.study_path.parent))
    paths = sorted(paths | {folder / "package.xml" for folder in found.values()
                            if (folder / "package.xml").is_file()})
    root = Path(os.path.commonpath([str(p.parent) for p in paths]))
    files = {str(p.relative_to(root)): p.read_bytes() for p in paths}
    study_rel = Path(study_path).resolve().relative_to(root)
    if study_bytes is not None:
        files[str(study_rel)] = study_bytes
    files[str(study_rel)] = _mapped(files[str(study_rel)], study_rel, found, root)
    h = hashlib.sha256()
    for k in sorted(files):
        h.update(k.encode() + b"\0" + files[k])
    return Bundle(files, str(Path(study_path).resolve().relative_to(root)), h.hexdigest(),
                  kernels.describe())


_MATERIALISED: dict[str, Path] = {}  # digest -> folder, per worker process
_PARENT: list[str | None] = [None]  # the folder the bundles go in (None: the system's temp)


def place_under(folder: str | None) -> None:
    """Write this process's bundles into ``folder``: a local pool's workers are given a folder
    their run removes, because a worker the run kills (a stopped run) runs no exit function
    (each stopped run left two folders in /tmp here before)."""
    _PARENT[0] = folder


def _parent() -> str | None:
    """The folder for this process's bundles: the one :func:`place_under` gave, else a Dask
    worker's own folder, which Dask removes when the worker closes and purges when a killed
    worker left it (the finaliser below does not run in a worker its nanny ends: each slow
    Dask test left a copy of the paper study in /tmp), else the system's temp."""
    if _PARENT[0] is None and "distributed" in sys.modules:
        from distributed import get_worker
        try:
            return get_worker().local_directory
        except ValueError:  # not in a Dask worker
            return None
    return _PARENT[0]


def materialise(b: Bundle) -> Path:
    """The study's path in a folder holding the bundle's files (written once per process), in a
    process that computes with the run's kernels (:func:`altplan.kernels.check`)."""
    kernels.check(b.kernels)
    root = _MATERIALISED.get(b.digest)
    if root is None or not root.is_dir():  # gone with a closed Dask worker's folder: again
        root = Path(tempfile.mkdtemp(prefix="altplan-bundle-", dir=_parent()))
        # removed when the process ends: a pool worker's exit runs multiprocessing's exit
        # functions (atexit does not run there), the main process's run at interpreter exit;
        # without it every task process left its copy behind (1647 folders in /tmp here)
        multiprocessing.util.Finalize(None, shutil.rmtree, args=(str(root),),
                                      kwargs={"ignore_errors": True}, exitpriority=1)
        for rel, data in b.files.items():
            (root / rel).parent.mkdir(parents=True, exist_ok=True)
            (root / rel).write_bytes(data)
        _MATERIALISED[b.digest] = root
    return root / b.study

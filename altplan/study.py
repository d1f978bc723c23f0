"""Study files: YAML in, one-line errors out, and the robot they describe.

``load_study(path)`` reads the study, merges the robot file it names (``robot: {file: ...}``),
validates the result (:mod:`altplan.schema`), and for a URDF robot matches the joints by name,
locks the joints the study locks, fills every limit the study leaves out from the URDF's
``<limit>`` and refuses any limit beyond it. ``build_robot(study)`` turns it into a
:class:`motion.robot.Robot`. Every problem is a ``StudyError("<where>: <what is wrong and how
to fix it>")``, where ``<where>`` is the field's path, prefixed by the robot file's path when
the field is written there.
"""

from __future__ import annotations

import hashlib
import os
import re
import sys
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
from pydantic import ValidationError

from motion import urdf as urdf_io
from motion.drake_model import (RobotModelError, build_plant, chain_from_plant, chain_joints,
                                check_inertia, parser_notes)
from motion.robot import RPM_TO_RAD_S, FixedBody, Joint, RigidBody, Robot, ScrewChain, rpy_matrix

from . import packages, traps, workcell
from .robotfile import LIMIT_FIELDS, Body, Inertia, RobotFile, ScrewTableRobot, UrdfRobot
from .schema import JointSpec, RobotRef, Study
from .studyfile import StudyError, one_line, read_text, read_yaml


@dataclass(frozen=True)
class Origin:
    """Where a study's parts were read from, for error messages, provenance and the report."""

    study_path: Path
    robot_path: Path | None = None  # the robot file, if the study names one
    urdf_path: Path | None = None
    urdf_text: str | None = None  # with the locked joints welded
    limit_sources: dict = field(default_factory=dict)  # joint -> {field: "study" | ...}
    robot_assumptions: tuple = ()
    payload_in_study: bool = True  # False: the payload is the robot file's
    srdf_path: Path | None = None
    warnings: tuple[str, ...] = ()  # likely unit mistakes (altplan.traps)

    def shown(self, path: Path) -> str:
        """``path`` as the study names it: relative to the study's folder."""
        return os.path.relpath(Path(path).resolve(), self.study_path.parent.resolve())


# ------------------------------------------------------------------------------ merging

def _merge(data: dict, study_path: Path) -> tuple[dict, Path | None, dict | None]:
    """The study with its robot file merged in, the robot file's path and raw data."""
    robot = data.get("robot")
    if not (isinstance(robot, dict) and "file" in robot):
        return data, None, None
    try:
        RobotRef.model_validate(robot)
    except ValidationError as err:
        raise StudyError(one_line(err, lambda loc: f"robot.{loc}" if loc else "robot")) from None
    path = (study_path.parent / robot["file"]).resolve()
    raw = read_yaml(path, "robot.file")
    shown = Origin(study_path).shown(path)
    try:
        RobotFile.model_validate(raw)
    except ValidationError as err:
        raise StudyError(f"{shown}: " + one_line(err)) from None
    merged_robot = {**raw["robot"], **{k: v for k, v in robot.items() if k != "file"}}
    for mine, theirs in (("payload", "payload_design"), ("payload_design", "payload")):
        if mine in robot and theirs not in robot:  # the study's choice replaces the file's
            merged_robot.pop(theirs, None)
    if isinstance(merged_robot.get("package_dirs"), dict):  # relative to the file naming them
        base = study_path.parent if "package_dirs" in robot else path.parent
        merged_robot["package_dirs"] = {str(k): str((base / str(v)).resolve())
                                        for k, v in merged_robot["package_dirs"].items()}
    if merged_robot.get("source") == "urdf":  # the URDF is relative to the robot file
        dirs = merged_robot.get("package_dirs") if isinstance(
            merged_robot.get("package_dirs"), dict) else None
        try:
            merged_robot["urdf"] = str(packages.resolve(merged_robot["urdf"], path.parent,
                                                        f"{shown}: robot.urdf", dirs).resolve())
        except packages.PackageError as exc:
            raise StudyError(str(exc)) from None
    if isinstance(merged_robot.get("srdf"), str):  # relative to the file that names it
        base = study_path.parent if "srdf" in robot else path.parent
        merged_robot["srdf"] = str((base / merged_robot["srdf"]).resolve())
    locked = set((robot.get("locked_joints") or raw["robot"].get("locked_joints") or {}))
    own = {j["name"]: j for j in raw["joints"] if j.get("name") not in locked}
    study_joints = data.get("joints") if isinstance(data.get("joints"), list) else []
    names = [j.get("name") for j in study_joints if isinstance(j, dict)]
    by_name = {j.get("name"): j for j in study_joints if isinstance(j, dict)}
    unknown = [str(n) for n in by_name if n not in own]
    missing = [n for n in own if n not in by_name]
    twice = sorted({str(n) for n in names if names.count(n) > 1})
    both = [str(n) for n in by_name if n in locked]
    if both:
        raise StudyError(f"joints: {', '.join(both)} is locked in robot.locked_joints and listed "
                         "here; remove one of the two")
    if unknown or missing or twice:
        what = (f"{', '.join(unknown)} not in {shown}" if unknown else
                f"{', '.join(twice)} listed more than once" if twice else
                f"{', '.join(missing)} missing")
        raise StudyError(f"joints: {what}; list each of {', '.join(own)} once, with its "
                         "start_deg and end_deg")
    joints = [{**own[n], **by_name.get(n, {})} for n in own]
    return {**data, "robot": merged_robot, "joints": joints}, path, raw


class _Locator:
    """Names a field of the merged study by the file and entry it was written in.

    ``where("joints[3].q_max_deg")`` takes a path in the merged study (pydantic's); a joint
    found by name uses ``where.joint("elbow", "q_max_deg")``. A field the study writes (or that
    neither file writes) is the study's; one only the robot file writes is prefixed by its path.
    """

    def __init__(self, data: dict, merged: dict, robot_raw: dict | None, shown: str):
        self.robot_raw, self.shown = robot_raw, shown
        self.study_robot = data.get("robot") if isinstance(data.get("robot"), dict) else {}
        self.study_joints = [j for j in data.get("joints") or [] if isinstance(j, dict)]
        self.merged_names = [j.get("name") for j in merged.get("joints") or []
                             if isinstance(j, dict)]

    def joint(self, name, key: str = "", rest: str = "") -> str:
        tail = (f".{key}" if key else "") + rest
        i = next((i for i, j in enumerate(self.study_joints) if j.get("name") == name), None)
        if self.robot_raw is None:
            return f"joints[{i if i is not None else 0}]" + tail
        r = next((r for r, j in enumerate(self.robot_raw["joints"]) if j.get("name") == name), 0)
        in_robot = key in self.robot_raw["joints"][r]
        if i is not None and (key in self.study_joints[i] or not in_robot):
            return f"joints[{i}]" + tail
        return f"{self.shown}: joints[{r}]" + tail

    def __call__(self, loc: str) -> str:
        if self.robot_raw is None:
            return loc
        m = re.match(r"joints\[(\d+)\]\.?(\w*)(.*)", loc)
        if m and int(m[1]) < len(self.merged_names):
            return self.joint(self.merged_names[int(m[1])], m[2], m[3])
        m = re.match(r"robot\.(\w+)", loc)
        if m and m[1] not in self.study_robot:
            return f"{self.shown}: {loc}"
        return loc


# ------------------------------------------------------------------------------ URDF resolution

def _resolve_urdf(study: Study, origin: Origin, where) -> tuple[Study, Origin]:
    """Joints matched by name, locked joints welded, limits filled from and checked against
    the URDF's ``<limit>``; joints in chain order."""
    r = study.robot
    try:
        path = packages.resolve(r.urdf, origin.study_path.parent, where("robot.urdf"),
                                packages.dirs_of(r, origin.study_path.parent)).resolve()
    except packages.PackageError as exc:
        raise StudyError(str(exc)) from None
    text = read_text(path, where("robot.urdf"))
    try:
        _, ujoints = urdf_io.parse(text, where("robot.urdf"))
    except urdf_io.UrdfError as exc:
        raise StudyError(str(exc)) from None
    locked_si = {}
    for name, value in r.locked_joints.items():
        j = ujoints.get(name)
        locked_si[name] = np.radians(value) if j is not None and j.type != "prismatic" else value
    for name, j in ujoints.items():
        if j.movable and j.mimic and name not in locked_si:
            raise StudyError(f"{where('robot.locked_joints')}: {name} mimics {j.mimic}; altplan "
                             f"does not couple joints, lock {name} too")
        if j.mimic in locked_si and name in locked_si:
            follows = j.mimic_multiplier * locked_si[j.mimic] + j.mimic_offset
            if abs(locked_si[name] - follows) > 1e-9:
                unit = "m" if j.type == "prismatic" else "deg"
                need = follows if unit == "m" else np.degrees(follows)
                raise StudyError(f"{where('robot.locked_joints')}.{name}: {r.locked_joints[name]:g}"
                                 f" {unit}, but it mimics {j.mimic} and must be {need:g} {unit}")
    try:
        locked_text = urdf_io.lock(text, locked_si, where("robot.locked_joints"))
    except urdf_io.UrdfError as exc:
        raise StudyError(str(exc)) from None
    movable = [n for n, j in ujoints.items() if j.movable and n not in locked_si]
    listed = [j.name for j in study.joints]
    both = [n for n in listed if n in locked_si]
    if both:
        raise StudyError(f"joints: {', '.join(both)} is locked in robot.locked_joints and listed "
                         "here; remove one of the two")
    unknown = [n for n in listed if n not in movable]
    missing = [n for n in movable if n not in listed]
    if unknown or missing:
        what = (f"{', '.join(unknown)} not a movable joint of the URDF" if unknown
                else f"{', '.join(missing)} missing")
        raise StudyError(f"joints: {what}; list each of {', '.join(movable)} once "
                         "(or lock it in robot.locked_joints)")
    probe = Robot(r.name, ScrewChain(np.zeros((0, 4, 4)), np.zeros((0, 6)), ()), (),
                  locked_text, None, "urdf")
    try:
        order = [j.name() for j in chain_joints(build_plant(probe))]
    except RobotModelError as exc:
        raise StudyError(str(exc)) from None
    spec = {j.name: j for j in study.joints}
    joints, sources, warnings = [], {}, []
    for name in order:
        j, u = spec[name], ujoints[name]
        urdf_value = {"q_min_deg": None if u.lower is None else float(np.degrees(u.lower)),
                      "q_max_deg": None if u.upper is None else float(np.degrees(u.upper)),
                      "qd_max_rpm": None if u.velocity is None else u.velocity / RPM_TO_RAD_S,
                      "tau_max_Nm": u.effort}
        values, src = {}, {}
        for key in LIMIT_FIELDS:
            mine, theirs = getattr(j, key), urdf_value[key]
            if mine is None and theirs is None:
                raise StudyError(f"{where.joint(name, key)}: the URDF gives no such limit "
                                 f"for {name}; add it")
            if mine is not None and theirs is not None and _beyond(key, mine, theirs):
                raise StudyError(f"{where.joint(name, key)}: {mine:g} is beyond the URDF's "
                                 f"limit {theirs:.6g} for {name}; a stricter value is allowed")
            values[key] = theirs if mine is None else mine
            src[key] = "URDF" if mine is None else "study"
            warnings += traps.limit_units(where.joint(name, key), key, mine, theirs)
        joints.append(j.model_copy(update=values))
        sources[name] = src
    for name, src in sources.items():  # what the URDF did not supply came from a file
        src.update({k: v for k, v in origin.limit_sources[name].items() if src[k] != "URDF"})
    resolved = study.model_copy(update={"joints": joints})
    srdf = None
    if r.srdf is not None:
        srdf = Path(r.srdf) if Path(r.srdf).is_absolute() else origin.study_path.parent / r.srdf
        if not srdf.is_file():
            raise StudyError(f"{where('robot.srdf')}: file {str(srdf)!r} does not exist")
    return resolved, replace(origin, urdf_path=path, urdf_text=locked_text,
                             limit_sources=sources, srdf_path=srdf, warnings=tuple(warnings))


def _beyond(key: str, mine: float, theirs: float) -> bool:
    slack = 1e-9 * max(1.0, abs(theirs))
    return mine < theirs - slack if key == "q_min_deg" else mine > theirs + slack


def _check_poses(study: Study, where: _Locator) -> None:
    """Every limit known (a screw table has no URDF to read one from), poses inside them."""
    for j in study.joints:
        for key in LIMIT_FIELDS:
            if getattr(j, key) is None:
                raise StudyError(f"{where.joint(j.name, key)}: required field is missing; "
                                 "add it")
        if not j.q_min_deg < j.q_max_deg:
            raise StudyError(f"{where.joint(j.name, 'q_min_deg')}: {j.q_min_deg} must be below "
                             f"q_max_deg {j.q_max_deg}")
        for key in ("start_deg", "end_deg"):
            v = getattr(j, key)
            if not j.q_min_deg <= v <= j.q_max_deg:
                raise StudyError(f"{where.joint(j.name, key)}: {v} deg is outside the joint "
                                 f"limits [{j.q_min_deg:g}, {j.q_max_deg:g}] deg; move the pose "
                                 "inside")


# ------------------------------------------------------------------------------ public API

def _sources(data: dict, robot_raw: dict | None, study: Study) -> dict:
    """Per joint and limit: written in the study or in the robot file."""
    def entry(joints, name):
        return next((j for j in joints or [] if isinstance(j, dict) and j.get("name") == name), {})
    return {j.name: {k: "study" if k in entry(data.get("joints"), j.name) else "robot file"
                     for k in LIMIT_FIELDS if k in entry(data.get("joints"), j.name)
                     or k in entry((robot_raw or {}).get("joints"), j.name)}
            for j in study.joints}


def load_study(path: str | Path, data: dict | None = None) -> Study:
    """The merged, resolved study; ``study.origin`` says where each part was read from.
    ``data`` replaces the file's content (a payload design's candidate: the paths it names
    stay relative to ``path``)."""
    study_path = Path(path)
    data = read_yaml(study_path, "study") if data is None else data
    if "origin" in data:  # a field of the loaded value, not of the file
        raise StudyError("origin: not a study field (altplan records where a study was read "
                         "from itself); remove it")
    merged, robot_path, robot_raw = _merge(data, study_path)
    where = _Locator(data, merged, robot_raw,
                     Origin(study_path).shown(robot_path) if robot_path else "")
    try:
        study = Study.model_validate(merged)
    except ValidationError as err:
        raise StudyError(one_line(err, where)) from None
    origin = Origin(study_path, robot_path, limit_sources=_sources(data, robot_raw, study),
                    robot_assumptions=tuple((robot_raw or {}).get("assumptions", [])),
                    payload_in_study=robot_raw is None or "payload" in (data.get("robot") or {}))
    if isinstance(study.robot, UrdfRobot):
        study, origin = _resolve_urdf(study, origin, where)
    _check_poses(study, where)
    origin = replace(origin, warnings=origin.warnings + tuple(traps.pose_units(study)))
    return study.model_copy(update={"origin": origin})


def warn(study: Study) -> None:
    """The study's likely unit mistakes on stderr, one line each (:mod:`altplan.traps`)."""
    for w in study.origin.warnings:
        print(f"altplan: warning: {w}", file=sys.stderr, flush=True)


def _joint(spec: JointSpec) -> Joint:
    g = spec.gearbox
    # the motion's cap: no torque above the robot's maximum, the gearbox's repeated-peak torque
    # or (never to be reached in a cycle) its momentary maximum
    cap = min(v for v in (spec.tau_max_Nm, g.peak_torque_Nm, g.momentary_torque_Nm)
              if v is not None)
    inf = np.inf
    return Joint(spec.name, np.radians(spec.q_min_deg), np.radians(spec.q_max_deg),
                 spec.qd_max_rpm * RPM_TO_RAD_S, cap, g.rated_torque_Nm,
                 g.rated_speed_rpm * RPM_TO_RAD_S, g.alpha,
                 inf if g.momentary_torque_Nm is None else g.momentary_torque_Nm,
                 inf if g.avg_torque_max_Nm is None else g.avg_torque_max_Nm,
                 inf if g.avg_speed_max_rpm is None else g.avg_speed_max_rpm * RPM_TO_RAD_S,
                 inf if spec.qdd_max_rad_s2 is None else spec.qdd_max_rad_s2,
                 inf if spec.qddd_max_rad_s3 is None else spec.qddd_max_rad_s3)


def _mount(r) -> tuple | None:
    """The base's orientation in the world as rows of R (None: upright, gravity along -z)."""
    if not any(r.mount_rpy_deg):
        return None
    return tuple(map(tuple, rpy_matrix(np.radians(r.mount_rpy_deg))))


def rigid_body(b: Body) -> RigidBody:
    """The dynamics' rigid body of a study's link or payload (mass, CoM, inertia about it)."""
    I = b.inertia_kgm2
    if isinstance(I, Inertia):
        return RigidBody.from_products(b.mass_kg, b.com_m, I.Ixx, I.Iyy, I.Izz, I.Ixy, I.Ixz,
                                       I.Iyz)
    return RigidBody(float(b.mass_kg), tuple(map(float, b.com_m)),
                     tuple(tuple(map(float, r)) for r in I))


def robot_file(study: Study) -> Path:
    """The file the robot's model comes from: the URDF, the robot file, or the study."""
    o = study.origin
    return (o.urdf_path or o.robot_path or o.study_path).resolve()


def build_robot(study: Study, study_path: str | Path | None = None) -> Robot:
    """The robot a loaded study describes (``study_path`` is accepted for old callers)."""
    origin = study.origin
    joints = tuple(_joint(j) for j in study.joints)
    r = study.robot
    p = r.payload
    if isinstance(r, ScrewTableRobot):
        try:
            workcell.geometry_of(study, None, None, None, None)
        except workcell.WorkcellError as exc:
            raise StudyError(str(exc)) from None
        fixed = () if p is None else (FixedBody(p.parent_link - 1, p.M, rigid_body(p)),)
        chain = ScrewChain(np.array([l.M for l in r.links]), np.array([l.screw for l in r.links]),
                           tuple(rigid_body(l) for l in r.links), fixed, r.gravity_m_s2,
                           _mount(r))
        robot = Robot(r.name, chain, joints, None, fixed[0] if fixed else None)
        # Drake checks every body's inertia (e.g. the triangle inequality) here, not later
        bodies = [(f"robot.links[{i}]", b) for i, b in enumerate(chain.links)]
        bodies += [("robot.payload", f.body) for f in fixed]
        for part, body in bodies:
            try:
                check_inertia(body)
            except RuntimeError as exc:
                if origin.robot_path is not None and not (part == "robot.payload" and
                                                          origin.payload_in_study):
                    part = f"{origin.shown(origin.robot_path)}: {part}"
                raise StudyError(f"{part}: Drake rejects the model: "
                                 f"{str(exc).strip().splitlines()[0]}") from None
        return robot
    payload = None if p is None else FixedBody(str(p.parent_link), p.M, rigid_body(p))
    probe = Robot(r.name, ScrewChain(np.zeros((0, 4, 4)), np.zeros((0, 6)), ()), (),
                  origin.urdf_text, payload, "urdf")
    messages: list[str] = []
    try:
        chain = chain_from_plant(build_plant(probe, messages), r.gravity_m_s2, _mount(r))
    except RobotModelError as exc:
        raise StudyError(str(exc)) from None
    except RuntimeError as exc:
        raise StudyError(f"robot.payload: Drake rejects the model: "
                         f"{str(exc).strip().splitlines()[0]}") from None
    try:
        geometry = workcell.geometry_of(study, origin.urdf_text, origin.urdf_path,
                                        origin.srdf_path, payload)
        if geometry is not None:
            workcell.check_poses_clear(geometry, [j.name for j in joints], *poses_rad(study))
    except workcell.WorkcellError as exc:
        raise StudyError(str(exc)) from None
    return Robot(r.name, chain, joints, origin.urdf_text, payload, "urdf",
                 tuple(parser_notes(messages)), geometry)


def poses_rad(study: Study) -> tuple[np.ndarray, np.ndarray]:
    return (np.radians([j.start_deg for j in study.joints]),
            np.radians([j.end_deg for j in study.joints]))


def sha256(path: str | Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()

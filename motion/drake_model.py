"""Drake ``MultibodyPlant`` for a :class:`Robot`, and the screw chain of a URDF read off Drake.

Drake is the authority on dynamics: :class:`DrakeInverseDynamics` is what the fast numpy RNEA is
tested against. A screw-table robot is built programmatically (link frames as
``FixedOffsetFrame(M_i)``, revolute joints about the screw axis, the payload as a separate welded
body); a URDF robot is parsed by Drake's ``Parser``.
"""

from __future__ import annotations

import logging
from contextlib import contextmanager

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import (
    FixedOffsetFrame,
    JointIndex,
    MultibodyForces,
    RevoluteJoint,
    RotationalInertia,
    SpatialInertia,
)

from .robot import FixedBody, RigidBody, Robot, ScrewChain
from .spatial import split_spatial_inertia


class RobotModelError(ValueError):
    """A robot description that cannot be turned into a serial revolute chain."""


# Parser warnings about tags that carry no dynamics; anything else Drake says is kept for the
# report (e.g. an ignored <mimic> or <transmission> can change what the joints do).
HARMLESS_TAGS = ("safety_controller", "gazebo", "calibration", "material", "visual")


@contextmanager
def _captured_drake_log(messages: list[str]):
    """Route Drake's log (Python logger ``drake``) into ``messages`` instead of the terminal."""
    logger = logging.getLogger("drake")

    class _Collect(logging.Handler):
        def emit(self, record):
            messages.append(record.getMessage())

    handler, propagate = _Collect(), logger.propagate
    logger.addHandler(handler)
    logger.propagate = False
    try:
        yield messages
    finally:
        logger.removeHandler(handler)
        logger.propagate = propagate


def parser_notes(messages: list[str]) -> list[str]:
    """Drake parser warnings that can matter for dynamics, each once, without line numbers."""
    out = []
    for m in messages:
        text = m.split("warning: ", 1)[-1].strip()
        if any(f"'{tag}'" in text for tag in HARMLESS_TAGS) or text in out:
            continue
        out.append(text)
    return out


def _rigid_transform(M) -> RigidTransform:
    M = np.asarray(M, dtype=float)
    return RigidTransform(RotationMatrix(M[:3, :3]), M[:3, 3])


def _drake_inertia(body: RigidBody) -> SpatialInertia:
    I = np.asarray(body.inertia_cog_kgm2)
    rot = RotationalInertia(I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2])
    return SpatialInertia.MakeFromCentralInertia(body.mass_kg, np.asarray(body.com_m), rot)


def check_inertia(body: RigidBody) -> None:
    """Drake's physical-validity check of one body (e.g. the triangle inequality); raises."""
    _drake_inertia(body)


def _add_screw_chain(plant: MultibodyPlant, chain: ScrewChain) -> None:
    parent = plant.world_body()
    bodies = []
    for i, (M, S, link) in enumerate(zip(chain.M, chain.S, chain.links)):
        child = plant.AddRigidBody(f"link{i + 1}", _drake_inertia(link))
        w, v = np.asarray(S[:3], float), np.asarray(S[3:], float)
        r = np.cross(w, v)  # a point on the screw axis, in the child frame (|w| = 1)
        on_child = plant.AddFrame(FixedOffsetFrame(f"joint{i + 1}_child", child.body_frame(),
                                                   RigidTransform(r)))
        on_parent = plant.AddFrame(FixedOffsetFrame(
            f"joint{i + 1}_parent", parent.body_frame(), _rigid_transform(M) @ RigidTransform(r)))
        plant.AddJoint(RevoluteJoint(f"joint{i + 1}", on_parent, on_child, w))
        bodies.append(child)
        parent = child
    for k, fixed in enumerate(chain.fixed):
        _weld_body(plant, f"fixed{k + 1}", bodies[fixed.parent], fixed)


def _weld_body(plant: MultibodyPlant, name: str, parent, fixed: FixedBody) -> None:
    body = plant.AddRigidBody(name, parent.model_instance(), _drake_inertia(fixed.body))
    plant.WeldFrames(parent.body_frame(), body.body_frame(), _rigid_transform(fixed.M))


def build_plant(robot: Robot, notes: list[str] | None = None) -> MultibodyPlant:
    """A finalized plant with gravity ``g`` along -z of the base (world) frame.

    A URDF robot's payload is welded to its named link; a screw table's is in ``chain.fixed``.
    Drake's log goes to ``notes`` (or nowhere), never to the terminal.
    """
    plant = MultibodyPlant(time_step=0.0)
    if robot.urdf_text is not None:
        notes = notes if notes is not None else []
        with _captured_drake_log(notes):
            _parse_urdf(plant, robot.urdf_text)
        _remove_damping(plant, notes)
        if robot.payload is not None:
            if not plant.HasBodyNamed(robot.payload.parent):
                raise RobotModelError(f"robot.payload.parent_link: no link "
                                      f"{robot.payload.parent!r} in the URDF")
            _weld_body(plant, "payload", plant.GetBodyByName(robot.payload.parent),
                       robot.payload)
    else:
        _add_screw_chain(plant, robot.chain)
    plant.mutable_gravity_field().set_gravity_vector(robot.chain.gravity_base_m_s2)
    plant.Finalize()
    return plant


def _remove_damping(plant: MultibodyPlant, notes: list[str]) -> None:
    """Zero every joint's viscous damping: the gearbox carries the link-side torque.

    A URDF's ``<dynamics damping>`` models friction for simulation; Drake would add it to the
    inverse-dynamics torque (0.009 N m on the Panda's joints at 3 rad/s), which no bearing of the
    output stage carries. It is dropped, and the report says so.
    """
    damped = []
    for j in range(plant.num_joints()):
        joint = plant.get_joint(JointIndex(j))
        if isinstance(joint, RevoluteJoint) and joint.default_damping() != 0.0:
            damped.append(f"{joint.name()} ({joint.default_damping():g} N m s/rad)")
            joint.set_default_damping(0.0)
    if damped:
        notes.append("warning: <dynamics damping> ignored (joint friction, not gearbox load): "
                     + ", ".join(damped))


def _parse_urdf(plant: MultibodyPlant, urdf_text: str) -> None:
    try:
        models = Parser(plant).AddModelsFromString(urdf_text, "urdf")
    except Exception as exc:  # Drake raises RuntimeError with a multi-line message
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise RobotModelError(f"robot.urdf: does not parse: {first}") from None
    # A URDF's root link floats unless welded; a floor-mounted robot is welded to the world.
    model = models[0]
    children = {plant.get_joint(j).child_body().index() for j in plant.GetJointIndices(model)}
    for b in plant.GetBodyIndices(model):
        if b not in children:
            plant.WeldFrames(plant.world_frame(), plant.get_body(b).body_frame())


def chain_joints(plant: MultibodyPlant) -> list[RevoluteJoint]:
    """The movable joints in chain order from the base, whatever their order in the file."""
    joints = [plant.get_joint(JointIndex(j)) for j in range(plant.num_joints())]
    movable = [j for j in joints if j.num_velocities() > 0]
    bad = [j.name() for j in movable if not isinstance(j, RevoluteJoint)]
    if bad:
        raise RobotModelError(f"robot.locked_joints: {', '.join(bad)} not revolute; lock "
                              "them (robot.locked_joints: {NAME: VALUE}), only revolute joints "
                              "carry a tested gearbox")
    ordered, body = [], plant.world_body()
    while len(ordered) < len(movable):
        welded = {b.index() for b in plant.GetBodiesWeldedTo(body)}
        nxt = [j for j in movable if j.parent_body().index() in welded]
        if len(nxt) != 1:
            rest = sorted(j.name() for j in movable if j not in ordered)
            what = "branches into" if nxt else "does not reach"
            raise RobotModelError(f"robot.urdf: the chain from the base {what} "
                                  f"{', '.join(rest)}; altplan needs one serial chain (lock the "
                                  "joints of other branches)")
        ordered.append(nxt[0])
        body = nxt[0].child_body()
    return ordered


def chain_from_plant(plant: MultibodyPlant, gravity_m_s2: float, mount_R=None) -> ScrewChain:
    """The paper's screw form of a finalized serial revolute plant, evaluated at q = 0.

    Every body welded to a moving link (fixed URDF links, locked joints, the payload) is merged
    into that link's inertia, as Section 5.1 does with the payload.
    """
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, np.zeros(plant.num_positions()))
    world = plant.world_body()
    M, S, links, previous = [], [], [], world
    for joint in chain_joints(plant):
        child = joint.child_body()
        M.append(plant.CalcRelativeTransform(context, previous.body_frame(),
                                             child.body_frame()).GetAsMatrix4())
        X_CJ = joint.frame_on_child().GetFixedPoseInBodyFrame()
        w = X_CJ.rotation().matrix() @ joint.revolute_axis()
        S.append(np.concatenate([w, np.cross(X_CJ.translation(), w)]))
        welded = [b.index() for b in plant.GetBodiesWeldedTo(child)]
        G = plant.CalcSpatialInertia(context, child.body_frame(), welded).CopyToFullMatrix6()
        mass, com, I = split_spatial_inertia(G)
        links.append(RigidBody(float(mass), tuple(com), tuple(map(tuple, I))))
        previous = child
    return ScrewChain(np.array(M), np.array(S), tuple(links), (), gravity_m_s2, mount_R)


class DrakeInverseDynamics:
    """Joint torques from Drake's ``CalcInverseDynamics``, gravity included.

    ``CalcInverseDynamics`` ignores gravity unless the ``MultibodyForces`` it is given were filled
    by ``CalcForceElementsContribution`` first (NOTES.md §4).
    """

    def __init__(self, robot: Robot):
        self.plant = build_plant(robot)
        self.context = self.plant.CreateDefaultContext()
        self.forces = MultibodyForces(self.plant)

    def torques(self, q, qd, qdd) -> np.ndarray:
        """Torques (N, K) for arrays (N, K), one Drake call per sample."""
        q, qd, qdd = (np.atleast_2d(np.asarray(a, dtype=float)) for a in (q, qd, qdd))
        out = np.empty_like(q)
        for k in range(q.shape[1]):
            self.plant.SetPositions(self.context, q[:, k])
            self.plant.SetVelocities(self.context, qd[:, k])
            self.plant.CalcForceElementsContribution(self.context, self.forces)
            out[:, k] = self.plant.CalcInverseDynamics(self.context, qdd[:, k], self.forces)
        return out

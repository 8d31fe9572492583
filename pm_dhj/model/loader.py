"""Model stage, loading: a closed-loop URDF -> :class:`ClosedLoopModel`, the URDF engine.

Pinocchio builds the tree (it ignores the closed-loop elements); :mod:`pm_dhj.model.format`
reads them. With ``length_unit="mm"`` every length of the model (joint and frame placements,
prismatic joint values and limits, loop and platform points, home pose) is rescaled, so that
every result is in mm.
"""

import contextlib
import io
import tempfile
from dataclasses import dataclass, field
from functools import cached_property, partial
from pathlib import Path

import numpy as np
import pinocchio as pin
import scipy.linalg
import xacro

from ..conventions import POSE_COORDS, MotionType, euler_xyz_to_matrix
from ..errors import ClosureError, InputError, ModelError, UnreachablePoseError
from ..kinematics import closure
from ..kinematics.continuation import evaluate_poses
from ..kinematics.limbs import decompose
from ..kinematics.limits import resolve_cones, urdf_joint_limits
from ..kinematics.loop_jacobian import control_ranks, home_freedoms, perturbed_configurations
from ..kinematics.screws import screw_reference
from ..units import length_scale
from ..validate import MAX_SI
from .format import LOOP_TYPES, read_spec, read_urdf_tree
from .mjcf import build_mjcf, home_configuration, is_mjcf, read_mjcf_spec
from .native import captured_native_stderr
from .tree import read_standard_part
from .xacro_eval import restricted_xacro

_LENGTH_Q = {"JointModelFreeFlyer": 3, "JointModelPlanar": 2, "JointModelTranslation": 3}


def _length_q_count(joint):
    """How many leading q components of ``joint`` are lengths."""
    name = joint.shortname()
    if name.startswith("JointModelP") and name != "JointModelPlanar" or "Prismatic" in name:
        return joint.nq
    return _LENGTH_Q.get(name, 0)


def length_q_mask(model):
    """Bool mask over q: True where the component is a length (prismatic, free-flyer position)."""
    mask = np.zeros(model.nq, dtype=bool)
    for joint in model.joints[1:]:
        mask[joint.idx_q : joint.idx_q + _length_q_count(joint)] = True
    return mask


def _scale_model(model, s):
    for i in range(model.njoints):
        m = model.jointPlacements[i]
        model.jointPlacements[i] = pin.SE3(m.rotation, m.translation * s)
        inertia = model.inertias[i]
        model.inertias[i] = pin.Inertia(inertia.mass, inertia.lever * s, inertia.inertia * s**2)
    for i in range(model.nframes):
        frame = model.frames[i]
        frame.placement = pin.SE3(frame.placement.rotation, frame.placement.translation * s)
        model.frames[i] = frame
    mask = length_q_mask(model)
    lower, upper = model.lowerPositionLimit.copy(), model.upperPositionLimit.copy()
    lower[mask] *= s
    upper[mask] *= s
    model.lowerPositionLimit, model.upperPositionLimit = lower, upper


def _side_placement(spec, s):
    """A loop side's placement in its frame; ``rpy`` as URDF reads it (R = Rz Ry Rx)."""
    return pin.SE3(pin.rpy.rpyToMatrix(*spec.rpy), np.array(spec.xyz) * s)


@dataclass
class Loop:
    name: str
    kind: str
    frames: tuple
    joints: tuple


@dataclass
class ClosedLoopModel:
    """A loaded parallel manipulator: Pinocchio model, loop constraints and task description.

    It is the URDF :class:`~pm_dhj.kinematics.engine.Engine`: loops closed numerically pose by
    pose (``continuation``), ``G^T`` from the generic screw layer. Treat it as immutable;
    per-evaluation scratch space comes from :meth:`new_data`. Lengths are in ``length_unit``.
    """

    path: Path
    name: str
    length_unit: str
    model: pin.Model
    visual_model: object
    loops: list
    constraint_models: list
    actuated: tuple
    actuated_idx_q: np.ndarray
    actuated_idx_v: np.ndarray
    platform: str = None
    platform_frame: int = None
    motion: MotionType = None
    point_names: tuple = ()
    point_frames: tuple = ()
    point_offsets: np.ndarray = None
    default_selection: str = None
    q_home: np.ndarray = None
    home_pose: np.ndarray = None
    mobility: int = None
    limbs: list = field(default_factory=list)
    """The limbs of the screw layer; None where the mechanism does not decompose (then
    ``limb_note`` says why and ``G^T`` comes from the screw-free ``J_a``)."""
    limb_note: str = None
    joint_limits: list = field(default_factory=list)
    """:class:`~pm_dhj.kinematics.limits.JointLimit` of the URDF's bounded joints."""
    cones: list = field(default_factory=list)
    """:class:`~pm_dhj.kinematics.limits.Cone` limits of spherical and universal joints."""
    warnings: list = field(default_factory=list)
    xacro_args: dict = None

    kind = "generic"
    continuation = True
    """Loop closure is numerical: poses are solved in order, each from its neighbour's solution."""

    @property
    def source(self):
        return str(self.path)

    @property
    def n_actuated(self):
        return len(self.actuated)

    @cached_property
    def loop_rows(self):
        rows, start = [], 0
        for cm in self.constraint_models:
            rows.append((start, start + cm.residualSize()))
            start += cm.residualSize()
        return rows

    @cached_property
    def n_constraint_rows(self):
        return sum(cm.residualSize() for cm in self.constraint_models)

    @cached_property
    def size(self):
        """Characteristic length of the model (largest joint offset), for unit-free weighting."""
        offsets = [np.linalg.norm(m.translation) for m in self.model.jointPlacements]
        return max(max(offsets), 1e-300)

    @cached_property
    def length_q(self):
        return length_q_mask(self.model)

    @cached_property
    def step_weights(self):
        """1/size on the tangent (velocity) components that are lengths, 1 on angles."""
        mask = np.zeros(self.model.nv, dtype=bool)
        for joint in self.model.joints[1:]:
            mask[joint.idx_v : joint.idx_v + _length_q_count(joint)] = True
        return np.where(mask, 1 / self.size, 1.0)

    @cached_property
    def constraint_weights(self):
        """1/size on the length rows of the loop residual, 1 on its angle rows."""
        rows = [
            np.full(3, 1 / self.size)
            if cm.residualSize() == 3
            else np.r_[np.full(3, 1 / self.size), np.ones(3)]
            for cm in self.constraint_models
        ]
        return np.concatenate(rows)

    @property
    def actuated_lengths(self):
        """Per actuator: True where ``q`` is a length (prismatic)."""
        return tuple(bool(v) for v in self.length_q[self.actuated_idx_q])

    @cached_property
    def loop_freedoms(self):
        """:class:`~pm_dhj.kinematics.loop_jacobian.LoopFreedoms` at the home configuration."""
        return home_freedoms(self)

    @cached_property
    def keeps_loop_jacobian(self):
        """Whether ``G^T`` needs each pose's loop-constraint Jacobian: internal loops, or the
        screw-free path where the limbs do not decompose."""
        return self.limbs is None or any(lb.internal_rows for lb in self.limbs)

    @property
    def jacobian_source(self):
        """How ``G^T`` is built: ``"screws"`` (limbs) or ``"loop-constraints"`` (screw-free)."""
        return "screws" if self.limbs is not None else "loop-constraints"

    def new_data(self):
        return self.model.createData(), [cm.createData() for cm in self.constraint_models]

    def limb_of_loop(self, loop_name):
        for k, limb in enumerate(self.limbs or ()):
            if limb.loop == loop_name:
                return k + 1
        return None

    def evaluate(self, poses, warm_start=None, progress=None, segments=None):
        """Close the loops at each pose (N, 6), segments side by side, then the generic
        ``G^T`` -> KinematicState (:func:`pm_dhj.kinematics.continuation.evaluate_poses`)."""
        return evaluate_poses(self, poses, progress, warm_start, segments)

    def pose_from_actuators(self, q_actuated):
        """Forward closure from the home configuration: the pose (6,) at ``q_actuated`` (f,)
        (length unit for prismatic joints, rad for revolute ones; the home's assembly mode)."""
        q_actuated = np.asarray(q_actuated, dtype=float)
        if q_actuated.shape != (self.n_actuated,) or not np.all(np.isfinite(q_actuated)):
            raise InputError(
                f"actuated: {q_actuated.tolist()} is not {self.n_actuated} finite values; "
                f"the model has {self.n_actuated} actuated joints ({', '.join(self.actuated)})"
            )
        try:
            return closure.close_at_actuators(self, q_actuated, self.q_home)[1]
        except ClosureError as exc:
            raise UnreachablePoseError(
                f"actuated joints {q_actuated.tolist()}: {exc}", limb=exc.limb
            ) from None

    def recipe(self):
        return partial(load, self.path, xacro_args=self.xacro_args)


def load(path, length_unit="m", xacro_args=None):
    """Load a closed-loop URDF, or a xacro expanded with ``xacro_args`` (name -> value).

    A ``.xacro`` file is expanded by the ``xacro`` package (its ``<xacro:arg>`` defaults
    overridden by ``xacro_args``) and then read like a URDF; errors name the xacro file.
    See :func:`load_urdf` for the rest.
    """
    path = Path(path)
    if path.name.endswith(".xacro"):
        return _load_xacro(path, length_unit, dict(xacro_args or {}))
    if xacro_args:
        raise InputError(f"{path}: xacro args {sorted(xacro_args)} given, but it is no .xacro file")
    if is_mjcf(path):
        return load_mjcf(path, length_unit)
    return load_urdf(path, length_unit)


def _load_xacro(path, length_unit, args):
    text = expand_xacro(path, args)
    with tempfile.TemporaryDirectory(prefix="pm_dhj-xacro-") as folder:
        urdf = Path(folder) / path.name[: -len(".xacro")]
        if urdf.suffix != ".urdf":
            urdf = urdf.with_name(urdf.name + ".urdf")
        urdf.write_text(text)
        try:
            clm = load_urdf(urdf, length_unit)
        except ModelError as exc:
            raise ModelError(str(exc).replace(str(urdf), f"{path} (expanded)")) from None
    clm.path, clm.xacro_args = path, args
    return clm


def expand_xacro(path, args):
    """The URDF text of the xacro at ``path`` with ``args`` set; a ModelError with xacro's own
    message and the file where it cannot be expanded.

    A xacro is code: its expressions are evaluated in the safe subset of
    :mod:`pm_dhj.model.xacro_eval` (no introspection, no builtins such as ``open``), and an
    expression outside it is refused."""
    if not path.exists():
        raise ModelError(f"{path}: no such file")
    try:
        with (
            contextlib.redirect_stdout(io.StringIO()),
            contextlib.redirect_stderr(io.StringIO()),
            restricted_xacro(),
        ):
            doc = xacro.process_file(str(path), mappings={str(k): str(v) for k, v in args.items()})
    except Exception as exc:  # xacro raises its own, XML and evaluation errors alike
        detail = " ".join(str(exc).split()) or type(exc).__name__
        raise ModelError(f"{path}: xacro cannot expand it: {detail}") from None
    return doc.toprettyxml(indent="  ")


def load_urdf(path, length_unit="m"):
    """Load a closed-loop URDF (pm_dhj format or Gepetto URDF + YAML).

    Raises :class:`ModelError` naming the file and element for anything unusable, including a
    mobility (rank of the loop-constraint Jacobian at the solved home configuration) that
    differs from the declared motion.
    """
    path = Path(path)
    scale = length_scale(length_unit)
    tree = read_urdf_tree(path)
    spec = read_spec(path, tree)
    _, warnings = read_standard_part(path, tree)
    model = _build_pinocchio(path)
    visual, visual_warnings = _build_visual(path, model)
    visual_warnings += confine_meshes(path, tree, visual)
    if scale != 1.0:
        _scale_model(model, scale)
    loops, cms = _constraints(path, model, spec, scale)
    clm = _assemble(
        path, length_unit, model, spec, (loops, cms), visual, warnings + visual_warnings
    )
    clm.joint_limits = urdf_joint_limits(tree, model, length_q_mask(model))
    return clm


def _assemble(path, length_unit, model, spec, loops, visual, warnings, q_start=None):
    """The ClosedLoopModel of a built tree and its loops ``(loops, constraint models)``: the
    actuated joints, the task (platform, motion, points, limbs), the closed home and mobility."""
    act_q, act_v = _actuated(path, model, spec)
    clm = ClosedLoopModel(
        path=path,
        name=model.name,
        length_unit=length_unit,
        model=model,
        visual_model=visual,
        loops=loops[0],
        constraint_models=loops[1],
        actuated=spec.actuated,
        actuated_idx_q=act_q,
        actuated_idx_v=act_v,
        warnings=warnings,
    )
    scale = length_scale(length_unit)
    clm.cones = resolve_cones(path, model, spec.cones, frame_id_of)
    _describe_task(path, clm, spec, scale)
    _home_and_mobility(path, clm, spec, scale, q_start)
    return clm


def load_mjcf(path, length_unit="m"):
    """Load an MJCF with closed loops (see :mod:`pm_dhj.model.mjcf`): Pinocchio builds the
    tree and the loops, the task comes from ``<actuator>`` and the ``pm:`` custom data; the
    home configuration starts from ``qpos0``. Errors as :func:`load_urdf`."""
    path = Path(path)
    scale = length_scale(length_unit)
    spec, names = read_mjcf_spec(path)
    model, constraints = build_mjcf(path)
    _check_placements(path, model)
    if len(constraints) != len(names):
        raise ModelError(
            f"{path}: Pinocchio made {len(constraints)} loops of the {len(names)} equalities"
        )
    q_start = home_configuration(model)
    if scale != 1.0:
        _scale_model(model, scale)
        q_start[length_q_mask(model)] *= scale
    loops = _pinocchio_loops(path, model, constraints, names, scale)
    return _assemble(path, length_unit, model, spec, loops, _mjcf_visual(path, model), [], q_start)


def _pinocchio_loops(path, model, constraints, names, scale):
    """Our loops from Pinocchio's constraint models, with their placements in the unit."""
    loops, cms = [], []
    for name, cm in zip(names, constraints):
        ctor = type(cm)
        p1, p2 = cm.joint1_placement, cm.joint2_placement
        new = ctor(
            model,
            cm.joint1_id,
            pin.SE3(p1.rotation, p1.translation * scale),
            cm.joint2_id,
            pin.SE3(p2.rotation, p2.translation * scale),
        )
        new.name = name
        kind = "spherical" if new.residualSize() == 3 else "rigid"
        bodies = tuple(_body_of(model, j) for j in (cm.joint1_id, cm.joint2_id))
        if cm.joint1_id == cm.joint2_id:
            raise ModelError(f"{path}: loop {name!r} joins two frames on the same body")
        cms.append(new)
        loops.append(Loop(name, kind, bodies, (cm.joint1_id, cm.joint2_id)))
    return loops, cms


def _body_of(model, joint_id):
    """The name of the body a joint carries (its first BODY frame), for messages."""
    for frame in model.frames:
        if frame.parentJoint == joint_id and frame.type == pin.FrameType.BODY:
            return frame.name
    return model.names[joint_id]


def _mjcf_visual(path, model):
    with captured_native_stderr():
        try:
            return pin.buildGeomFromMJCF(model, str(path), pin.GeometryType.VISUAL)
        except (RuntimeError, ValueError):
            return None


def _build_pinocchio(path):
    with captured_native_stderr() as messages:
        try:
            model = pin.buildModelFromUrdf(str(path))
        except (RuntimeError, ValueError) as exc:
            model, error = None, exc
    if model is None:
        detail = (
            next((m for m in messages if m.startswith("Error:")), "").replace("Error:", "").strip()
        )
        raise ModelError(
            f"{path}: Pinocchio cannot build the kinematic tree: {detail or error}"
        ) from None
    _check_placements(path, model)
    return model


def _check_placements(path, model):
    """Every joint and frame origin finite and within :data:`MAX_SI` metres (SI, as written)."""
    placements = [
        (f"joint {model.names[j]!r}", model.jointPlacements[j]) for j in range(1, model.njoints)
    ]
    placements += [(f"frame {f.name!r}", f.placement) for f in model.frames]
    for what, placement in placements:
        values = np.concatenate([placement.translation, placement.rotation.ravel()])
        if not np.all(np.isfinite(values)) or np.max(np.abs(placement.translation)) > MAX_SI:
            raise ModelError(
                f"{path}: the origin of {what} is not finite or beyond {MAX_SI:g} m: "
                f"{placement.translation.tolist()}"
            )


def _build_visual(path, model):
    with captured_native_stderr():
        try:
            return pin.buildGeomFromUrdf(model, str(path), pin.GeometryType.VISUAL), []
        except (RuntimeError, ValueError) as exc:
            return None, [f"visual geometry not loaded ({str(exc).splitlines()[0][:120]})"]


def confine_meshes(path, tree, visual):
    """Remove from ``visual`` every mesh outside the model's folder that the URDF does not
    name by ``package://`` (a ``file://`` or absolute path, or a relative one that climbs
    out): a page of the model embeds its meshes' bytes, so a model file must not pull in
    arbitrary files. Returns the warnings, one per mesh left out."""
    if visual is None:
        return []
    folder = Path(path).resolve().parent
    packaged = [
        uri.split("://", 1)[1].split("/", 1)[-1]
        for uri in (m.get("filename", "") for m in tree.getroot().iter("mesh"))
        if uri.startswith("package://")
    ]
    warnings = []
    for obj in list(visual.geometryObjects):
        mesh = Path(obj.meshPath) if obj.meshPath else None
        if mesh is None or not mesh.suffix or _inside(mesh, folder):
            continue
        if any(tail and str(mesh).endswith("/" + tail) for tail in packaged):
            continue
        visual.removeGeometryObject(obj.name)
        warnings.append(f"mesh {mesh} is outside the model's folder: not shown")
    return warnings


def _inside(path, folder):
    try:
        return path.resolve().is_relative_to(folder)
    except OSError:
        return False


def frame_id_of(path, model, name, what):
    """Frame of a link (preferred) or joint named ``name``; URDF keeps the two namespaces apart."""
    for kind in (
        pin.FrameType.BODY,
        pin.FrameType.JOINT,
        pin.FrameType.FIXED_JOINT,
        pin.FrameType.OP_FRAME,
    ):
        if model.existFrame(name, kind):
            return model.getFrameId(name, kind)
    known = sorted(
        {f.name for f in model.frames if f.type in (pin.FrameType.BODY, pin.FrameType.JOINT)}
    )
    raise ModelError(
        f"{path}: {what} names {name!r}, which is no link or joint of the model "
        f"(known: {', '.join(known[:12])}{', ...' if len(known) > 12 else ''})"
    )


def _constraints(path, model, spec, scale):
    loops, cms = [], []
    for lp in spec.loops:
        frames, joints, placements = [], [], []
        for side in lp.sides:
            fid = frame_id_of(path, model, side.frame, f"loop {lp.name!r}")
            frame = model.frames[fid]
            frames.append(side.frame)
            joints.append(frame.parentJoint)
            placements.append(frame.placement * _side_placement(side, scale))
        if joints[0] == joints[1]:
            raise ModelError(
                f"{path}: loop {lp.name!r} joins two frames on the same body; it closes nothing"
            )
        ctor = (
            pin.PointAnchorConstraintModel
            if LOOP_TYPES[lp.kind] == 3
            else pin.FrameAnchorConstraintModel
        )
        cm = ctor(model, joints[0], placements[0], joints[1], placements[1])
        cm.name = lp.name
        cms.append(cm)
        loops.append(Loop(lp.name, lp.kind, tuple(frames), tuple(joints)))
    if not loops:
        raise ModelError(f"{path}: declares no loop closure")
    return loops, cms


def _actuated(path, model, spec):
    if not spec.actuated:
        raise ModelError(f"{path}: declares no actuated joint")
    q_idx, v_idx = [], []
    for name in spec.actuated:
        if not model.existJointName(name):
            raise ModelError(
                f"{path}: actuated joint {name!r} does not exist (joints: "
                f"{', '.join(model.names[1:])})"
            )
        joint = model.joints[model.getJointId(name)]
        if joint.nv != 1:
            raise ModelError(
                f"{path}: actuated joint {name!r} has {joint.nv} DoF; only 1-DoF actuators"
            )
        q_idx.append(joint.idx_q)
        v_idx.append(joint.idx_v)
    return np.array(q_idx), np.array(v_idx)


def _describe_task(path, clm, spec, scale):
    if spec.platform is None:
        return
    clm.platform = spec.platform
    clm.platform_frame = frame_id_of(path, clm.model, spec.platform, "the platform")
    try:
        clm.motion = MotionType.parse(spec.motion or "")
    except InputError as exc:
        raise ModelError(f"{path}: <pm:parallel_manipulator motion=...>: {exc}") from None
    if clm.motion.dof > clm.n_actuated:
        raise ModelError(
            f"{path}: motion {clm.motion.name} has {clm.motion.dof} DoF but only "
            f"{clm.n_actuated} joints are actuated"
        )
    if not spec.points:
        raise ModelError(f"{path}: declares no platform points (<pm:point>) for V_p")
    clm.point_names = tuple(p.name for p in spec.points)
    clm.point_frames = tuple(
        frame_id_of(path, clm.model, p.frame, f"point {p.name!r}") for p in spec.points
    )
    clm.point_offsets = np.array([p.xyz for p in spec.points]) * scale
    clm.default_selection = spec.selection
    clm.limbs, clm.limb_note = decompose(clm)


def _home_and_mobility(path, clm, spec, scale, q_start=None):
    q = pin.neutral(clm.model) if q_start is None else q_start.copy()
    mask = length_q_mask(clm.model)
    for name, value in spec.home_joints.items():
        if not clm.model.existJointName(name):
            raise ModelError(f"{path}: <pm:home> sets joint {name!r}, which does not exist")
        joint = clm.model.joints[clm.model.getJointId(name)]
        q[joint.idx_q] = value * (scale if mask[joint.idx_q] else 1.0)
    if spec.home_pose is not None and clm.platform is not None:
        pose = np.array([spec.home_pose[k] for k in POSE_COORDS])
        pose[:3] *= scale
        clm.home_pose = pose
        _place_platform(clm, q, pose)
    try:
        clm.q_home = closure.close_loops(clm, q)
    except ClosureError as exc:
        raise ModelError(
            f"{path}: the loops do not close near the home configuration: {exc}"
        ) from None
    try:
        clm.mobility = mobility(clm, clm.q_home)
    except ClosureError as exc:
        raise ModelError(f"{path}: at the home configuration: {exc}") from None
    if clm.home_pose is None and clm.platform is not None:
        data, _ = clm.new_data()
        pin.framesForwardKinematics(clm.model, data, clm.q_home)
        clm.home_pose = closure.pose_coordinates(clm, data)
    if clm.motion is not None:
        check_task_mobility(path, clm)


def check_task_mobility(path, clm):
    """The declared motion against the loops at home, by the ranks the evaluation uses: the
    platform's freedoms (rank of the permitted twists ``J_p N``), the motion's independent
    components able to parametrize them, the actuators controlling them, and (screw layer)
    the span of the limbs' constraint wrenches. Each failure is one ModelError with numbers."""
    fr, motion = clm.loop_freedoms, clm.motion
    where = f"{path}: at the home configuration"
    if fr.platform != motion.dof:
        raise ModelError(
            f"{path}: mobility at the home configuration is {clm.mobility} (the platform "
            f"{clm.platform!r} has {fr.platform} DoF, {fr.idle} idle) but the declared motion "
            f"{motion.name} has {motion.dof}{_suggest(fr)}"
        )
    independent = fr.twists[list(motion.independent)]
    if closure.rank(independent) < motion.dof:
        raise ModelError(
            f"{where} the platform's permitted twists have no independent "
            f"{motion.name} components (rank {closure.rank(independent)} of {motion.dof}): "
            f"the limbs do not allow this motion{_suggest(fr)}"
        )
    if fr.moving != fr.actuated and not _controlled_nearby(clm):
        raise ModelError(
            f"{path}: the actuated joints ({', '.join(clm.actuated)}) do not control the "
            f"motion: with them locked {fr.moving - fr.actuated} DoF still move, at the home "
            f"configuration and near it (rank of the actuator rates {fr.actuated}, platform "
            f"{fr.platform})"
        )
    if clm.limbs is not None:
        screw_reference(clm)  # the limbs' constraint wrench span: ModelError if its rank differs


def _controlled_nearby(clm):
    """True if the actuators control the motion at a closed configuration near home (a home at
    a type II singularity, like the 2PUS-2PRS's, must not fail the check)."""
    for q in perturbed_configurations(clm):
        moving, actuated = control_ranks(clm, q)
        if moving == actuated:
            return True
    return False


def _suggest(fr):
    """``" (the twists suggest TxTyRz)"``: the motion type of the best-pivoted components."""
    if not fr.platform:
        return ""
    pivots = scipy.linalg.qr(fr.twists.T, pivoting=True)[2][: fr.platform]
    name = "".join(("T" if k < 3 else "R") + "xyz"[k % 3] for k in sorted(pivots))
    return f" (the permitted twists suggest {name})"


def _place_platform(clm, q, pose):
    """Set the platform's floating joint (if it has one) from a pose; other trees are left as is."""
    joint_id = clm.model.frames[clm.platform_frame].parentJoint
    joint = clm.model.joints[joint_id]
    if joint.shortname() != "JointModelFreeFlyer":
        return
    target = pin.SE3(euler_xyz_to_matrix(*pose[3:]), pose[:3])
    # oMf = jointPlacement * M(q) * framePlacement, solved for the joint's own motion M(q).
    motion = (
        clm.model.jointPlacements[joint_id].inverse()
        * target
        * clm.model.frames[clm.platform_frame].placement.inverse()
    )
    q[joint.idx_q : joint.idx_q + 7] = pin.SE3ToXYZQUAT(motion)


def mobility(clm, q):
    """``nv - rank(J_c)`` of the unit-free loop-constraint Jacobian at ``q`` (the same in every
    length unit)."""
    return clm.model.nv - closure.rank(closure.unit_free_jacobian(clm, q))


__all__ = ["load", "ClosedLoopModel", "mobility"]

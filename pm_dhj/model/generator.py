"""Model stage, generation: the closed-loop URDFs of the bundled mechanisms (``pm-dhj model``).

Every model is a tree — ``base`` -> floating ``platform``, and ``base`` -> one chain per limb —
built as yourdfpy model objects and written by yourdfpy, plus the pm_dhj closed-loop
declarations (:mod:`pm_dhj.formats.urdf_loops`) appended after it: one spherical loop per limb onto
the platform, the actuated joints, the platform points and a home configuration. At zero
passive angles every limb points at its joint of the home pose, so the home configuration
written into the file closes every loop exactly. Geometry comes from the analytic models
(``pm_dhj.engines.analytic``), so both describe the same machine. Every ``rpy`` is URDF's
fixed-axis roll-pitch-yaw (R = Rz(yaw) Ry(pitch) Rx(roll)), converted by Pinocchio.
"""

from __future__ import annotations

import contextlib
import math
import threading
from dataclasses import fields, replace
from typing import TYPE_CHECKING, Any, Callable, Iterator, Mapping, Optional, TypeVar, Union

import numpy as np
import pinocchio as pin
from lxml import etree
from numpy.typing import ArrayLike, NDArray

from pm_dhj.core.conventions import POSE_COORDS
from pm_dhj.core.errors import InputError
from pm_dhj.engines.analytic import (
    Delta,
    GoughStewart6UPS,
    Pm2PUS2PRS,
    Pm2RUS2RRS,
    Pm3PRS,
    Pm3RPS,
    Pm3RRR,
    Pm3UPU,
    Pm4RRR,
)
from pm_dhj.formats.urdf_loops import NS, NSMAP, format_numbers, numbers_at_stated_precision

if TYPE_CHECKING:  # annotations only
    from yourdfpy.urdf import Link

    from pm_dhj.engines.analytic.base import AnalyticModel


_Closed = TypeVar("_Closed")

Geometry = tuple[str, Mapping[str, object]]
"""A visual's shape: ``("cylinder", {"radius", "length"})``, ``("sphere", {"radius"})`` or
``("box", {"size"})``."""
LoopSide = Union[tuple[str, ArrayLike], tuple[str, ArrayLike, ArrayLike]]
"""One side of a loop: ``(link, xyz)`` or ``(link, xyz, rpy)`` in that link's frame."""

_COLORS = {
    "base": "0.35 0.35 0.4 0.35",
    "rail": "0.3 0.3 0.35 1",
    "slider": "0.9 0.6 0.1 1",
    "rod": "0.6 0.6 0.65 1",
    "platform": "0.75 0.75 0.78 1",
    "joint": "0.8 0.2 0.2 1",
}


PASSIVE_LIMIT = np.pi / 4
"""Range of the passive revolutes of the universal and revolute joints of the linear PMs
(+-45 deg); the others keep +-3 rad. Actuated joints get the closed form's stroke."""


def _real(x):
    """A number as a float, or (placements recorded with dual numbers) as it is."""
    return x if _recording() else float(x)


def _exp3(v):
    """``pin.exp3`` (Rodrigues), also for a vector of dual numbers (:func:`placements`)."""
    if not _recording():
        return pin.exp3(np.asarray(v, float))
    v = np.asarray(v, dtype=object)
    angle = _sqrt(sum(v * v))
    if float(getattr(angle, "value", angle)) < 1e-300:
        return np.eye(3)
    k = v / angle
    cross = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]], dtype=object)
    return np.eye(3) + np.sin(angle) * cross + (1.0 - np.cos(angle)) * (cross @ cross)


def _matrix_to_rpy(rotation):
    """``pin.rpy.matrixToRpy``, also for a rotation of dual numbers (away from pitch +-90
    deg, where the generator's rotations are)."""
    if not _recording():
        return tuple(pin.rpy.matrixToRpy(np.asarray(rotation, float)))
    r = np.asarray(rotation, dtype=object)
    pitch = np.arctan2(-r[2, 0] + 0.0 * r[0, 0], _sqrt(r[0, 0] ** 2 + r[1, 0] ** 2))
    return (np.arctan2(r[2, 1] + 0.0 * r[2, 2], r[2, 2]), pitch,
            np.arctan2(r[1, 0] + 0.0 * r[0, 0], r[0, 0]))


def _sqrt(x):
    return x.sqrt() if hasattr(x, "sqrt") else math.sqrt(x)


def _rpy_z_onto(vector):
    """URDF ``rpy`` of the shortest rotation turning the z axis onto ``vector``."""
    turn = pin.Quaternion.FromTwoVectors(np.array([0.0, 0.0, 1.0]), np.asarray(vector, float))
    return tuple(pin.rpy.matrixToRpy(turn.matrix()))


def _origin(xyz=(0, 0, 0), rpy=(0, 0, 0)):
    """A yourdfpy origin (4x4) from URDF ``xyz`` and fixed-axis ``rpy`` (R = Rz Ry Rx)."""
    return pin.SE3(pin.rpy.rpyToMatrix(*np.asarray(rpy, float)), np.asarray(xyz, float)).homogeneous


def _geometry(kind, attrs):
    from yourdfpy import urdf  # heavy (trimesh): only when a URDF is written

    if kind == "cylinder":
        return urdf.Geometry(cylinder=urdf.Cylinder(attrs["radius"], attrs["length"]))
    if kind == "sphere":
        return urdf.Geometry(sphere=urdf.Sphere(attrs["radius"]))
    return urdf.Geometry(box=urdf.Box(np.asarray(attrs["size"], float)))


class UrdfBuilder:
    """Builds one robot: links, joints and visuals as yourdfpy model objects (written by
    yourdfpy), then the closed-loop declarations appended in the ``pm:`` namespace."""

    def __init__(
        self,
        name: str,
        comment: str,
        platform_radius: float,
        base_radius: float,
        motion: str,
        selection: str,
        model: Optional[AnalyticModel] = None,
    ) -> None:
        from yourdfpy import urdf  # heavy (trimesh): only when a URDF is written

        self.robot = urdf.Robot(name=name)
        self.actuator_limits = None if model is None else model.actuator_limits()
        self.passive_limit = 3.0
        self.comment = f" Generated by 'pm-dhj model': {comment} "
        self.base = self.link("base", mass=10.0)
        self.visual(
            self.base,
            ("cylinder", {"radius": base_radius * 1.1, "length": 0.01}),
            "base",
            (0, 0, -0.005),
        )
        self.platform = self.link("platform", mass=1.0)
        self.visual(
            self.platform, ("cylinder", {"radius": platform_radius, "length": 0.01}), "platform"
        )
        self.joint("platform_joint", "floating", "base", "platform")
        self.ext = etree.Element(
            f"{{{NS}}}parallel_manipulator", platform="platform", motion=motion, selection=selection
        )
        self.points: list = []
        self.home_joints: list = []

    def link(self, name: str, mass: float = 0.1) -> Link:
        from yourdfpy import urdf  # heavy (trimesh): only when a URDF is written

        link = urdf.Link(
            name=name,
            inertial=urdf.Inertial(origin=np.eye(4), mass=float(mass), inertia=np.eye(3) * 1e-4),
        )
        self.robot.links.append(link)
        return link

    @staticmethod
    def visual(
        link: Link,
        geometry: Geometry,
        color: str,
        xyz: ArrayLike = (0, 0, 0),
        rpy: ArrayLike = (0, 0, 0),
    ) -> None:
        from yourdfpy import urdf  # heavy (trimesh): only when a URDF is written

        link.visuals.append(
            urdf.Visual(
                origin=_origin(xyz, rpy),
                geometry=_geometry(*geometry),
                material=urdf.Material(
                    name=color, color=urdf.Color(np.array(_COLORS[color].split(), float))
                ),
            )
        )

    def joint(
        self,
        name: str,
        kind: str,
        parent: str,
        child: str,
        xyz: ArrayLike = (0, 0, 0),
        axis: Optional[ArrayLike] = None,
        limit: Optional[tuple[float, ...]] = None,
    ) -> None:
        from yourdfpy import urdf  # heavy (trimesh): only when a URDF is written

        self.robot.joints.append(
            urdf.Joint(
                name=name,
                type=kind,
                parent=parent,
                child=child,
                origin=_origin(xyz),
                axis=None if axis is None else np.asarray(axis, float) / np.linalg.norm(axis),
                limit=None
                if limit is None
                else urdf.Limit(
                    effort=1000.0, velocity=10.0, lower=float(limit[0]), upper=float(limit[1])
                ),
            )
        )

    def revolute(
        self, name: str, parent: str, child: str, axis: ArrayLike, xyz: ArrayLike = (0, 0, 0)
    ) -> None:
        """A revolute joint with the passive range +- :attr:`passive_limit` (an actuated one
        gets the actuator's range in :meth:`actuated`)."""
        limit = (-self.passive_limit, self.passive_limit)
        self.joint(name, "revolute", parent, child, xyz, axis, limit=limit)

    def rod(self, name: str, vector: ArrayLike, radius: float = 0.006) -> Link:
        """A link drawn as a cylinder from its origin along ``vector``."""
        link = self.link(name)
        self.visual(
            link,
            ("cylinder", {"radius": radius, "length": float(np.linalg.norm(vector))}),
            "rod",
            np.asarray(vector) / 2,
            _rpy_z_onto(vector),
        )
        return link

    def actuated(self, joint: str, home_value: float) -> None:
        """Declare ``joint`` actuated, with its home value and the closed form's stroke as its
        ``<limit>`` (:meth:`~pm_dhj.engines.analytic.base.AnalyticModel.actuator_limits`)."""
        from yourdfpy import urdf  # heavy (trimesh): only when a URDF is written

        if self.actuator_limits is not None:
            k = len(self.home_joints)
            urdf_joint = next(j for j in self.robot.joints if j.name == joint)
            urdf_joint.limit = urdf.Limit(
                effort=1000.0,
                velocity=10.0,
                lower=float(self.actuator_limits[0][k]),
                upper=float(self.actuator_limits[1][k]),
            )
        etree.SubElement(self.ext, f"{{{NS}}}actuated", joint=joint)
        self.home_joints.append((joint, home_value))

    def spherical_loop(
        self, name: str, link: str, xyz_on_link: ArrayLike, xyz_on_platform: NDArray[Any]
    ) -> None:
        self.loop(name, "spherical", (link, xyz_on_link), ("platform", xyz_on_platform))
        self.points.append(xyz_on_platform)
        self.visual(self.platform, ("sphere", {"radius": 0.015}), "joint", xyz_on_platform)

    def rigid_loop(
        self,
        name: str,
        link: str,
        xyz_on_platform: NDArray[Any],
        rpy_on_platform: ArrayLike = (0, 0, 0),
    ) -> None:
        """``link``'s frame welded to the platform at ``xyz_on_platform`` (platform point), the
        two frames coinciding at home (``rpy_on_platform``: the link frame's home rotation)."""
        self.loop(name, "rigid", (link, (0, 0, 0)), ("platform", xyz_on_platform, rpy_on_platform))
        self.points.append(xyz_on_platform)
        self.visual(self.platform, ("sphere", {"radius": 0.012}), "joint", xyz_on_platform)

    def loop(self, name: str, kind: str, *sides: LoopSide) -> None:
        """A loop between two (link, xyz[, rpy]) sides, e.g. one inside a limb."""
        loop = etree.SubElement(self.ext, f"{{{NS}}}loop", name=name, type=kind)
        for link, xyz, *rpy in sides:
            attrs = {"link": link, "xyz": format_numbers(xyz)}
            if rpy and np.any(np.abs(rpy[0]) > 1e-15):
                attrs["rpy"] = format_numbers(rpy[0])
            etree.SubElement(loop, f"{{{NS}}}frame", **attrs)

    def text(self, home_pose: NDArray[Any]) -> str:
        from yourdfpy import urdf  # heavy (trimesh): only when a URDF is written

        for k, xyz in enumerate(self.points):
            etree.SubElement(
                self.ext,
                f"{{{NS}}}point",
                name=f"B{k + 1}",
                link="platform",
                xyz=format_numbers(xyz),
            )
        home_attrs = {k: format_numbers(v) for k, v in zip(POSE_COORDS, home_pose)}
        home = etree.SubElement(self.ext, f"{{{NS}}}home", **home_attrs)
        for joint, value in self.home_joints:
            etree.SubElement(home, f"{{{NS}}}joint", name=joint, value=format_numbers(value))
        written = urdf.URDF(robot=self.robot, build_scene_graph=False, load_meshes=False)
        standard = written.write_xml().getroot()
        root = etree.Element("robot", attrib=dict(standard.attrib), nsmap=NSMAP)
        root.append(etree.Comment(self.comment))
        root.extend(list(standard))
        root.append(self.ext)
        numbers_at_stated_precision(root)
        return etree.tostring(
            root, pretty_print=True, xml_declaration=True, encoding="utf-8"
        ).decode()


_STATE = threading.local()
"""While :func:`placements` records: ``lift(field, value)``, the recorder's number type."""


def _recording() -> bool:
    return getattr(_STATE, "lift", None) is not None


class PlacementRecorder(UrdfBuilder):
    """A :class:`UrdfBuilder` that writes nothing and records what the generator places, in
    the generator's own number type (dual numbers under :func:`placements`): per joint
    ``(kind, parent, child, xyz, unit axis or None)``, per loop its sides ``(link, xyz, rpy)``,
    and the platform points."""

    def __init__(self) -> None:  # noqa: D107 (nothing of UrdfBuilder's is built)
        self.joints: dict[str, tuple] = {}
        self.loops: dict[str, tuple] = {}
        self.points: list = []
        self.actuator_limits = None
        self.passive_limit = 3.0
        self.base, self.platform = "base", "platform"

    def link(self, name: str, mass: float = 0.1) -> Any:
        return name

    @staticmethod
    def visual(*args: object, **kwargs: object) -> None:
        return None

    def joint(self, name: str, kind: str, parent: str, child: str, xyz: ArrayLike = (0, 0, 0),
              axis: Optional[ArrayLike] = None, limit: Optional[tuple[float, ...]] = None) -> None:
        unit = None
        if axis is not None:
            a = np.asarray(axis, dtype=object)
            unit = a / _sqrt(sum(a * a))
        self.joints[name] = (kind, parent, child, np.asarray(xyz, dtype=object), unit)

    def rod(self, name: str, vector: ArrayLike, radius: float = 0.006) -> Any:
        return name

    def actuated(self, joint: str, home_value: float) -> None:
        return None

    def loop(self, name: str, kind: str, *sides: LoopSide) -> None:
        self.loops[name] = tuple(
            (link, np.asarray(xyz, dtype=object),
             np.asarray(rpy[0] if rpy else (0.0, 0.0, 0.0), dtype=object))
            for link, xyz, *rpy in sides
        )

    def text(self, home_pose: NDArray[Any]) -> Any:
        return self


@contextlib.contextmanager
def placements(lift: Callable[[str, object], object]) -> Iterator[None]:
    """While the block runs, a generator function (``pm_3rrr_urdf(**design)``) returns a
    :class:`PlacementRecorder` instead of a URDF: the closed form's float fields are
    ``lift(field, value)`` (e.g. dual numbers, one field's derivative 1) and its home
    inverse kinematics and every placement are computed in that number type, by the same
    formulas that write the file. Thread-local."""
    _STATE.lift = lift
    try:
        yield
    finally:
        _STATE.lift = None


def _home(model, home_pose):
    """The closed-form IK at the home pose, unbatched: arrays (m, 3) and (m,)."""
    if _recording():  # positions lifted (the dual arithmetic), angles plain
        pose = np.array([_STATE.lift("", x) if k < 3 else float(x)
                         for k, x in enumerate(home_pose)], dtype=object)
    else:
        pose = np.asarray(home_pose, float)
    ik = model.inverse_kinematics(pose[None])
    if not ik.reachable[0]:
        raise InputError(
            f"{model.name}: home pose {home_pose.tolist()} is unreachable with this "
            f"geometry ({ik.problems[0]}); change the lengths"
        )
    return _First(ik)


class _First:
    """Pose 0 of a batched :class:`~pm_dhj.kinematics.state.ClosedFormIK`."""

    def __init__(self, ik: Any) -> None:
        self.q, self.A, self.B, self.a = ik.q[0], ik.base[0], ik.platform[0], ik.offsets[0]
        self.C = None if ik.rod_start is None else ik.rod_start[0]


def _comment(model):
    """What the file's comment records: the closed form's architecture lengths, and any other
    design field (home height, angles) that differs from its default."""
    names = list(model.geometry_fields())
    names += [
        f.name
        for f in fields(model)
        if f.type in (float, "float")
        and f.name not in names
        and float(getattr(model, f.name)) != float(getattr(type(model), f.name))
    ]
    angles = any(n in model._not_lengths for n in names)
    shown = " ".join(f"{n}={float(getattr(model, n))!r}" for n in names)
    return f"{model.registry_name} {shown} ({'m, rad' if angles else 'm'})"


def _model(closed_form: Callable[..., _Closed], design: Mapping[str, float]) -> _Closed:
    """The closed form built with the SI ``design`` (its fields by name); while
    :func:`placements` records, its float fields are lifted by the recorder's ``lift``."""
    model = closed_form(**design)
    state = getattr(_STATE, "lift", None)
    if state is None:
        return model
    lifted = {f.name: state(f.name, getattr(model, f.name)) for f in fields(model)  # type: ignore[arg-type]
              if isinstance(getattr(model, f.name), float)}
    out = replace(model)  # type: ignore[type-var]
    for name, value in lifted.items():
        object.__setattr__(out, name, value)  # frozen: dual fields bypass its checks
    return out


def _builder(model, robot):
    """The :class:`UrdfBuilder` of closed form ``model``'s URDF (robot ``robot``): its motion,
    default selection, rings and actuator strokes are the closed form's, and passive joints of a
    linear PM get :data:`PASSIVE_LIMIT`; and the closed-form IK at its home."""
    ik = _home(model, model.home_pose)
    if _recording():
        return PlacementRecorder(), ik
    b = UrdfBuilder(
        robot,
        _comment(model),
        model.ra,
        model.rb,
        model.motion.name,
        model.default_selection,
        model=model,
    )
    if model.linear_actuators:
        b.passive_limit = PASSIVE_LIMIT
    return b, ik


def _slider(b, n, axis_point, length):
    """Actuated prismatic along world z through ``axis_point`` with a carriage link."""
    carriage = b.link(f"carriage_{n}")
    b.visual(carriage, ("box", {"size": (0.04, 0.04, 0.03)}), "slider")
    b.visual(b.base, ("cylinder", {"radius": 0.008, "length": 2 * length}), "rail", axis_point)
    b.joint(
        f"slider_{n}",
        "prismatic",
        "base",
        f"carriage_{n}",
        xyz=axis_point,
        axis=(0, 0, 1),
        limit=(-2 * length, 2 * length),
    )
    return f"carriage_{n}"


def pm_2pus_2prs_urdf(**design: float) -> str:
    """The reference mechanism (docs: the reference mechanism); ``design``: the SI fields of
    :class:`~pm_dhj.engines.analytic.Pm2PUS2PRS` (``ra``, ``rb``, ``l``, ``home_z``)."""
    model = _model(Pm2PUS2PRS, design)
    b, ik = _builder(model, "pm_2pus_2prs")
    l = model.l
    for i in range(4):
        n = i + 1
        parent = _slider(b, n, ik.A[i], l)
        rod_vec = ik.B[i] - ik.C[i]
        if i in (0, 2):
            b.link(f"ucross_{n}", mass=0.01)
            b.revolute(f"u_{n}_x", parent, f"ucross_{n}", (1, 0, 0))
            b.revolute(f"u_{n}_y", f"ucross_{n}", f"rod_{n}", (0, 1, 0))
        else:
            b.revolute(f"r_{n}", parent, f"rod_{n}", (1, 0, 0))
        b.rod(f"rod_{n}", rod_vec)
        b.actuated(f"slider_{n}", ik.q[i])
        b.spherical_loop(f"sph_{n}", f"rod_{n}", rod_vec, ik.a[i])
    return b.text(model.home_pose)


def pm_2rus_2rrs_urdf(**design: float) -> str:
    """The reference mechanism with rotary actuators (paper's case 2): cranks at the base;
    ``design``: the SI fields of :class:`~pm_dhj.engines.analytic.Pm2RUS2RRS`."""
    model = _model(Pm2RUS2RRS, design)
    b, ik = _builder(model, "pm_2rus_2rrs")
    h = model.h
    axes = model.crank_axes()
    for i in range(4):
        n = i + 1
        radial = ik.A[i] / np.linalg.norm(ik.A[i])
        b.revolute(f"crank_{n}", "base", f"crank_{n}", axes[i], xyz=ik.A[i])
        b.rod(f"crank_{n}", h * radial, radius=0.012)
        # the crank frame at its home angle q0: express the rod in it (a turn about the crank axis)
        to_crank = _exp3(ik.q[i] * axes[i] / np.linalg.norm(axes[i])).T
        rod_vec = to_crank @ (ik.B[i] - ik.C[i])
        if i in (0, 2):
            second = np.cross(axes[i], rod_vec)
            b.link(f"ucross_{n}", mass=0.01)
            b.revolute(f"u_{n}_a", f"crank_{n}", f"ucross_{n}", axes[i], xyz=h * radial)
            b.revolute(f"u_{n}_b", f"ucross_{n}", f"rod_{n}", second)
        else:
            b.revolute(f"r_{n}", f"crank_{n}", f"rod_{n}", axes[i], xyz=h * radial)
        b.rod(f"rod_{n}", rod_vec)
        b.actuated(f"crank_{n}", ik.q[i])
        b.spherical_loop(f"sph_{n}", f"rod_{n}", rod_vec, ik.a[i])
    return b.text(model.home_pose)


def pm_3prs_urdf(**design: float) -> str:
    """3-PRS: sliders along z, revolutes with tangential axes, spherical joints on the platform;
    ``design``: the SI fields of :class:`~pm_dhj.engines.analytic.Pm3PRS`."""
    model = _model(Pm3PRS, design)
    b, ik = _builder(model, "pm_3prs")
    l = model.l
    for i in range(3):
        n = i + 1
        parent = _slider(b, n, ik.C[i] - ik.q[i] * np.array([0, 0, 1.0]), l)
        rod_vec = ik.B[i] - ik.C[i]
        tangent = np.cross([0, 0, 1.0], ik.C[i])
        b.revolute(f"r_{n}", parent, f"rod_{n}", tangent)
        b.rod(f"rod_{n}", rod_vec)
        b.actuated(f"slider_{n}", ik.q[i])
        b.spherical_loop(f"sph_{n}", f"rod_{n}", rod_vec, ik.a[i])
    return b.text(model.home_pose)


def pm_3rps_urdf(**design: float) -> str:
    """3-RPS (Lee & Shah): tangential revolutes at the base, actuated legs, spherical joints;
    ``design``: the SI fields of :class:`~pm_dhj.engines.analytic.Pm3RPS`."""
    model = _model(Pm3RPS, design)
    b, ik = _builder(model, "pm_3rps")
    for i in range(3):
        _leg(b, i + 1, ik.A[i], ik.B[i], ik.a[i], ik.q[i], [np.cross([0, 0, 1.0], ik.A[i])], "r")
    return b.text(model.home_pose)


def _leg(b, n, base_point, platform_point, offset, length, base_axes, tag):
    """Revolute(s) at ``base_point`` (one: R, two: U), then the actuated prismatic ``leg_n``
    along the home direction; the piston's origin is the spherical joint, so ``q = |B - A|``."""
    direction = platform_point - base_point
    names = [f"{tag}_{n}"] if len(base_axes) == 1 else [f"{tag}_{n}_{k}" for k in "ab"]
    parent = "base"
    for k, (name, axis) in enumerate(zip(names, base_axes)):
        child = f"cylinder_{n}" if k == len(base_axes) - 1 else f"{tag}cross_{n}"
        if child != f"cylinder_{n}":
            b.link(child, mass=0.01)
        b.revolute(name, parent, child, axis, xyz=base_point if k == 0 else (0, 0, 0))
        parent = child
    b.rod(f"cylinder_{n}", 0.6 * direction, radius=0.012)
    b.rod(f"piston_{n}", -0.5 * direction)
    b.joint(
        f"leg_{n}",
        "prismatic",
        f"cylinder_{n}",
        f"piston_{n}",
        axis=direction,
        limit=(0.0, 3 * length),
    )
    b.actuated(f"leg_{n}", length)
    if offset is not None:
        b.spherical_loop(f"sph_{n}", f"piston_{n}", (0.0, 0.0, 0.0), offset)


def gough_stewart_urdf(**design: float) -> str:
    """6-UPS Gough-Stewart: universal joints at the base, actuated legs, spherical joints;
    ``design``: the SI fields of :class:`~pm_dhj.engines.analytic.GoughStewart6UPS` (lengths
    and the half-angles ``beta_b``, ``beta_p`` of the joint pairs, rad)."""
    model = _model(GoughStewart6UPS, design)
    b, ik = _builder(model, "pm_6ups")
    for i in range(6):
        u = ik.B[i] - ik.A[i]
        first = np.cross([0, 0, 1.0], u)
        _leg(b, i + 1, ik.A[i], ik.B[i], ik.a[i], ik.q[i], [first, np.cross(u, first)], "u")
    return b.text(model.home_pose)


def _planar_rrr_urdf(model, name):
    """A planar n-RRR: revolutes about z, frames world-aligned at zero joint values; the
    proximal link's zero points along x, so the actuated value is the absolute arm angle."""
    b, ik = _builder(model, name)
    z = (0.0, 0.0, 1.0)
    for i in range(model.n_actuated):
        n, q = i + 1, _real(ik.q[i])
        turn = _exp3(-q * np.array(z))  # world -> arm frame at home
        b.revolute(f"a_{n}", "base", f"proximal_{n}", z, xyz=ik.A[i])
        b.rod(f"proximal_{n}", (model.l1, 0.0, 0.0), radius=0.01)
        b.revolute(f"c_{n}", f"proximal_{n}", f"distal_{n}", z, xyz=(model.l1, 0.0, 0.0))
        distal = turn @ (ik.B[i] - ik.C[i])
        b.rod(f"distal_{n}", distal)
        b.revolute(f"b_{n}", f"distal_{n}", f"end_{n}", z, xyz=distal)
        b.link(f"end_{n}", mass=0.01)
        b.actuated(f"a_{n}", q)
        b.rigid_loop(f"weld_{n}", f"end_{n}", ik.a[i], (0.0, 0.0, q))
    return b.text(model.home_pose)


def pm_3rrr_urdf(**design: float) -> str:
    """Planar 3-RRR (TxTyRz, over-constrained in 3D): rigid loops onto the platform;
    ``design``: the SI fields of :class:`~pm_dhj.engines.analytic.Pm3RRR`."""
    return _planar_rrr_urdf(_model(Pm3RRR, design), "pm_3rrr")


def pm_4rrr_urdf(**design: float) -> str:
    """Redundantly actuated planar 4-RRR (four actuators, three freedoms); ``design``: the SI
    fields of :class:`~pm_dhj.engines.analytic.Pm4RRR`."""
    return _planar_rrr_urdf(_model(Pm4RRR, design), "pm_4rrr")


def delta_urdf(**design: float) -> str:
    """Clavel's Delta: rotary arms, each forearm a parallelogram of four revolutes (three tree
    revolutes and a spherical loop inside the limb), revolutes about the arm axis at both ends
    of it, and a rigid loop onto the platform; ``design``: the SI fields of
    :class:`~pm_dhj.engines.analytic.Delta`."""
    model = _model(Delta, design)
    b, ik = _builder(model, "pm_delta")
    for i in range(3):
        _delta_limb(b, i + 1, ik, i, model)
    return b.text(model.home_pose)


def _delta_limb(b, n, ik, i, model):
    radial = ik.A[i] / np.linalg.norm(ik.A[i])
    s = np.cross(radial, [0.0, 0.0, 1.0])
    q = _real(ik.q[i])
    home = _exp3(q * s)  # arm, bars and rods frames at home
    u = home.T @ (ik.B[i] - ik.C[i]) / model.l2  # rods' direction in those frames
    normal = np.cross(s, u)
    half = 0.5 * model.w * s
    b.revolute(f"arm_{n}", "base", f"arm_{n}", s, xyz=ik.A[i])
    b.rod(f"arm_{n}", model.l1 * radial, radius=0.01)
    b.revolute(f"elbow_{n}", f"arm_{n}", f"upper_bar_{n}", s, xyz=model.l1 * radial)
    b.rod(f"upper_bar_{n}", 2 * half)
    b.revolute(f"pa_{n}_1", f"upper_bar_{n}", f"rod_{n}_1", normal, xyz=half)
    b.rod(f"rod_{n}_1", model.l2 * u)
    b.revolute(f"pa_{n}_2", f"rod_{n}_1", f"lower_bar_{n}", normal, xyz=model.l2 * u)
    b.rod(f"lower_bar_{n}", -2 * half)
    b.revolute(f"pa_{n}_3", f"upper_bar_{n}", f"rod_{n}_2", normal, xyz=-half)
    b.rod(f"rod_{n}_2", model.l2 * u)
    b.loop(
        f"parallelogram_{n}",
        "spherical",
        (f"rod_{n}_2", model.l2 * u),
        (f"lower_bar_{n}", -2 * half),
    )
    b.revolute(f"wrist_{n}", f"lower_bar_{n}", f"end_{n}", s, xyz=-half)
    b.link(f"end_{n}", mass=0.01)
    b.actuated(f"arm_{n}", q)
    b.rigid_loop(f"weld_{n}", f"end_{n}", ik.a[i], _matrix_to_rpy(home))


def pm_3upu_urdf(**design: float) -> str:
    """Tsai's 3-UPU: base U (tangent first), actuated leg, platform U with the axes parallel to
    the base U's in reverse order, rigid loops onto the platform; ``design``: the SI fields of
    :class:`~pm_dhj.engines.analytic.Pm3UPU`."""
    model = _model(Pm3UPU, design)
    b, ik = _builder(model, "pm_3upu")
    for i in range(3):
        n = i + 1
        leg = ik.B[i] - ik.A[i]
        first = np.cross([0.0, 0.0, 1.0], ik.A[i])
        second = np.cross(first, leg)
        _leg(b, n, ik.A[i], ik.B[i], None, ik.q[i], [first, second], "u")
        b.link(f"pcross_{n}", mass=0.01)
        b.revolute(f"v_{n}_b", f"piston_{n}", f"pcross_{n}", second)
        b.revolute(f"v_{n}_a", f"pcross_{n}", f"end_{n}", first)
        b.link(f"end_{n}", mass=0.01)
        b.rigid_loop(f"weld_{n}", f"end_{n}", ik.a[i])
    return b.text(model.home_pose)


__all__ = [
    "PlacementRecorder",
    "placements",
    "UrdfBuilder",
    "delta_urdf",
    "pm_3rrr_urdf",
    "pm_3upu_urdf",
    "pm_4rrr_urdf",
    "gough_stewart_urdf",
    "pm_2pus_2prs_urdf",
    "pm_2rus_2rrs_urdf",
    "pm_3prs_urdf",
    "pm_3rps_urdf",
]
